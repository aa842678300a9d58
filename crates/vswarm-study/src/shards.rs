//! A study split into shards for a Slurm job array: the job script and shard list, each array
//! task's own run store, and the merge of what the tasks wrote.
//!
//! Layout of a shard directory `DIR`: `manifest.json` (study file, fingerprint, shard count),
//! `shards.tsv` (run key, shard, cell, repetition, seed), `sweep.sbatch` (the job array),
//! `shards/K/runs/*.json` (task K's finished runs), `logs/` (Slurm's output).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::store::{RunRow, RunStore};
use crate::study::{RunSpec, Study};

/// What the collect step needs to know of an emitted study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The study file, absolute.
    pub study: PathBuf,
    pub fingerprint: String,
    pub shards: usize,
    pub runs: usize,
    /// The repetitions emitted (`--max-repetitions` may set more than the study file's); absent
    /// in manifests written before it was kept: the study file's.
    #[serde(default)]
    pub repetitions: Option<u32>,
}

impl Manifest {
    /// Sets `study`'s repetitions to the emitted ones.
    pub fn apply(&self, study: &mut Study) {
        if let Some(n) = self.repetitions {
            study.repetitions = n;
        }
    }
}

/// The shard of run number `index` (round robin, so that every shard gets a mix of cells).
pub fn shard_of(index: usize, shards: usize) -> usize {
    index % shards
}

/// The runs of shard `shard`.
pub fn shard_runs(runs: &[RunSpec], shard: usize, shards: usize) -> Vec<RunSpec> {
    runs.iter()
        .enumerate()
        .filter(|(i, _)| shard_of(*i, shards) == shard)
        .map(|(_, r)| r.clone())
        .collect()
}

/// The run store of shard `shard` in `dir`.
pub fn shard_store(dir: &Path, shard: usize) -> Result<RunStore, String> {
    RunStore::open(&dir.join("shards").join(shard.to_string()))
}

fn quoted(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', "'\\''"))
}

/// Writes the manifest, shard list and job array script for `study` into `dir` (created; it must
/// be empty or absent). `binary` is the `vswarm-twin` each task runs.
pub fn emit_slurm(
    study: &Study,
    runs: &[RunSpec],
    dir: &Path,
    shards: usize,
    binary: &Path,
) -> Result<PathBuf, String> {
    let fail = |e: String| format!("slurm directory {}: {e}", dir.display());
    if shards == 0 {
        return Err(fail("--shards 0: expected at least 1".into()));
    }
    let shards = shards.min(runs.len().max(1));
    if dir.exists() {
        let mut entries = std::fs::read_dir(dir).map_err(|e| fail(e.to_string()))?;
        if entries.next().is_some() {
            return Err(fail("not empty; give a new or empty directory".into()));
        }
    }
    std::fs::create_dir_all(dir.join("logs")).map_err(|e| fail(format!("cannot create: {e}")))?;
    let dir = dir
        .canonicalize()
        .map_err(|e| fail(format!("cannot resolve: {e}")))?;
    let study_path = study
        .path
        .canonicalize()
        .map_err(|e| fail(format!("study file {}: {e}", study.path.display())))?;
    let manifest = Manifest {
        study: study_path.clone(),
        fingerprint: study.fingerprint().to_string(),
        shards,
        runs: runs.len(),
        repetitions: Some(study.repetitions),
    };
    let write = |name: &str, text: &str| {
        std::fs::write(dir.join(name), text).map_err(|e| fail(format!("{name}: {e}")))
    };
    write(
        "manifest.json",
        &serde_json::to_string_pretty(&manifest).expect("manifests serialise"),
    )?;
    let mut list = String::from("run\tshard\tcell\trepetition\tseed\n");
    for (i, run) in runs.iter().enumerate() {
        let _ = writeln!(
            list,
            "{}\t{}\t{}\t{}\t{}",
            run.key(),
            shard_of(i, shards),
            run.cell,
            run.repetition,
            run.seed
        );
    }
    write("shards.tsv", &list)?;
    let script = format!(
        "#!/bin/bash\n\
         # Study {name}: {runs} runs in {shards} array tasks. Submit with `sbatch {script}`, then\n\
         # merge with `vswarm-twin sweep collect {dir}`.\n\
         #SBATCH --job-name=vswarm-{name}\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={logs}/shard-%a.log\n\
         set -euo pipefail\n\
         exec {binary} sweep {study} --shard \"$SLURM_ARRAY_TASK_ID\" --shard-dir {dirq} \\\n    \
         --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" --no-progress\n",
        name = study.name,
        runs = runs.len(),
        script = dir.join("sweep.sbatch").display(),
        dir = dir.display(),
        last = shards - 1,
        logs = dir.join("logs").display(),
        binary = quoted(binary),
        study = quoted(&study_path),
        dirq = quoted(&dir),
    );
    write("sweep.sbatch", &script)?;
    Ok(dir.join("sweep.sbatch"))
}

