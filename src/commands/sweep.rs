//! `vswarm-twin sweep`, `sweep collect`, `plot` and `report`: parameter studies on this machine
//! or as a Slurm job array, their tables, plots and the beta0 report.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use clap::{Args, Subcommand};
use indicatif::ProgressBar;
use vswarm_record::{McapRecorder, RecordingOptions};
use vswarm_sim::{SimConfig, Simulation, VisionSource};
use vswarm_spec::{Arena, RobotModel, load_arena, load_robot_model};
use vswarm_study::adaptive;
use vswarm_study::shards::{
    JobInputs, Manifest, collect, emit_slurm, read_manifest, shard_runs, shard_store,
};
use vswarm_study::tables::write_tables;
use vswarm_study::{
    ModelKind, RunLength, RunRow, RunSetup, RunStore, Study, SweepEnd, SweepOptions, SweepProgress,
    plot, report, sweep,
};

use super::outputs::lock_output;
use super::progress::{progress_bar, stop_on_signals};
use super::project_files::resolve;
use super::render_rig::{RenderArgs, render_flags, render_inputs, render_rig};
use super::run_metadata::RunDescription;
use crate::error::CliError;
use crate::values::{parse_count, parse_positive, parse_whole};

/// The options of `sweep`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub action: Option<SweepAction>,

    /// The study file (TOML); see studies/README.md.
    #[arg(value_name = "STUDY.toml", required = true)]
    pub study: Option<PathBuf>,

    /// Directory receiving runs/, results.csv, results.parquet, aggregate.csv and plots/
    /// [default: beside the study file, named after it].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,

    /// Worker threads [default: one per core].
    #[arg(long, value_parser = parse_count, allow_hyphen_values = true)]
    pub threads: Option<u64>,

    /// Discard runs already stored in the output directory and start over.
    #[arg(long)]
    pub force: bool,

    /// Add repetitions in batches (the study's `repetitions` each) until the 95 % interval of
    /// the fitted P optimum of the one swept parameter is narrower than WIDTH, or
    /// --max-repetitions is reached.
    #[arg(long, value_name = "WIDTH", value_parser = parse_positive, allow_hyphen_values = true,
          conflicts_with_all = ["emit_slurm", "shard", "run"])]
    pub target_ci: Option<f64>,

    /// The most repetitions --target-ci may add up to; with --emit-slurm, the repetitions of
    /// the emitted array.
    #[arg(long, value_name = "N", value_parser = parse_count, allow_hyphen_values = true)]
    pub max_repetitions: Option<u64>,

    /// Write a Slurm job array (sweep.sbatch, shards.tsv, manifest.json) into DIR instead of
    /// running.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["shard", "out"])]
    pub emit_slurm: Option<PathBuf>,

    /// Array tasks of the emitted job (at most one per run).
    #[arg(long, default_value = "16", value_parser = parse_count, allow_hyphen_values = true)]
    pub shards: u64,

    /// Run only this shard of an emitted study (what each array task does).
    #[arg(long, requires = "shard_dir", value_parser = parse_whole, allow_hyphen_values = true)]
    pub shard: Option<u64>,

    /// The directory written by --emit-slurm, for --shard.
    #[arg(long, value_name = "DIR", requires = "shard")]
    pub shard_dir: Option<PathBuf>,

    /// No progress bar.
    #[arg(long)]
    pub no_progress: bool,

    /// Repeat one run alone (its key or seed, as in results.csv or runs/) and print its row as
    /// JSON; nothing is stored.
    #[arg(long, value_name = "KEY|SEED", conflicts_with_all = ["emit_slurm", "shard"])]
    pub run: Option<String>,

    /// With --run, record the run as MCAP (a twin study's run; replaced only with --force), for
    /// `analyze`, `export` or Foxglove.
    #[arg(long, value_name = "FILE.mcap", requires = "run")]
    pub record: Option<PathBuf>,

    #[command(flatten)]
    pub render: RenderArgs,
}

/// The subcommands of `sweep`.
#[derive(Debug, Subcommand)]
pub enum SweepAction {
    /// Merge the shards written by the array tasks of `sweep --emit-slurm DIR` into the study's
    /// tables and plots; partial or duplicate shard outputs are refused.
    Collect(CollectArgs),
}

/// The options of `sweep collect`.
#[derive(Debug, Args)]
pub struct CollectArgs {
    /// The directory given to --emit-slurm.
    pub dir: PathBuf,

