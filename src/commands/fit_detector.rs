//! `vswarm-twin fit-detector`: a perception model fitted to the real detector on rendered random
//! scenes; `vswarm-twin perception-check`: the fitted oracle against the detector on fresh ones.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Args;
use vswarm_eval::{DetectorSetup, FitCheck, SceneStream, check_fit, fit_detector};
use vswarm_output::AtomicFile;
use vswarm_render::Look;
use vswarm_spec::{Provenance, load_fitted_perception};

use super::project_files::resolve;
use super::render_rig::{MeasureFiles, RenderArgs};
use super::render_rig::{
    detector_model_path, load_detector_pool, measure_progress, measure_setup, onboard_detection,
};
use super::run_metadata::sha256_of;
use super::vision_params::print_report;
use crate::error::CliError;
use crate::values::{parse_count, parse_whole};

/// The options of `fit-detector`.
#[derive(Debug, Args)]
pub struct FitDetectorArgs {
    /// Number of random scenes (one frame each), at least 1.
    #[arg(long, default_value = "5000", value_parser = parse_count, allow_hyphen_values = true)]
    pub scenes: u64,

    /// Seed of the scenes, the room's layout and the sensor noise.
    #[arg(long, default_value = "0", value_parser = parse_whole, allow_hyphen_values = true)]
    pub seed: u64,

    /// The fitted perception file to write (TOML).
    #[arg(long, value_name = "FILE.toml")]
    pub out: PathBuf,

    #[command(flatten)]
    pub files: MeasureFiles,

    #[command(flatten)]
    pub render: RenderArgs,
}

/// The options of `perception-check`.
#[derive(Debug, Args)]
pub struct PerceptionCheckArgs {
    /// The fitted perception file (from fit-detector).
    #[arg(value_name = "FILE.toml")]
    pub fitted: PathBuf,

    /// Number of fresh random scenes (one frame each), at least 1.
    #[arg(long, default_value = "1000", value_parser = parse_count, allow_hyphen_values = true)]
    pub scenes: u64,

    /// Seed of the scenes and of the oracle's draws; use another than the fit's.
    #[arg(long, default_value = "1", value_parser = parse_whole, allow_hyphen_values = true)]
    pub seed: u64,

    #[command(flatten)]
    pub files: MeasureFiles,

    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,

    #[command(flatten)]
    pub render: RenderArgs,
}

/// IoU from which a detection finds a true box (vision-eval's).
const IOU_THRESHOLD: f64 = vswarm_eval::IOU_THRESHOLD;

/// Ctrl-C, SIGTERM or SIGHUP during the fit ends the command at once with exit status 1 and
/// nothing written (a fit of fewer frames than asked would be another fit); once the returned
/// flag is raised the file is being written, and a signal waits for it to be whole.
fn exit_on_signals_until_writing(out: &Path) -> Arc<AtomicBool> {
    let writing = Arc::new(AtomicBool::new(false));
    let raised = writing.clone();
    let out = out.display().to_string();
    let _ = ctrlc::set_handler(move || {
        if !raised.load(Ordering::SeqCst) {
            eprintln!("error: fit-detector interrupted by a signal; nothing written to {out}");
            std::process::exit(1);
        }
    });
    writing
}

