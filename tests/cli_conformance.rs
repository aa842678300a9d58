//! `vswarm-twin conformance`: the reference vectors of the robots' onboard code, through the
//! command line: its exit statuses, JSON and text reports, refusals. Every failure kind is
//! caught by a tampered copy in the crate's own tests (`crates/vswarm-conformance/tests`).

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::vswarm;
use vswarm_spec::models::conformance_for_test;

/// `../shared/conformance` beside the project; missing: a skip here, a failure under CI.
fn shared_conformance() -> Option<PathBuf> {
    conformance_for_test(Path::new(env!("CARGO_MANIFEST_DIR")), "conformance vectors")
}

/// The first `n` lines of a reference file, the first one changed by `edit`.
fn tampered(source: &Path, n: usize, edit: impl Fn(&mut serde_json::Value)) -> String {
    let text = fs::read_to_string(source).unwrap();
    let mut lines: Vec<String> = text.lines().take(n).map(String::from).collect();
    let mut first: serde_json::Value = serde_json::from_str(&lines[0]).unwrap();
    edit(&mut first);
    lines[0] = first.to_string();
    lines.join("\n") + "\n"
}

#[test]
fn every_shared_vector_passes_with_its_counts() {
    let Some(dir) = shared_conformance() else {
        return;
    };
    let o = vswarm(
        &["conformance", dir.to_str().unwrap(), "--json"],
        Path::new("."),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["failed"], 0);
    let cases: Vec<(String, u64)> = report["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["file"].as_str().unwrap().to_string(),
                f["cases"].as_u64().unwrap(),
            )
        })
        .collect();
    let expected = [
        ("vpf.jsonl", 2000),
        ("vpf_overlap.jsonl", 800),
        ("sequences.jsonl", 260),
        ("avoidance.jsonl", 250),
    ];
    let expected: Vec<(String, u64)> = expected.iter().map(|(f, n)| (f.to_string(), *n)).collect();
    assert_eq!(cases, expected);
}

#[test]
fn a_changed_expectation_fails_by_its_kind() {
    let Some(dir) = shared_conformance() else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let vpf = tampered(&dir.join("vpf.jsonl"), 50, |case| {
        let dv = case["expect"]["dv"].as_f64().unwrap();
        case["expect"]["dv"] = (dv * (1.0 + 1e-6) + 1e-6).into();
    });
    fs::write(tmp.path().join("vpf.jsonl"), vpf).unwrap();
    let avoidance = tampered(&dir.join("avoidance.jsonl"), 5, |case| {
        let s = case["expect"]["sentinel"].as_str().unwrap().to_string();
        let flipped: String = s
            .chars()
            .enumerate()
            .map(|(i, c)| match (i, c) {
                (5, '0') => 'F',
                (5, _) => '0',
                _ => c,
            })
            .collect();
        case["expect"]["sentinel"] = flipped.into();
    });
    fs::write(tmp.path().join("avoidance.jsonl"), avoidance).unwrap();

    let o = vswarm(
        &["conformance", tmp.path().to_str().unwrap(), "--json"],
        Path::new("."),
    );
    assert_eq!(o.status.code(), Some(1));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["failed"], 2);
    let files = report["files"].as_array().unwrap();
    assert_eq!(files.len(), 2);
    assert_eq!(
        (files[0]["cases"].as_u64(), files[0]["failed"].as_u64()),
        (Some(50), Some(1))
    );
    assert_eq!(files[0]["failures_by_kind"], serde_json::json!({"dv": 1}));
    assert_eq!(
        files[1]["failures_by_kind"],
        serde_json::json!({"sentinel": 1})
    );

    // The text report names the first failing case with its inputs and both outputs.
    let o = vswarm(
        &["conformance", tmp.path().to_str().unwrap()],
        Path::new("."),
    );
    assert_eq!(o.status.code(), Some(1));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("first failing case: id 0"), "{text}");
    assert!(
        text.contains("boxes") && text.contains("expected dv"),
        "{text}"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("2 conformance cases failed"));
}

#[test]
fn unreadable_input_is_refused_naming_the_file_and_line() {
    let tmp = tempfile::tempdir().unwrap();
    let refused = |dir: &Path, needle: &str| {
        let o = vswarm(&["conformance", dir.to_str().unwrap()], Path::new("."));
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(needle), "{stderr}");
        assert!(o.stdout.is_empty());
    };
    refused(&tmp.path().join("missing"), "not a directory");
    refused(tmp.path(), "no conformance file");
    fs::write(
        tmp.path().join("sequences.jsonl"),
        "{\"seq\": 0, \"params\": {}, \"frames\": [], \"expect\": []}\n",
    )
    .unwrap();
    refused(tmp.path(), "sequences.jsonl line 1: missing field `GAM`");
    fs::write(tmp.path().join("sequences.jsonl"), "\n{not json\n").unwrap();
    refused(tmp.path(), "sequences.jsonl line 2");
}
