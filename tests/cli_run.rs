//! The `run` and `analyze` subcommands end to end: the default main job, determinism of
//! recordings, Ctrl-C, refusals of bad input, and the official Python MCAP reader.

mod common;

use common::{assert_refused, json, vswarm};
use std::path::Path;
use std::process::Command;
use vswarm_metrics::Metric;

#[test]
fn run_without_options_records_ten_minutes_of_ten_robots() {
    let dir = tempfile::tempdir().unwrap();
    let o = vswarm(&["run"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("10 robots")
            && text.contains("600 of 600")
            && text.contains("metrics over the 9000 time points after 300 s"),
        "{text}"
    );
    let rec = dir.path().join("run.mcap");
    assert!(rec.metadata().unwrap().len() > 1000);
    // 600 s at 30 Hz, the second half of it as the run summarised; all of it from 0 s.
    let v = json(&vswarm(&["analyze", "run.mcap", "--json"], dir.path()));
    assert_eq!(v["steps"], 9000);
    let all = json(&vswarm(
        &["analyze", "run.mcap", "--json", "--transient", "0"],
        dir.path(),
    ));
    assert_eq!(all["steps"], 18000);
    for key in Metric::ALL.iter().map(|m| m.name()) {
        assert!(v[key]["mean"].is_f64(), "{key}: {v}");
    }
}

#[test]
fn same_seed_gives_byte_identical_recordings() {
    let dir = tempfile::tempdir().unwrap();
    let run = |seed: &str, out: &str| {
        let o = vswarm(
            &[
                "run",
                "--duration",
                "30",
                "--seed",
                seed,
                "--out",
                out,
                "--json",
            ],
            dir.path(),
        );
        let v = json(&o);
        (v, std::fs::read(dir.path().join(out)).unwrap())
    };
    let (a_json, a) = run("3", "a.mcap");
    let (_, b) = run("3", "b.mcap");
    let (c_json, c) = run("4", "c.mcap");
    assert!(a == b, "same seed, different bytes");
    assert!(a != c, "different seeds, same bytes");
    assert_ne!(a_json["polarization"], c_json["polarization"]);
    assert_eq!(a_json["seed"], 3);
}

#[test]
fn analyze_matches_the_run_summary_and_filters_wall_avoidance() {
    let dir = tempfile::tempdir().unwrap();
    let run = json(&vswarm(
        &["run", "--duration", "60", "--transient", "0", "--json"],
        dir.path(),
    ));
    let all = json(&vswarm(&["analyze", "run.mcap", "--json"], dir.path()));
    for key in Metric::ALL.iter().map(|m| m.name()) {
        let (r, a) = (
            run[key]["mean"].as_f64().unwrap(),
            all[key]["mean"].as_f64().unwrap(),
        );
        assert!((r - a).abs() < 1e-9, "{key}: run {r} vs analyze {a}");
    }
    let filtered = json(&vswarm(
        &["analyze", "run.mcap", "--json", "--exclude-wall-avoidance"],
        dir.path(),
    ));
    assert_eq!(filtered["steps"], run["steps_without_wall_avoidance"]);
    assert!(filtered["steps"].as_u64() <= all["steps"].as_u64());
    let rows = json(&vswarm(
        &["analyze", "run.mcap", "--json", "--cluster-input", "rows"],
        dir.path(),
    ));
    assert_eq!(rows["polarization"], all["polarization"]);
    assert!(
        rows["largest_cluster"]["mean"].as_f64() <= all["largest_cluster"]["mean"].as_f64(),
        "rows {} vs precomputed {}",
        rows["largest_cluster"],
        all["largest_cluster"]
    );
    let p_run = run["without_wall_avoidance"]["polarization"]["mean"]
        .as_f64()
        .unwrap();
    let p_filtered = filtered["polarization"]["mean"].as_f64().unwrap();
    assert!((p_run - p_filtered).abs() < 1e-9, "{p_run} vs {p_filtered}");
}

/// `analyze` summarises a recording as its run did: with the run's default transient (half the
/// run) and with one given to the run, with no option of its own.
#[test]
fn analyze_prints_what_the_run_printed() {
    let dir = tempfile::tempdir().unwrap();
    for transient in [None, Some("12")] {
        let mut args = vec!["run", "--duration", "40", "--force", "--json"];
        if let Some(t) = transient {
            args.extend(["--transient", t]);
        }
        let run = json(&vswarm(&args, dir.path()));
        let analyzed = json(&vswarm(&["analyze", "run.mcap", "--json"], dir.path()));
        assert_eq!(analyzed["steps"], run["steps"], "{transient:?}");
        assert_eq!(analyzed["transient_s"], run["transient_s"], "{transient:?}");
        for key in Metric::ALL.iter().map(|m| m.name()) {
            assert_eq!(analyzed[key], run[key], "{key}, transient {transient:?}");
        }
    }
}

/// Seed 1 at the paper's point: robots meet face to face within minutes and stay (docs/running.md); the
/// measure sees it, and the recording gives the same figure.
#[test]
fn the_stand_off_measure_sees_robots_stopped_face_to_face() {
    let dir = tempfile::tempdir().unwrap();
    let run = json(&vswarm(
        &[
            "run",
            "--duration",
            "300",
            "--seed",
            "1",
            "--transient",
            "0",
            "--json",
        ],
        dir.path(),
    ));
    let analyzed = json(&vswarm(&["analyze", "run.mcap", "--json"], dir.path()));
    let (r, a) = (
        run["stand_off_percent"]["mean"].as_f64().unwrap(),
        analyzed["stand_off_percent"]["mean"].as_f64().unwrap(),
    );
    assert!((r - a).abs() < 1e-9, "run {r} vs analyze {a}");
    assert!(r > 5.0, "stand-off {r} %");
    let p = run["polarization"]["mean"].as_f64().unwrap();
    assert!(p < 0.8, "P {p}: the swarm is not stuck");
}

/// The shipped perception model fitted to the real detector.
fn fitted_file() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robot_models/perception/thymio_ssd_fitted.toml")
        .display()
        .to_string()
}

