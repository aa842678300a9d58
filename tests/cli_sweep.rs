//! The `sweep` subcommand end to end: tables and plots, a sweep killed midway and resumed equals
//! one run straight through (at another thread count), shards merged by `sweep collect` with
//! partial and duplicate outputs refused, a real Slurm job array, and bad study files refused
//! before any run.

mod common;

use common::{assert_ok, kill_once_written, vswarm};
use std::path::{Path, PathBuf};
use std::process::Command;

/// An idealised-model study of 12 runs, each long enough to be caught midway.
const ABM_STUDY: &str = "model = \"abm\"\nseed = 3\nrepetitions = 2\nsteps = 12000\n\
    [fixed]\nboundary = \"walls\"\nfov = 0.5\n[sweep]\nalpha0 = [0.5, 1]\nbeta0 = [0.1, 1, 4]\n";

/// A twin study of 4 short runs with oracle vision.
const TWIN_STUDY: &str = "model = \"twin\"\nseed = 5\nrepetitions = 2\nduration_s = 40\n\
    transient_s = 10\nexclude_wall_avoidance = true\n[fixed]\nalpha0 = 0.9\n\
    \"robot.motors.time_constant_s\" = 0.15\n[sweep]\nbeta0 = [0.5, 2.5]\n";

fn write_study(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_sweep_writes_tidy_tables_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    write_study(dir.path(), "twin.toml", TWIN_STUDY);
    assert_ok(&vswarm(
        &["sweep", "twin.toml", "--no-progress"],
        dir.path(),
    ));
    let out = dir.path().join("twin");
    let results = String::from_utf8(read(&out.join("results.csv"))).unwrap();
    let mut lines = results.lines();
    let header = lines.next().unwrap();
    assert!(
        header
            .starts_with("beta0,alpha0,robot.motors.time_constant_s,repetition,seed,polarization,"),
        "{header}"
    );
    assert_eq!(lines.count(), 4);
    let aggregate = String::from_utf8(read(&out.join("aggregate.csv"))).unwrap();
    assert!(
        aggregate
            .lines()
            .next()
            .unwrap()
            .contains("polarization_mean,polarization_std")
    );
    assert_eq!(aggregate.lines().count(), 3);
    let parquet = read(&out.join("results.parquet"));
    assert_eq!(
        (&parquet[..4], &parquet[parquet.len() - 4..]),
        (&b"PAR1"[..], &b"PAR1"[..])
    );
    for plot in ["lines.png", "lines.svg"] {
        assert!(
            out.join("plots").join(plot).metadata().unwrap().len() > 1000,
            "{plot}"
        );
    }
    // Any one run repeated alone gives its stored row.
    let seed = results.lines().nth(3).unwrap().split(',').nth(4).unwrap();
    let o = vswarm(&["sweep", "twin.toml", "--run", seed], dir.path());
    assert_ok(&o);
    let alone: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let key = format!("{:016x}", seed.parse::<u64>().unwrap());
    let stored: serde_json::Value =
        serde_json::from_slice(&read(&out.join("runs").join(format!("{key}.json")))).unwrap();
    assert_eq!(alone, stored);
    // Polarization is a fraction; the twin has ten robots, so the largest cluster is 1 to 10.
    for row in results.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        let p: f64 = cells[5].parse().unwrap();
        let cluster: f64 = cells[13].parse().unwrap();
        assert!(
            (0.0..=1.0).contains(&p) && (1.0..=10.0).contains(&cluster),
            "{row}"
        );
    }
}

#[test]
fn the_smoke_study_sweeps_in_seconds_and_gives_the_same_tables_twice() {
    let dir = tempfile::tempdir().unwrap();
    let study = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/smoke.toml");
    let tables: Vec<String> = ["a", "b"]
        .iter()
        .map(|out| {
            let out = dir.path().join(out);
            assert_ok(&vswarm(
                &[
                    "sweep",
                    study.to_str().unwrap(),
                    "--out",
                    out.to_str().unwrap(),
                    "--no-progress",
                ],
                dir.path(),
            ));
            String::from_utf8(read(&out.join("results.csv"))).unwrap()
        })
        .collect();
    assert_eq!(tables[0], tables[1]);
    let rows: Vec<&str> = tables[0].lines().skip(1).collect();
    assert_eq!(rows.len(), 4, "two gains, two repetitions");
    let gains: Vec<&str> = rows.iter().map(|r| r.split(',').next().unwrap()).collect();
    assert_eq!(gains, ["0.25", "0.25", "1.25", "1.25"]);
    // Each run's behavioural faults: counts and shares of robot-time, in [0, 1].
    let header: Vec<&str> = tables[0].lines().next().unwrap().split(',').collect();
    for column in [
        "fault_count",
        "fault_robots",
        "fault_share",
        "held_in_avoidance_share",
        "stalled_share",
        "pressed_share",
        "non_finite_share",
    ] {
        let k = header.iter().position(|h| *h == column).expect(column);
        for row in &rows {
            let v: f64 = row.split(',').nth(k).unwrap().parse().unwrap();
            assert!(
                v >= 0.0 && (column.ends_with("count") || v <= 10.0),
                "{column}: {v}"
            );
        }
    }
}