pub fn fit(args: &FitDetectorArgs) -> Result<(), CliError> {
    if args.out.extension().is_none_or(|x| x != "toml") {
        return Err(CliError::bad_input(format!(
            "--out {}: expected a .toml file",
            args.out.display()
        )));
    }
    let writing = exit_on_signals_until_writing(&args.out);
    let setup = measure_setup(&args.files, &args.render, args.seed)?;
    let pool = load_detector_pool(&args.render, &setup.model)?;
    let model_file = detector_model_path(&args.render, &setup.model);
    let model_sha256 = sha256_of(&model_file)?;
    let onboard = onboard_detection(&setup.model);
    let look = Look::default();
    let stream = SceneStream::new(&setup.arena, &setup.scene, &setup.cameras, &look, args.seed);
    let progress = measure_progress(args.scenes, "frames");
    let started = std::time::Instant::now();
    let detector = DetectorSetup {
        model: &setup.model,
        pool: &pool,
        onboard: &onboard,
    };
    let tally = fit_detector(stream, &detector, args.scenes as usize, |done| {
        progress.set_position(done as u64)
    })
    .map_err(|e| CliError::failed(e.to_string()))?;
    progress.finish_and_clear();
    let fitted = tally.finish(Provenance {
        program: format!("vswarm-twin {}", env!("CARGO_PKG_VERSION")),
        model_file: model_file
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        model_sha256,
        runtime: pool.options().to_string(),
        frames: tally.frames(),
        seed: args.seed,
        arena: args.files.arena.display().to_string(),
        score_threshold: onboard.score_threshold,
        max_detections: onboard.max_detections,
        iou_threshold: IOU_THRESHOLD,
    });
    let text = format!(
        "# A perception model fitted to the real detector by `vswarm-twin fit-detector` (format in\n\
         # crates/vswarm-spec/src/fitted.rs); use it with `--perception {}`.\n{}",
        args.out.display(),
        toml::to_string(&fitted).map_err(|e| CliError::failed(e.to_string()))?
    );
    writing.store(true, Ordering::SeqCst);
    let mut file = AtomicFile::create(&args.out).map_err(CliError::bad_input)?;
    file.write_all(text.as_bytes())
        .map_err(|e| CliError::failed(format!("{}: {e}", args.out.display())))?;
    file.finish().map_err(CliError::failed)?;
    let recall: Vec<String> = fitted
        .by_height
        .iter()
        .filter(|b| b.boxes > 0)
        .map(|b| format!("{}px {:.2}", b.height_from_px, b.recall))
        .collect();
    println!(
        "fit-detector: {} frames (seed {}, {}) in {:.0} s -> {}",
        tally.frames(),
        args.seed,
        fitted.provenance.runtime,
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    println!("  recall by true box height from: {}", recall.join(", "));
    let f = &fitted.false_positives;
    println!(
        "  false positives: duplicate {:.3} per found robot, misplaced {:.3} per true box, \
         beyond the walls {:.3} and background {:.3} per frame",
        f.duplicate.rate, f.misplaced.rate, f.beyond_walls.rate, f.background.rate
    );
    Ok(())
}

pub fn check(args: &PerceptionCheckArgs) -> Result<(), CliError> {
    let path = resolve(&args.fitted);
    let fitted = load_fitted_perception(&path)?;
    let setup = measure_setup(&args.files, &args.render, args.seed)?;
    let pool = load_detector_pool(&args.render, &setup.model)?;
    let look = Look::default();
    let stream = SceneStream::new(&setup.arena, &setup.scene, &setup.cameras, &look, args.seed);
    let progress = measure_progress(args.scenes, "frames");
    let onboard = onboard_detection(&setup.model);
    let detector = DetectorSetup {
        model: &setup.model,
        pool: &pool,
        onboard: &onboard,
    };
    let report = check_fit(
        stream,
        &detector,
        &fitted,
        args.scenes as usize,
        args.seed,
        |done| progress.set_position(done as u64),
    )
    .map_err(|e| CliError::failed(e.to_string()))?;
    progress.finish_and_clear();
    print_report(args.json, &report, |out, r| print_check(out, &path, r))
}

/// Bins with fewer true boxes are shown but not judged.
const JUDGED_BOXES: usize = 100;

fn print_check(out: &mut impl Write, path: &Path, r: &FitCheck) -> std::io::Result<()> {
    writeln!(
        out,
        "perception-check: {} against the detector, {} fresh frames (seed {})",
        path.display(),
        r.frames,
        r.seed
    )?;
    writeln!(
        out,
        "  {:>9} {:>7} {:>9} {:>9} {:>7}  {:>27}  {:>27}",
        "height px",
        "boxes",
        "recall",
        "fitted",
        "gap",
        "detector offsets (sizes)",
        "fitted offsets"
    )?;
    let offsets = |o: [f64; 4]| format!("{:+.2} {:+.2} {:+.2} {:+.2}", o[0], o[1], o[2], o[3]);
    for b in &r.bins {
        writeln!(
            out,
            "  {:>9} {:>7} {:>9.3} {:>9.3} {:>7.3}  {:>27}  {:>27}",
            format!(">= {}", b.height_from_px),
            b.boxes,
            b.detector_recall,
            b.fitted_recall,
            (b.detector_recall - b.fitted_recall).abs(),
            offsets(b.detector_offset_mean),
            offsets(b.fitted_offset_mean)
        )?;
    }
    writeln!(
        out,
        "  largest recall gap over bins of >= {JUDGED_BOXES} boxes: {}",
        r.worst_recall_gap(JUDGED_BOXES)
            .map_or("-".into(), |g| format!("{g:.3}"))
    )?;
    writeln!(
        out,
        "  false positives per frame: detector {:.3}, fitted oracle {:.3}",
        r.detector_false_positives_per_frame, r.fitted_false_positives_per_frame
    )
}
