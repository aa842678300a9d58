//! Finding, checking and opening `libLiteRt.so`, once per process.
//!
//! Looked for, in order: the file `$VSWARM_LITERT_LIB`; `libLiteRt.so` beside the running
//! executable (how the robots get it); the project's `third_party/litert/host/`, which
//! `scripts/fetch-litert` fills. The file must be LiteRT 2.1.4's, by its sha256: later versions
//! change the C ABI without changing the symbols' names.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use libloading::Library;
use sha2::{Digest, Sha256};

use super::api::Api;

/// The environment variable that names the library file.
pub const LIBRARY_VARIABLE: &str = "VSWARM_LITERT_LIB";
const FILE_NAME: &str = "libLiteRt.so";
const PROJECT_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../third_party/litert/host");
/// `sha256  arch/libLiteRt.so` lines, as `sha256sum` writes them.
const CHECKSUMS: &str = include_str!("../../../../third_party/litert/SHA256SUMS");
const HOW_TO_FETCH: &str =
    "run scripts/fetch-litert (LiteRT 2.1.4 from PyPI), or use --detector-runtime tflitec";

/// The opened library: its functions and the folder it came from.
pub(crate) struct Opened {
    pub api: Api,
    pub dir: PathBuf,
}

/// The process's LiteRT, opened on first use; the same error every time when it cannot be.
pub(crate) fn litert() -> Result<&'static Opened, String> {
    static OPENED: OnceLock<Result<Opened, String>> = OnceLock::new();
    OPENED.get_or_init(open).as_ref().map_err(Clone::clone)
}

fn open() -> Result<Opened, String> {
    let path = locate()?;
    check_checksum(&path)?;
    // SAFETY: opening runs the library's initialisers; the file is LiteRT 2.1.4's own build (its
    // sha256 was checked just above), whose initialisers only set up its own state.
    let library = unsafe { Library::new(&path) }
        .map_err(|e| format!("{}: cannot be opened: {e}", path.display()))?;
    let api = Api::resolve(library).map_err(|e| format!("{}: {e}", path.display()))?;
    let dir = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
    Ok(Opened { api, dir })
}

fn locate() -> Result<PathBuf, String> {
    if let Some(path) = std::env::var_os(LIBRARY_VARIABLE) {
        let path = PathBuf::from(path);
        return if path.is_file() {
            Ok(path)
        } else {
            Err(format!(
                "{LIBRARY_VARIABLE}={}: no such file; expected LiteRT 2.1.4's {FILE_NAME}",
                path.display()
            ))
        };
    }
    let beside_exe = std::env::current_exe()
        .ok()
        .and_then(|exe| exe.parent().map(|d| d.join(FILE_NAME)));
    let project = Path::new(PROJECT_DIR);
    let in_project = project
        .canonicalize()
        .unwrap_or_else(|_| project.to_path_buf())
        .join(FILE_NAME);
    let candidates: Vec<PathBuf> = beside_exe.into_iter().chain([in_project]).collect();
    candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .ok_or_else(|| {
            let looked: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
            format!(
                "LiteRT library {FILE_NAME} not found (looked at {}): {HOW_TO_FETCH}",
                looked.join(", ")
            )
        })
}

fn check_checksum(path: &Path) -> Result<(), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let digest: String = Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    if pinned_checksums().any(|(sum, _)| sum == digest) {
        return Ok(());
    }
    Err(format!(
        "{}: sha256 {digest} is not LiteRT 2.1.4's {FILE_NAME} (third_party/litert/SHA256SUMS): \
         {HOW_TO_FETCH}",
        path.display()
    ))
}

/// (sha256, file) of each pinned library.
fn pinned_checksums() -> impl Iterator<Item = (&'static str, &'static str)> {
    CHECKSUMS
        .lines()
        .filter_map(|line| line.split_once("  "))
        .map(|(sum, file)| (sum.trim(), file.trim()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_architectures_are_pinned() {
        let files: Vec<&str> = pinned_checksums().map(|(_, f)| f).collect();
        assert_eq!(files, ["x86_64/libLiteRt.so", "aarch64/libLiteRt.so"]);
        assert!(pinned_checksums().all(|(s, _)| s.len() == 64));
    }

    #[test]
    fn a_foreign_file_is_refused_by_its_checksum() {
        let dir = std::env::temp_dir().join(format!("vswarm-litert-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fake = dir.join(FILE_NAME);
        std::fs::write(&fake, b"not LiteRT").unwrap();
        let err = check_checksum(&fake).unwrap_err();
        assert!(
            err.contains("is not LiteRT 2.1.4's") && err.contains("fetch-litert"),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