    /// Directory receiving the tables and plots [default: DIR].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// The options of `plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The study file the results belong to.
    #[arg(value_name = "STUDY.toml")]
    pub study: PathBuf,

    /// The directory holding aggregate.csv [default: the study's default output directory];
    /// plots go to its plots/.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// The options of `report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Output directory of the idealised model's study (holding results.csv).
    #[arg(long, value_name = "DIR")]
    pub idealised: PathBuf,

    /// Output directory of the twin's study with the same swept gain.
    #[arg(long, value_name = "DIR")]
    pub twin: PathBuf,

    /// Output directories of twin ablation studies (the same sweep with one physical parameter
    /// changed), as LABEL=DIR (repeatable).
    #[arg(long, value_name = "LABEL=DIR", value_parser = parse_labelled_dir)]
    pub ablation: Vec<(String, PathBuf)>,

    /// Output directories of the twin's study under other perception models (the same sweep
    /// with `perception = ...`), as LABEL=DIR (repeatable).
    #[arg(long, value_name = "LABEL=DIR", value_parser = parse_labelled_dir)]
    pub perception: Vec<(String, PathBuf)>,

    /// The embodiment ladder: a TOML file of `[[rung]]` entries (name, study directory, change,
    /// optional `against`), see studies/beta0_report/ladder.toml.
    #[arg(long, value_name = "FILE")]
    pub ladder: Option<PathBuf>,

    /// Output directory of the idealised model's sweep of alpha0 (for the alpha0 checks).
    #[arg(long, value_name = "DIR", requires = "alpha0_twin")]
    pub alpha0_idealised: Option<PathBuf>,

    /// Output directory of the twin's sweep of alpha0 (for the alpha0 checks).
    #[arg(long, value_name = "DIR", requires = "alpha0_idealised")]
    pub alpha0_twin: Option<PathBuf>,

    /// The swept gain whose optimum is compared.
    #[arg(long, default_value = "beta0")]
    pub parameter: String,

    /// The Markdown file to write (plots beside it).
    #[arg(long, value_name = "FILE", default_value = "beta0_report.md")]
    pub out: PathBuf,

    /// Also write the report's figures as JSON to this file.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// The options of `perception-report`.
#[derive(Debug, Args)]
pub struct PerceptionReportArgs {
    /// The reference source's runs, as LABEL=FILE (the reports of `run --json`, one after
    /// another).
    #[arg(long, value_name = "LABEL=FILE", value_parser = parse_labelled_dir)]
    pub reference: (String, PathBuf),

    /// Another source's runs, as LABEL=FILE (repeatable).
    #[arg(long, value_name = "LABEL=FILE", value_parser = parse_labelled_dir)]
    pub source: Vec<(String, PathBuf)>,

    /// A `perception-check --json` report for the detection level.
    #[arg(long, value_name = "FILE")]
    pub check: Option<PathBuf>,

