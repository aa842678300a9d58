//! `vswarm-twin analyze`: the paper's robot metrics from a recording.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use serde::Serialize;
use vswarm_faults::{FaultConfig, FaultMonitor};
use vswarm_metrics::WardInput;
use vswarm_metrics::{
    ClusterConfig, MetricSeries, Space, StandOffRule, StandOffSample, SwarmSummary,
};
use vswarm_record::Recording;

use super::fault_report::{FaultsJson, write_faults};
use super::summary_table::write_table;
use super::vision_params::write_json;
use crate::error::CliError;
use crate::values::{named, parse_seconds, parse_seconds_or_zero};

/// The options of `analyze`.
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

#[derive(Serialize)]
struct AnalyzeReport {
    #[serde(flatten)]
    summary: SwarmSummary,
    /// Time points used.
    steps: usize,
    seed: Option<u64>,
    /// Time points in the recording after the transient.
    available_steps: usize,
    /// Seconds after the transient covered; `None`: to the end.
    #[serde(skip_serializing_if = "Option::is_none")]
    window_s: Option<f64>,
    /// The transient discarded, s, and where it came from.
    transient_s: f64,
    transient_from: &'static str,
    exclude_wall_avoidance: bool,
    /// For a partial recording (a run that did not finish): the last time read, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    partial_until_s: Option<f64>,
    /// Faults found in the robots' status samples over the whole recording.
    #[serde(flatten)]
    faults: FaultsJson,
}

/// The behavioural faults in a recording's status samples, found as the run found them.
fn faults_of(rec: &Recording, args: &AnalyzeArgs) -> Result<FaultsJson, CliError> {
    let recorded = rec
        .metadata
        .get("sim_config")
        .and_then(|c| serde_json::from_str::<vswarm_sim::SimConfig>(c).ok())
        .map(|c| c.faults)
        .unwrap_or_default();
    let config = FaultConfig {
        after_s: args.fault_after.unwrap_or(recorded.after_s),
        ..recorded
    };
    let mut samples = Vec::new();
    for (&robot, messages) in &rec.status {
        for m in messages {
            samples.push(m.sample(robot).ok_or_else(|| {
                CliError::bad_input(format!(
                    "{}: /robot{robot}/status at {} s: unknown mode `{}`",
                    args.recording.display(),
                    m.time,
                    m.mode
                ))
            })?);
        }
    }
    // The run's order: by time, robots in id order at each instant.
    samples.sort_by(|a, b| a.time.total_cmp(&b.time).then(a.robot.cmp(&b.robot)));
    let mut monitor = FaultMonitor::new(config.clone());
    for sample in &samples {
        monitor.observe(sample);
    }
    Ok(FaultsJson::of(&monitor.report(), config.after_s))
}

/// The transient to discard, s, and where it came from: `--transient`, else the one the run
/// summarised with (its end-of-run record), else the rule its start record gives (a number, or
/// half of the run, here of the time recorded), else none.
fn transient_of(rec: &Recording, args: &AnalyzeArgs) -> Result<(f64, &'static str), CliError> {
    if let Some(t) = args.transient {
        return Ok((t, "--transient"));
    }
    let number = |map: &std::collections::BTreeMap<String, String>, key: &str| {
        map.get(key)
            .map(|v| {
                v.parse::<f64>()
                    .ok()
                    .filter(|t| t.is_finite() && *t >= 0.0)
                    .ok_or_else(|| {
                        CliError::bad_input(format!(
                            "{}: metadata key `{key}` is `{v}`, not a number of seconds >= 0",
                            args.recording.display()
                        ))
                    })
            })
            .transpose()
    };
    if let Some(t) = number(&rec.run_end, "transient_s")? {
        return Ok((t, "the run's"));
    }
    match rec.metadata.get("transient").map(String::as_str) {
        Some("half of the run") => {
            let end = rec.poses.last().map_or(0.0, |f| f.time);
            Ok((end / 2.0, "half of the recorded time, as the run would"))
        }
        Some(_) => Ok((
            number(&rec.metadata, "transient")?.unwrap_or(0.0),
            "the run's --transient",
        )),
        None => Ok((0.0, "none: the recording does not say the run's")),
    }
}

/// The window after the transient: `--window`, else the one the run summarised with (a study
/// run's end-of-run record), else to the end.
fn window_of(rec: &Recording, args: &AnalyzeArgs) -> Result<Option<f64>, CliError> {
    if args.window.is_some() {
        return Ok(args.window);
    }
    rec.run_end
        .get("window_s")
        .map(|v| {
            vswarm_spec::Range::POSITIVE.parse(v).map_err(|e| {
                CliError::bad_input(format!(
                    "{}: metadata key `window_s`: {e}",
                    args.recording.display()
                ))
            })
        })
        .transpose()
}

/// The pose samples per second of the run that made `rec`.
fn record_hz(rec: &Recording) -> Result<f64, CliError> {
    rec.metadata
        .get("sim_config")
        .and_then(|c| serde_json::from_str::<vswarm_sim::SimConfig>(c).ok())
        .map(|c| c.record_hz)
        .ok_or_else(|| {
            CliError::bad_input(
                "a window needs the run's record rate: the recording has no sim_config",
            )
        })
}

