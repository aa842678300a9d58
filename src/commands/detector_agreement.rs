//! `vswarm-twin detector-agreement`: two detector runtimes on the same rendered frames.

use std::io::Write;

use clap::Args;
use vswarm_detector::{DetectorOptions, DetectorPool};
use vswarm_eval::{AgreementReport, agreement};
use vswarm_render::Look;

use super::render_rig::{MeasureFiles, RenderArgs};
use super::render_rig::{
    detector_model_path, load_detector_pool, measure_progress, measure_setup, onboard_detection,
};
use super::vision_params::print_report;
use crate::error::CliError;
use crate::values::{parse_count, parse_whole};

/// The options of `detector-agreement`.
#[derive(Debug, Args)]
pub struct DetectorAgreementArgs {
    /// Number of random scenes (one frame each), at least 1.
    #[arg(long, default_value = "200", value_parser = parse_count, allow_hyphen_values = true)]
    pub frames: u64,

    /// Seed of the scenes, the room's layout and the sensor noise.
    #[arg(long, default_value = "0", value_parser = parse_whole, allow_hyphen_values = true)]
    pub seed: u64,

    /// The runtime compared with the one --detector-runtime selects (on one thread).
    #[arg(long, value_name = "NAME", default_value = "tflitec")]
    pub against: vswarm_detector::Runtime,

    #[command(flatten)]
    pub files: MeasureFiles,

    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,

    #[command(flatten)]
    pub render: RenderArgs,
}

pub fn run(args: &DetectorAgreementArgs) -> Result<(), CliError> {
    let setup = measure_setup(&args.files, &args.render, args.seed)?;
    let pool = load_detector_pool(&args.render, &setup.model)?;
    let against = DetectorOptions {
        runtime: args.against,
        ..DetectorOptions::default()
    };
    let other = DetectorPool::load(
        &detector_model_path(&args.render, &setup.model),
        &against,
        pool.workers(),
    )?;
    let progress = measure_progress(args.frames, "frames");
    let report = agreement(
        &setup.arena,
        &setup.scene,
        &setup.cameras,
        &Look::default(),
        &pool,
        &other,
        &onboard_detection(&setup.model),
        args.frames as usize,
        args.seed,
        |done| progress.set_position(done as u64),
    )
    .map_err(|e| CliError::failed(e.to_string()))?;
    progress.finish_and_clear();
    print_report(args.json, &report, |out, r| print_table(out, r))
}

fn print_table(out: &mut impl Write, r: &AgreementReport) -> std::io::Result<()> {
    let figure = |x: Option<f64>, digits: usize| x.map_or("-".into(), |v| format!("{v:.digits$}"));
    writeln!(
        out,
        "detector-agreement: {} against {}, {} frames (seed {})",
        r.a, r.b, r.frames, r.seed
    )?;
    writeln!(
        out,
        "  same detections above {} (IoU >= {}): {} frames ({:.1} %)",
        r.score_threshold,
        r.iou_threshold,
        r.frames_agreeing,
        100.0 * r.agreement
    )?;
    writeln!(
        out,
        "  detections {} / {}, matched {}, class flips {}",
        r.detections_a, r.detections_b, r.matched, r.class_flips
    )?;
    writeln!(
        out,
        "  matched: mean score difference {}, largest box shift {} px",
        figure(r.mean_score_difference, 3),
        figure(r.max_box_shift_px, 1)
    )
}
