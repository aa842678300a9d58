//! Command-line definitions of every subcommand.

use std::path::PathBuf;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand};
use vswarm_abm::{Boundary, UpdateOrder};
use vswarm_dataset::Split;
use vswarm_detector::DetectorArgs;
use vswarm_metrics::{DistanceScale, WardInput};
use vswarm_record::Compression;
use vswarm_sim::VisionSource;
use vswarm_spec::{Named, Range, parse_whole_number, parse_whole_number_between};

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

#[derive(Debug, Args)]
pub struct ConformanceArgs {
    /// Directory holding any of the reference files (e.g. ../shared/conformance).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,

    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
}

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

    /// Arena description (TOML).
    #[arg(long, value_name = "FILE", default_value = "arenas/vswarm_9x6.toml")]
    pub arena: PathBuf,

    /// Robot model (TOML).
    #[arg(long, value_name = "FILE", default_value = "robot_models/thymio2.toml")]
    pub robot_model: PathBuf,

    #[command(flatten)]
    pub render: RenderArgs,
}

#[derive(Debug, Subcommand)]
pub enum DatasetAction {
    /// Run the real detector on a dataset's unwarped frames and report COCO AP@0.5,
    /// AP@[.5:.95] and recall by box size and distance band.
    Eval(DatasetEvalArgs),
}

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

#[derive(Debug, Subcommand)]
pub enum SweepAction {
    /// Merge the shards written by the array tasks of `sweep --emit-slurm DIR` into the study's
    /// tables and plots; partial or duplicate shard outputs are refused.
    Collect(CollectArgs),
}

#[derive(Debug, Args)]
pub struct CollectArgs {
    /// The directory given to --emit-slurm.
    pub dir: PathBuf,

    /// Directory receiving the tables and plots [default: DIR].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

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

#[derive(Debug, Args)]
pub struct ViewArgs {
    /// Seed of the scene.
    #[arg(long, default_value = "0", value_parser = parse_whole, allow_hyphen_values = true)]
    pub seed: u64,

    /// Other robots placed mostly in view.
    #[arg(long, default_value = "5", value_parser = parse_count, allow_hyphen_values = true)]
    pub robots: u64,

    /// Which real robot's camera looks (0-based, modulo the calibrations).
    #[arg(long, default_value = "0", value_parser = parse_whole, allow_hyphen_values = true)]
    pub camera_robot: u64,

    /// Directory receiving raw.png and unwarped.png.
    #[arg(long, value_name = "DIR", default_value = ".")]
    pub out_dir: PathBuf,

    /// Draw only the true boxes (no detector model needed).
    #[arg(long)]
    pub no_detector: bool,

    /// Arena description (TOML).
    #[arg(long, value_name = "FILE", default_value = "arenas/vswarm_9x6.toml")]
    pub arena: PathBuf,

    /// Robot model (TOML).
    #[arg(long, value_name = "FILE", default_value = "robot_models/thymio2.toml")]
    pub robot_model: PathBuf,

    #[command(flatten)]
    pub render: RenderArgs,
}

/// The arena and robot model a measure renders its scenes in.
#[derive(Debug, Args)]
pub struct MeasureFiles {
    /// Arena description (TOML).
    #[arg(long, value_name = "FILE", default_value = "arenas/vswarm_9x6.toml")]
    pub arena: PathBuf,

    /// Robot model (TOML).
    #[arg(long, value_name = "FILE", default_value = "robot_models/thymio2.toml")]
    pub robot_model: PathBuf,
}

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

#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// Model directory holding calibration/robotN_unwarp_maps.npz [default: ../shared/models
    /// beside the project, or $VSWARM_MODELS].
    #[arg(long, value_name = "DIR")]
    pub models: Option<PathBuf>,

    /// Directory receiving robotN.toml.
    #[arg(long, value_name = "DIR", default_value = "robot_models/calibration")]
    pub out: PathBuf,

    /// Print the fits as one JSON array instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Where rendered vision finds its cameras and detector.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Detector model (TFLite) [default: the robot model's `detector.model_path`, or the same file
    /// name in $VSWARM_MODELS].
    #[arg(long, value_name = "PATH")]
    pub model: Option<PathBuf>,

