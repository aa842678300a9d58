//! One run of a study: its configuration built from the study and its cell, executed to its
//! metric summary.

use std::sync::atomic::{AtomicBool, Ordering};

use vswarm_abm::run_recorded;
use vswarm_metrics::{ClusterConfig, SwarmSummary};
use vswarm_sim::{NoObserver, Observer, SimConfig, Simulation};
use vswarm_spec::{Arena, RobotModel};

use crate::params::{RunSetup, TwinSetup};
use crate::store::{RunFaults, Unfiltered};
use crate::study::{ModelKind, RunLength, RunSpec, Study};

/// Builds a twin simulation for a run; the caller's choice, since rendered vision needs cameras
/// and a detector model that only it knows where to find.
pub type TwinBuilder<'a> =
    dyn Fn(&Arena, &RobotModel, &SimConfig) -> Result<Simulation, String> + Sync + 'a;

/// The metrics of one finished run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// `None` when no sample was left to summarise (e.g. every sample had wall avoidance).
    pub summary: Option<SwarmSummary>,
    /// Samples (twin) or steps (idealised model) the summary covers.
    pub samples: usize,
    /// The twin run's behavioural faults, over the whole run.
    pub faults: Option<RunFaults>,
    /// The twin run's P over every time point of the window, before the wall-avoidance filter.
    pub unfiltered: Option<Unfiltered>,
}

/// The base configuration of a study's runs, with its fixed parameters set.
pub fn base_setup(
    study: &Study,
    arena: Option<&Arena>,
    robot: Option<&RobotModel>,
) -> Result<RunSetup, String> {
    let mut setup = match (study.model, arena, robot) {
        (ModelKind::Abm, _, _) => RunSetup::Abm(Box::default()),
        (ModelKind::Twin(vision), Some(arena), Some(robot)) => {
            let RunLength::Twin { duration_s, .. } = study.length else {
                unreachable!("a twin study has a twin run length")
            };
            RunSetup::Twin(Box::new(TwinSetup {
                sim: SimConfig {
                    duration_s,
                    vision,
                    ..SimConfig::default()
                },
                robot: robot.clone(),
                arena: arena.clone(),
            }))
        }
        (ModelKind::Twin(_), _, _) => {
            return Err("the twin needs an arena and a robot model".into());
        }
    };
    for (name, value) in &study.fixed {
        setup.set(name, value)?;
    }
    Ok(setup)
}

/// The configuration of `run`: `base` with the run's swept values and seed, checked as the
/// model would check it.
pub fn run_setup(base: &RunSetup, run: &RunSpec) -> Result<RunSetup, String> {
    let mut setup = base.clone();
    for (name, value) in &run.values {
        setup.set(name, value)?;
    }
    setup.set_seed(run.seed);
    if let RunSetup::Abm(config) = &setup {
        config.validate().map_err(|e| e.to_string())?;
    }
    Ok(setup)
}

/// Executes one run; `None` if `stop` was raised before it finished.
pub fn execute(
    study: &Study,
    setup: &RunSetup,
    build_twin: &TwinBuilder<'_>,
    stop: &AtomicBool,
) -> Result<Option<RunOutcome>, String> {
    execute_observed(study, setup, build_twin, stop, &mut NoObserver)
}

/// [`execute`], with a twin run shown to `observer` (a recorder) as it goes; the idealised
/// model's runs have nothing to show it.
pub fn execute_observed(
    study: &Study,
    setup: &RunSetup,
    build_twin: &TwinBuilder<'_>,
    stop: &AtomicBool,
    observer: &mut dyn Observer,
) -> Result<Option<RunOutcome>, String> {
    match (setup, study.length) {
        (
            RunSetup::Abm(config),
            RunLength::Abm {
                steps,
                transient_steps,
                window_steps,
            },
        ) => {
            let mut series = run_recorded(config, steps, ClusterConfig::simulation(), |_, _| {})
                .map_err(|e| e.to_string())?;
            if stop.load(Ordering::SeqCst) {
                return Ok(None);
            }
            let first = transient_steps as usize;
            let end = window_steps.map_or(series.len(), |w| (first + w as usize).min(series.len()));
            Ok(Some(RunOutcome {
                summary: Some(series.summary_of(first..end)),
                samples: end.saturating_sub(first),
                faults: None,
                unfiltered: None,
            }))
        }
        (
            RunSetup::Twin(twin),
            RunLength::Twin {
                transient_s,
                window_s,
                ..
            },
        ) => {
            let mut simulation = build_twin(&twin.arena, &twin.robot, &twin.sim)?;
            simulation.expect_summary_after(transient_s);
            simulation.run(observer, |_| stop.load(Ordering::SeqCst));
            if let Some(failure) = simulation.failure() {
                return Err(failure.to_string());
            }
            if !simulation.finished() {
                return Ok(None);
            }
            let summary = simulation.summary_window(transient_s, window_s);
            let faults = Some(RunFaults::of(&simulation.faults()));
            let unfiltered = Some(Unfiltered {
                polarization: summary.all.polarization.mean,
                samples: summary.samples,
            });
            Ok(Some(if study.exclude_wall_avoidance {
                RunOutcome {
                    summary: summary.without_wall_avoidance,
                    samples: summary.samples_without_wall_avoidance,
                    faults,
                    unfiltered,
                }
            } else {
                RunOutcome {
                    summary: Some(summary.all),
                    samples: summary.samples,
                    faults,
                    unfiltered,
                }
            }))
        }
        _ => Err("the run's setup does not match the study's model".into()),
    }
}
