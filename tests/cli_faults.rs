//! Behavioural faults through the command line: found in a run (text, JSON, `/events`), found
//! again by `analyze` in its recording, absent where nothing is wrong, freed by a fix, and the
//! fault options refused when wrong.

mod common;

use common::{assert_ok, assert_refused, json, vswarm};
use serde_json::Value;

/// The faults of a `--json` report of `run` or `analyze`.
fn faults(report: &Value) -> &Vec<Value> {
    report["faults"].as_array().expect("a faults array")
}

fn of_robot<'a>(faults: &'a [Value], robot: u64, kind: &str) -> Vec<&'a Value> {
    faults
        .iter()
        .filter(|f| f["robot"] == robot && f["kind"] == kind)
        .collect()
}

#[test]
fn the_seed_0_deadlock_is_reported_by_run_its_recording_and_analyze() {
    let dir = tempfile::tempdir().unwrap();
    let o = vswarm(
        &["run", "--seed", "0", "--out", "s0.mcap", "--json"],
        dir.path(),
    );
    let report = json(&o);
    // Robot 7 reverses to the wall and stays in back-stop from about 280.8 s to the end.
    let held = of_robot(faults(&report), 7, "held-in-avoidance");
    assert_eq!(held.len(), 1, "{:#?}", faults(&report));
    let f = held[0];
    assert!((f["start_s"].as_f64().unwrap() - 280.8).abs() < 0.25, "{f}");
    assert!(f["end_s"].is_null(), "held to the end: {f}");
    assert_eq!(f["modes"][0][0], "back-stop");
    let place = f["place_m"].as_array().unwrap();
    assert!(place[0].as_f64().unwrap() > 8.8, "at the east wall: {f}");
    assert!(f["prox_at_end"][5].as_i64().unwrap() > 2000, "{f}");
    assert!(f["rule"].as_str().unwrap().contains("5 s or more"));
    let share = report["fault_share"].as_f64().unwrap();
    assert!(share > 0.05 && share < 0.5, "{share}");

    // The recording carries the events: a log line, a marker and the fault itself.
    let bytes = std::fs::read(dir.path().join("s0.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let count = |topic: &str| {
        let ids: Vec<u16> = summary
            .channels
            .values()
            .filter(|c| c.topic == topic)
            .map(|c| c.id)
            .collect();
        let stats = summary.stats.as_ref().expect("statistics");
        ids.iter()
            .map(|id| stats.channel_message_counts.get(id).copied().unwrap_or(0))
            .sum::<u64>()
    };
    let found = faults(&report).len() as u64;
    let ended = faults(&report)
        .iter()
        .filter(|f| !f["end_s"].is_null())
        .count() as u64;
    // One monitor line at the start, then one line and one marker per found and per ended fault.
    assert_eq!(count("/events"), 1 + found + ended);
    assert_eq!(count("/events/markers"), 1 + found + ended);
    assert_eq!(count("/events/faults"), found + ended);
    let events: Vec<Value> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == "/events/faults")
        .map(|m| serde_json::from_slice(&m.data).unwrap())
        .collect();
    assert!(events.iter().any(|e| e["event"] == "found"
        && e["fault"]["robot"] == 7
        && e["fault"]["kind"] == "held-in-avoidance"));

    // The text report says it too.
    let o = vswarm(&["run", "--seed", "0", "--no-record"], dir.path());
    assert_ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("robot 7 held-in-avoidance from 280."),
        "{text}"
    );
    assert!(
        text.contains("without wall avoidance (328 of 9000 time points kept)"),
        "{text}"
    );

    // analyze finds the same faults in the recording.
    let o = vswarm(&["analyze", "s0.mcap", "--json"], dir.path());
    let analyzed = json(&o);
    assert_eq!(analyzed["faults"], report["faults"]);
    assert_eq!(analyzed["fault_share"], report["fault_share"]);
    let o = vswarm(&["analyze", "s0.mcap"], dir.path());
    assert!(String::from_utf8_lossy(&o.stdout).contains("robot 7 held-in-avoidance from 280."));
}