    /// Directory of the robots' onboard unwarp maps (calibration/robotN_unwarp_maps.npz); robots
    /// without maps unwarp through maps generated from their fitted cameras [default:
    /// ../shared/models beside the project, or $VSWARM_MODELS].
    #[arg(long, value_name = "DIR")]
    pub models: Option<PathBuf>,

    /// Directory of the robots' fitted cameras (robotN.toml); robot i uses the (i mod n)-th.
    #[arg(long, value_name = "DIR", default_value = "robot_models/calibration")]
    pub calibrations: PathBuf,

    #[command(flatten)]
    pub detector: DetectorArgs,

    /// Detector interpreters that detect a camera tick's frames together [default: one per
    /// core]; results do not depend on it.
    #[arg(long, value_name = "N", value_parser = parse_workers, allow_hyphen_values = true)]
    pub detector_workers: Option<u16>,
}

#[derive(Debug, Args)]
pub struct SilArgs {
    /// The onboard binary (`vswarm-robot`).
    #[arg(long, value_name = "PATH")]
    pub robot_bin: PathBuf,

    /// Stop the run (exit code 1) at the first robot that crashes, hangs or sends garbage; by
    /// default its motors stop, the run goes on, and the exit code is 1 at the end.
    #[arg(long)]
    pub fail_fast: bool,

    /// Exit 0 although robots failed: their motors stop and the run goes on, as by default.
    #[arg(long, conflicts_with = "fail_fast")]
    pub allow_robot_failures: bool,

    /// Seconds a robot may take to connect or to answer a tick.
    #[arg(long, default_value = "10", value_parser = parse_seconds, allow_hyphen_values = true)]
    pub robot_timeout: f64,

    /// An extra argument for one robot's process, as ID=ARG (repeatable), e.g. 3=--fault=crash@5.
    #[arg(long, value_name = "ID=ARG", value_parser = parse_robot_arg)]
    pub robot_arg: Vec<(usize, String)>,

    #[command(flatten)]
    pub run: RunArgs,
}

