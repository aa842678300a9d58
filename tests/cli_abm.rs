//! The `abm` subcommand end to end: its JSON summary, its CSV output and its refusals of bad input.

mod common;

use common::{assert_refused, json, vswarm};
use std::path::Path;
use vswarm_metrics::Metric;

#[test]
fn json_summary_has_the_documented_keys() {
    let dir = tempfile::tempdir().unwrap();
    let v = json(&vswarm(
        &["abm", "--steps", "400", "--seed", "3", "--json"],
        dir.path(),
    ));
    for key in Metric::ALL.iter().map(|m| m.name()) {
        let stat = &v[key];
        assert!(
            stat["mean"].is_f64() && stat["std"].is_f64(),
            "{key}: {stat}"
        );
    }
    assert_eq!(v["steps"], 400);
    assert_eq!(v["seed"], 3);
    let p = v["polarization"]["mean"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&p));
}

#[test]
fn same_seed_same_output_other_seed_other_output() {
    let dir = tempfile::tempdir().unwrap();
    let run = |seed: &str, out: &str| {
        let o = vswarm(
            &[
                "abm", "--steps", "300", "--seed", seed, "--out", out, "--json",
            ],
            dir.path(),
        );
        (json(&o), std::fs::read(dir.path().join(out)).unwrap())
    };
    let (a_json, a_csv) = run("7", "a.csv");
    let (b_json, b_csv) = run("7", "b.csv");
    let (c_json, c_csv) = run("8", "c.csv");
    assert_eq!(a_json, b_json);
    assert_eq!(a_csv, b_csv);
    assert_ne!(a_json, c_json);
    assert_ne!(a_csv, c_csv);
}

#[test]
fn csv_has_every_agent_at_every_step() {
    let dir = tempfile::tempdir().unwrap();
    let o = vswarm(
        &[
            "abm",
            "--steps",
            "50",
            "--agents",
            "4",
            "--boundary",
            "walls",
            "--out",
            "run.csv",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("step,agent,x,y,heading,speed"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 51 * 4);
    assert_eq!(rows.last().unwrap()[0], 50.0);
    // Between walls, discs of radius 5.5 stay inside the 900 px square.
    assert!(
        rows.iter()
            .all(|r| (5.5..=894.5).contains(&r[2]) && (5.5..=894.5).contains(&r[3]))
    );
}

/// Runs a bad command line and checks it is refused without leaving a file.
fn refused(args: &[&str], needle: &str, dir: &Path) {
    assert_refused(&["abm", "--out", "out.csv"], args, needle, dir, ".csv");
}

#[test]
fn bad_input_is_refused_with_one_line_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    refused(&["--fov", "0"], "'0' for '--fov", d);
    refused(
        &["--fov", "1.5"],
        "expected a finite number > 0 and <= 1, got `1.5`",
        d,
    );
    refused(&["--agents", "0"], ">= 1", d);
    refused(&["--steps", "-5"], "'-5' for '--steps", d);
    refused(&["--params", "missing.json"], "missing.json", d);
    std::fs::write(d.join("typo.json"), r#"{"GAM": 0.1, "BETA0": 2}"#).unwrap();
    refused(&["--params", "typo.json"], "BETA0", d);
    std::fs::write(d.join("broken.json"), r#"{"GAM": "#).unwrap();
    refused(&["--params", "broken.json"], "broken.json", d);
    std::fs::write(d.join("huge.json"), r#"{"V0": 1e999}"#).unwrap();
    refused(&["--params", "huge.json"], "huge.json", d);
    refused(&["--transient", "20000"], "--transient", d);
    refused(&["--init-radius", "600"], "--init-radius 600", d);
    refused(&["--metrics-every", "0"], "'0' for '--metrics-every", d);
    refused(
        &["--steps", "100", "--metrics-every", "120"],
        "--metrics-every 120",
        d,
    );
    let o = vswarm(&["abm", "--out", "no/such/dir/run.csv"], d);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("does not exist"));
}

#[test]
fn parameter_file_with_onboard_keys_is_used() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.json"), r#"{"BET0": 0.0}"#).unwrap();
    let v = json(&vswarm(
        &["abm", "--steps", "200", "--params", "p.json", "--json"],
        dir.path(),
    ));
    assert_eq!(v["beta0"], 0.0);
    // The CLI flag overrides the file.
    let v = json(&vswarm(
        &[
            "abm", "--steps", "200", "--params", "p.json", "--beta0", "0.2", "--json",
        ],
        dir.path(),
    ));
    assert_eq!(v["beta0"], 0.2);
}
