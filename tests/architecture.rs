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

/// The sibling modules a file's top-level `use crate::...` and `use super::...` statements name
/// (statements inside inline modules, such as tests, are indented and not read).
fn imported_modules(text: &str, own_prefix: &[String]) -> BTreeSet<Vec<String>> {
    let mut found = BTreeSet::new();
    let mut rest = text;
    while let Some(at) = rest.find("use ") {
        let line_start = rest[..at].rfind('\n').map_or(0, |i| i + 1);
        let before = &rest[line_start..at];
        let statement_end = rest[at..].find(';').map_or(rest.len(), |i| at + i);
        let statement: String = rest[at + 4..statement_end]
            .chars()
            .filter(|c| !c.is_whitespace())
            .collect();
        rest = &rest[statement_end.min(rest.len())..];
        if !matches!(before, "" | "pub " | "pub(crate) ") {
            continue;
        }
        let (base, path) = if let Some(path) = statement.strip_prefix("crate::") {
            (Vec::new(), path)
        } else if let Some(path) = statement.strip_prefix("super::") {
            (
                own_prefix[..own_prefix.len().saturating_sub(1)].to_vec(),
                path,
            )
        } else {
            continue;
        };
        let heads: Vec<&str> = match path.strip_prefix('{') {
            Some(group) => group
                .trim_end_matches('}')
                .split(',')
                .map(|item| item.split("::").next().unwrap_or(""))
                .collect(),
            None => vec![path.split("::").next().unwrap_or("")],
        };
        for head in heads {
            if !head.is_empty() && head != "*" && head != "self" {
                let mut module = base.clone();
                module.push(head.to_string());
                found.insert(module);
            }
        }
    }
    found
}

/// Each source file of the crate at `src` (but its root) as its module path, with its text.
fn modules(src: &Path) -> Vec<(Vec<String>, String)> {
    let mut out = Vec::new();
    let mut dirs = vec![(src.to_path_buf(), Vec::<String>::new())];
    while let Some((dir, prefix)) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap().flatten() {
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().into_owned();
            if path.is_dir() {
                let mut p = prefix.clone();
                p.push(name);
                dirs.push((path, p));
            } else if let Some(stem) = name.strip_suffix(".rs") {
                if prefix.is_empty() && matches!(stem, "lib" | "main") || dir.ends_with("bin") {
                    continue;
                }
                let mut module = prefix.clone();
                if stem != "mod" {
                    module.push(stem.to_string());
                }
                out.push((module, std::fs::read_to_string(&path).unwrap()));
            }
        }
    }
    out
}

#[test]
fn no_two_files_of_a_crate_import_each_other() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut sources: Vec<PathBuf> = vec![root.join("src")];
    for entry in std::fs::read_dir(root.join("crates")).unwrap().flatten() {
        sources.push(entry.path().join("src"));
    }
    let mut cycles = Vec::new();
    for src in sources {
        let files = modules(&src);
        let edges: BTreeSet<(Vec<String>, Vec<String>)> = files
            .iter()
            .flat_map(|(module, text)| {
                imported_modules(text, module)
                    .into_iter()
                    .filter(move |to| to != module)
                    .map(move |to| (module.clone(), to))
            })
            .collect();
        let krate = src
            .parent()
            .and_then(|p| p.file_name())
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        for (from, to) in &edges {
            if from < to && edges.contains(&(to.clone(), from.clone())) {
                cycles.push(format!(
                    "{krate}: {} <-> {}",
                    from.join("::"),
                    to.join("::")
                ));
            }
        }
    }
    assert!(
        cycles.is_empty(),
        "files that import each other:\n{}",
        cycles.join("\n")
    );
}

#[test]
fn imports_are_read_from_groups_and_super_but_not_from_inline_modules() {
    let text = "use crate::{alpha::A, beta};\npub use super::gamma::G;\nuse std::fmt;\n\
                mod tests {\n    use super::*;\n    use crate::delta::D;\n}\n";
    let own = vec!["outer".to_string(), "me".to_string()];
    let found: Vec<String> = imported_modules(text, &own)
        .into_iter()
        .map(|m| m.join("::"))
        .collect();
    assert_eq!(found, ["alpha", "beta", "outer::gamma"]);
}

/// Every `.rs` file under `dir`, recursively.
fn rust_files(dir: &Path, found: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, found);
        } else if path.extension().is_some_and(|e| e == "rs") {
            found.push(path);
        }
    }
}

/// Whether four or more different `keys` occur within 600 bytes of one another in `text`.
fn lists_keys(text: &str, keys: &[&str]) -> bool {
    let mut at: Vec<(usize, usize)> = keys
        .iter()
        .enumerate()
        .flat_map(|(k, key)| text.match_indices(key).map(move |(i, _)| (i, k)))
        .collect();
    at.sort_unstable();
    at.iter().any(|&(start, _)| {
        let near: BTreeSet<usize> = at
            .iter()
            .filter(|&&(i, _)| i >= start && i < start + 600)
            .map(|&(_, k)| k)
            .collect();
        near.len() >= 4
    })
}

#[test]
fn the_metric_list_is_written_once() {
    // Four or more of the summary metrics' keys spelt out together is a copy of the list that
    // `vswarm_metrics::Metric` declares; checks that name a key or two here and there are not.
    let keys = [
        "\"polarization\"",
        "\"mean_distance\"",
        "\"overlap_percent\"",
        "\"circularity\"",
        "\"largest_cluster\"",
        "\"stand_off_percent\"",
    ];
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["crates", "src", "tests", "benches"] {
        rust_files(&root.join(dir), &mut files);
    }
    let declared = root.join("crates/vswarm-metrics/src/metric.rs");
    assert!(files.contains(&declared), "{}", declared.display());
    let copies: Vec<String> = files
        .iter()
        .filter(|f| **f != declared)
        .filter(|f| lists_keys(&std::fs::read_to_string(f).unwrap(), &keys))
        .map(|f| f.strip_prefix(&root).unwrap().display().to_string())
        .collect();
    assert!(copies.is_empty(), "the metric list is copied in {copies:?}");
    assert!(lists_keys(
        &std::fs::read_to_string(&declared).unwrap(),
        &keys
    ));
}
