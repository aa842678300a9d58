//! Executing a study's runs on all cores, skipping those already in the run store.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use vswarm_sim::{SimConfig, Simulation, VisionSource};
use vswarm_spec::{Arena, RobotModel};

use crate::execute::{TwinBuilder, base_setup, execute, run_setup};
use crate::params::RunSetup;
use crate::store::{RunRow, RunStore};
use crate::study::{RunSpec, Study};

/// How a sweep runs.
#[derive(Clone, Debug, Default)]
pub struct SweepOptions {
    /// Worker threads; `None`: one per core.
    pub threads: Option<usize>,
}

/// Told about the sweep's progress (a progress bar, a log).
pub trait SweepProgress: Sync {
    /// `total` runs, of which `done` were already finished.
    fn start(&self, total: usize, done: usize);
    /// One more run finished.
    fn run_finished(&self);
}

/// What a sweep ended with.
#[derive(Debug)]
pub enum SweepEnd {
    /// Every run finished: their rows in the order of `runs`.
    Finished(Vec<RunRow>),
    /// Stopped by the caller; this many runs are stored.
    Interrupted { stored: usize, total: usize },
}

/// The setups of `runs`, every one checked before any runs: a twin run is set up (with oracle
/// vision, which needs no files) and dropped, so that its rates, durations and robot model are
/// checked as the run will check them.
pub fn setups(
    study: &Study,
    arena: Option<&Arena>,
    robot: Option<&RobotModel>,
    runs: &[RunSpec],
) -> Result<Vec<RunSetup>, String> {
    let at = |e: String| format!("study file {}: {e}", study.path.display());
    let base = base_setup(study, arena, robot).map_err(at)?;
    runs.iter()
        .map(|run| {
            let setup = run_setup(&base, run).map_err(at)?;
            if let RunSetup::Twin(twin) = &setup {
                let oracle = SimConfig {
                    vision: VisionSource::Oracle,
                    ..twin.sim.clone()
                };
                Simulation::new(&twin.arena, &twin.robot, &oracle).map_err(|e| {
                    at(format!(
                        "run with {}: {e}",
                        run.values
                            .iter()
                            .map(|(k, v)| format!("{k} = {}", crate::study::value_text(v)))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ))
                })?;
            }
            Ok(setup)
        })
        .collect()
}

/// Runs every run of `runs` not yet in `store` and stores it; stops early when `stop` is raised
/// (runs cut short are not stored) or at the first failing run.
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    study: &Study,
    runs: &[RunSpec],
    store: &RunStore,
    arena: Option<&Arena>,
    robot: Option<&RobotModel>,
    build_twin: &TwinBuilder<'_>,
    options: &SweepOptions,
    progress: &dyn SweepProgress,
    stop: &AtomicBool,
) -> Result<SweepEnd, String> {
    let setups = setups(study, arena, robot, runs)?;
    let mut rows: Vec<Option<RunRow>> = runs
        .iter()
        .map(|run| store.get(study, run))
        .collect::<Result<_, _>>()?;
    let pending: Vec<usize> = (0..runs.len()).filter(|&i| rows[i].is_none()).collect();
    progress.start(runs.len(), runs.len() - pending.len());

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads.unwrap_or(0))
        .build()
        .map_err(|e| format!("cannot start the worker threads: {e}"))?;
    let first_error: Mutex<Option<String>> = Mutex::new(None);
    let finished: Mutex<Vec<(usize, RunRow)>> = Mutex::new(Vec::new());
    pool.install(|| {
        pending.par_iter().for_each(|&i| {
            if stop.load(Ordering::SeqCst) {
                return;
            }
            let run = &runs[i];
            let result = execute(study, &setups[i], build_twin, stop).and_then(|outcome| {
                let Some(outcome) = outcome else {
                    return Ok(());
                };
                let row = RunRow::new(study, run, outcome.summary, outcome.samples)
                    .with_unfiltered(outcome.unfiltered)
                    .with_faults(outcome.faults);
                store.put(run, &row)?;
                finished.lock().expect("no panics").push((i, row));
                progress.run_finished();
                Ok(())
            });
            if let Err(e) = result {
                let mut slot = first_error.lock().expect("no panics");
                slot.get_or_insert_with(|| {
                    format!(
                        "run {} (cell {}, repetition {}, seed {}): {e}",
                        run.key(),
                        run.cell,
                        run.repetition,
                        run.seed
                    )
                });
                stop.store(true, Ordering::SeqCst);
            }
        })
    });
    if let Some(e) = first_error.into_inner().expect("no panics") {
        return Err(e);
    }
    for (i, row) in finished.into_inner().expect("no panics") {
        rows[i] = Some(row);
    }
    let stored = rows.iter().filter(|r| r.is_some()).count();
    if stored < runs.len() {
        return Ok(SweepEnd::Interrupted {
            stored,
            total: runs.len(),
        });
    }
    Ok(SweepEnd::Finished(rows.into_iter().flatten().collect()))
}
