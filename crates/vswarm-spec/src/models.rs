//! Where the shared model data lives: the detector file and the robots' calibration maps are never
//! part of the project, they are read from `../shared/models` beside the project root, or from
//! the directory in `VSWARM_MODELS`.

use std::path::{Path, PathBuf};

/// Environment variable naming the model directory instead of the default.
pub const MODELS_ENV: &str = "VSWARM_MODELS";

/// The model directory: `$VSWARM_MODELS`, or `../shared/models` relative to `project_root`.
pub fn models_dir(project_root: &Path) -> PathBuf {
    match std::env::var_os(MODELS_ENV) {
        Some(dir) => PathBuf::from(dir),
        None => project_root.join("../shared/models"),
    }
}

/// For tests that need the model data: the directory if it holds `file`; otherwise `None` after
/// saying why the test is skipped. Under CI (`CI=true`) missing data fails the test instead.
pub fn models_for_test(project_root: &Path, file: &str, test: &str) -> Option<PathBuf> {
    let dir = models_dir(project_root);
    let found = dir.join(file).exists();
    let why = || {
        format!(
            "{test}: model data {} not found (set {MODELS_ENV} or put the shared models beside \
             the project)",
            dir.join(file).display()
        )
    };
    required_for_test(found, why).then_some(dir)
}

/// For tests that need the shared conformance vectors (`../shared/conformance` beside the
/// project root): the directory, or `None` after saying why the test is skipped; under CI a
/// failure.
pub fn conformance_for_test(project_root: &Path, test: &str) -> Option<PathBuf> {
    let dir = project_root.join("../shared/conformance");
    let found = dir.is_dir();
    let why = || {
        format!(
            "{test}: {} is missing (the shared conformance vectors)",
            dir.display()
        )
    };
    required_for_test(found, why).then_some(dir)
}

/// Whether shared test data was `found`; if not, says `why` the test is skipped, or fails it
/// under CI (`CI=true`), where the data is required.
fn required_for_test(found: bool, why: impl FnOnce() -> String) -> bool {
    if found {
        return true;
    }
    let why = why();
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("{why}; required under CI");
    }
    eprintln!("skipped {why}");
    false
}
