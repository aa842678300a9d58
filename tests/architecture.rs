//! The workspace's layering: the simulation and what builds on it link no detector runtime (the
//! command layer hands the simulation a detector through `vswarm_sim::FrameDetector`).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The workspace crates `krate` links, directly or through others: the `path` entries of each
/// manifest's `[dependencies]` (what its tests and benches use is not linked into it).
fn path_dependencies(root: &Path, krate: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut todo = vec![krate.to_string()];
    while let Some(name) = todo.pop() {
        let manifest = root.join("crates").join(&name).join("Cargo.toml");
        let text = std::fs::read_to_string(&manifest)
            .unwrap_or_else(|e| panic!("{}: {e}", manifest.display()));
        let toml: toml::Table = text.parse().expect("a manifest");
        let Some(deps) = toml.get("dependencies").and_then(|d| d.as_table()) else {
            continue;
        };
        for (dep, spec) in deps {
            let is_path = spec.get("path").is_some();
            if is_path && seen.insert(dep.clone()) {
                todo.push(dep.clone());
            }
        }
    }
    seen
}

#[test]
fn the_simulation_and_what_builds_on_it_link_no_detector() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    for krate in ["vswarm-sim", "vswarm-record", "vswarm-study", "vswarm-sil"] {
        let deps = path_dependencies(&root, krate);
        assert!(
            !deps.contains("vswarm-detector"),
            "{krate} depends on vswarm-detector through {deps:?}"
        );
        assert!(!deps.is_empty(), "{krate}: no dependency read");
    }
    // The check itself sees a detector where there is one.
    assert!(path_dependencies(&root, "vswarm-eval").contains("vswarm-detector"));
}