#[test]
fn paired_seeds_give_every_cell_the_same_seed_per_repetition() {
    let dir = tempfile::tempdir().unwrap();
    write_study(
        dir.path(),
        "paired.toml",
        "model = \"abm\"\nseeds = \"paired\"\nrepetitions = 2\nsteps = 200\n[sweep]\nbeta0 = [0, 0.5, 1]\n",
    );
    assert_ok(&vswarm(
        &["sweep", "paired.toml", "--no-progress"],
        dir.path(),
    ));
    let results = String::from_utf8(read(&dir.path().join("paired/results.csv"))).unwrap();
    let header: Vec<&str> = results.lines().next().unwrap().split(',').collect();
    let (rep, seed) = (
        header.iter().position(|h| *h == "repetition").unwrap(),
        header.iter().position(|h| *h == "seed").unwrap(),
    );
    let mut by_repetition: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for row in results.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        by_repetition
            .entry(cells[rep].to_string())
            .or_default()
            .push(cells[seed].to_string());
    }
    assert_eq!(by_repetition.len(), 2);
    for seeds in by_repetition.values() {
        assert_eq!(seeds.len(), 3);
        assert!(seeds.iter().all(|s| *s == seeds[0]), "{seeds:?}");
    }
    assert_eq!(common::json_files(&dir.path().join("paired/runs")), 6);
    // A seed alone names three runs: the key is asked for.
    let shared = &by_repetition["0"][0];
    let o = vswarm(&["sweep", "paired.toml", "--run", shared], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("share this seed"));
}