/// Reads the manifest of shard directory `dir`.
pub fn read_manifest(dir: &Path) -> Result<Manifest, String> {
    let path = dir.join("manifest.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "{}: {e} (is {} a directory written by `sweep --emit-slurm`?)",
            path.display(),
            dir.display()
        )
    })?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The rows of every run of `study` from the shard stores in `dir`, in run order. Refused when a
/// run is missing (a shard that did not finish), stored by more than one shard or by the wrong
/// one, or when a shard holds a run the study does not have.
pub fn collect(study: &Study, runs: &[RunSpec], dir: &Path) -> Result<Vec<RunRow>, String> {
    let manifest = read_manifest(dir)?;
    if manifest.fingerprint != study.fingerprint() || manifest.runs != runs.len() {
        return Err(format!(
            "{}: emitted for another version of {} (fingerprint or run count differs)",
            dir.display(),
            study.path.display()
        ));
    }
    let index_of: BTreeMap<String, usize> =
        runs.iter().enumerate().map(|(i, r)| (r.key(), i)).collect();
    let mut found: Vec<Vec<usize>> = vec![Vec::new(); runs.len()];
    let mut problems = Vec::new();
    for shard in 0..manifest.shards {
        let runs_dir = dir.join("shards").join(shard.to_string()).join("runs");
        let Ok(entries) = std::fs::read_dir(&runs_dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let Some(key) = name.strip_suffix(".json") else {
                continue;
            };
            match index_of.get(key) {
                Some(&i) => found[i].push(shard),
                None => problems.push(format!(
                    "shard {shard} holds run {key}, which the study does not have"
                )),
            }
        }
    }
    let mut missing_by_shard: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    for (i, shards) in found.iter().enumerate() {
        let expected = shard_of(i, manifest.shards);
        match shards.as_slice() {
            [] => missing_by_shard
                .entry(expected)
                .or_default()
                .push(runs[i].key()),
            [one] if *one == expected => {}
            [one] => problems.push(format!(
                "run {} was written by shard {one}, but belongs to shard {expected}",
                runs[i].key()
            )),
            many => problems.push(format!(
                "run {} was written by more than one shard: {many:?} (duplicate shard outputs)",
                runs[i].key()
            )),
        }
    }
    for (shard, missing) in &missing_by_shard {
        let total = runs
            .iter()
            .enumerate()
            .filter(|(i, _)| shard_of(*i, manifest.shards) == *shard)
            .count();
        problems.push(format!(
            "shard {shard} is partial: {} of its {total} runs are missing ({}{})",
            missing.len(),
            missing
                .iter()
                .take(3)
                .cloned()
                .collect::<Vec<_>>()
                .join(", "),
            if missing.len() > 3 { ", ..." } else { "" }
        ));
    }
    if !problems.is_empty() {
        return Err(format!(
            "{}: cannot collect:\n  {}",
            dir.display(),
            problems.join("\n  ")
        ));
    }
    runs.iter()
        .enumerate()
        .map(|(i, run)| {
            let store = shard_store(dir, shard_of(i, manifest.shards))?;
            store
                .get(study, run)?
                .ok_or_else(|| format!("run {} vanished while collecting", run.key()))
        })
        .collect()
}
