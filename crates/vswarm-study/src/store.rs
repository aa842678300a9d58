//! Finished runs kept on disk, one small JSON file each, so that an interrupted sweep resumes
//! where it stopped and Slurm array tasks can each write their own.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use vswarm_faults::{FaultKind, FaultReport};
use vswarm_metrics::SwarmSummary;

use crate::study::{RunSpec, Study, value_text};

/// One finished run, as stored and as tabulated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// The study's fingerprint when the run was made.
    pub fingerprint: String,
    /// Swept values of the run's cell, as text (see [`value_text`]).
    pub values: BTreeMap<String, String>,
    pub repetition: u32,
    pub seed: u64,
    pub summary: Option<SwarmSummary>,
    pub samples: usize,
    /// The twin run's behavioural faults over the whole run; `None` for the idealised model
    /// (and runs stored before faults were counted).
    #[serde(default)]
    pub faults: Option<RunFaults>,
    /// The twin run's P before the wall-avoidance filter; `None` for the idealised model (which
    /// has no filter) and runs stored before it was kept.
    #[serde(default)]
    pub unfiltered: Option<Unfiltered>,
}

/// A twin run's polarization over every time point of its metric window, wall avoidance or not.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Unfiltered {
    /// P's time mean.
    pub polarization: f64,
    /// The time points of the window, before the filter.
    pub samples: usize,
}

/// How much of a twin run its behavioural faults took.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunFaults {
    /// Faults found.
    pub count: usize,
    /// Robots with at least one fault.
    pub robots: usize,
    /// Share of robot-time in at least one fault, 0-1.
    pub share: f64,
    /// Share of robot-time in each kind, by kind name.
    pub share_by_kind: BTreeMap<String, f64>,
}

impl RunFaults {
    pub fn of(report: &FaultReport) -> Self {
        Self {
            count: report.faults.len(),
            robots: report.robots_with_faults,
            share: report.robot_time_share,
            share_by_kind: FaultKind::ALL
                .iter()
                .map(|&k| (k.name().to_string(), report.share_of(k)))
                .collect(),
        }
    }

    /// The share of `kind` (0 if the row has none recorded).
    pub fn share_of(&self, kind: FaultKind) -> f64 {
        self.share_by_kind.get(kind.name()).copied().unwrap_or(0.0)
    }
}

impl RunRow {
    /// The row of `run` of `study` with its outcome.
    pub fn new(
        study: &Study,
        run: &RunSpec,
        summary: Option<SwarmSummary>,
        samples: usize,
    ) -> Self {
        Self {
            fingerprint: study.fingerprint().to_string(),
            values: run
                .values
                .iter()
                .map(|(k, v)| (k.clone(), value_text(v)))
                .collect(),
            repetition: run.repetition,
            seed: run.seed,
            summary,
            samples,
            faults: None,
            unfiltered: None,
        }
    }

    /// The row with the run's faults.
    pub fn with_faults(mut self, faults: Option<RunFaults>) -> Self {
        self.faults = faults;
        self
    }

    /// The row with the run's P before the wall-avoidance filter.
    pub fn with_unfiltered(mut self, unfiltered: Option<Unfiltered>) -> Self {
        self.unfiltered = unfiltered;
        self
    }

    /// Whether this row is the outcome of `run` (same cell values, repetition and seed).
    pub fn is_of(&self, run: &RunSpec) -> bool {
        self.seed == run.seed
            && self.repetition == run.repetition
            && run.values.len() == self.values.len()
            && run
                .values
                .iter()
                .all(|(k, v)| self.values.get(k) == Some(&value_text(v)))
    }
}

/// A directory of finished runs: `DIR/runs/<key>.json`.
#[derive(Clone, Debug)]
pub struct RunStore {
    dir: PathBuf,
}

impl RunStore {
    /// The store in `dir`, created if missing; the error names the directory if it cannot be
    /// written.
    pub fn open(dir: &Path) -> Result<Self, String> {
        let runs = dir.join("runs");
        std::fs::create_dir_all(&runs)
            .map_err(|e| format!("output directory {}: cannot create it: {e}", dir.display()))?;
        // Prove it is writable now, before any run is spent on it.
        tempfile::Builder::new()
            .prefix(".vswarm-probe-")
            .tempfile_in(&runs)
            .map_err(|e| format!("output directory {}: not writable: {e}", dir.display()))?;
        Ok(Self {
            dir: dir.to_path_buf(),
        })
    }

    /// The store's directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn path_of(&self, key: &str) -> PathBuf {
        self.dir.join("runs").join(format!("{key}.json"))
    }

    /// The stored row of `run`, if it finished; an error if the file is unreadable or belongs
    /// to another study.
    pub fn get(&self, study: &Study, run: &RunSpec) -> Result<Option<RunRow>, String> {
        let path = self.path_of(&run.key());
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(format!("{}: {e}", path.display())),
        };
        let row: RunRow = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not a run record: {e}", path.display()))?;
        if row.fingerprint != study.fingerprint() || !row.is_of(run) {
            return Err(format!(
                "{}: a run of another study or of a changed one (its fixed parameters, length, \
                 model or files differ)",
                path.display()
            ));
        }
        Ok(Some(row))
    }

    /// Stores `row` as the outcome of `run`: written to a temporary file, then renamed, so a
    /// run file is either whole or absent.
    pub fn put(&self, run: &RunSpec, row: &RunRow) -> Result<(), String> {
        let path = self.path_of(&run.key());
        let text = serde_json::to_string_pretty(row).expect("rows serialise");
        vswarm_output::write_atomically(&path, text.as_bytes())
    }

    /// Removes every stored run (for `--force`).
    pub fn clear(&self) -> Result<(), String> {
        let runs = self.dir.join("runs");
        std::fs::remove_dir_all(&runs)
            .and_then(|()| std::fs::create_dir_all(&runs))
            .map_err(|e| format!("{}: cannot clear it: {e}", runs.display()))
    }
}
