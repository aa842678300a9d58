//! `vswarm-twin run`: the physics twin with the onboard controller, recorded as MCAP.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::Ordering;

use clap::Args;
use serde::Serialize;
use vswarm_controller::VisionParams;
use vswarm_metrics::SwarmSummary;
use vswarm_record::{Compression, McapRecorder, RecordingOptions};
use vswarm_sim::{
    NoObserver, Observer, RemoteBrains, SimConfig, Simulation, StartConfig, VisionSource,
};
use vswarm_spec::{Perception, Range, load_arena, load_robot_model, load_scenario};

use super::fault_report::{FaultsJson, write_faults};
use super::progress::{LateProgressBar, stop_on_signals};
use super::project_files::resolve;
use super::render_rig::{RenderArgs, detector_options, render_rig};
use super::run_metadata::RunDescription;
use super::summary_table::write_table;
use super::vision_params::{vision_params, write_json};
use crate::error::CliError;
use crate::values::{
    named, parse_count, parse_gain, parse_hz, parse_hz_or_zero, parse_metres, parse_seconds,
    parse_seconds_or_zero, parse_whole,
};

/// The options of `run`.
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
          allow_hyphen_values = true, requires = "live")]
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
    Range::POSITIVE.parse(text).map(Speed::Times).map_err(|_| {
        format!(
            "expected {} (times real time) or max, got `{text}`",
            Range::POSITIVE
        )
    })
}

fn parse_address(text: &str) -> Result<std::net::SocketAddr, String> {
    text.parse()
        .map_err(|_| "expected HOST:PORT with an IP address, e.g. 127.0.0.1:8765".into())
}

/// The `--json` output: the `abm --json` shape plus what identifies the run.
#[derive(Serialize)]
struct RunReport {
    #[serde(flatten)]
    summary: SwarmSummary,
    /// Metric samples in the summary window.
    steps: usize,
    seed: u64,
    robots: usize,
    duration_s: f64,
    simulated_s: f64,
    /// Wall-clock time of the simulation loop, s.
    wall_s: f64,
    transient_s: f64,
    alpha0: f64,
    beta0: f64,
    /// Whether the onboard overlap filter was on.
    overlap_removal: bool,
    /// The detector runtime and its settings, when frames go through the detector.
    detector: Option<String>,
    /// The oracle's perception (`exact`, `estimated` or a fitted file), with oracle vision.
    perception: Option<String>,
    interrupted: bool,
    /// The same metrics over the samples at which no robot was avoiding a wall.
    without_wall_avoidance: Option<SwarmSummary>,
    steps_without_wall_avoidance: usize,
    /// The candidate deadlock fix in the controllers (`onboard`: none).
    avoidance_fix: String,
    #[serde(flatten)]
    faults: FaultsJson,
    /// Robots whose controller stopped answering (software in the loop): their motors were held
    /// at 0 from then on.
    robot_failures: Vec<RobotFailure>,
    recording: Option<String>,
}

/// A robot whose brain stopped answering.
#[derive(Serialize)]
struct RobotFailure {
    robot: usize,
    /// Simulated s.
    time_s: f64,
    reason: String,
}

pub fn run(args: &RunArgs) -> Result<(), CliError> {
    run_with(args, None, OnRobotFailure::GoOn)
}

/// Where the robots' controllers run in a software-in-the-loop run, given the simulation's setup.
pub type AttachBrains<'a> =
    &'a dyn Fn(&Simulation, &RunArgs) -> Result<Box<dyn RemoteBrains>, CliError>;