/// The report on two tiny sweeps of beta0: every optimum (grid and fitted) with its bootstrap
/// interval, the shift with its own and a plain verdict, the ablation's likewise, the ladder and
/// the checks, the JSON beside the Markdown, and the plot.
#[test]
fn the_report_gives_each_optimum_and_shift_a_bootstrap_interval() {
    let dir = tempfile::tempdir().unwrap();
    write_study(
        dir.path(),
        "ideal.toml",
        "model = \"abm\"\nseed = 1\nseeds = \"paired\"\nrepetitions = 4\nsteps = 600\n\
         [fixed]\nboundary = \"walls\"\n[sweep]\nbeta0 = [0, 0.1, 0.25, 0.75, 1.25]\n",
    );
    write_study(
        dir.path(),
        "twin.toml",
        "model = \"twin\"\nvision = \"oracle\"\nseed = 7\nseeds = \"paired\"\nrepetitions = 2\n\
         duration_s = 12\ntransient_s = 2\nexclude_wall_avoidance = true\n[fixed]\nalpha0 = 0.9\n\
         [sweep]\nbeta0 = [0, 0.25, 1.25, 4]\n",
    );
    write_study(
        dir.path(),
        "ladder.toml",
        "[[rung]]\nname = \"ideal\"\nstudy = \"ideal\"\nchange = \"start\"\n\
         [[rung]]\nname = \"twin\"\nstudy = \"twin\"\nchange = \"everything\"\n\
         [[rung]]\nname = \"twin again\"\nstudy = \"twin\"\nchange = \"nothing\"\n\
         against = \"twin\"\n",
    );
    for (file, out) in [("ideal.toml", "ideal"), ("twin.toml", "twin")] {
        assert_ok(&vswarm(
            &["sweep", file, "--out", out, "--no-progress"],
            dir.path(),
        ));
    }
    let report = |out: &str, json: &str| {
        assert_ok(&vswarm(
            &[
                "report",
                "--idealised",
                "ideal",
                "--twin",
                "twin",
                "--ablation",
                "same again=twin",
                "--perception",
                "same perception=twin",
                "--ladder",
                "ladder.toml",
                "--out",
                out,
                "--json",
                json,
            ],
            dir.path(),
        ));
        String::from_utf8(read(&dir.path().join(out))).unwrap()
    };
    let md = report("r.md", "r.json");
    let again = report("again.md", "again.json").replace("again_polarization", "r_polarization");
    assert_eq!(md, again, "the resamples are seeded");
    assert_eq!(
        read(&dir.path().join("r.json")),
        read(&dir.path().join("again.json"))
    );
    assert!(
        md.contains("| idealised model | idealised | 4 | 0 | paired |"),
        "{md}"
    );
    assert!(md.contains("| twin | twin | 2 | 0 | paired |"), "{md}");
    assert!(md.contains("**Twin against idealised model.**"), "{md}");
    // The optima are compared only where both studies show an effect of the gain.
    let figures: serde_json::Value =
        serde_json::from_slice(&read(&dir.path().join("r.json"))).unwrap();
    let detected = |k: usize| !figures["studies"][k]["headline_optimum"].is_null();
    if detected(0) && detected(1) {
        assert!(md.contains("95 % interval ["), "{md}");
    } else {
        assert!(
            md.contains("**Twin against idealised model.** Not compared:"),
            "{md}"
        );
    }
    // The ablation is the twin itself: every paired shift is 0.
    let row = md
        .lines()
        .find(|l| l.starts_with("| same again |") && l.contains("| 0 | [0, 0] | yes (2) |"))
        .unwrap_or_else(|| panic!("{md}"));
    assert!(row.contains("Not established"), "{row}");
    assert!(md.contains("the two resampled independently"), "{md}");
    assert!(md.contains("## Perception models"), "{md}");
    assert!(md.contains("## Embodiment ladder"), "{md}");
    assert!(
        md.lines()
            .any(|l| l.starts_with("| twin again | nothing | twin |")
                && l.contains("| 0 | [0, 0] | yes |")),
        "{md}"
    );
    assert!(md.contains("## The robots' findings, checked"), "{md}");
    let json: serde_json::Value =
        serde_json::from_slice(&read(&dir.path().join("r.json"))).unwrap();
    assert_eq!(json["parameter"], "beta0");
    assert_eq!(json["studies"][0]["repetitions"], 4);
    assert_eq!(json["studies"][0]["seeds"], "paired");
    for key in ["grid", "fitted", "ci"] {
        assert!(
            !json["studies"][0]["optimum"][key].is_null(),
            "{key}: {json}"
        );
    }
    assert!(
        json["studies"][0]["flat"]["largest_difference"]
            .as_f64()
            .unwrap()
            >= 0.0
    );
    assert_eq!(json["shifts"][1]["label"], "same again");
    assert_eq!(json["shifts"][1]["paired"], true);
    assert_eq!(json["ladder"].as_array().unwrap().len(), 3);
    assert_eq!(json["ladder"][2]["shift"], 0.0);
    let checks = json["checks"].as_array().unwrap();
    assert!(checks.iter().any(|c| {
        c["name"]
            .as_str()
            .unwrap()
            .contains("the twin's optimum is larger than the idealised model's")
    }));
    for c in checks {
        let verdict = c["verdict"].as_str().unwrap();
        assert!(
            ["reproduced", "not reproduced", "not established"].contains(&verdict),
            "{c}"
        );
    }
    assert!(
        dir.path()
            .join("r_polarization.png")
            .metadata()
            .unwrap()
            .len()
            > 1000
    );
    // A ladder naming a rung that does not exist: named, exit 2, nothing written.
    write_study(
        dir.path(),
        "bad_ladder.toml",
        "[[rung]]\nname = \"a\"\nstudy = \"ideal\"\nchange = \"s\"\nagainst = \"z\"\n",
    );
    let o = vswarm(
        &[
            "report",
            "--idealised",
            "ideal",
            "--twin",
            "twin",
            "--ladder",
            "bad_ladder.toml",
            "--out",
            "bad.md",
            "--json",
            "bad.json",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("against = \"z\" names no rung"));
    assert!(!dir.path().join("bad.md").exists() && !dir.path().join("bad.json").exists());
}

/// A `run --json` report of `seed` with polarization `p` and mean distance `d` (other metrics
/// fixed), as the validation reads it.
fn run_report(seed: u64, p: f64, d: f64) -> String {
    let stat = |m: f64| format!("{{\"mean\": {m}, \"std\": 0.1}}");
    format!(
        "{{\"polarization\": {}, \"mean_distance\": {}, \"overlap_percent\": {}, \
         \"circularity\": {}, \"largest_cluster\": {}, \"stand_off_percent\": {}, \
         \"seed\": {seed}, \"simulated_s\": 120.0, \"wall_s\": 12.0}}\n",
        stat(p),
        stat(d),
        stat(0.0),
        stat(0.5),
        stat(5.0),
        stat(10.0)
    )
}

#[test]
fn the_perception_report_pairs_seeds_and_names_the_closest_source() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, runs: &[(u64, f64, f64)]| {
        let text: String = runs.iter().map(|&(s, p, d)| run_report(s, p, d)).collect();
        std::fs::write(dir.path().join(name), text).unwrap();
    };
    write(
        "reference.json",
        &[(1, 0.5, 2.0), (2, 0.7, 2.4), (3, 0.6, 1.6)],
    );
    // Off by a constant on every seed: a difference the pairing establishes.
    write(
        "shifted.json",
        &[(1, 0.8, 2.0), (2, 1.0, 2.4), (3, 0.9, 1.6)],
    );
    write(
        "near.json",
        &[(1, 0.52, 2.0), (2, 0.68, 2.4), (3, 0.61, 1.6)],
    );
    let o = vswarm(
        &[
            "perception-report",
            "--reference",
            "detector=reference.json",
            "--source",
            "shifted=shifted.json",
            "--source",
            "near=near.json",
            "--out",
            "v.md",
        ],
        dir.path(),
    );
    assert_ok(&o);
    let md = String::from_utf8(read(&dir.path().join("v.md"))).unwrap();
    assert!(md.contains("| detector | 3 | 0.600 ["), "{md}");
    assert!(md.contains("| 0.100 |"), "cost 12 s per 120 s: {md}");
    // The second table's row: the paired differences.
    let shifted = md
        .lines()
        .filter(|l| l.starts_with("| shifted | 3 |"))
        .nth(1)
        .unwrap_or_else(|| panic!("{md}"));
    assert!(
        shifted.contains("| 0.300 [0.300, 0.300] (differs) |"),
        "{shifted}"
    );
    assert!(shifted.contains("| 0.000 [0.000, 0.000] |"), "{shifted}");
    assert!(md.contains("Closest to `detector`: **near**"), "{md}");
    std::fs::write(dir.path().join("bad.json"), "{\"seed\": 1}").unwrap();
    common::assert_refused(
        &["perception-report", "--out", "w.md"],
        &["--reference", "d=bad.json"],
        "bad.json: run 1 is not a `run --json` report",
        dir.path(),
        "w.md",
    );
}