#[test]
fn perception_exact_estimated_or_fitted_is_chosen_named_and_checked() {
    let dir = tempfile::tempdir().unwrap();
    let run = |perception: &str| {
        json(&vswarm(
            &[
                "run",
                "--duration",
                "60",
                "--seed",
                "2",
                "--no-record",
                "--json",
                "--perception",
                perception,
            ],
            dir.path(),
        ))
    };
    let fitted_path = fitted_file();
    let (exact, estimated, fitted) = (run("exact"), run("estimated"), run(&fitted_path));
    assert_eq!(exact["perception"], "exact");
    assert_eq!(estimated["perception"], "estimated");
    assert_eq!(fitted["perception"], fitted_path.as_str());
    assert_ne!(
        exact["mean_distance"], estimated["mean_distance"],
        "geometric boxes without the reach drive another run"
    );
    assert_ne!(
        fitted["mean_distance"], estimated["mean_distance"],
        "the fitted detector drives another run"
    );
    let base = ["run", "--duration", "1", "--out", "x.mcap"];
    for perception in ["exact", fitted_path.as_str()] {
        assert_refused(
            &base,
            &["--perception", perception, "--detector-errors"],
            "--detector-errors needs --perception estimated",
            dir.path(),
            ".mcap",
        );
    }
    assert_refused(
        &base,
        &["--perception", "fuzzy"],
        "unknown perception 'fuzzy': expected exact, estimated or a fitted perception file",
        dir.path(),
        ".mcap",
    );
}

#[test]
fn a_fitted_perception_gives_byte_identical_recordings() {
    let dir = tempfile::tempdir().unwrap();
    let fitted = fitted_file();
    let record = |out: &str| {
        let o = vswarm(
            &[
                "run",
                "--duration",
                "30",
                "--seed",
                "5",
                "--perception",
                &fitted,
                "--out",
                out,
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(dir.path().join(out)).unwrap()
    };
    assert!(
        record("a.mcap") == record("b.mcap"),
        "same seed and file, different bytes"
    );
}

#[test]
fn bad_fitted_perception_files_are_refused_naming_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(fitted_file()).unwrap();
    let cases = [
        (
            "other_format.toml",
            text.replacen("format = 1", "format = 2", 1),
            "key `format`: 2 is not readable here",
        ),
        (
            "no_sha.toml",
            text.lines()
                .filter(|l| !l.starts_with("model_sha256"))
                .collect::<Vec<_>>()
                .join("\n"),
            "missing field `model_sha256`",
        ),
        (
            "improbable.toml",
            text.replacen("recall = 0.0\n", "recall = -0.5\n", 1),
            "key `by_height[0].recall`: -0.5 is not a probability",
        ),
    ];
    for (name, body, needle) in cases {
        std::fs::write(dir.path().join(name), body).unwrap();
        let o = vswarm(
            &[
                "run",
                "--duration",
                "1",
                "--out",
                "x.mcap",
                "--perception",
                name,
            ],
            dir.path(),
        );
        common::assert_refused_output(&o, name, needle, dir.path(), ".mcap");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(name),
            "the message names the file"
        );
    }
}