fn parse_robot_arg(text: &str) -> Result<(usize, String), String> {
    let (id, arg) = text
        .split_once('=')
        .ok_or_else(|| format!("'{text}': expected ID=ARG"))?;
    let id = id
        .parse()
        .map_err(|_| format!("'{id}' in '{text}': expected a robot id (0, 1, ...)"))?;
    Ok((id, arg.to_string()))
}

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Arena description (TOML).
    #[arg(long, value_name = "FILE", default_value = "arenas/vswarm_9x6.toml")]
    pub arena: PathBuf,

    /// Robot model (TOML).
    #[arg(long, value_name = "FILE", default_value = "robot_models/thymio2.toml")]
    pub robot_model: PathBuf,

    /// Number of robots, at least 1.
    #[arg(long, default_value = "10", value_parser = parse_count, allow_hyphen_values = true)]
    pub robots: u64,

    /// Simulated duration in seconds.
    #[arg(long, default_value = "600", value_parser = parse_seconds, allow_hyphen_values = true)]
    pub duration: f64,

    /// Seed of the start placement, calibration spread and sensor noise.
    #[arg(long, default_value = "0", value_parser = parse_whole, allow_hyphen_values = true)]
    pub seed: u64,

    /// Speed-response gain alpha0 (paper convention, ALP0 = alpha0 * V0). Overrides --params.
    #[arg(long, value_parser = parse_gain, allow_hyphen_values = true)]
    pub alpha0: Option<f64>,

    /// Turning gain beta0 (BET0). Overrides --params.
    #[arg(long, value_parser = parse_gain, allow_hyphen_values = true)]
    pub beta0: Option<f64>,

    /// Onboard parameter file: a JSON object with any of GAM, V0, ALP0, ALP1, BET0, BET1, KAP (motor
    /// units; V0 defaults to 90).
    #[arg(long, value_name = "JSON")]
    pub params: Option<PathBuf>,

    /// Source of the controller's boxes.
    #[arg(long, value_parser = named::<VisionSource>(), default_value = "oracle")]
    pub vision: VisionSource,

    /// Turn on the robot model's detector-error model (misses, jitter, false positives).
    #[arg(long)]
    pub detector_errors: bool,

    /// The oracle's perception: exact (every visible robot at its geometric box), estimated
    /// (the robot model's detector reach and, where enabled, its error model) or FILE.toml (a
    /// perception model fitted to the real detector by `fit-detector`).
    #[arg(long, value_name = "NAME|FILE.toml", default_value = "estimated")]
    pub perception: vswarm_spec::Perception,

    /// The onboard overlap filter (boxes overlapping by more than half are thinned), as the
    /// robots' `OVERLAP_REMOVAL=1`, which is also honoured; off by default, as onboard.
    #[arg(long)]
    pub overlap_removal: bool,

    /// Recording path (MCAP). It is written as PATH.partial and renamed when the run ends; an
    /// existing PATH is not replaced without --force.
    #[arg(long, value_name = "PATH", default_value = "run.mcap")]
    pub out: PathBuf,

    /// Replace an existing recording at --out, or the PATH.partial a killed run left.
    #[arg(long)]
    pub force: bool,

    /// Scenario file (TOML): robots put down or taken out at given times.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,

    /// Do not write a recording.
    #[arg(long)]
    pub no_record: bool,

    /// Serve the run live to Foxglove (its WebSocket protocol; open a connection to
    /// ws://ADDR in Foxglove), with the recording's topics.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8765",
          value_parser = parse_address)]
    pub live: Option<std::net::SocketAddr>,

    /// With --live, run at this many times real time, or `max` for as fast as it goes.
    #[arg(long, value_name = "X|max", default_value = "1", value_parser = parse_speed,
          allow_hyphen_values = true)]
    pub speed: Speed,

    /// Chunk compression of the recording.
    #[arg(long, value_parser = named::<Compression>(), default_value = "lz4")]
    pub compression: Compression,

    /// Print the end-of-run summary as one JSON object (the `abm --json` shape).
    #[arg(long)]
    pub json: bool,

    /// Seconds discarded before the metric summary; default: the first half of the run.
    #[arg(long, value_parser = parse_seconds_or_zero, allow_hyphen_values = true)]
    pub transient: Option<f64>,

    /// Capture-to-command latency of the vision loop, s (rounded to controller ticks).
    #[arg(long, default_value = "0", value_parser = parse_seconds_or_zero, allow_hyphen_values = true)]
    pub latency: f64,

    /// Physics substeps per second (at least 200).
    #[arg(long, default_value = "200", value_parser = parse_hz, allow_hyphen_values = true)]
    pub substep_hz: f64,

    /// Controller ticks per second.
    #[arg(long, default_value = "50", value_parser = parse_hz, allow_hyphen_values = true)]
    pub control_hz: f64,

    /// Camera frames per second (default: the robot model's).
    #[arg(long, value_parser = parse_hz, allow_hyphen_values = true)]
    pub camera_hz: Option<f64>,

    /// Pose samples per second in the recording and the metrics.
    #[arg(long, default_value = "30", value_parser = parse_hz, allow_hyphen_values = true)]
    pub record_hz: f64,

    /// Start: distance from the chosen wall to the group's centre, m.
    #[arg(long, default_value = "1.0", value_parser = parse_metres, allow_hyphen_values = true)]
    pub start_wall_distance: f64,

    /// Start: spacing of the robots' grid, m.
    #[arg(long, default_value = "0.4", value_parser = parse_metres, allow_hyphen_values = true)]
    pub start_spacing: f64,

    /// Robot status samples per second in the recording (must divide --record-hz).
    #[arg(long, default_value = "10", value_parser = parse_hz, allow_hyphen_values = true)]
    pub status_hz: f64,

    /// Camera frames recorded per robot and second with rendered vision (raw and unwarped JPEG,
    /// boxes); 0 records none.
    #[arg(long, default_value = "1", value_parser = parse_hz_or_zero, allow_hyphen_values = true)]
    pub frame_record_hz: f64,

    /// Seconds a condition of a robot's status (held in avoidance, stalled, pressed) must last
    /// to be reported as a fault.
    #[arg(long, value_name = "SECONDS", default_value = "5", value_parser = parse_seconds,
          allow_hyphen_values = true)]
    pub fault_after: f64,

    /// A candidate fix of the back-stop deadlock in every robot's controller: onboard (none, the
    /// robots' code), pass-forward (a forward vision command goes through a back trigger) or
    /// step-forward (a back trigger steps forward instead of stopping).
    #[arg(long, value_name = "FIX", default_value = "onboard", value_parser = parse_avoidance_fix)]
    pub avoidance_fix: vswarm_controller::avoidance::AvoidanceFix,

    #[command(flatten)]
    pub render: RenderArgs,
}