    /// The Markdown file to write.
    #[arg(long, value_name = "FILE", default_value = "perception_validation.md")]
    pub out: PathBuf,
}

fn parse_labelled_dir(text: &str) -> Result<(String, PathBuf), String> {
    let (label, dir) = text
        .split_once('=')
        .ok_or_else(|| format!("'{text}': expected LABEL=DIR"))?;
    if label.is_empty() {
        return Err(format!("'{text}': the label before '=' is empty"));
    }
    Ok((label.to_string(), PathBuf::from(dir)))
}

/// The study file (found in the project when the path is not there), read and checked; an
/// emitted study's arena and robot model are the ones its manifest pinned.
fn load_study(path: &Path, emitted: Option<&Manifest>) -> Result<Study, CliError> {
    let (arena, robot) = emitted.and_then(Manifest::twin_files).unwrap_or_else(|| {
        (
            resolve(Path::new("arenas/vswarm_9x6.toml")),
            resolve(Path::new("robot_models/thymio2.toml")),
        )
    });
    Study::load(&resolve(path), (&arena, &robot)).map_err(|e| CliError::bad_input(e.to_string()))
}

/// The manifest of an emitted study, refused when any input it pinned has changed since, or
/// when `study` is not what was emitted.
fn emitted_manifest(dir: &Path) -> Result<Manifest, CliError> {
    let manifest = read_manifest(dir).map_err(CliError::bad_input)?;
    manifest.check_inputs(dir).map_err(CliError::bad_input)?;
    Ok(manifest)
}

fn check_emitted(study: &Study, manifest: &Manifest, dir: &Path) -> Result<(), CliError> {
    if study.fingerprint() != manifest.fingerprint {
        return Err(CliError::bad_input(format!(
            "{}: {} is not the study that was emitted there (its settings or files differ); \
             emit it again into a new directory",
            dir.display(),
            study.path.display()
        )));
    }
    Ok(())
}

/// The default output directory: beside the study file, named after it.
fn default_out(study: &Study) -> PathBuf {
    let stem = study
        .path
        .file_stem()
        .map_or("study".into(), |s| s.to_string_lossy().into_owned());
    study.path.with_file_name(stem)
}

/// The arena and robot model of a twin study.
fn twin_files(study: &Study) -> Result<(Option<Arena>, Option<RobotModel>), CliError> {
    match study.model {
        ModelKind::Abm => Ok((None, None)),
        ModelKind::Twin(_) => {
            let arena = load_arena(&study.arena)?;
            let robot = load_robot_model(&study.robot_model)?;
            Ok((Some(arena), Some(robot)))
        }
    }
}

/// Builds each run's twin: oracle vision directly, rendered vision with cameras (and the
/// detector) found as `run` finds them.
fn twin_builder(
    render: &RenderArgs,
) -> impl Fn(&Arena, &RobotModel, &SimConfig) -> Result<Simulation, String> + Sync + '_ {
    move |arena, robot, config| match config.vision {
        VisionSource::Oracle => Simulation::new(arena, robot, config).map_err(|e| e.to_string()),
        source => {
            let with_detector = source == VisionSource::RenderDetector;
            let rig = render_rig(render, arena, robot, config.seed, with_detector)
                .map_err(|e| e.to_string())?;
            Simulation::rendered(arena, robot, config, rig).map_err(|e| e.to_string())
        }
    }
}

/// An indicatif bar over runs, or nothing.
struct Bar(Option<ProgressBar>);

impl SweepProgress for Bar {
    fn start(&self, total: usize, done: usize) {
        if let Some(bar) = &self.0 {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
            bar.reset_eta();
        }
    }

    fn run_finished(&self) {
        if let Some(bar) = &self.0 {
            bar.inc(1);
        }
    }
}

fn runs_bar(hidden: bool) -> Bar {
    if hidden {
        return Bar(None);
    }
    Bar(Some(progress_bar(
        0,
        "{pos}/{len} runs, {elapsed} elapsed, eta {eta}",
    )))
}

pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    if let Some(SweepAction::Collect(collect_args)) = &args.action {
        return run_collect(collect_args);
    }
    let study_path = args.study.as_deref().expect("clap requires the study");
    // An array task checks what it was emitted with before anything else.
    let emitted = match (args.shard, &args.shard_dir) {
        (Some(_), Some(dir)) => Some(emitted_manifest(dir)?),
        _ => None,
    };
    let mut study = load_study(study_path, emitted.as_ref())?;
    if let (Some(manifest), Some(dir)) = (&emitted, &args.shard_dir) {
        check_emitted(&study, manifest, dir)?;
    }
    if let Some(target) = args.target_ci {
        if args.max_repetitions.is_none() {
            return Err(CliError::bad_input(format!(
                "--target-ci {target} needs --max-repetitions N, the most repetitions to grow to"
            )));
        }
        adaptive::check_adaptable(&study).map_err(CliError::bad_input)?;
    }
    let batch = study.repetitions;
    if let (Some(max), None) = (args.max_repetitions, args.target_ci) {
        if args.emit_slurm.is_none() {
            return Err(CliError::bad_input(
                "--max-repetitions goes with --target-ci (or --emit-slurm)",
            ));
        }
        study.repetitions = u32::try_from(max)
            .map_err(|_| CliError::bad_input(format!("--max-repetitions {max}: too large")))?;
    }
    let runs = study.runs();
    let (arena, robot) = twin_files(&study)?;
    // Every run's configuration is checked before anything is written or run.
    vswarm_study::sweep::setups(&study, arena.as_ref(), robot.as_ref(), &runs)
        .map_err(CliError::bad_input)?;

    if let Some(wanted) = &args.run {
        return run_one(&study, &runs, wanted, arena.as_ref(), robot.as_ref(), args);
    }

    if let Some(dir) = &args.emit_slurm {
        let binary = std::env::current_exe()
            .map_err(|e| CliError::failed(format!("cannot find this binary: {e}")))?;
        let files = match (&study.model, robot.as_ref()) {
            (ModelKind::Twin(vision), Some(robot)) if *vision != VisionSource::Oracle => {
                render_inputs(&args.render, robot, *vision == VisionSource::RenderDetector)?
            }
            _ => Vec::new(),
        };
        let options = render_flags(&args.render)?;
        let job = JobInputs {
            binary: &binary,
            files: &files,
            options: &options,
        };
        let script = emit_slurm(&study, &runs, dir, args.shards as usize, &job)
            .map_err(CliError::bad_input)?;
        println!(
            "{} runs of {} in a job array: sbatch {}\nthen: vswarm-twin sweep collect {}",
            runs.len(),
            study.name,
            script.display(),
            dir.display()
        );
        return Ok(());
    }

    let (runs, store, _lock) = match (args.shard, &args.shard_dir) {
        (Some(shard), Some(dir)) => {
            let manifest = emitted.expect("read above for a shard");
            let shard = shard as usize;
            if shard >= manifest.shards {
                return Err(CliError::bad_input(format!(
                    "--shard {shard}: {} has shards 0 to {}",
                    dir.display(),
                    manifest.shards - 1
                )));
            }
            let store = shard_store(dir, shard).map_err(CliError::bad_input)?;
            let lock = lock_output(store.dir())?;
            manifest.apply(&mut study);
            (
                shard_runs(&study.runs(), shard, manifest.shards),
                store,
                lock,
            )
        }
        _ => {
            let out = args.out.clone().unwrap_or_else(|| default_out(&study));
            let store = RunStore::open(&out).map_err(CliError::bad_input)?;
            let lock = lock_output(&out)?;
            if args.force {
                store.clear().map_err(CliError::failed)?;
            }
            (runs, store, lock)
        }
    };

    // Runs of a changed study in the output are refused before anything runs; the others found
    // are counted for the closing line.
    let mut stored_before = 0;
    for run in &runs {
        let stored = store.get(&study, run).map_err(|e| match args.shard {
            Some(_) => CliError::bad_input(e),
            None => CliError::bad_input(format!("{e}; use another --out or --force to start over")),
        })?;
        stored_before += usize::from(stored.is_some());
    }
    let stop = stop_on_signals();
    let bar = runs_bar(args.no_progress);
    let options = SweepOptions {
        threads: args.threads.map(|t| t as usize),
    };
    let builder = twin_builder(&args.render);
    let started = std::time::Instant::now();
    let mut runs = runs;
    let end = loop {
        let end = sweep(
            &study,
            &runs,
            &store,
            arena.as_ref(),
            robot.as_ref(),
            &builder,
            &options,
            &bar,
            &stop,
        )
        .map_err(CliError::failed)?;
        let (Some(target), Some(max), SweepEnd::Finished(rows)) =
            (args.target_ci, args.max_repetitions, &end)
        else {
            break end;
        };
        let so_far = adaptive::optimum_so_far(&study, rows, study.seed);
        let next = adaptive::next_repetitions(&so_far, target, batch, max as u32);
        eprintln!(
            "{}: {} repetitions, fitted optimum {:.3}, 95 % interval {}, width {:.3} ({})",
            study.name,
            so_far.repetitions,
            so_far.fitted,
            so_far
                .ci
                .map_or("-".into(), |(lo, hi)| format!("[{lo:.3}, {hi:.3}]")),
            so_far.width(),
            match next {
                Some(n) => format!("over {target}: growing to {n}"),
                None if so_far.width() < target => format!("under {target}: done"),
                None => format!("the cap of {max} repetitions is reached"),
            }
        );
        match next {
            Some(n) => {
                study.repetitions = n;
                runs = study.runs();
            }
            None => break end,
        }
    };
    if let Some(bar) = &bar.0 {
        bar.finish_and_clear();
    }
    match end {
        SweepEnd::Interrupted { stored, total } => Err(CliError::failed(format!(
            "interrupted: {stored} of {total} runs are stored in {}; the same command resumes",
            store.dir().display()
        ))),
        SweepEnd::Finished(rows) => {
            if args.shard.is_some() {
                println!(
                    "shard done: {} runs in {}",
                    rows.len(),
                    store.dir().display()
                );
                return Ok(());
            }
            write_outputs(&study, &rows, store.dir())?;
            let ran = rows.len().saturating_sub(stored_before);
            let how = if ran == 0 {
                format!("all {} runs were stored already", rows.len())
            } else if stored_before == 0 {
                format!(
                    "{} runs in {:.1} s",
                    rows.len(),
                    started.elapsed().as_secs_f64()
                )
            } else {
                format!(
                    "{} runs, {ran} of them run now in {:.1} s, {stored_before} stored already",
                    rows.len(),
                    started.elapsed().as_secs_f64()
                )
            };
            println!(
                "{}: {how}; {}/results.csv, results.parquet, aggregate.csv, plots/",
                study.name,
                store.dir().display()
            );
            Ok(())
        }
    }
}