#[test]
fn every_compression_records_the_same_run() {
    let dir = tempfile::tempdir().unwrap();
    let mut sizes = Vec::new();
    let mut metrics = Vec::new();
    for compression in ["lz4", "zstd", "none"] {
        let out = format!("{compression}.mcap");
        let o = vswarm(
            &[
                "run",
                "--duration",
                "30",
                "--compression",
                compression,
                "--out",
                &out,
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        sizes.push(std::fs::metadata(dir.path().join(&out)).unwrap().len());
        metrics.push(json(&vswarm(&["analyze", &out, "--json"], dir.path())));
    }
    assert!(metrics.iter().all(|m| *m == metrics[0]), "{metrics:?}");
    let [lz4, zstd, none] = sizes[..] else {
        unreachable!()
    };
    assert!(
        zstd < lz4 && lz4 < none,
        "zstd {zstd}, lz4 {lz4}, none {none} bytes"
    );
}

/// Ctrl-C, SIGTERM (Slurm at the end of a job's time, `kill`, `docker stop`) and SIGHUP (a closed
/// terminal) all end a run with its recording finished and valid.
#[test]
fn ctrl_c_sigterm_and_sighup_finish_a_valid_shorter_recording() {
    for signal in ["INT", "TERM", "HUP"] {
        let dir = tempfile::tempdir().unwrap();
        let child = common::spawn(
            &["run", "--duration", "36000", "--json", "--out", "long.mcap"],
            dir.path(),
        );
        let partial = dir.path().join("long.mcap.partial");
        assert!(common::wait_until(|| common::file_size(&partial) > 0));
        common::signal(child.id(), signal);
        let out = child.wait_with_output().unwrap();
        assert!(out.status.success(), "SIG{signal}: {out:?}");
        let v = json(&out);
        assert_eq!(v["interrupted"], true, "SIG{signal}");
        let simulated = v["simulated_s"].as_f64().unwrap();
        assert!(simulated > 0.0 && simulated < 36000.0, "SIG{signal}");
        let a = json(&vswarm(&["analyze", "long.mcap", "--json"], dir.path()));
        assert!(a["steps"].as_u64().unwrap() > 0, "SIG{signal}");
    }
}

/// Runs a bad command line and checks it is refused without leaving a file.
fn refused(args: &[&str], needle: &str, dir: &Path) {
    assert_refused(&["run", "--duration", "5"], args, needle, dir, ".mcap");
}

#[test]
fn bad_input_is_refused_with_one_line_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let arena = std::fs::read_to_string(root.join("arenas/vswarm_9x6.toml")).unwrap();
    std::fs::write(
        d.join("typo.toml"),
        arena.replace("thickness_m", "thicknes_m"),
    )
    .unwrap();
    refused(&["--arena", "typo.toml"], "thicknes_m", d);
    std::fs::write(
        d.join("negative.toml"),
        arena.replace("height_m = 0.40", "height_m = -0.40"),
    )
    .unwrap();
    refused(&["--arena", "negative.toml"], "outer_wall.height_m", d);
    refused(
        &["--robots", "331"],
        "cannot place 331 robots: the 9 x 6 m floor holds at most 330",
        d,
    );
    refused(&["--out", "missing/dir/run.mcap"], "does not exist", d);
    refused(&["--robots", "0"], "'0' for '--robots", d);
    refused(&["--substep-hz", "100"], "substep rate 100", d);
    refused(&["--arena", "nowhere.toml"], "nowhere.toml", d);
    refused(&["--compression", "gzip"], "'gzip' for '--compression", d);
    let scenario = |name: &str, text: &str| {
        let path = d.join(name);
        std::fs::write(&path, text).unwrap();
        path.to_string_lossy().into_owned()
    };
    let typo = scenario("typo.toml", "[[event]]\ntime_s = 5\nremvoe = 2\n");
    refused(&["--scenario", &typo], "unknown field `remvoe`", d);
    let absent = scenario("absent.toml", "[[event]]\ntime_s = 5\nremove = 12\n");
    refused(&["--scenario", &absent], "remove = 12: no robot 12", d);
    let outside = scenario(
        "outside.toml",
        "[[event]]\ntime_s = 1\nadd = { x_m = 20.0, y_m = 1.0, heading_deg = 0.0 }\n",
    );
    refused(
        &["--scenario", &outside],
        "does not fit on the 9 x 6 m floor",
        d,
    );
    let both = scenario(
        "both.toml",
        "[[event]]\ntime_s = 1\nremove = 1\nadd = { x_m = 2.0, y_m = 1.0, heading_deg = 0.0 }\n",
    );
    refused(
        &["--scenario", &both],
        "key `event[0]`: expected exactly one",
        d,
    );
}

/// A swarm too large for the protocol's block at the wall starts with the defaults: 200 robots in
/// the 18 x 12 m arena (the square block would cross the wall from its centre 1 m off it).
#[test]
fn two_hundred_robots_start_in_the_large_arena_with_the_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let arena = root.join("arenas/vswarm_18x12.toml");
    let args = ["run", "--arena", arena.to_str().unwrap(), "--robots", "200"];
    let full: Vec<&str> = args
        .iter()
        .chain(&["--duration", "2", "--no-record", "--json"])
        .copied()
        .collect();
    let report = json(&vswarm(&full, dir.path()));
    assert_eq!(
        (report["robots"].as_u64(), report["simulated_s"].as_f64()),
        (Some(200), Some(2.0))
    );
    assert_refused(
        &args[..3],
        &["--robots", "1351", "--duration", "1"],
        "holds at most 1350",
        dir.path(),
        ".mcap",
    );
}