#[test]
fn a_sweep_killed_midway_resumes_to_the_same_tables_as_an_uninterrupted_one() {
    let dir = tempfile::tempdir().unwrap();
    write_study(dir.path(), "abm.toml", ABM_STUDY);
    let whole = vswarm(
        &[
            "sweep",
            "abm.toml",
            "--out",
            "whole",
            "--threads",
            "2",
            "--no-progress",
        ],
        dir.path(),
    );
    assert_ok(&whole);

    let resumed = dir.path().join("resumed");
    let stored = kill_once_written(
        &[
            "sweep",
            "abm.toml",
            "--out",
            "resumed",
            "--threads",
            "1",
            "--no-progress",
        ],
        dir.path(),
        &resumed.join("runs"),
        2,
    );
    assert!(
        (2..12).contains(&stored),
        "{stored} runs stored when killed"
    );
    assert!(!resumed.join("results.csv").exists());

    let o = vswarm(
        &["sweep", "abm.toml", "--out", "resumed", "--no-progress"],
        dir.path(),
    );
    assert_ok(&o);
    for table in ["results.csv", "aggregate.csv", "results.parquet"] {
        assert_eq!(
            read(&dir.path().join("whole").join(table)),
            read(&resumed.join(table)),
            "{table}"
        );
    }
    // It says which runs it ran and which it found; run again, that all were found.
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains("of them run now in") && said.contains(&format!("{stored} stored already")),
        "{said}"
    );
    let again = vswarm(
        &["sweep", "abm.toml", "--out", "resumed", "--no-progress"],
        dir.path(),
    );
    assert_ok(&again);
    let said = String::from_utf8_lossy(&again.stdout);
    assert!(said.contains("runs were stored already"), "{said}");
}

/// Runs every shard of an emitted study the way its array tasks would.
fn run_shards(dir: &Path, study: &str, shards: usize) {
    for k in 0..shards {
        let k = k.to_string();
        let o = vswarm(
            &[
                "sweep",
                study,
                "--shard",
                &k,
                "--shard-dir",
                "slurm",
                "--no-progress",
            ],
            dir,
        );
        assert_ok(&o);
    }
}

