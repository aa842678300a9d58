//! `vswarm-twin dataset` and `dataset eval`: labelled synthetic frames for the robots' detector,
//! and the real detector scored on them.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use indicatif::ProgressBar;
use vswarm_dataset::eval::eval_dataset;
use vswarm_dataset::{DatasetCamera, DatasetSpec, End, Progress, Split, Target, generate};
use vswarm_spec::{load_arena, load_robot_model};

use super::outputs::lock_output;
use super::progress::{progress_bar, stop_on_signals};
use super::project_files::resolve;
use super::render_rig::{
    MeasureFiles, RenderArgs, load_detector_pool, robot_camera_files, robot_cameras,
};
use super::vision_params::write_json;
use crate::error::CliError;
use crate::values::{named, parse_count};

/// The options of `dataset`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct DatasetArgs {
    #[command(subcommand)]
    pub action: Option<DatasetAction>,

    /// The dataset spec (TOML); see datasets/README.md.
    #[arg(value_name = "SPEC.toml", required = true)]
    pub spec: Option<PathBuf>,

    /// Directory receiving the dataset; it must be new or empty unless --resume or --force.
    #[arg(long, value_name = "DIR", required = true)]
    pub out: Option<PathBuf>,

    /// Go on with a dataset generation that was interrupted (frames already written are kept).
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,

    /// Delete what the output directory holds and start over.
    #[arg(long)]
    pub force: bool,

    /// Worker threads [default: one per core].
    #[arg(long, value_parser = parse_count, allow_hyphen_values = true)]
    pub threads: Option<u64>,

    /// No progress bar.
    #[arg(long)]
    pub no_progress: bool,

    #[command(flatten)]
    pub files: MeasureFiles,

    #[command(flatten)]
    pub render: RenderArgs,
}

/// The subcommands of `dataset`.
#[derive(Debug, Subcommand)]
pub enum DatasetAction {
    /// Run the real detector on a dataset's unwarped frames and report COCO AP@0.5,
    /// AP@[.5:.95] and recall by box size and distance band.
    Eval(DatasetEvalArgs),
}

/// The options of `dataset eval`.
#[derive(Debug, Args)]
pub struct DatasetEvalArgs {
    /// The dataset directory.
    pub dir: PathBuf,

    /// Splits to score (repeatable) [default: all three].
    #[arg(long, value_parser = named::<Split>())]
    pub split: Vec<Split>,

    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,

    /// Robot model (TOML), for its detector model path.
    #[arg(long, value_name = "FILE", default_value = "robot_models/thymio2.toml")]
    pub robot_model: PathBuf,

    #[command(flatten)]
    pub render: RenderArgs,
}

struct Bar(Option<ProgressBar>);

impl Progress for Bar {
    fn start(&self, total: u64, done: u64) {
        if let Some(bar) = &self.0 {
            bar.set_length(total);
            bar.set_position(done);
            bar.reset_eta();
        }
    }

    fn frame_done(&self) {
        if let Some(bar) = &self.0 {
            bar.inc(1);
        }
    }
}

fn bar(hidden: bool, what: &str) -> Bar {
    if hidden {
        return Bar(None);
    }
    Bar(Some(progress_bar(
        0,
        &format!("{{pos}}/{{len}} {what}, {{elapsed}} elapsed, eta {{eta}}"),
    )))
}

/// Whether `dir` exists and holds anything.
/// What `dir` holds besides its lock file.
fn entries_besides(dir: &Path, lock: &Path) -> Vec<std::path::PathBuf> {
    std::fs::read_dir(dir).map_or(Vec::new(), |entries| {
        entries
            .flatten()
            .map(|e| e.path())
            .filter(|p| p != lock)
            .collect()
    })
}

