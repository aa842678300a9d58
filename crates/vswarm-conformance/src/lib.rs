//! The onboard controller held to the robots' reference vectors.
//!
//! The reference files (`vpf.jsonl`, `vpf_overlap.jsonl`, `sequences.jsonl`, `avoidance.jsonl`;
//! their format is described beside them) hold inputs and the outputs of the onboard Python. Each
//! case runs through the code the robot binary runs: single frames through
//! [`ControllerConfig::perceive`](vswarm_controller::ControllerConfig::perceive), sequences and
//! avoidance scenarios through [`vswarm_robot::Onboard`] step by step. A case fails with the first
//! difference beyond the files' tolerances; the report counts failures by kind and shows the
//! first failing case with its inputs and both outputs.
//!
//! Not for: producing reference vectors (they come from executing the onboard code).

mod avoidance;
mod cases;
mod compare;
mod error;
mod report;
mod sequences;
mod vpf;

use std::fs;
use std::path::Path;

pub use error::InputError;
pub use report::{ConformanceReport, FileReport, FirstFailure};

/// The reference files this crate knows, in the order they are run.
pub const FILES: [&str; 4] = [
    "vpf.jsonl",
    "vpf_overlap.jsonl",
    "sequences.jsonl",
    "avoidance.jsonl",
];

/// Runs every reference file present in `dir`; an error if none is, or one cannot be read.
pub fn run_dir(dir: &Path) -> Result<ConformanceReport, InputError> {
    if !dir.is_dir() {
        return Err(InputError(format!(
            "{}: not a directory (expected one holding any of {})",
            dir.display(),
            FILES.join(", ")
        )));
    }
    let mut files = Vec::new();
    for name in FILES {
        let path = dir.join(name);
        if path.exists() {
            files.push(run_file(&path)?);
        }
    }
    if files.is_empty() {
        return Err(InputError(format!(
            "{}: no conformance file (expected any of {})",
            dir.display(),
            FILES.join(", ")
        )));
    }
    Ok(ConformanceReport::new(files))
}

/// Runs one reference file, chosen by its name.
pub fn run_file(path: &Path) -> Result<FileReport, InputError> {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or_default()
        .to_string();
    let text = fs::read_to_string(path)
        .map_err(|e| InputError(format!("{}: cannot read: {e}", path.display())))?;
    let mut report = FileReport::new(&name);
    let lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    for (index, line) in lines {
        let at = |e: serde_json::Error| {
            InputError(format!("{} line {}: {e}", path.display(), index + 1))
        };
        let outcome = match name.as_str() {
            "vpf.jsonl" | "vpf_overlap.jsonl" => {
                let case = serde_json::from_str(line).map_err(at)?;
                vpf::check(&case).map_err(|e| bad_case(path, index, e))?
            }
            "sequences.jsonl" => {
                let case = serde_json::from_str(line).map_err(at)?;
                sequences::check(&case).map_err(|e| bad_case(path, index, e))?
            }
            "avoidance.jsonl" => {
                let case = serde_json::from_str(line).map_err(at)?;
                avoidance::check(&case).map_err(|e| bad_case(path, index, e))?
            }
            _ => {
                return Err(InputError(format!(
                    "{}: unknown conformance file (expected one of {})",
                    path.display(),
                    FILES.join(", ")
                )));
            }
        };
        report.add(outcome);
    }
    Ok(report)
}

fn bad_case(path: &Path, index: usize, message: String) -> InputError {
    InputError(format!("{} line {}: {message}", path.display(), index + 1))
}