#[test]
fn collect_merges_shards_and_refuses_partial_or_duplicate_ones() {
    let dir = tempfile::tempdir().unwrap();
    write_study(dir.path(), "twin.toml", TWIN_STUDY);
    assert_ok(&vswarm(
        &["sweep", "twin.toml", "--out", "local", "--no-progress"],
        dir.path(),
    ));
    let o = vswarm(
        &[
            "sweep",
            "twin.toml",
            "--emit-slurm",
            "slurm",
            "--shards",
            "3",
            "--calibrations",
            "cameras",
            "--detector-threads",
            "2",
        ],
        dir.path(),
    );
    assert_ok(&o);
    let slurm = dir.path().join("slurm");
    let script = String::from_utf8(read(&slurm.join("sweep.sbatch"))).unwrap();
    assert!(script.contains("#SBATCH --array=0-2"), "{script}");
    // Every option the runs use reaches the tasks, paths absolute; logs are appended to.
    let cameras = dir.path().canonicalize().unwrap().join("cameras");
    assert!(
        script.contains(&format!("'--calibrations={}'", cameras.display())),
        "{script}"
    );
    assert!(script.contains("'--detector-threads=2'"), "{script}");
    assert!(script.contains("#SBATCH --open-mode=append"), "{script}");
    let manifest: serde_json::Value =
        serde_json::from_slice(&read(&slurm.join("manifest.json"))).unwrap();
    let roles: Vec<&str> = manifest["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["role"].as_str().unwrap())
        .collect();
    assert_eq!(roles, ["study", "arena", "robot_model"]);
    for f in manifest["inputs"].as_array().unwrap() {
        assert!(Path::new(f["path"].as_str().unwrap()).is_absolute());
        assert_eq!(f["sha256"].as_str().unwrap().len(), 64);
    }
    let shards = String::from_utf8(read(&slurm.join("shards.tsv"))).unwrap();
    assert_eq!(shards.lines().count(), 5);

    // Shard 2 not run yet: partial.
    run_shards(dir.path(), "twin.toml", 2);
    let o = vswarm(&["sweep", "collect", "slurm"], dir.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("shard 2 is partial"),
        "{err}"
    );

    run_shards(dir.path(), "twin.toml", 3);
    // A run file copied into another shard: a duplicate.
    let runs0 = slurm.join("shards/0/runs");
    let first = std::fs::read_dir(&runs0)
        .unwrap()
        .flatten()
        .next()
        .unwrap()
        .path();
    let copy = slurm.join("shards/1/runs").join(first.file_name().unwrap());
    std::fs::copy(&first, &copy).unwrap();
    let o = vswarm(&["sweep", "collect", "slurm"], dir.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("more than one shard"),
        "{err}"
    );
    std::fs::remove_file(&copy).unwrap();

    assert_ok(&vswarm(&["sweep", "collect", "slurm"], dir.path()));
    for table in ["results.csv", "aggregate.csv"] {
        assert_eq!(
            read(&dir.path().join("local").join(table)),
            read(&slurm.join(table)),
            "{table}"
        );
    }
}

fn slurm_is_up() -> bool {
    Command::new("sinfo")
        .args(["-h", "-o", "%T"])
        .output()
        .is_ok_and(|o| {
            let states = String::from_utf8_lossy(&o.stdout);
            o.status.success()
                && ["idle", "mixed", "allocated"]
                    .iter()
                    .any(|s| states.contains(s))
        })
}

#[test]
fn a_real_slurm_job_array_gives_the_local_tables() {
    if !slurm_is_up() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true but no Slurm cluster answers (.ci/start-slurm starts one)"
        );
        eprintln!("skipped: no Slurm cluster answers sinfo (run .ci/start-slurm as root)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    write_study(dir.path(), "twin.toml", TWIN_STUDY);
    assert_ok(&vswarm(
        &["sweep", "twin.toml", "--out", "local", "--no-progress"],
        dir.path(),
    ));
    assert_ok(&vswarm(
        &[
            "sweep",
            "twin.toml",
            "--emit-slurm",
            "slurm",
            "--shards",
            "2",
        ],
        dir.path(),
    ));
    let slurm = dir.path().join("slurm");
    let o = Command::new("sbatch")
        .args(["--wait"])
        .arg(slurm.join("sweep.sbatch"))
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_ok(&o);
    assert_ok(&vswarm(&["sweep", "collect", "slurm"], dir.path()));
    for table in ["results.csv", "aggregate.csv", "results.parquet"] {
        assert_eq!(
            read(&dir.path().join("local").join(table)),
            read(&slurm.join(table)),
            "{table}"
        );
    }
}

/// Skips (or, under CI, fails) when no Slurm cluster answers.
fn slurm_or_skip() -> bool {
    if slurm_is_up() {
        return true;
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "CI=true but no Slurm cluster answers (.ci/start-slurm starts one)"
    );
    eprintln!("skipped: no Slurm cluster answers sinfo (run .ci/start-slurm as root)");
    false
}

/// Runs a Slurm command in `dir`; its standard output.
fn slurm(command: &str, args: &[&str], dir: &Path) -> String {
    let o = Command::new(command)
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{command} {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).trim().to_string()
}

/// Waits until job `id` has left the queue.
fn wait_for_job(id: &str, dir: &Path) {
    let start = std::time::Instant::now();
    while !slurm("squeue", &["-h", "-j", id], dir).is_empty() {
        assert!(
            start.elapsed().as_secs() < 300,
            "job {id} still queued after 300 s"
        );
        std::thread::sleep(std::time::Duration::from_millis(200));
    }
}

#[test]
fn a_cancelled_slurm_task_resubmitted_alone_fills_its_gap_from_any_submit_directory() {
    if !slurm_or_skip() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_study(d, "twin.toml", TWIN_STUDY);
    assert_ok(&vswarm(
        &["sweep", "twin.toml", "--out", "local", "--no-progress"],
        d,
    ));
    assert_ok(&vswarm(
        &[
            "sweep",
            "twin.toml",
            "--emit-slurm",
            "slurm",
            "--shards",
            "2",
        ],
        d,
    ));
    // Submitted from a directory whose arenas/vswarm_9x6.toml was edited after emission: the
    // tasks read the arena pinned in the manifest, not this one.
    let submit = d.join("elsewhere");
    std::fs::create_dir_all(submit.join("arenas")).unwrap();
    let arena = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("arenas/vswarm_9x6.toml"),
    )
    .unwrap();
    std::fs::write(
        submit.join("arenas/vswarm_9x6.toml"),
        arena.replace("[inner_wall]", "[inner_wall]\n# edited"),
    )
    .unwrap();
    let script = d.join("slurm/sweep.sbatch");
    let script = script.to_str().unwrap();
    // Task 1 is cancelled before it starts; task 0 runs.
    let job = slurm("sbatch", &["--parsable", "--hold", script], &submit);
    slurm("scancel", &[&format!("{job}_1")], &submit);
    slurm("scontrol", &["release", &job], &submit);
    wait_for_job(&job, &submit);
    let o = vswarm(&["sweep", "collect", "slurm"], d);
    assert_eq!(o.status.code(), Some(2), "a partial array is refused");
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard 1 is partial"));
    // Resubmitted alone, it fills the gap; task 0 again only finds its runs done, and its log
    // keeps both attempts.
    slurm("sbatch", &["--wait", "--array=1", script], &submit);
    slurm("sbatch", &["--wait", "--array=0", script], &submit);
    assert_ok(&vswarm(&["sweep", "collect", "slurm"], d));
    for table in ["results.csv", "aggregate.csv", "results.parquet"] {
        assert_eq!(
            read(&d.join("local").join(table)),
            read(&d.join("slurm").join(table)),
            "{table}"
        );
    }
    let log = std::fs::read_to_string(d.join("slurm/logs/shard-0.log")).unwrap();
    assert_eq!(log.matches("shard done").count(), 2, "{log}");
}

