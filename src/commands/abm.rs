//! `vswarm-twin abm`: one run of the idealised model with the paper's metrics.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use serde::Serialize;
use vswarm_abm::{
    Abm, AbmConfig, Boundary, Embodiment, RobotKinematics, RobotTiming, UpdateOrder, run_sampled,
};
use vswarm_metrics::{ClusterConfig, Dissimilarity, DistanceScale, SwarmSummary, WardInput};
use vswarm_output::AtomicFile;

use super::progress::progress_bar;
use super::summary_table::write_table;
use super::vision_params::{vision_params, write_json};
use crate::error::CliError;
use crate::values::{
    named, parse_count, parse_fov, parse_gain, parse_metres, parse_metres_or_zero, parse_positive,
    parse_whole,
};

/// The options of `abm`.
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

    /// The turn-rate multiplier k of the dose-response study: every turn (idealised or through
    /// the robots' kinematics) times k.
    #[arg(long, value_name = "K", default_value = "1", value_parser = parse_positive, allow_hyphen_values = true)]
    pub turn_scale: f64,

    /// Input of Ward's method in the largest-cluster metric.
    #[arg(long, value_parser = named::<WardInput>(), default_value = "rows")]
    pub cluster_input: WardInput,

    /// What distances are divided by in the largest-cluster metric: half the arena's diagonal
    /// (the paper's reference analysis, also between walls) or the largest possible distance
    /// (the diagonal between walls).
    #[arg(long, value_parser = named::<DistanceScale>(), default_value = "half-diagonal")]
    pub cluster_distance: DistanceScale,
}

/// The `--json` output: the summary metrics plus what identifies the run.
#[derive(Serialize)]
struct AbmReport {
    #[serde(flatten)]
    summary: SwarmSummary,
    steps: u64,
    seed: u64,
    transient: u64,
    /// Metrics recorded after every this many steps.
    metrics_every: u64,
    agents: usize,
    boundary: Boundary,
    fov: f64,
    alpha0: f64,
    beta0: f64,
}

pub fn run(args: &AbmArgs) -> Result<(), CliError> {
    let config = config_from_args(args)?;
    let transient = args.transient.unwrap_or(args.steps / 2);
    if transient >= args.steps {
        return Err(CliError::bad_input(format!(
            "--transient {transient}: must be smaller than --steps {}",
            args.steps
        )));
    }
    let every = args.metrics_every;
    if args.steps / every <= transient / every {
        return Err(CliError::bad_input(format!(
            "--metrics-every {every}: no step after the transient ({transient}) up to --steps {} \
             is a multiple of it, so no metric would be recorded",
            args.steps
        )));
    }
    let mut csv = match &args.out {
        Some(path) => Some(csv::Writer::from_writer(
            AtomicFile::create(path).map_err(CliError::bad_input)?,
        )),
        None => None,
    };
    let cluster = ClusterConfig {
        input: args.cluster_input,
        dissimilarity: Dissimilarity::Simulation(args.cluster_distance),
        ..ClusterConfig::simulation()
    };
    if let Some(w) = csv.as_mut() {
        write_csv_header(w)?;
    }

    let progress = progress_bar(args.steps, "{pos}/{len} steps {per_sec} eta {eta}");
    let mut csv_result = Ok(());
    let mut series = run_sampled(&config, args.steps, every, cluster, |step, abm| {
        if let (Some(w), Ok(())) = (csv.as_mut(), &csv_result) {
            csv_result = write_csv_step(w, step, abm);
        }
        if step % 256 == 0 {
            progress.set_position(step);
        }
    })?;
    progress.finish_and_clear();
    csv_result?;
    if let Some(w) = csv {
        let file = w
            .into_inner()
            .map_err(|e| CliError::failed(format!("writing CSV: {e}")))?;
        file.finish().map_err(CliError::failed)?;
    }

    let report = AbmReport {
        // Samples of steps up to the transient are dropped.
        summary: series.summary_after((transient / every) as usize),
        metrics_every: every,
        steps: args.steps,
        seed: args.seed,
        transient,
        agents: config.agents,
        boundary: config.boundary,
        fov: config.fov,
        alpha0: config.params.alpha0(),
        beta0: config.params.bet0,
    };
    print_report(&report, args.json)
}

fn config_from_args(args: &AbmArgs) -> Result<AbmConfig, CliError> {
    let defaults = AbmConfig::default();
    let params = vision_params(
        defaults.params,
        args.params.as_deref(),
        args.alpha0,
        args.beta0,
    )?;
    let config = AbmConfig {
        agents: usize::try_from(args.agents)
            .map_err(|_| CliError::bad_input(format!("--agents {}: too large", args.agents)))?,
        radius: args.radius,
        arena_size: args.arena_size,
        fov: args.fov,
        boundary: args.boundary,
        update_order: args.update_order,
        params,
        init_radius: args.init_radius,
        seed: args.seed,
        embodiment: Embodiment {
            timing: args.robot_timing.then(RobotTiming::default),
            kinematics: args.robot_kinematics.then(RobotKinematics::default),
            turn_scale: args.turn_scale,
            ..Embodiment::default()
        },
        ..defaults
    };
    config.validate().map_err(|e| {
        let flag = format!("--{}", e.key.replace('_', "-"));
        CliError::bad_input(format!("{flag} {}: expected {}", e.value, e.allowed))
    })?;
    Ok(config)
}

fn write_csv_header(w: &mut csv::Writer<AtomicFile>) -> Result<(), CliError> {
    w.write_record(["step", "agent", "x", "y", "heading", "speed"])
        .map_err(csv_error)
}

fn write_csv_step(w: &mut csv::Writer<AtomicFile>, step: u64, abm: &Abm) -> Result<(), CliError> {
    for (i, a) in abm.agents().iter().enumerate() {
        w.write_record(&[
            step.to_string(),
            i.to_string(),
            a.x.to_string(),
            a.y.to_string(),
            a.heading.to_string(),
            a.speed.to_string(),
        ])
        .map_err(csv_error)?;
    }
    Ok(())
}

fn csv_error(e: csv::Error) -> CliError {
    CliError::failed(format!("writing CSV: {e}"))
}

fn print_report(report: &AbmReport, json: bool) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    let result = if json {
        write_json(&mut out, report)
    } else {
        writeln!(
            out,
            "abm: {} agents, {:?}, fov {}, alpha0 {}, beta0 {}, {} steps (seed {}), metrics over steps {}..{} (distances in px)",
            report.agents,
            report.boundary,
            report.fov,
            report.alpha0,
            report.beta0,
            report.steps,
            report.seed,
            report.transient,
            report.steps
        )
        .and_then(|()| write_table(&mut out, &report.summary))
    };
    result.map_err(|e| CliError::failed(format!("writing the summary: {e}")))
}
