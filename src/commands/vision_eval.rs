//! `vswarm-twin vision-eval`: the real detector on rendered random scenes, scored against the
//! renderer's ground truth.

use std::io::Write;

use clap::Args;
use serde::Serialize;
use vswarm_eval::{BandReport, EvalReport, evaluate};
use vswarm_render::Look;

use super::render_rig::{
    MeasureFiles, RenderArgs, load_detector_pool, measure_progress, measure_setup,
    onboard_detection,
};
use super::vision_params::print_report;
use crate::error::CliError;
use crate::values::{parse_count, parse_whole};

/// The options of `vision-eval`.
#[derive(Debug, Args)]
pub struct VisionEvalArgs {
    /// Number of random scenes (one frame each), at least 1.
    #[arg(long, default_value = "200", value_parser = parse_count, allow_hyphen_values = true)]
    pub scenes: u64,

    /// Seed of the scenes, the room's layout and the sensor noise.
    #[arg(long, default_value = "0", value_parser = parse_whole, allow_hyphen_values = true)]
    pub seed: u64,

    #[command(flatten)]
    pub files: MeasureFiles,

    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,

    #[command(flatten)]
    pub render: RenderArgs,
}

pub fn run(args: &VisionEvalArgs) -> Result<(), CliError> {
    let setup = measure_setup(&args.files, &args.render, args.seed)?;
    let pool = load_detector_pool(&args.render, &setup.model)?;
    let onboard = onboard_detection(&setup.model);
    let progress = measure_progress(args.scenes, "scenes");
    let report = evaluate(
        &setup.arena,
        &setup.scene,
        &setup.cameras,
        &Look::default(),
        &pool,
        &onboard,
        args.scenes as usize,
        args.seed,
        |done| progress.set_position(done as u64),
    )
    .map_err(|e| CliError::failed(e.to_string()))?;
    progress.finish_and_clear();
    let labelled = Labelled {
        detector: pool.options().to_string(),
        report: &report,
    };
    print_report(args.json, &labelled, |out, l| {
        print_table(out, &l.detector, l.report)
    })
}

/// The report with the detector that made it.
#[derive(Serialize)]
struct Labelled<'a> {
    detector: String,
    #[serde(flatten)]
    report: &'a EvalReport,
}

fn figure(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.3}"))
}

fn row(out: &mut impl Write, label: &str, b: &BandReport) -> std::io::Result<()> {
    writeln!(
        out,
        "  {label:<14} {:>9} {:>9} {:>9} {:>7}",
        figure(b.precision),
        figure(b.recall),
        figure(b.mean_iou),
        b.count
    )
}

fn print_table(out: &mut impl Write, detector: &str, r: &EvalReport) -> std::io::Result<()> {
    writeln!(
        out,
        "vision-eval: {} scenes (seed {}, {detector}): precision {}, recall {}, mean IoU {}",
        r.scenes,
        r.seed,
        figure(r.precision),
        figure(r.recall),
        figure(r.mean_iou)
    )?;
    writeln!(
        out,
        "  {:<14} {:>9} {:>9} {:>9} {:>7}",
        "", "precision", "recall", "mean IoU", "robots"
    )?;
    for b in &r.bands {
        let label = match b.to_m {
            Some(to) => format!("{}-{} m", b.from_m, to),
            None => format!("> {} m", b.from_m),
        };
        row(out, &label, b)?;
    }
    row(out, "truncated", &r.truncated)?;
    row(out, "whole", &r.untruncated)?;
    row(out, "whole, < 2 m", &r.whole_within_2m)?;
    writeln!(
        out,
        "  false positives on people beyond the walls: {:.3} per frame; feet detections: {:.3} per frame",
        r.false_positives_beyond_walls_per_frame, r.feet_detections_per_frame
    )?;
    let c = &r.false_positive_causes;
    writeln!(
        out,
        "  false positives: {} duplicate, {} beyond the walls, {} misplaced on robots in full view, \
         {} on robots partly seen, {} on the background",
        c.duplicate,
        c.beyond_walls,
        c.misplaced_on_robot_in_full_view,
        c.misplaced_on_robot_partly_seen,
        c.background
    )
}
