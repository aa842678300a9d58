//! A study split into shards for a Slurm job array: the job script and shard list, each array
//! task's own run store, and the merge of what the tasks wrote.
//!
//! Layout of a shard directory `DIR`: `manifest.json` (study file, fingerprint, shard count, every
//! input file pinned by absolute path and sha256, the options every task gets), `shards.tsv` (run
//! key, shard, cell, repetition, seed), `sweep.sbatch` (the job array), `shards/K/runs/*.json`
//! (task K's finished runs), `logs/` (Slurm's output, appended to on resubmission).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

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
    /// The files the runs read, as they were at emission (absent in older manifests).
    #[serde(default)]
    pub inputs: Vec<PinnedFile>,
    /// The options (besides the study, shard and threads) every task is run with.
    #[serde(default)]
    pub options: Vec<String>,
}

/// One input file of an emitted study: its role, absolute path and content hash.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PinnedFile {
    /// What the file is to the study: "study", "arena", "robot_model", "detector model", ...
    pub role: String,
    pub path: PathBuf,
    pub sha256: String,
}

/// The hex sha256 of a file's bytes.
fn sha256_of(path: &Path) -> Result<String, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

impl PinnedFile {
    /// Pins `path` (made absolute) as it is now.
    pub fn pin(role: &str, path: &Path) -> Result<Self, String> {
        let path = path
            .canonicalize()
            .map_err(|e| format!("{role} {}: {e}", path.display()))?;
        Ok(Self {
            role: role.into(),
            sha256: sha256_of(&path)?,
            path,
        })
    }

    /// Refused when the file is gone or differs from what was pinned.
    pub fn check(&self, dir: &Path) -> Result<(), String> {
        let again = || {
            format!(
                "emit the study again into a new directory (not {})",
                dir.display()
            )
        };
        let now = sha256_of(&self.path).map_err(|e| {
            format!(
                "{}: the {} pinned at emission cannot be read: {e}; {}",
                dir.display(),
                self.role,
                again()
            )
        })?;
        if now != self.sha256 {
            return Err(format!(
                "{}: the {} {} changed since the study was emitted (sha256 {} now, {} pinned); {}",
                dir.display(),
                self.role,
                self.path.display(),
                &now[..12],
                &self.sha256[..12.min(self.sha256.len())],
                again()
            ));
        }
        Ok(())
    }
}

impl Manifest {
    /// Refused when any pinned input changed or is gone since emission (`dir`: the shard
    /// directory, for the message).
    pub fn check_inputs(&self, dir: &Path) -> Result<(), String> {
        self.inputs.iter().try_for_each(|f| f.check(dir))
    }

    /// The arena and robot model pinned at emission, for loading the study as it was emitted
    /// whatever the working directory (absent in older manifests).
    pub fn twin_files(&self) -> Option<(PathBuf, PathBuf)> {
        let find = |role: &str| {
            self.inputs
                .iter()
                .find(|f| f.role == role)
                .map(|f| f.path.clone())
        };
        find("arena").zip(find("robot_model"))
    }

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

/// What an emitted job array is made of besides the study: the binary each task runs, the input
/// files the runs read beyond the study, arena and robot model (role and path), and the options
/// every task is run with.
pub struct JobInputs<'a> {
    pub binary: &'a Path,
    pub files: &'a [(String, PathBuf)],
    pub options: &'a [String],
}

/// Writes the manifest, shard list and job array script for `study` into `dir` (created; it must
/// be empty or absent).
pub fn emit_slurm(
    study: &Study,
    runs: &[RunSpec],
    dir: &Path,
    shards: usize,
    job: &JobInputs,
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
    let mut inputs = vec![PinnedFile::pin("study", &study_path).map_err(fail)?];
    if let crate::study::ModelKind::Twin(_) = study.model {
        inputs.push(PinnedFile::pin("arena", &study.arena).map_err(fail)?);
        inputs.push(PinnedFile::pin("robot_model", &study.robot_model).map_err(fail)?);
    }
    for (role, path) in job.files {
        inputs.push(PinnedFile::pin(role, path).map_err(fail)?);
    }
    let manifest = Manifest {
        study: study_path.clone(),
        fingerprint: study.fingerprint().to_string(),
        shards,
        runs: runs.len(),
        repetitions: Some(study.repetitions),
        inputs,
        options: job.options.to_vec(),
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
         # Study {name}: {runs} runs in {shards} array tasks. Submit with `sbatch {script}`\n\
         # (add --time and --mem for your cluster), wait for the array to end (`squeue`), then merge\n\
         # with `vswarm-twin sweep collect {dir}`. A task that failed or was cancelled: resubmit\n\
         # it alone with `sbatch --array=K {script}`; its finished runs are kept.\n\
         #SBATCH --job-name=vswarm-{name}\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={logs}/shard-%a.log\n\
         #SBATCH --open-mode=append\n\
         set -euo pipefail\n\
         exec {binary} sweep {study} --shard \"$SLURM_ARRAY_TASK_ID\" --shard-dir {dirq} \\\n    \
         --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" --no-progress{options}\n",
        name = study.name,
        runs = runs.len(),
        script = dir.join("sweep.sbatch").display(),
        dir = dir.display(),
        last = shards - 1,
        logs = dir.join("logs").display(),
        binary = quoted(job.binary),
        study = quoted(&study_path),
        dirq = quoted(&dir),
        options = job
            .options
            .iter()
            .map(|o| format!(" {}", quoted(Path::new(o))))
            .collect::<String>(),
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
