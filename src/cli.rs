//! The command line: the subcommands, each with its options beside its code in `commands/`
//! (the rules their values are parsed by are in `values.rs`).

use crate::commands::abm::AbmArgs;
use crate::commands::analyze::AnalyzeArgs;
use crate::commands::calibrate::CalibrateArgs;
use crate::commands::conformance::ConformanceArgs;
use crate::commands::dataset::DatasetArgs;
use crate::commands::detector_agreement::DetectorAgreementArgs;
use crate::commands::fit_detector::{FitDetectorArgs, PerceptionCheckArgs};
use crate::commands::recover::RecoverArgs;
use crate::commands::run::RunArgs;
use crate::commands::sil::SilArgs;
use crate::commands::sweep::{PerceptionReportArgs, PlotArgs, ReportArgs, SweepArgs};
use crate::commands::view::ViewArgs;
use crate::commands::vision_eval::VisionEvalArgs;
use crate::error::CliError;
use clap::{Parser, Subcommand};

use crate::commands;

/// A physics-based digital twin of a purely vision-based swarm of Thymio II robots, with the
/// idealised agent-based model of the paper beside it.
#[derive(Debug, Parser)]
#[command(name = "vswarm-twin", version, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the idealised agent-based model (disc agents, 1D retina, torus or reflective walls) and
    /// summarise the paper's metrics over the second half of the run.
    Abm(AbmArgs),
    /// Run the physics twin: ten Thymios in the 9 x 6 m arena driven by the onboard controller,
    /// recorded as MCAP (the main job).
    Run(RunArgs),
    /// Compute the paper's robot metrics from a recording (a killed run's PATH.partial too).
    Analyze(AnalyzeArgs),
    /// Rewrite what a killed run's recording (PATH.partial) holds, up to its last complete
    /// chunk, as a whole MCAP file with its summary and statistics.
    Recover(RecoverArgs),
    /// Write a recording's samples as tables (CSV or Parquet) for pandas, polars or R: poses and
    /// velocities, status (modes, avoidance causes, IR, motor targets, v/dv/dpsi), camera cycles
    /// and detections, one row per robot per sample, with the run's metadata as run.json.
    Export(crate::commands::export::ExportArgs),
    /// Fit each robot's camera models (Kannala-Brandt lens, cylindrical unwarped frame) to its
    /// onboard unwarp maps and write them to robot_models/calibration/.
    Calibrate(CalibrateArgs),
    /// Render random scenes in the arena, run the real detector on them and report precision,
    /// recall and mean IoU against the renderer's ground truth, by distance band and truncation.
    VisionEval(VisionEvalArgs),
    /// Render random scenes and run two detector runtimes on the same frames: in how many frames
    /// they give the same detections above the onboard threshold, and how far scores and boxes
    /// move.
    DetectorAgreement(DetectorAgreementArgs),
    /// Fit a perception model to the real detector: render random scenes, detect, and write
    /// how often it finds robots by their true box, where its boxes lie, their scores and its
    /// false positives (a file for `--perception FILE.toml`).
    FitDetector(FitDetectorArgs),
    /// Compare the real detector with the oracle driven by a fitted perception file on the same
    /// fresh scenes: recall and box offsets by box height, false positives per frame.
    PerceptionCheck(PerceptionCheckArgs),
    /// The perception validation report: runs of the same seeds under several vision sources
    /// (`run --json` reports), each metric's mean and 95 % interval, each source's paired
    /// difference from the reference, and the detection-level check.
    PerceptionReport(PerceptionReportArgs),
    /// Software in the loop: the `run` job with every robot's controller in its own process of the
    /// onboard binary, stepped in lockstep with the world over Unix sockets.
    Sil(SilArgs),
    /// Write one robot's view of a random scene as PNGs (raw.png, unwarped.png) with the true and
    /// detected boxes drawn on the unwarped frame.
    View(ViewArgs),
    /// Run a parameter study (a study file) on all cores, resumably, into results tables and
    /// plots; or emit it as a Slurm job array (`--emit-slurm`) and merge the array's output
    /// (`sweep collect DIR`).
    Sweep(SweepArgs),
    /// Draw a study's plots again from its aggregate table.
    Plot(PlotArgs),
    /// Compare the optimum of a swept gain between an idealised and a twin study, with
    /// ablations, as a Markdown report with plots.
    Report(ReportArgs),
    /// Render randomised scenes into a labelled dataset for the robots' detector (COCO, YOLO,
    /// TFRecord, a dataset card); `dataset eval DIR` scores the real detector on one.
    Dataset(DatasetArgs),
    /// Hold the onboard controller to the robots' reference vectors (vpf.jsonl,
    /// vpf_overlap.jsonl, sequences.jsonl, avoidance.jsonl): cases and failures by kind per file,
    /// the first failing case; exit 1 if any case fails.
    Conformance(ConformanceArgs),
}

impl Command {
    /// Runs the subcommand.
    pub fn run(self) -> Result<(), CliError> {
        match self {
            Command::Abm(args) => commands::abm::run(&args),
            Command::Run(args) => commands::run::run(&args),
            Command::Analyze(args) => commands::analyze::run(&args),
            Command::Recover(args) => commands::recover::run(&args),
            Command::Export(args) => commands::export::run(&args),
            Command::Calibrate(args) => commands::calibrate::run(&args),
            Command::VisionEval(args) => commands::vision_eval::run(&args),
            Command::DetectorAgreement(args) => commands::detector_agreement::run(&args),
            Command::FitDetector(args) => commands::fit_detector::fit(&args),
            Command::PerceptionCheck(args) => commands::fit_detector::check(&args),
            Command::Sil(args) => commands::sil::run(&args),
            Command::View(args) => commands::view::run(&args),
            Command::Sweep(args) => commands::sweep::run(&args),
            Command::Plot(args) => commands::sweep::plot(&args),
            Command::Report(args) => commands::sweep::report(&args),
            Command::PerceptionReport(args) => commands::sweep::perception_report(&args),
            Command::Dataset(args) => commands::dataset::run(&args),
            Command::Conformance(args) => commands::conformance::run(&args),
        }
    }
}