#[test]
fn a_run_without_trouble_reports_no_fault() {
    let dir = tempfile::tempdir().unwrap();
    let o = vswarm(
        &[
            "run",
            "--robots",
            "3",
            "--duration",
            "60",
            "--seed",
            "1",
            "--out",
            "ok.mcap",
            "--json",
        ],
        dir.path(),
    );
    let report = json(&o);
    assert!(faults(&report).is_empty(), "{:#?}", faults(&report));
    assert_eq!(report["fault_share"], 0.0);
    let analyzed = json(&vswarm(&["analyze", "ok.mcap", "--json"], dir.path()));
    assert!(faults(&analyzed).is_empty());
    let o = vswarm(
        &[
            "run",
            "--robots",
            "3",
            "--duration",
            "60",
            "--seed",
            "1",
            "--no-record",
        ],
        dir.path(),
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("faults: none"));
}

#[test]
fn a_scripted_deadlock_is_found() {
    // A preferred speed of -90 units drives the lone robot backwards into a wall: its back
    // sensors trigger, and every command stops it again.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("reverse.json"), r#"{"V0": -90}"#).unwrap();
    let reverse = [
        "run",
        "--robots",
        "1",
        "--duration",
        "120",
        "--params",
        "reverse.json",
        "--no-record",
        "--json",
    ];
    let report = json(&vswarm(&reverse, dir.path()));
    let held = of_robot(faults(&report), 0, "held-in-avoidance");
    assert_eq!(held.len(), 1, "{report}");
    assert_eq!(held[0]["modes"][0][0], "back-stop");
    assert!(held[0]["end_s"].is_null());
    let v = held[0]["v_at_end"].as_f64().unwrap();
    assert!((v + 90.0).abs() < 0.01, "it wants to reverse on: v {v}");
    // A longer threshold finds it later, from the same start.
    let later = json(&vswarm(
        &[&reverse[..], &["--fault-after", "20"]].concat(),
        dir.path(),
    ));
    let held_later = of_robot(faults(&later), 0, "held-in-avoidance");
    assert_eq!(held_later[0]["start_s"], held[0]["start_s"]);
    assert_eq!(later["fault_after_s"], 20.0);
}

#[test]
fn a_fix_frees_the_seed_0_robot_and_bad_fault_options_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let o = vswarm(
        &[
            "run",
            "--seed",
            "0",
            "--no-record",
            "--json",
            "--avoidance-fix",
            "step-forward",
        ],
        dir.path(),
    );
    let report = json(&o);
    assert_eq!(report["avoidance_fix"], "step-forward");
    assert!(
        of_robot(faults(&report), 7, "held-in-avoidance").is_empty(),
        "{:#?}",
        faults(&report)
    );
    let run = ["run", "--duration", "5", "--out", "x.mcap"];
    assert_refused(
        &run,
        &["--avoidance-fix", "reverse"],
        "unknown avoidance fix `reverse`",
        dir.path(),
        ".mcap",
    );
    for bad in ["0", "-3", "nan", "inf"] {
        assert_refused(
            &run,
            &["--fault-after", bad],
            "--fault-after",
            dir.path(),
            ".mcap",
        );
    }
    assert_refused(
        &["analyze", "x.mcap"],
        &["--fault-after", "0"],
        "--fault-after",
        dir.path(),
        ".json",
    );
}

#[test]
fn the_deadlock_summary_intervals_cover_the_truth() {
    // studies/deadlock/summarise.py's 95 % t-intervals on synthetic data with a known mean.
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/deadlock/summarise.py");
    let o = match std::process::Command::new("python3")
        .args([script, "--self-test"])
        .output()
    {
        Ok(o) => o,
        Err(e) if std::env::var("CI").is_ok_and(|v| v == "true") => panic!("python3: {e}"),
        Err(e) => {
            eprintln!("skipped: python3 cannot run ({e})");
            return;
        }
    };
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(text.lines().count(), 3, "{text}");
}