#[test]
fn every_task_of_a_study_edited_after_emission_refuses_to_start() {
    if !slurm_or_skip() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_study(d, "twin.toml", TWIN_STUDY);
    assert_ok(&vswarm(
        &[
            "sweep",
            "twin.toml",
            "--emit-slurm",
            "slurm",
            "--shards",
            "2",
        ],
        d,
    ));
    write_study(
        d,
        "twin.toml",
        &TWIN_STUDY.replace("duration_s = 40", "duration_s = 50"),
    );
    let job = slurm("sbatch", &["--parsable", "slurm/sweep.sbatch"], d);
    wait_for_job(&job, d);
    for shard in 0..2 {
        let log = std::fs::read_to_string(d.join(format!("slurm/logs/shard-{shard}.log"))).unwrap();
        assert!(
            log.contains("the study") && log.contains("changed since the study was emitted"),
            "shard {shard}: {log}"
        );
        let runs = d.join(format!("slurm/shards/{shard}/runs"));
        assert!(
            std::fs::read_dir(&runs).map_or(true, |mut e| e.next().is_none()),
            "shard {shard} ran"
        );
    }
    // The same refusal outside Slurm, as the issue saw it: exit 2, nothing run.
    let o = Command::new("bash")
        .arg("slurm/sweep.sbatch")
        .env("SLURM_ARRAY_TASK_ID", "0")
        .current_dir(d)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!String::from_utf8_lossy(&o.stdout).contains("shard done"));
    let o = vswarm(&["sweep", "collect", "slurm"], d);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("emit the study again"));
}