fn parse_avoidance_fix(text: &str) -> Result<vswarm_controller::avoidance::AvoidanceFix, String> {
    vswarm_controller::avoidance::AvoidanceFix::from_name(text)
}

#[derive(Debug, Args)]
pub struct RecoverArgs {
    /// The partial recording (for example run.mcap.partial).
    pub recording: PathBuf,

    /// Where the whole recording is written.
    #[arg(long, value_name = "PATH")]
    pub out: PathBuf,

    /// Replace an existing file at --out.
    #[arg(long)]
    pub force: bool,
}

#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    /// The recording (MCAP) of a `run`.
    pub recording: PathBuf,

    /// Print the summary as one JSON object (the `abm --json` shape).
    #[arg(long)]
    pub json: bool,

    /// Use only time points at which no robot is in wall avoidance, as the paper's analysis did.
    #[arg(long)]
    pub exclude_wall_avoidance: bool,

    /// Seconds discarded from the start of the recording.
    /// [default: the run's own, from the recording: the `--transient` it was given, else half of
    /// the simulated time; 0 for a recording that says neither]
    #[arg(long, value_parser = parse_seconds_or_zero, allow_hyphen_values = true)]
    pub transient: Option<f64>,

    /// Seconds after the transient that the figures cover.
    /// [default: the run's own, from the recording (a study's `window_s`); else to the end]
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds, allow_hyphen_values = true)]
    pub window: Option<f64>,

    /// Input of Ward's method in the largest-cluster metric (robot dissimilarity, cut at 0.1653).
    #[arg(long, value_parser = named::<WardInput>(), default_value = "precomputed")]
    pub cluster_input: WardInput,

    /// Seconds a condition of a robot's status must last to be reported as a fault (default:
    /// the run's own, from the recording's metadata).
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds, allow_hyphen_values = true)]
    pub fault_after: Option<f64>,
}

#[derive(Debug, Args)]
pub struct AbmArgs {
    /// Boundary of the square arena.
    #[arg(long, value_parser = named::<Boundary>(), default_value = "torus")]
    pub boundary: Boundary,

    /// Field of view as a fraction of the full circle, in (0, 1].
    #[arg(long, default_value = "1.0", value_parser = parse_fov, allow_hyphen_values = true)]
    pub fov: f64,

    /// Speed-response gain alpha0 (paper convention; ALP0 = alpha0 * V0). Overrides --params.
    #[arg(long, value_parser = parse_gain, allow_hyphen_values = true)]
    pub alpha0: Option<f64>,

    /// Turning gain beta0 (BET0). Overrides --params.
    #[arg(long, value_parser = parse_gain, allow_hyphen_values = true)]
    pub beta0: Option<f64>,

    /// Number of agents, at least 1.
    #[arg(long, default_value = "10", value_parser = parse_count, allow_hyphen_values = true)]
    pub agents: u64,

    /// Number of time steps, at least 1.
    #[arg(long, default_value = "20000", value_parser = parse_count, allow_hyphen_values = true)]
    pub steps: u64,

    /// Seed of the initial placement.
    #[arg(long, default_value = "0", value_parser = parse_whole, allow_hyphen_values = true)]
    pub seed: u64,

    /// Steps discarded before the metric summary; default: the first half of the run.
    #[arg(long, value_parser = parse_whole, allow_hyphen_values = true)]
    pub transient: Option<u64>,

    /// Record the metrics after every K-th step only (the summary is over those samples): for
    /// large swarms, whose cluster metric costs far more than a step (N^3 for 1000 agents).
    #[arg(long, value_name = "K", default_value = "1", value_parser = parse_count, allow_hyphen_values = true)]
    pub metrics_every: u64,

    /// Parameter file: a JSON object with any of the onboard keys GAM, V0, ALP0, ALP1, BET0, BET1,
    /// KAP (speeds in px/step here; V0 defaults to 1).
    #[arg(long, value_name = "JSON")]
    pub params: Option<PathBuf>,

    /// Write per-step positions, headings and speeds of every agent to this CSV file.
    #[arg(long, value_name = "CSV")]
    pub out: Option<PathBuf>,

    /// Print the summary as one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,