pub fn run(args: &DatasetArgs) -> Result<(), CliError> {
    if let Some(DatasetAction::Eval(eval_args)) = &args.action {
        return run_eval(eval_args);
    }
    let spec_path = args.spec.as_deref().expect("clap requires the spec");
    let out = args.out.as_deref().expect("clap requires --out");
    let spec_text = std::fs::read_to_string(spec_path)
        .map_err(|e| CliError::bad_input(format!("dataset spec {}: {e}", spec_path.display())))?;
    let spec = DatasetSpec::parse(&spec_text, spec_path)?;
    if out.is_file() {
        return Err(CliError::bad_input(format!(
            "--out {}: a file, expected a directory",
            out.display()
        )));
    }
    let arena = load_arena(&resolve(&args.files.arena))?;
    let model = load_robot_model(&resolve(&args.files.robot_model))?;
    let numbers: Vec<u32> = robot_camera_files(&args.render)?
        .iter()
        .map(|f| f.calibration.robot)
        .collect();
    let cameras: Vec<DatasetCamera> = robot_cameras(&args.render, &model)?
        .into_iter()
        .enumerate()
        .map(|(i, camera)| DatasetCamera {
            robot: numbers.get(i).copied().unwrap_or(1),
            camera,
        })
        .collect();
    let existed = out.exists();
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::bad_input(format!("--out {}: cannot create: {e}", out.display())))?;
    let lock = lock_output(out)?;
    let others = entries_besides(out, lock.path());
    if !others.is_empty() && !args.resume && !args.force {
        drop(lock);
        if !existed {
            let _ = std::fs::remove_dir(out);
        }
        return Err(CliError::bad_input(format!(
            "--out {}: the directory is not empty; give --resume to go on with the dataset there \
             or --force to replace it",
            out.display()
        )));
    }
    if args.force {
        for entry in others {
            let cleared = if entry.is_dir() {
                std::fs::remove_dir_all(&entry)
            } else {
                std::fs::remove_file(&entry)
            };
            cleared.map_err(|e| {
                CliError::failed(format!("--force: cannot clear {}: {e}", entry.display()))
            })?;
        }
    }

    let stop = stop_on_signals();
    let progress = bar(args.no_progress, "frames");
    let started = std::time::Instant::now();
    let target = Target {
        dir: out,
        spec_text: &spec_text,
        threads: args.threads.map(|t| t as usize),
    };
    let end = generate(&spec, &arena, &model, &cameras, &target, &progress, &stop)
        .map_err(CliError::failed)?;
    if let Some(bar) = &progress.0 {
        bar.finish_and_clear();
    }
    match end {
        End::Interrupted { stored, total } => Err(CliError::failed(format!(
            "interrupted: {stored} of {total} frames are in {}; --resume goes on",
            out.display()
        ))),
        End::Finished { frames } => {
            let seconds = started.elapsed().as_secs_f64();
            println!(
                "{}: {frames} scenes in {seconds:.1} s ({:.0} frames/s); {}/README.md, coco/, labels/, tfrecord/",
                spec.name,
                frames as f64 / seconds.max(1e-9),
                out.display()
            );
            Ok(())
        }
    }
}

fn run_eval(args: &DatasetEvalArgs) -> Result<(), CliError> {
    let model = load_robot_model(&resolve(&args.robot_model))?;
    let pool = load_detector_pool(&args.render, &model)?;
    let splits: Vec<Split> = if args.split.is_empty() {
        Split::ALL.to_vec()
    } else {
        args.split.clone()
    };
    let progress = bar(args.json, "images");
    let report = eval_dataset(&args.dir, &splits, &pool, |done, total| {
        if let Some(bar) = &progress.0 {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
    })
    .map_err(CliError::bad_input)?;
    if let Some(bar) = &progress.0 {
        bar.finish_and_clear();
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        return write_json(&mut out, &report)
            .map_err(|e| CliError::failed(format!("writing the report: {e}")));
    }
    let f = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.3}"));
    let mut write = || -> std::io::Result<()> {
        writeln!(
            out,
            "{} unwarped images ({}): thymio AP@0.5 {}, AP@[.5:.95] {}; feet AP@0.5 {}",
            report.images,
            report.splits.join(", "),
            f(report.ap50),
            f(report.ap),
            f(report.feet_ap50)
        )?;
        for (name, r) in &report.recall_by_size {
            writeln!(out, "  recall ({name} boxes, IoU .5:.95): {}", f(*r))?;
        }
        for b in &report.recall_by_distance {
            writeln!(
                out,
                "  recall at IoU 0.5, robots {}-{} m: {} ({} robots)",
                b.from_m,
                b.to_m,
                f(b.recall),
                b.count
            )?;
        }
        writeln!(out, "detections: {}", report.detections_file)
    };
    write().map_err(|e| CliError::failed(format!("writing the report: {e}")))
}