/// `--run`: one run of the study, repeated alone, printed as its results row; with `--record`,
/// recorded.
fn run_one(
    study: &Study,
    runs: &[vswarm_study::RunSpec],
    wanted: &str,
    arena: Option<&Arena>,
    robot: Option<&RobotModel>,
    args: &SweepArgs,
) -> Result<(), CliError> {
    if args.record.is_some() && study.model == ModelKind::Abm {
        return Err(CliError::bad_input(format!(
            "--record: {} is a study of the idealised model, which has nothing to record; \
             runs of model = \"twin\" are recorded",
            study.path.display()
        )));
    }
    let matching: Vec<&vswarm_study::RunSpec> = runs
        .iter()
        .filter(|r| r.key() == wanted || r.seed.to_string() == wanted)
        .collect();
    let run = match matching.as_slice() {
        [run] => *run,
        [] => {
            return Err(CliError::bad_input(format!(
                "--run {wanted}: no run of {} has this key or seed",
                study.path.display()
            )));
        }
        several => {
            let keys: Vec<String> = several.iter().map(|r| r.key()).collect();
            return Err(CliError::bad_input(format!(
                "--run {wanted}: {} runs of {} share this seed (paired seeds); name one by its key: {}",
                several.len(),
                study.path.display(),
                keys.join(", ")
            )));
        }
    };
    let setups = vswarm_study::sweep::setups(study, arena, robot, std::slice::from_ref(run))
        .map_err(CliError::bad_input)?;
    let builder = twin_builder(&args.render);
    let stop = AtomicBool::new(false);
    let outcome = match &args.record {
        None => vswarm_study::execute::execute(study, &setups[0], &builder, &stop),
        Some(path) => record_one(study, run, &setups[0], &builder, &stop, path, args.force)?,
    }
    .map_err(CliError::failed)?
    .ok_or_else(|| CliError::failed("the run was interrupted"))?;
    let row = RunRow::new(study, run, outcome.summary, outcome.samples)
        .with_faults(outcome.faults)
        .with_unfiltered(outcome.unfiltered);
    println!(
        "{}",
        serde_json::to_string(&row).map_err(|e| CliError::failed(e.to_string()))?
    );
    Ok(())
}