/// The parallel parts of a run (IR, oracle vision, metrics) give the same results whatever the
/// thread count: 400 robots, crowded enough that the grid and the parallel metrics are at work.
#[test]
fn a_large_swarm_gives_the_same_json_with_one_thread_and_with_two() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let arena = root.join("arenas/vswarm_60x40.toml");
    let report = |threads: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_vswarm-twin"))
            .args(["run", "--arena", arena.to_str().unwrap(), "--robots", "400"])
            .args(["--duration", "3", "--no-record", "--json"])
            .env("RAYON_NUM_THREADS", threads)
            .current_dir(dir.path())
            .output()
            .unwrap();
        let mut report = json(&o);
        report.as_object_mut().unwrap().remove("wall_s");
        report
    };
    let (one, two) = (report("1"), report("2"));
    assert_eq!(one["robots"].as_u64(), Some(400));
    assert!(one["largest_cluster"]["mean"].as_f64().unwrap() > 1.0);
    assert_eq!(one, two);
}

/// The official Python reader, when installed (CI installs it; elsewhere the test says why it skips).
#[test]
fn official_python_mcap_reader_reads_the_recording() {
    let probe = Command::new("python3")
        .args(["-c", "import mcap.reader"])
        .output();
    if !probe.is_ok_and(|o| o.status.success()) {
        assert!(
            std::env::var("CI").is_err(),
            "CI must have the Python `mcap` package (pip install mcap)"
        );
        eprintln!("skipped: the Python `mcap` package is not installed (pip install mcap)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let o = vswarm(&["run", "--duration", "20", "--robots", "4"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let script = r#"
import json, sys
from mcap.reader import make_reader
counts = {}
with open("run.mcap", "rb") as f:
    reader = make_reader(f)
    for schema, channel, message in reader.iter_messages():
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        if channel.topic == "/robot0/status":
            json.loads(message.data)
    meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
print(json.dumps({"counts": counts, "seed": meta["vswarm-run"]["seed"]}))
"#;
    let py = Command::new("python3")
        .args(["-c", script])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(
        py.status.success(),
        "{}",
        String::from_utf8_lossy(&py.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&py.stdout).unwrap();
    assert_eq!(v["counts"]["/tf"], 600);
    assert_eq!(v["counts"]["/robot3/status"], 200);
    assert_eq!(v["counts"]["/robots/avoidance"], 600);
    assert_eq!(v["counts"]["/scene"], 1);
    assert_eq!(v["seed"], "0");
}

#[test]
fn the_overlap_filter_is_off_by_default_and_switched_as_onboard() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let arena = root.join("arenas/vswarm_9x6.toml");
    let model = root.join("robot_models/thymio2.toml");
    let run = |flag: Option<&str>, env: Option<&str>| {
        let mut args = vec![
            "run",
            "--duration",
            "2",
            "--no-record",
            "--json",
            "--arena",
            arena.to_str().unwrap(),
            "--robot-model",
            model.to_str().unwrap(),
        ];
        args.extend(flag);
        let mut command = Command::new(env!("CARGO_BIN_EXE_vswarm-twin"));
        command
            .args(&args)
            .current_dir(dir.path())
            .env_remove("OVERLAP_REMOVAL");
        if let Some(value) = env {
            command.env("OVERLAP_REMOVAL", value);
        }
        command.output().unwrap()
    };
    assert_eq!(json(&run(None, None))["overlap_removal"], false);
    assert_eq!(
        json(&run(Some("--overlap-removal"), None))["overlap_removal"],
        true
    );
    assert_eq!(json(&run(None, Some("1")))["overlap_removal"], true);
    assert_eq!(json(&run(None, Some("0")))["overlap_removal"], false);
    let bad = run(None, Some("yes"));
    assert_eq!(bad.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(
        stderr.contains("OVERLAP_REMOVAL = `yes`") && stderr.contains("integer"),
        "{stderr}"
    );
}

/// A run long enough to take over a second: on a terminal (a pseudo-terminal from `script`) it
/// shows the share simulated, the simulated seconds and the time left; through a pipe, nothing.
#[test]
fn a_long_run_shows_its_progress_on_a_terminal_only() {
    let dir = tempfile::tempdir().unwrap();
    let binary = env!("CARGO_BIN_EXE_vswarm-twin");
    let args = "run --duration 1500 --no-record --json";
    let on_terminal = Command::new("script")
        .args(["-qec", &format!("{binary} {args}"), "/dev/null"])
        .current_dir(dir.path())
        .output()
        .expect("script (util-linux) gives the run a terminal");
    assert!(on_terminal.status.success());
    let screen = String::from_utf8_lossy(&on_terminal.stdout);
    assert!(
        screen.contains("% simulated (") && screen.contains(" of 1500 s), eta "),
        "{screen}"
    );
    let piped = vswarm(&args.split(' ').collect::<Vec<_>>(), dir.path());
    assert!(piped.status.success());
    let stderr = String::from_utf8_lossy(&piped.stderr);
    assert!(!stderr.contains("eta"), "{stderr}");
}

/// The recording's start record names the run's settings and the exact files and code behind it.
#[test]
fn recordings_describe_their_run_with_the_files_hashes_and_the_commit() {
    use sha2::{Digest, Sha256};
    let dir = tempfile::tempdir().unwrap();
    let o = vswarm(
        &[
            "run",
            "--duration",
            "2",
            "--seed",
            "4",
            "--transient",
            "0.5",
        ],
        dir.path(),
    );
    assert!(o.status.success());
    let rec = vswarm_record::Recording::read(&dir.path().join("run.mcap")).unwrap();
    let meta = &rec.metadata;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (key, file) in [
        ("arena_sha256", "arenas/vswarm_9x6.toml"),
        ("robot_model_sha256", "robot_models/thymio2.toml"),
    ] {
        let digest = Sha256::digest(std::fs::read(root.join(file)).unwrap());
        let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(meta[key], hex, "{key}");
    }
    assert_eq!(meta["vision"], "oracle");
    assert_eq!(meta["perception"], "estimated");
    assert_eq!(meta["detector_runtime"], "none");
    assert_eq!(meta["transient"], "0.5");
    assert_eq!(meta["window"], "to the end of the run");
    assert_eq!(meta["seed"], "4");
    assert_eq!(meta["program_version"], env!("CARGO_PKG_VERSION"));
    let head = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(root)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map_or("unknown".to_string(), |o| {
            String::from_utf8_lossy(&o.stdout).trim().to_string()
        });
    assert_eq!(meta["program_commit"], head);
    let config: serde_json::Value = serde_json::from_str(&meta["sim_config"]).unwrap();
    assert_eq!(config["vision"], "oracle");
    assert_eq!(config["controller"]["vision"]["BET0"], 1.25);
    assert_eq!(rec.run_end["transient_s"], "0.5");
}
