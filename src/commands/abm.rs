//! `vswarm-twin abm`: one run of the idealised model with the paper's metrics.

use std::io::Write;

use serde::Serialize;
use vswarm_abm::{Abm, AbmConfig, Boundary, Embodiment, RobotKinematics, RobotTiming, run_sampled};
use vswarm_metrics::{ClusterConfig, Dissimilarity, SwarmSummary};
use vswarm_output::AtomicFile;

use super::progress::progress_bar;
use super::summary_table::write_table;
use super::vision_params::{vision_params, write_json};
use crate::cli::AbmArgs;
use crate::error::CliError;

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
    let series = run_sampled(&config, args.steps, every, cluster, |step, abm| {
        if let (Some(w), Ok(())) = (csv.as_mut(), &csv_result) {
            csv_result = write_csv_step(w, step, abm);
        }
        if step % 256 == 0 {
            progress.set_position(step);
        }
    })
    .map_err(|e| CliError::bad_input(e.to_string()))?;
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
        .and_then(|()| write_table(&mut out, &report.summary, "overlap (%)"))
    };
    result.map_err(|e| CliError::failed(format!("writing the summary: {e}")))
}