#[test]
fn bad_studies_and_outputs_are_refused_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "model = \"twin\"\n[sweep]\n\"robot.wheels.grip\" = [0.1, 0.2]\n",
            "parameter `robot.wheels.grip` = 0.1: unknown field `grip`",
        ),
        (
            "model = \"abm\"\n[sweep]\nbeta0 = []\n",
            "key `sweep.beta0` is an empty list",
        ),
        (
            "model = \"abm\"\n[sweep]\nbeta0 = [0.5, 1, 0.5]\n",
            "value 0.5 appears twice (a duplicate cell)",
        ),
        (
            "model = \"abm\"\n[sweep]\nfriction = [1]\n",
            "parameter `friction` = 1: unknown parameter",
        ),
        ("model = \"abm\"\n[fixed]\nfov = 1.5\n", "fov"),
        (
            "model = \"twin\"\n[sweep]\n\"sim.camera_hz\" = [5, 20]\n",
            "run with sim.camera_hz = 20: the camera rate = 20 Hz must divide the control rate",
        ),
        (
            "model = \"twin\"\n[fixed]\n\"controller.avoidance.fix\" = \"reverse\"\n[sweep]\nbeta0 = [1]\n",
            "unknown variant `reverse`, expected one of `onboard`, `pass-forward`, `step-forward`",
        ),
        (
            "model = \"twin\"\n[fixed]\n\"sim.faults.after_s\" = 0\n[sweep]\nbeta0 = [1]\n",
            "faults.after_s = 0: expected a finite number > 0 (seconds)",
        ),
        (
            "model = \"abm\"\nseeds = \"random\"\n[sweep]\nbeta0 = [1]\n",
            "key `seeds` = \"random\": expected \"paired\" or \"hashed\"",
        ),
        // A syntax error says where on one line, instead of TOML's snippet and caret folded.
        (
            "model = \"abm\"\nseed = [\n",
            "line 2, column 9 (`seed = [`): unclosed array, expected `]`",
        ),
    ];
    for (k, (text, needle)) in cases.iter().enumerate() {
        let name = format!("bad{k}.toml");
        write_study(dir.path(), &name, text);
        let o = vswarm(&["sweep", &name, "--no-progress"], dir.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{text}: {err}");
        assert!(err.contains(&name) && err.contains(needle), "{text}: {err}");
        assert!(
            !dir.path().join(format!("bad{k}")).exists(),
            "{text}: output written"
        );
    }
    write_study(dir.path(), "good.toml", TWIN_STUDY);
    std::fs::write(dir.path().join("a_file"), b"").unwrap();
    let o = vswarm(&["sweep", "good.toml", "--out", "a_file/out"], dir.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("output directory a_file/out"), "{err}");
}