    /// Agent radius in px.
    #[arg(long, default_value = "5.5", value_parser = parse_metres, allow_hyphen_values = true)]
    pub radius: f64,

    /// Side of the square arena in px.
    #[arg(long, default_value = "900", value_parser = parse_metres, allow_hyphen_values = true)]
    pub arena_size: f64,

    /// Agents start uniformly in a disc of this radius around the centre, px.
    #[arg(long, default_value = "100", value_parser = parse_metres_or_zero, allow_hyphen_values = true)]
    pub init_radius: f64,

    /// Order of the agents' updates within a step.
    #[arg(long, value_parser = named::<UpdateOrder>(), default_value = "simultaneous")]
    pub update_order: UpdateOrder,

    /// The robots' timing (embodiment ladder): decide at the camera's 5 Hz instead of every step,
    /// with the onboard speed update over seconds (a step is 0.3086 s).
    #[arg(long)]
    pub robot_timing: bool,

    /// The robots' kinematics (embodiment ladder): the onboard motor mapping, where turning is
    /// proportional to speed, and wheels saturated at 500 units.
    #[arg(long)]
    pub robot_kinematics: bool,

    /// Input of Ward's method in the largest-cluster metric.
    #[arg(long, value_parser = named::<WardInput>(), default_value = "rows")]
    pub cluster_input: WardInput,

    /// What distances are divided by in the largest-cluster metric: half the arena's diagonal
    /// (the paper's reference analysis, also between walls) or the largest possible distance
    /// (the diagonal between walls).
    #[arg(long, value_parser = named::<DistanceScale>(), default_value = "half-diagonal")]
    pub cluster_distance: DistanceScale,
}

/// A choice named once, in the crate that owns it (`vswarm_spec::Named`): its names and their
/// help are clap's possible values.
fn named<T: Named + Clone + Send + Sync>() -> impl TypedValueParser<Value = T> {
    let values = T::NAMES
        .iter()
        .zip(T::HELP)
        .map(|(name, help)| PossibleValue::new(*name).help(*help));
    PossibleValuesParser::new(values).try_map(|name: String| T::from_name(&name))
}

// Every number on the command line goes through the shared rule (`vswarm_spec::Range`).

fn parse_gain(text: &str) -> Result<f64, String> {
    Range::GAIN.parse(text)
}

fn parse_positive(text: &str) -> Result<f64, String> {
    Range::POSITIVE.parse(text)
}

fn parse_fov(text: &str) -> Result<f64, String> {
    Range::FRACTION.parse(text)
}

fn parse_seconds(text: &str) -> Result<f64, String> {
    Range::POSITIVE.parse(text)
}

fn parse_seconds_or_zero(text: &str) -> Result<f64, String> {
    Range::NON_NEGATIVE.parse(text)
}

fn parse_hz(text: &str) -> Result<f64, String> {
    Range::POSITIVE.parse(text)
}

fn parse_metres(text: &str) -> Result<f64, String> {
    Range::POSITIVE.parse(text)
}

fn parse_hz_or_zero(text: &str) -> Result<f64, String> {
    Range::NON_NEGATIVE.parse(text)
}

fn parse_metres_or_zero(text: &str) -> Result<f64, String> {
    Range::NON_NEGATIVE.parse(text)
}

fn parse_workers(text: &str) -> Result<u16, String> {
    parse_whole_number_between(text, 1, 256).map(|n| n as u16)
}

/// A seed, an index or a number of steps: a whole number >= 0.
fn parse_whole(text: &str) -> Result<u64, String> {
    parse_whole_number(text, 0)
}

/// How fast a live run goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Speed {
    /// Simulated seconds per wall-clock second.
    Times(f64),
    /// As fast as the machine runs it.
    Max,
}

fn parse_speed(text: &str) -> Result<Speed, String> {
    if text == "max" {
        return Ok(Speed::Max);
    }
    Range::POSITIVE
        .parse(text)
        .map(Speed::Times)
        .map_err(|e| format!("{e} (times real time), or max"))
}

fn parse_address(text: &str) -> Result<std::net::SocketAddr, String> {
    text.parse()
        .map_err(|_| "expected HOST:PORT with an IP address, e.g. 127.0.0.1:8765".into())
}

fn parse_count(text: &str) -> Result<u64, String> {
    parse_whole_number(text, 1)
}
