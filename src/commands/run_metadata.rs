//! What a recording says about its run beyond the simulation's configuration (which the
//! recorder adds itself): the files it was built from with their SHA-256, the program's commit,
//! the vision source, perception and detector runtime, and how its summary is taken.

use std::io::Read;
use std::path::Path;

use sha2::{Digest, Sha256};
use vswarm_record::RunMetadata;
use vswarm_sim::VisionSource;
use vswarm_spec::Arena;

use crate::error::CliError;

/// The commit the binary was built from (`unknown` outside a git checkout).
pub const PROGRAM_COMMIT: &str = env!("VSWARM_COMMIT");

/// The run a recording describes.
pub struct RunDescription<'a> {
    pub arena_file: &'a Path,
    pub arena: &'a Arena,
    pub robot_model_file: &'a Path,
    pub vision: VisionSource,
    /// The oracle's perception (`exact`, `estimated` or the fitted file).
    pub perception: String,
    /// The detector runtime and its settings, for a run whose frames go through the detector.
    pub detector: Option<String>,
    /// The summary's transient, s, as given; `None`: half of the run.
    pub transient_s: Option<f64>,
    /// The summary's window after the transient, s; `None`: to the end of the run.
    pub window_s: Option<f64>,
}

impl RunDescription<'_> {
    /// The metadata entries, with the files' hashes.
    pub fn metadata(&self) -> Result<RunMetadata, CliError> {
        let mut metadata = RunMetadata::default();
        let mut put = |key: &str, value: String| {
            metadata.entries.insert(key.to_string(), value);
        };
        put("arena_file", self.arena_file.display().to_string());
        put("arena_sha256", sha256_of(self.arena_file)?);
        put("arena_width_m", self.arena.floor.width_m.to_string());
        put("arena_depth_m", self.arena.floor.depth_m.to_string());
        put(
            "robot_model_file",
            self.robot_model_file.display().to_string(),
        );
        put("robot_model_sha256", sha256_of(self.robot_model_file)?);
        put("vision", self.vision.name().to_string());
        put("perception", self.perception.clone());
        put(
            "detector_runtime",
            self.detector.clone().unwrap_or_else(|| "none".into()),
        );
        // As given, or half the run (written again, as used, at the end).
        put(
            "transient",
            self.transient_s
                .map_or("half of the run".into(), |t| t.to_string()),
        );
        put(
            "window",
            self.window_s
                .map_or("to the end of the run".into(), |w| w.to_string()),
        );
        put("program_commit", PROGRAM_COMMIT.to_string());
        Ok(metadata)
    }
}

/// The SHA-256 of a file, as lowercase hex.
pub fn sha256_of(path: &Path) -> Result<String, CliError> {
    let mut file = std::fs::File::open(path)
        .map_err(|e| CliError::bad_input(format!("{}: cannot read: {e}", path.display())))?;
    let mut hasher = Sha256::new();
    let mut buffer = vec![0u8; 1 << 16];
    loop {
        let n = file
            .read(&mut buffer)
            .map_err(|e| CliError::failed(format!("{}: {e}", path.display())))?;
        if n == 0 {
            break;
        }
        hasher.update(&buffer[..n]);
    }
    Ok(hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}
