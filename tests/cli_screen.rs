//! A screen study end to end: the idealised model's gain grid at the defaults and at each end of
//! each factor, its response (P at high gains minus at low) and each factor's paired effect in
//! `screen.md`/`screen.json`; the same screen through Slurm shards and `collect`; bad screens
//! refused before any run.

mod common;

use common::{assert_ok, vswarm};
use std::path::Path;

/// Turning at 1/17 of the idealised rate moves the optimum to 17 times higher gains (the
/// dose-response study), so it must raise the response; the arena's size is a second factor.
const SCREEN: &str = "model = \"abm\"\nseed = 38\nseeds = \"paired\"\nrepetitions = 16\n\
    steps = 5830\ntransient_steps = 970\n\
    [fixed]\nboundary = \"walls\"\nfov = 0.486\nalpha0 = 0.9\n\
    [sweep]\nbeta0 = [0.1, 0.25, 2.5, 4]\n\
    [screen]\nlow = [0.1, 0.25]\nhigh = [2.5, 4]\n\
    [screen.factors]\nturn_scale = [1, 0.0588]\n\"abm.radius\" = [3, 4]\n";

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

fn screen_json(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("screen.json")).unwrap()).unwrap()
}

#[test]
fn a_screen_gives_each_factors_paired_effect_on_the_response() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "screen.toml", SCREEN);
    assert_ok(&vswarm(
        &["sweep", "screen.toml", "--out", "local", "--no-progress"],
        dir.path(),
    ));
    let local = dir.path().join("local");
    // 4 gains x (defaults + 2 factors x 2 ends) x 16 repetitions.
    let results = std::fs::read_to_string(local.join("results.csv")).unwrap();
    assert_eq!(results.lines().count(), 1 + 4 * 5 * 16);
    let header: Vec<&str> = results.lines().next().unwrap().split(',').collect();
    assert_eq!(&header[..3], ["beta0", "turn_scale", "abm.radius"]);
    let report = screen_json(&local);
    assert_eq!(report["gain"], "beta0");
    let factors = report["factors"].as_array().unwrap();
    assert_eq!(factors.len(), 2);
    let turn = factors
        .iter()
        .find(|f| f["factor"] == "turn_scale")
        .unwrap();
    assert_eq!(turn["ends"], serde_json::json!(["1", "0.0588"]));
    // Pairs of repetitions the effect rests on (both sides of a paired difference).
    assert_eq!(turn["effect"]["repetitions"], serde_json::json!([16, 16]));
    let ci = turn["effect"]["ci"].as_array().unwrap();
    assert!(ci[0].as_f64().unwrap() > 0.0, "{turn}");
    assert_eq!(turn["effect"]["verdict"], "above");
    // The factor's response at its default end is the defaults' response, run for run.
    assert_eq!(
        turn["response"][0]["estimate"],
        report["defaults"]["estimate"]
    );
    // Largest |effect| first.
    let effect = |k: usize| factors[k]["effect"]["estimate"].as_f64().unwrap().abs();
    assert!(effect(0) >= effect(1));
    let md = std::fs::read_to_string(local.join("screen.md")).unwrap();
    assert!(
        md.contains("| `turn_scale` | 1 |") && md.contains("raises the response"),
        "{md}"
    );

    // The same screen as a Slurm array's shards, collected: the same figures.
    assert_ok(&vswarm(
        &[
            "sweep",
            "screen.toml",
            "--emit-slurm",
            "slurm",
            "--shards",
            "2",
        ],
        dir.path(),
    ));
    let shards = std::fs::read_to_string(dir.path().join("slurm/shards.tsv")).unwrap();
    assert_eq!(shards.lines().count(), 1 + 320);
    for k in ["0", "1"] {
        assert_ok(&vswarm(
            &[
                "sweep",
                "screen.toml",
                "--shard",
                k,
                "--shard-dir",
                "slurm",
                "--no-progress",
            ],
            dir.path(),
        ));
    }
    assert_ok(&vswarm(&["sweep", "collect", "slurm"], dir.path()));
    assert_eq!(screen_json(&dir.path().join("slurm")), report);
}

#[test]
fn bad_screens_are_refused_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let base = "model = \"abm\"\nseed = 1\nrepetitions = 2\nsteps = 200\n\
                [sweep]\nbeta0 = [0.1, 0.25, 2.5, 4]\n";
    for (screen, needle) in [
        (
            "[screen]\nlow = [0.1]\nhigh = [2.5]\n[screen.factors]\nturn_scale = [1, 0]\n",
            "parameter `turn_scale`: expected a finite number > 0, got 0",
        ),
        (
            "[screen]\nlow = [0.1]\nhigh = [2.5]\n[screen.factors]\nfov = [0.5, 2]\n",
            "parameter `fov`",
        ),
        (
            "[screen]\nlow = [0.3]\nhigh = [2.5]\n[screen.factors]\nturn_scale = [1, 0.5]\n",
            "screen.low = 0.3: not on the beta0 grid [0.1, 0.25, 2.5, 4]",
        ),
        (
            "[screen]\nlow = []\nhigh = [2.5]\n[screen.factors]\nturn_scale = [1, 0.5]\n",
            "screen.low = []",
        ),
        (
            "[screen]\nlow = [0.1]\nhigh = [2.5]\n[screen.factors]\nturn_scale = [1, 0.5, 0.25]\n",
            "screen.factors.\"turn_scale\" = [1, 0.5, 0.25]: expected its two ends",
        ),
        (
            "[screen]\nlow = [0.1]\nhigh = [2.5]\n[screen.factors]\n",
            "screen.factors is empty",
        ),
    ] {
        write(dir.path(), "bad.toml", &format!("{base}{screen}"));
        let o = vswarm(
            &["sweep", "bad.toml", "--out", "bad", "--no-progress"],
            dir.path(),
        );
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{screen}: {stderr}");
        assert!(
            stderr.contains("bad.toml") && stderr.contains(needle),
            "{screen}: {stderr}"
        );
        assert!(!dir.path().join("bad/results.csv").exists(), "{screen}");
    }
}