/// `--target-ci`: batches of the study's repetitions until the fitted optimum's interval is
/// narrow enough or the cap is reached; bad values and unfit studies are refused.
#[test]
fn target_ci_adds_repetitions_in_batches_up_to_the_cap() {
    let dir = tempfile::tempdir().unwrap();
    write_study(
        dir.path(),
        "grow.toml",
        "model = \"abm\"\nseed = 3\nseeds = \"paired\"\nrepetitions = 2\nsteps = 300\n\
         [fixed]\nboundary = \"walls\"\n[sweep]\nbeta0 = [0, 0.1, 0.25, 0.75, 1.25]\n",
    );
    // A width no 6 repetitions reach: 2, 4, then 6, the cap.
    let o = vswarm(
        &[
            "sweep",
            "grow.toml",
            "--target-ci",
            "0.0001",
            "--max-repetitions",
            "6",
            "--no-progress",
        ],
        dir.path(),
    );
    assert_ok(&o);
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(
        log.contains("2 repetitions") && log.contains("growing to 4"),
        "{log}"
    );
    assert!(log.contains("the cap of 6 repetitions is reached"), "{log}");
    let results = String::from_utf8(read(&dir.path().join("grow/results.csv"))).unwrap();
    assert_eq!(results.lines().count(), 1 + 6 * 5);
    // A wide target is met at once.
    let o = vswarm(
        &[
            "sweep",
            "grow.toml",
            "--target-ci",
            "100",
            "--max-repetitions",
            "6",
            "--no-progress",
        ],
        dir.path(),
    );
    assert_ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("under 100: done"));
    for (args, expected) in [
        (
            vec!["--target-ci", "0", "--max-repetitions", "4"],
            "expected a finite number > 0",
        ),
        (
            vec!["--target-ci=-1", "--max-repetitions", "4"],
            "expected a finite number > 0",
        ),
        (vec!["--target-ci", "0.5"], "--max-repetitions"),
    ] {
        let mut all = vec!["sweep", "grow.toml"];
        all.extend(args);
        let o = vswarm(&all, dir.path());
        assert_eq!(o.status.code(), Some(2), "{all:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(expected),
            "{o:?}"
        );
    }
    write_study(
        dir.path(),
        "two_d.toml",
        "model = \"abm\"\nrepetitions = 2\nsteps = 300\n[sweep]\nbeta0 = [0, 1]\nalpha0 = [0.5, 1]\n",
    );
    let o = vswarm(
        &[
            "sweep",
            "two_d.toml",
            "--target-ci",
            "0.5",
            "--max-repetitions",
            "4",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("[sweep] has 2"));
    assert!(!dir.path().join("two_d").exists());
    // A ladder option on the wrong model: named, nothing written.
    write_study(
        dir.path(),
        "wrong.toml",
        "model = \"twin\"\nrepetitions = 1\nduration_s = 5\n[fixed]\nrobot_timing = true\n\
         [sweep]\nbeta0 = [0]\n",
    );
    let o = vswarm(&["sweep", "wrong.toml", "--no-progress"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("a ladder option of the idealised model"),
        "{o:?}"
    );
    assert!(!dir.path().join("wrong").exists());
}

/// `--emit-slurm --max-repetitions N`: the array, its tasks and `collect` all use N repetitions.
#[test]
fn an_emitted_array_can_carry_more_repetitions_than_the_study_file() {
    let dir = tempfile::tempdir().unwrap();
    write_study(
        dir.path(),
        "more.toml",
        "model = \"abm\"\nseed = 3\nseeds = \"paired\"\nrepetitions = 1\nsteps = 200\n\
         [sweep]\nbeta0 = [0, 0.5]\n",
    );
    assert_ok(&vswarm(
        &[
            "sweep",
            "more.toml",
            "--emit-slurm",
            "array",
            "--shards",
            "2",
            "--max-repetitions",
            "3",
        ],
        dir.path(),
    ));
    for shard in ["0", "1"] {
        assert_ok(&vswarm(
            &[
                "sweep",
                "more.toml",
                "--shard",
                shard,
                "--shard-dir",
                "array",
                "--no-progress",
            ],
            dir.path(),
        ));
    }
    assert_ok(&vswarm(&["sweep", "collect", "array"], dir.path()));
    let results = String::from_utf8(read(&dir.path().join("array/results.csv"))).unwrap();
    assert_eq!(results.lines().count(), 1 + 3 * 2, "{results}");
}

#[test]
fn one_run_of_a_twin_study_is_recorded_and_analyze_gives_its_row() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let study = "model = \"twin\"\nseed = 2\nrepetitions = 1\nduration_s = 30\ntransient_s = 6\n\
        window_s = 18\nexclude_wall_avoidance = true\n[sweep]\nbeta0 = [0.5, 3]\n";
    write_study(d, "w.toml", study);
    assert_ok(&vswarm(&["sweep", "w.toml", "--no-progress"], d));
    let results = String::from_utf8(read(&d.join("w/results.csv"))).unwrap();
    let seed = results.lines().nth(2).unwrap().split(',').nth(2).unwrap();
    let o = vswarm(&["sweep", "w.toml", "--run", seed, "--record", "r.mcap"], d);
    assert_ok(&o);
    let row: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let o = vswarm(&["analyze", "r.mcap", "--json"], d);
    assert_ok(&o);
    let analyzed: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // The study's transient, window and wall-avoidance filter come with the recording.
    assert_eq!(analyzed["transient_s"], 6.0);
    assert_eq!(analyzed["window_s"], 18.0);
    assert_eq!(analyzed["exclude_wall_avoidance"], true);
    assert_eq!(analyzed["steps"], row["samples"]);
    // Equal but for the last bits the recorded headings' quaternions round away.
    for metric in ["polarization", "mean_distance", "largest_cluster"] {
        for stat in ["mean", "std"] {
            let (a, r) = (&analyzed[metric][stat], &row["summary"][metric][stat]);
            let (a, r) = (a.as_f64().unwrap(), r.as_f64().unwrap());
            assert!(
                (a - r).abs() <= 1e-9 * r.abs().max(1.0),
                "{metric} {stat}: {a} vs {r}"
            );
        }
    }
    let rec = vswarm_record::Recording::read(&d.join("r.mcap")).unwrap();
    assert_eq!(rec.metadata["study_parameters"], "beta0=3");
    assert_eq!(rec.metadata["seed"], seed);
    // Recorded again only with --force; an idealised-model study has nothing to record.
    let o = vswarm(&["sweep", "w.toml", "--run", seed, "--record", "r.mcap"], d);
    assert_eq!(o.status.code(), Some(2));
    assert_ok(&vswarm(
        &[
            "sweep", "w.toml", "--run", seed, "--record", "r.mcap", "--force",
        ],
        d,
    ));
    write_study(d, "a.toml", ABM_STUDY);
    let o = vswarm(&["sweep", "a.toml", "--run", "0", "--record", "a.mcap"], d);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("nothing to record"), "{stderr}");
    assert!(!d.join("a.mcap").exists());
}
