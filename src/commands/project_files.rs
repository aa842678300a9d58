//! Finding the project's own data files (arenas, robot models) from any working directory.

use std::path::{Path, PathBuf};

/// `path` as given if it exists; a relative path that does not exist is also tried against the
/// project root this binary was built from, so the defaults work outside the repository root.
pub fn resolve(path: &Path) -> PathBuf {
    if path.exists() || path.is_absolute() {
        return path.to_path_buf();
    }
    let fallback = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    if fallback.exists() {
        fallback
    } else {
        path.to_path_buf()
    }
}