/// One run of a twin study executed with a recorder, its recording finished (the outcome's
/// error is the run's).
#[allow(clippy::too_many_arguments)]
fn record_one(
    study: &Study,
    run: &vswarm_study::RunSpec,
    setup: &RunSetup,
    builder: &vswarm_study::TwinBuilder<'_>,
    stop: &AtomicBool,
    path: &Path,
    force: bool,
) -> Result<Result<Option<vswarm_study::RunOutcome>, String>, CliError> {
    let (
        RunSetup::Twin(twin),
        RunLength::Twin {
            transient_s,
            window_s,
            duration_s,
        },
    ) = (setup, study.length)
    else {
        return Err(CliError::bad_input(
            "--record: the run's setup is not a twin's",
        ));
    };
    let texts = |values: &[vswarm_study::study::Assignment]| {
        values
            .iter()
            .map(|(k, v)| format!("{k}={}", vswarm_study::study::value_text(v)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut metadata = RunDescription {
        arena_file: &study.arena,
        arena: &twin.arena,
        robot_model_file: &study.robot_model,
        vision: twin.sim.vision,
        perception: "the study's (its robot settings are in study_fixed)".into(),
        detector: None,
        transient_s: Some(transient_s),
        window_s,
    }
    .metadata()?;
    for (key, value) in [
        ("study_file", study.path.display().to_string()),
        ("study_run", run.key()),
        ("study_parameters", texts(&run.values)),
        ("study_fixed", texts(&study.fixed)),
    ] {
        metadata.entries.insert(key.into(), value);
    }
    let mut recorder = McapRecorder::create_with_options(
        path,
        metadata,
        RecordingOptions {
            replace_existing: force,
            ..RecordingOptions::default()
        },
    )?;
    let outcome =
        vswarm_study::execute::execute_observed(study, setup, builder, stop, &mut recorder);
    let finished = matches!(outcome, Ok(Some(_)));
    let mut end = BTreeMap::from([
        ("transient_s".to_string(), transient_s.to_string()),
        ("interrupted".to_string(), (!finished).to_string()),
    ]);
    if finished {
        end.insert("simulated_s".into(), duration_s.to_string());
    }
    if let Some(w) = window_s {
        end.insert("window_s".into(), w.to_string());
    }
    end.insert(
        "exclude_wall_avoidance".into(),
        study.exclude_wall_avoidance.to_string(),
    );
    recorder.end_of_run(end);
    recorder
        .finish()
        .map_err(|e| CliError::failed(e.to_string()))?;
    eprintln!("recording: {}", path.display());
    Ok(outcome)
}

fn write_outputs(study: &Study, rows: &[RunRow], dir: &Path) -> Result<(), CliError> {
    write_tables(study, rows, dir).map_err(CliError::failed)?;
    plot::plot_study(study, dir).map_err(CliError::failed)?;
    if let Some(screen) = &study.screen {
        vswarm_study::screen_report::write_screen(study, screen, rows, dir)
            .map_err(CliError::failed)?;
    }
    Ok(())
}

fn run_collect(args: &CollectArgs) -> Result<(), CliError> {
    let manifest = emitted_manifest(&args.dir)?;
    let mut study = load_study(&manifest.study, Some(&manifest))?;
    manifest.apply(&mut study);
    let runs = study.runs();
    let rows = collect(&study, &runs, &args.dir).map_err(CliError::bad_input)?;
    let out = args.out.clone().unwrap_or_else(|| args.dir.clone());
    std::fs::create_dir_all(&out)
        .map_err(|e| CliError::bad_input(format!("output directory {}: {e}", out.display())))?;
    let _lock = lock_output(&out)?;
    write_outputs(&study, &rows, &out)?;
    println!(
        "{}: {} runs from {} shards; {}/results.csv, results.parquet, aggregate.csv, plots/",
        study.name,
        rows.len(),
        manifest.shards,
        out.display()
    );
    Ok(())
}

pub fn plot(args: &PlotArgs) -> Result<(), CliError> {
    let study = load_study(&args.study, None)?;
    let dir = args.out.clone().unwrap_or_else(|| default_out(&study));
    let written = plot::plot_study(&study, &dir).map_err(CliError::failed)?;
    for path in written {
        println!("{}", path.display());
    }
    Ok(())
}

pub fn report(args: &ReportArgs) -> Result<(), CliError> {
    let ablations: Vec<(&str, &Path)> = args
        .ablation
        .iter()
        .map(|(label, dir)| (label.as_str(), dir.as_path()))
        .collect();
    let perceptions: Vec<(&str, &Path)> = args
        .perception
        .iter()
        .map(|(label, dir)| (label.as_str(), dir.as_path()))
        .collect();
    let inputs = report::ReportInputs {
        parameter: &args.parameter,
        idealised: &args.idealised,
        twin: &args.twin,
        ablations: &ablations,
        perceptions: &perceptions,
        ladder: args.ladder.as_deref(),
        alpha0: args
            .alpha0_idealised
            .as_deref()
            .zip(args.alpha0_twin.as_deref()),
        out: &args.out,
        json: args.json.as_deref(),
    };
    let (text, _) = report::write_report(&inputs).map_err(CliError::bad_input)?;
    print!("{text}");
    Ok(())
}

pub fn perception_report(args: &PerceptionReportArgs) -> Result<(), CliError> {
    let (label, file) = &args.reference;
    let text = vswarm_study::validation::write_validation(
        (label, file),
        &args.source,
        args.check.as_deref(),
        &args.out,
    )
    .map_err(CliError::bad_input)?;
    print!("{text}");
    Ok(())
}