pub fn run(args: &AnalyzeArgs) -> Result<(), CliError> {
    let rec = Recording::read(&args.recording)?;
    if let Some(end) = &rec.partial {
        eprintln!(
            "warning: {} is a partial recording (its run did not finish): read up to t = {:.3} s \
             ({} messages{}); `vswarm-twin recover` rewrites it as a whole file",
            args.recording.display(),
            end.last_time_s.unwrap_or(0.0),
            end.messages,
            end.stopped_by
                .as_ref()
                .map(|r| format!(", then {r}"))
                .unwrap_or_default()
        );
    }
    let dimension = |key: &str| -> Result<f64, CliError> {
        rec.metadata
            .get(key)
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| {
                CliError::bad_input(format!(
                    "{}: metadata key `{key}` missing or not a number",
                    args.recording.display()
                ))
            })
    };
    let (width, depth) = (dimension("arena_width_m")?, dimension("arena_depth_m")?);
    let space = Space::Bounded {
        width,
        height: depth,
    };
    let cluster = ClusterConfig {
        input: args.cluster_input,
        ..ClusterConfig::robot(width.hypot(depth))
    };
    let mut series = MetricSeries::new(space, 0.0, cluster, StandOffRule::ROBOTS);
    if rec.avoidance.len() != rec.poses.len() {
        return Err(CliError::bad_input(format!(
            "{}: {} pose samples but {} avoidance samples: the recording is incomplete",
            args.recording.display(),
            rec.poses.len(),
            rec.avoidance.len()
        )));
    }
    let mut wall_avoiding = Vec::with_capacity(rec.poses.len());
    for (frame, avoidance) in rec.poses.iter().zip(&rec.avoidance) {
        let positions: Vec<[f64; 2]> = frame.robots.iter().map(|(_, p)| [p.x, p.y]).collect();
        let headings: Vec<f64> = frame.robots.iter().map(|(_, p)| p.theta).collect();
        let cause = |id: &usize| {
            let k = avoidance.robots.iter().position(|r| r == id)?;
            avoidance.causes[k].as_deref()
        };
        let robot_avoiding: Vec<bool> = frame
            .robots
            .iter()
            .map(|(id, _)| cause(id) == Some("robot"))
            .collect();
        wall_avoiding.push(frame.robots.iter().any(|(id, _)| cause(id) == Some("wall")));
        let avoiding: Vec<bool> = frame
            .robots
            .iter()
            .map(|(id, _)| cause(id).is_some())
            .collect();
        let sample = StandOffSample {
            time: frame.time,
            positions: &positions,
            headings: &headings,
            avoiding: &avoiding,
        };
        series.record_robots(&sample, &robot_avoiding);
    }
    let (transient, transient_from) = transient_of(&rec, args)?;
    let first = rec
        .poses
        .iter()
        .position(|f| f.time >= transient)
        .unwrap_or(rec.poses.len());
    let window = window_of(&rec, args)?;
    // A study that summarised without wall avoidance says so in its end-of-run record.
    let exclude_wall_avoidance = args.exclude_wall_avoidance
        || rec
            .run_end
            .get("exclude_wall_avoidance")
            .map(String::as_str)
            == Some("true");
    let end = match window {
        Some(w) => (first + (w * record_hz(&rec)?).round() as usize).min(rec.poses.len()),
        None => rec.poses.len(),
    };
    let kept: Vec<usize> = (first..end)
        .filter(|&i| !(exclude_wall_avoidance && wall_avoiding[i]))
        .collect();
    if kept.is_empty() {
        return Err(CliError::bad_input(format!(
            "{}: no time points left after the transient and filters",
            args.recording.display()
        )));
    }
    let faults = faults_of(&rec, args)?;
    let report = AnalyzeReport {
        faults,
        summary: series.summary_of(kept.iter().copied()),
        steps: kept.len(),
        seed: rec.metadata.get("seed").and_then(|s| s.parse().ok()),
        available_steps: end - first,
        window_s: window,
        transient_s: transient,
        transient_from,
        exclude_wall_avoidance,
        partial_until_s: rec.partial.as_ref().and_then(|p| p.last_time_s),
    };
    let mut out = std::io::stdout().lock();
    let result = if args.json {
        write_json(&mut out, &report)
    } else {
        writeln!(
            out,
            "analyze {}: {} of {} time points after {} s ({}){}{} (distances in m)",
            args.recording.display(),
            report.steps,
            report.available_steps,
            report.transient_s,
            report.transient_from,
            window.map_or(String::new(), |w| format!(" for {w} s")),
            if exclude_wall_avoidance {
                ", without wall avoidance"
            } else {
                ""
            }
        )
        .and_then(|()| write_table(&mut out, &report.summary))
        .and_then(|()| write_faults(&mut out, &report.faults))
    };
    result.map_err(|e| CliError::failed(format!("writing the summary: {e}")))
}
