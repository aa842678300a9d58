//! The shared reference vectors pass with their counts, and a tampered copy of any one
//! expectation fails by the kind that was changed: deleting any comparison fails a test here.

use std::fs;
use std::path::{Path, PathBuf};

use serde_json::Value;
use vswarm_conformance::{run_dir, run_file};
use vswarm_spec::models::conformance_for_test;

/// `../shared/conformance` beside the project; missing: a skip here, a failure under CI.
fn shared_conformance() -> Option<PathBuf> {
    conformance_for_test(
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")),
        "conformance vectors",
    )
}

/// The first `n` lines of a reference file, the first one changed by `edit`.
fn tampered(source: &Path, n: usize, edit: impl Fn(&mut Value)) -> String {
    let text = fs::read_to_string(source).unwrap();
    let mut lines: Vec<String> = text.lines().take(n).map(String::from).collect();
    let mut first: Value = serde_json::from_str(&lines[0]).unwrap();
    edit(&mut first);
    lines[0] = first.to_string();
    lines.join("\n") + "\n"
}

fn bump(x: &mut Value) {
    *x = (x.as_f64().unwrap() + 1.0).into();
}

#[test]
fn every_shared_vector_passes_with_its_counts() {
    let Some(dir) = shared_conformance() else {
        return;
    };
    let report = run_dir(&dir).unwrap();
    let counts: Vec<(&str, usize, usize)> = report
        .files
        .iter()
        .map(|f| (f.file.as_str(), f.cases, f.failed))
        .collect();
    assert_eq!(
        counts,
        [
            ("vpf.jsonl", 2000, 0),
            ("vpf_overlap.jsonl", 800, 0),
            ("sequences.jsonl", 260, 0),
            ("avoidance.jsonl", 250, 0),
        ]
    );
    assert_eq!(report.failed, 0);
    assert!(report.files.iter().all(|f| f.first_failure.is_none()));
}

/// Every failure kind the suite reports, each caught when one expectation (or, for the sample
/// schedule, the input's sample period) of one case is changed, and only that case failing.
#[test]
fn every_failure_kind_is_caught_by_a_tampered_copy() {
    let Some(dir) = shared_conformance() else {
        return;
    };
    type Edit = fn(&mut Value);
    let cases: [(&str, &str, Edit); 17] = [
        ("vpf.jsonl", "field", |c| {
            c["expect"]["V_runs"][0][0] = 3.into()
        }),
        ("vpf.jsonl", "dv", |c| bump(&mut c["expect"]["dv"])),
        ("vpf.jsonl", "dpsi", |c| bump(&mut c["expect"]["dpsi"])),
        ("vpf_overlap.jsonl", "dv", |c| bump(&mut c["expect"]["dv"])),
        ("sequences.jsonl", "field", |c| {
            c["expect"][1]["V_runs"] = serde_json::json!([[0, 5]])
        }),
        ("sequences.jsonl", "v", |c| {
            bump(&mut c["expect"][1]["cmd"]["v"])
        }),
        ("sequences.jsonl", "dv", |c| {
            bump(&mut c["expect"][1]["cmd"]["dv"])
        }),
        ("sequences.jsonl", "dpsi", |c| {
            bump(&mut c["expect"][1]["cmd"]["dpsi"])
        }),
        ("sequences.jsonl", "left", |c| {
            bump(&mut c["expect"][1]["cmd"]["left"])
        }),
        ("sequences.jsonl", "right", |c| {
            bump(&mut c["expect"][1]["cmd"]["right"])
        }),
        ("sequences.jsonl", "command", |c| {
            c["expect"][1]["cmd"] = Value::Null
        }),
        ("avoidance.jsonl", "sentinel", |c| {
            let s = c["expect"]["sentinel"].as_str().unwrap();
            c["expect"]["sentinel"] = format!("F{}", &s[1..]).into();
        }),
        ("avoidance.jsonl", "commands", |c| {
            c["expect"]["commands"][1][2] = "avoid".into()
        }),
        ("avoidance.jsonl", "sequence", |c| {
            c["expect"]["sequence"] = serde_json::json!(["BackStop", "BackStop"])
        }),
        ("avoidance.jsonl", "end", |c| {
            c["expect"]["end"]["queue"] = "emergency".into()
        }),
        ("avoidance.jsonl", "steps", |c| {
            bump(&mut c["expect"]["steps"][3][1])
        }),
        // The sample schedule is the controller's: samples arriving ten times as often as it
        // takes them are reported as not taken.
        ("avoidance.jsonl", "schedule", |c| {
            c["sample_period_us"] = 10_000.into()
        }),
    ];
    let tmp = tempfile::tempdir().unwrap();
    for (file, kind, edit) in cases {
        let copy = tmp.path().join(format!("{file}-{kind}")).join(file);
        fs::create_dir_all(copy.parent().unwrap()).unwrap();
        // Two cases: the tampered first and an untouched second, which must still pass.
        fs::write(&copy, tampered(&dir.join(file), 2, edit)).unwrap();
        let whole = run_dir(copy.parent().unwrap()).unwrap();
        let text = whole.to_string();
        let report = whole.files.into_iter().next().unwrap();
        assert_eq!(
            (report.cases, report.failed),
            (2, 1),
            "{file} {kind}: {report:?}"
        );
        assert!(
            report.failures_by_kind.get(kind) == Some(&1),
            "{file} {kind}: {:?}",
            report.failures_by_kind
        );
        let first = report.first_failure.expect("a failing case is shown");
        assert!(
            first.kinds.iter().any(|k| k == kind),
            "{file} {kind}: {first:?}"
        );
        assert!(!first.details[kind].is_empty());
        // The text report: the file's counts, the kind, the first failing case and its detail.
        for line in [
            format!("{file:<20}     2 cases      1 failed"),
            format!("    {kind}: 1"),
            format!("    first failing case: {}", first.case),
            format!("      {kind}: {}", first.details[kind]),
            "2 cases, 1 failed".to_string(),
        ] {
            assert!(
                text.contains(&line),
                "{file} {kind}: no '{line}' in\n{text}"
            );
        }
    }
}

#[test]
fn unreadable_and_unknown_files_are_refused_naming_them() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = run_dir(&tmp.path().join("missing")).unwrap_err();
    assert!(missing.0.contains("not a directory"), "{missing}");
    assert_eq!(missing.to_string(), missing.0);
    let empty = run_dir(tmp.path()).unwrap_err();
    assert!(empty.0.contains("no conformance file"), "{empty}");
    let bad = tmp.path().join("vpf.jsonl");
    fs::write(&bad, "{\"id\": 0}\nnot json\n").unwrap();
    let refused = run_dir(tmp.path()).unwrap_err();
    assert!(refused.0.contains("vpf.jsonl line 1"), "{refused}");
    let unknown = tmp.path().join("other.jsonl");
    fs::write(&unknown, "{}\n").unwrap();
    let refused = run_file(&unknown).unwrap_err();
    assert!(refused.0.contains("unknown conformance file"), "{refused}");
}