/// The `run` job; with `attach`, the controllers run where it puts them. `render+detector` then
/// renders frames in the twin and leaves detection to the robots.
/// `on_failure` says what a robot whose brain stops answering does to the run and its exit status.
pub fn run_with(
    args: &RunArgs,
    attach: Option<AttachBrains>,
    on_failure: OnRobotFailure,
) -> Result<(), CliError> {
    let fail_fast = on_failure == OnRobotFailure::Stop;
    if let Some(transient) = args.transient
        && transient >= args.duration
    {
        return Err(CliError::bad_input(format!(
            "--transient {transient}: must be shorter than --duration {}, or no time point is left \
             for the metrics",
            args.duration
        )));
    }
    let arena_path = resolve(&args.arena);
    let model_path = resolve(&args.robot_model);
    let arena = load_arena(&arena_path)?;
    let mut model = load_robot_model(&model_path)?;
    if args.detector_errors {
        if args.perception != Perception::Estimated {
            return Err(CliError::bad_input(format!(
                "--detector-errors needs --perception estimated; {} has errors of its own or none",
                args.perception
            )));
        }
        model.detector.errors.enabled = true;
    }
    let perception = match &args.perception {
        Perception::Fitted(path) => {
            let path = resolve(path);
            vswarm_spec::load_fitted_perception(&path)
                .map_err(|e| CliError::bad_input(format!("--perception: {e}")))?;
            Perception::Fitted(path)
        }
        other => other.clone(),
    };
    perception.apply(&mut model);
    let mut config = sim_config(args)?;
    let detector = (config.vision == VisionSource::RenderDetector)
        .then(|| detector_options(&args.render).map(|o| o.to_string()))
        .transpose()?;
    let detector_in_twin = attach.is_none();
    if !detector_in_twin && config.vision == VisionSource::RenderDetector {
        config.vision = VisionSource::RenderGt;
    }
    let mut sim = match config.vision {
        VisionSource::Oracle => Simulation::new(&arena, &model, &config),
        source => {
            let with_detector = source == VisionSource::RenderDetector;
            let rig = render_rig(&args.render, &arena, &model, config.seed, with_detector)?;
            Simulation::rendered(&arena, &model, &config, rig)
        }
    }
    .map_err(|e| CliError::bad_input(format!("run: {e}")))?;
    // The summary of a run that ends as planned: a run stopped early summarises from half the
    // time it reached, which the series then works out.
    sim.expect_summary_after(args.transient.unwrap_or(args.duration / 2.0));
    if let Some(path) = &args.scenario {
        let path = resolve(path);
        let scenario = load_scenario(&path)?;
        sim = sim
            .with_scenario(&scenario)
            .map_err(|e| CliError::bad_input(format!("{}: {e}", path.display())))?;
    }
    if let Some(attach) = attach {
        let brains = attach(&sim, args)?;
        sim = sim.with_remote_brains(brains);
    }

    let metadata = RunDescription {
        arena_file: &arena_path,
        arena: &arena,
        robot_model_file: &model_path,
        vision: args.vision,
        perception: perception.to_string(),
        detector: detector.clone(),
        transient_s: args.transient,
        window_s: None,
    }
    .metadata()?;
    let recorder = if args.no_record {
        args.live
            .map(|_| McapRecorder::unrecorded(metadata).with_frame_rate(args.frame_record_hz))
    } else {
        Some(
            McapRecorder::create_with_options(
                &args.out,
                metadata,
                RecordingOptions {
                    compression: args.compression,
                    replace_existing: args.force,
                    ..RecordingOptions::default()
                },
            )?
            .with_frame_rate(args.frame_record_hz),
        )
    };
    let mut recorder = match (recorder, args.live) {
        (Some(r), Some(address)) => {
            let r = r.serving(address)?;
            if let Some(live) = r.live() {
                eprintln!(
                    "serving live at ws://{} (Foxglove: Open connection, Foxglove WebSocket)",
                    live.address()
                );
            }
            Some(r)
        }
        (r, _) => r,
    };
    // Live runs keep to --speed times real time; others run flat out.
    let pace = match (args.live, args.speed) {
        (Some(_), Speed::Times(x)) => Some(x),
        _ => None,
    };

    let stop = stop_on_signals();
    // Drawn on a terminal once the run has taken a second, with the time left.
    let mut progress = LateProgressBar::new(
        1000,
        "{percent}% simulated ({msg}), eta {eta}",
        std::time::Duration::from_secs(1),
    );
    let mut ticks = 0u64;
    let started = std::time::Instant::now();
    let observer: &mut dyn Observer = match recorder.as_mut() {
        Some(r) => r,
        None => &mut NoObserver,
    };
    sim.run(observer, |s| {
        ticks += 1;
        if ticks.is_multiple_of(500) {
            let message = format!("{:.0} of {:.0} s", s.time(), s.config().duration_s);
            progress.set_position((s.progress() * 1000.0) as u64, message);
        }
        if let Some(speed) = pace {
            let due = std::time::Duration::from_secs_f64(s.time() / speed);
            if let Some(wait) = due.checked_sub(started.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        stop.load(Ordering::SeqCst) || (fail_fast && s.first_dead().is_some())
    });
    let wall_s = started.elapsed().as_secs_f64();
    progress.finish_and_clear();
    let transient = args.transient.unwrap_or(sim.time() / 2.0);
    let recording = match recorder {
        Some(mut r) => {
            r.end_of_run(BTreeMap::from([
                ("transient_s".to_string(), transient.to_string()),
                ("simulated_s".to_string(), sim.time().to_string()),
                ("interrupted".to_string(), (!sim.finished()).to_string()),
            ]));
            r
        }
        .finish()
        .map_err(|e| CliError::failed(e.to_string()))?
        .map(|path| path.display().to_string()),
        None => None,
    };
    if let Some(failure) = sim.failure() {
        let kept = recording
            .map(|path| format!("; the recording up to then is {path}"))
            .unwrap_or_default();
        return Err(CliError::failed(format!(
            "run stopped at t = {:.1} s: {failure}{kept}",
            sim.time()
        )));
    }
    let interrupted = !sim.finished();

    let summary = sim.summary(transient);
    let report = RunReport {
        summary: summary.all,
        steps: summary.samples,
        seed: config.seed,
        robots: config.robots,
        duration_s: config.duration_s,
        simulated_s: sim.time(),
        wall_s,
        transient_s: transient,
        alpha0: config.controller.vision.alpha0(),
        beta0: config.controller.vision.bet0,
        overlap_removal: config.controller.detection.overlap_removal,
        detector,
        perception: (config.vision == VisionSource::Oracle).then(|| perception.to_string()),
        interrupted,
        without_wall_avoidance: summary.without_wall_avoidance,
        steps_without_wall_avoidance: summary.samples_without_wall_avoidance,
        avoidance_fix: config.controller.avoidance.fix.to_string(),
        faults: FaultsJson::of(&sim.faults(), config.faults.after_s),
        robot_failures: sim
            .dead_robots()
            .into_iter()
            .map(|(robot, time_s, reason)| RobotFailure {
                robot,
                time_s,
                reason: reason.to_string(),
            })
            .collect(),
        recording,
    };
    for f in &report.robot_failures {
        eprintln!(
            "robot {} stopped answering at {:.2} s simulated (its motors were held at 0 from then on): {}",
            f.robot, f.time_s, f.reason
        );
    }
    let command = if detector_in_twin { "run" } else { "sil" };
    print_report(command, &report, args.json)?;
    match (sim.first_dead(), on_failure) {
        (Some((id, reason)), OnRobotFailure::Stop) => Err(CliError::failed(format!(
            "robot {id} failed at {:.2} s simulated (--fail-fast): {reason}",
            sim.time()
        ))),
        (Some(_), OnRobotFailure::GoOnThenFail) => {
            let ids: Vec<String> = report
                .robot_failures
                .iter()
                .map(|f| f.robot.to_string())
                .collect();
            Err(CliError::failed(format!(
                "robots that failed during the run: {} (the run went on without them; its report \
                 and recording are complete; --allow-robot-failures makes this exit 0)",
                ids.join(", ")
            )))
        }
        _ => Ok(()),
    }
}

/// What a robot whose controller stops answering (software in the loop) does to the run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnRobotFailure {
    /// The run ends at once with exit status 1 (`--fail-fast`).
    Stop,
    /// The robot's motors stop, the run goes on, and the exit status is 1 (the default).
    GoOnThenFail,
    /// The robot's motors stop, the run goes on, and the exit status is 0.
    GoOn,
}

fn sim_config(args: &RunArgs) -> Result<SimConfig, CliError> {
    let params = vision_params(
        VisionParams::default(),
        args.params.as_deref(),
        args.alpha0,
        args.beta0,
    )?;
    let mut config = SimConfig {
        robots: usize::try_from(args.robots)
            .map_err(|_| CliError::bad_input(format!("--robots {}: too large", args.robots)))?,
        duration_s: args.duration,
        seed: args.seed,
        substep_hz: args.substep_hz,
        control_hz: args.control_hz,
        camera_hz: args.camera_hz,
        latency_s: args.latency,
        record_hz: args.record_hz,
        status_hz: args.status_hz,
        start: StartConfig {
            wall_distance_m: args.start_wall_distance,
            spacing_m: args.start_spacing,
            ..StartConfig::default()
        },
        vision: args.vision,
        ..SimConfig::default()
    };
    config.controller.vision = params;
    config
        .controller
        .detection
        .apply_onboard_env(|key| std::env::var(key).ok())
        .map_err(|e| CliError::bad_input(format!("environment: {e}")))?;
    config.controller.detection.overlap_removal |= args.overlap_removal;
    config.controller.avoidance.fix = args.avoidance_fix;
    config.faults.after_s = args.fault_after;
    Ok(config)
}

/// Prints the run's report, as JSON or as text headed by the `command` that ran it.
fn print_report(command: &str, report: &RunReport, json: bool) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    let result = if json {
        write_json(&mut out, report)
    } else {
        (|| {
            writeln!(
                out,
                "{command}: {} robots, alpha0 {}, beta0 {}{}, {:.0} of {:.0} simulated s (seed {}){}, metrics over the {} time points after {} s, mean +- standard deviation over time (distances in m)",
                report.robots,
                report.alpha0,
                report.beta0,
                if report.overlap_removal {
                    ", overlap removal on"
                } else {
                    ""
                },
                report.simulated_s,
                report.duration_s,
                report.seed,
                if report.interrupted {
                    ", interrupted"
                } else {
                    ""
                },
                report.steps,
                report.transient_s
            )?;
            write_table(&mut out, &report.summary)?;
            match &report.without_wall_avoidance {
                Some(s) => {
                    writeln!(
                        out,
                        " without wall avoidance ({} of {} time points kept):",
                        report.steps_without_wall_avoidance, report.steps
                    )?;
                    write_table(&mut out, s)?;
                }
                None => writeln!(
                    out,
                    " without wall avoidance: no time point kept of {}",
                    report.steps
                )?,
            }
            if report.avoidance_fix != "onboard" {
                writeln!(out, "avoidance fix: {}", report.avoidance_fix)?;
            }
            write_faults(&mut out, &report.faults)?;
            for f in &report.robot_failures {
                writeln!(
                    out,
                    "robot {} stopped answering at {:.2} s: {}",
                    f.robot, f.time_s, f.reason
                )?;
            }
            if let Some(path) = &report.recording {
                writeln!(out, "recording: {path}")?;
            }
            Ok(())
        })()
    };
    result.map_err(|e: std::io::Error| CliError::failed(format!("writing the summary: {e}")))
}
