//! `export` end to end: a recording's tables read back by pandas and polars (installed by
//! `.ci/run`), in CSV and Parquet, one row per robot per sample, agreeing with the recording and
//! with each other; outputs already there and files that are not recordings refused.

mod common;

use common::{assert_ok, assert_refused_output, python_with, vswarm};
use serde_json::Value;
use std::path::Path;
use std::process::Command;
use vswarm_record::Recording;

/// Reads every table in both formats with both libraries and reports what they saw.
const READER: &str = r#"
import json, math
import pandas as pd, polars as pl
report = {}
for name in ["poses", "status", "vision", "detections"]:
    frames = {}
    for fmt in ["csv", "parquet"]:
        path = f"{fmt}/{name}.{fmt}"
        pd_frame = pd.read_csv(path) if fmt == "csv" else pd.read_parquet(path)
        pl_frame = pl.read_csv(path) if fmt == "csv" else pl.read_parquet(path)
        frames[fmt] = pd_frame
        assert list(pd_frame.columns) == pl_frame.columns, (path, pl_frame.columns)
        assert len(pd_frame) == pl_frame.height, path
        numeric = [c for c in pd_frame.columns if pd.api.types.is_numeric_dtype(pd_frame[c])]
        for c in numeric:
            a = pd_frame[c].to_numpy(dtype=float)
            b = pl_frame[c].cast(pl.Float64).to_numpy()
            assert all((x == y) or (math.isnan(x) and math.isnan(y)) for x, y in zip(a, b)), (path, c)
        report[f"{fmt}/{name}"] = {
            "rows": len(pd_frame),
            "columns": list(pd_frame.columns),
            "numeric": numeric,
            "polars_integers": [c for c, t in pl_frame.schema.items() if t.is_integer()],
            "per_robot_and_time": int(pd_frame.groupby(["time_s", "robot"]).size().max())
                if len(pd_frame) else 0,
            "robots": sorted(int(r) for r in pd_frame["robot"].unique()),
        }
    csv, parquet = frames["csv"], frames["parquet"]
    for c in csv.columns:
        if pd.api.types.is_bool_dtype(parquet[c]):
            assert list(csv[c]) == list(parquet[c]), (name, c)
        elif pd.api.types.is_numeric_dtype(parquet[c]):
            assert ((csv[c] - parquet[c]).abs().max() or 0) < 1e-9 or csv[c].isna().all(), (name, c)
        else:
            assert list(csv[c].fillna("").astype(str)) == list(parquet[c].fillna("")), (name, c)
poses = pd.read_parquet("parquet/poses.parquet")
first = poses[poses.robot == 0].iloc[:2]
report["robot0_first_two"] = [[None if math.isnan(v) else v for v in row]
    for row in first[["time_s", "x_m", "y_m", "vx_m_s"]].to_numpy().tolist()]
status = pl.read_parquet("parquet/status.parquet")
report["status_modes"] = sorted(status["mode"].unique().to_list())
report["status_dtypes"] = {c: str(t) for c, t in status.schema.items() if c in ["mode", "touching_wall", "prox_0"]}
print(json.dumps(report))
"#;

fn reader(dir: &Path) -> Value {
    let o = Command::new("python3")
        .args(["-c", READER])
        .current_dir(dir)
        .output()
        .unwrap();
    assert_ok(&o);
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn pandas_and_polars_read_one_row_per_robot_per_sample() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = ["run", "--duration", "3", "--seed", "5", "--out", "run.mcap"];
    assert_ok(&vswarm(&run, d));
    for format in ["csv", "parquet"] {
        let o = vswarm(
            &["export", "run.mcap", "--format", format, "--out", format],
            d,
        );
        assert_ok(&o);
        let said = String::from_utf8_lossy(&o.stdout);
        assert!(said.contains(&format!("poses.{format}: ")), "{said}");
        let meta: Value =
            serde_json::from_slice(&std::fs::read(d.join(format).join("run.json")).unwrap())
                .unwrap();
        assert_eq!(meta["metadata"]["seed"], "5");
        assert_eq!(meta["run_end"]["simulated_s"], "3");
    }
    // A killed run's partial file exports up to its last complete chunk, and says so.
    let whole = std::fs::read(d.join("run.mcap")).unwrap();
    std::fs::write(d.join("cut.mcap.partial"), &whole[..whole.len() * 3 / 4]).unwrap();
    let o = vswarm(&["export", "cut.mcap.partial", "--out", "cut"], d);
    assert_ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr).contains("is a partial recording"));
    let rows = |path: &str| {
        std::fs::read_to_string(d.join(path))
            .unwrap()
            .lines()
            .count()
            - 1
    };
    let (cut, full) = (rows("cut/poses.csv"), rows("csv/poses.csv"));
    assert!(cut >= 10 && cut < full, "{cut} of {full}");
    // The run's boxes came from the camera oracle (its default `--vision`), and say so, beside
    // the true boxes.
    let detections = std::fs::read_to_string(d.join("csv/detections.csv")).unwrap();
    let header: Vec<&str> = detections.lines().next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == "source").unwrap();
    let sources: std::collections::BTreeSet<&str> = detections
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(k).unwrap())
        .collect();
    assert_eq!(sources.into_iter().collect::<Vec<_>>(), ["oracle", "truth"]);
    if python_with("pandas, polars, pyarrow").is_none() {
        return;
    }
    let rec = Recording::read(&d.join("run.mcap")).unwrap();
    let report = reader(d);
    let robots: Vec<u64> = (0..10).collect();
    let status_samples: usize = rec.status.values().map(Vec::len).sum();
    let vision_cycles: usize = rec.vision.values().map(Vec::len).sum();
    let boxes: usize = rec
        .vision
        .values()
        .flatten()
        .map(|v| v.detections.len() + v.truth.len())
        .sum();
    for format in ["csv", "parquet"] {
        let table = |name: &str| &report[format!("{format}/{name}")];
        assert_eq!(table("poses")["rows"], 10 * rec.poses.len());
        assert_eq!(table("status")["rows"], status_samples);
        assert_eq!(table("vision")["rows"], vision_cycles);
        assert_eq!(table("detections")["rows"], boxes);
        assert!(
            boxes > 0 && rec.poses.len() >= 90,
            "{boxes} {}",
            rec.poses.len()
        );
        for name in ["poses", "status", "vision"] {
            assert_eq!(table(name)["per_robot_and_time"], 1, "{format}/{name}");
            assert_eq!(table(name)["robots"], serde_json::json!(robots));
        }
        let integers = table("status")["polars_integers"].as_array().unwrap();
        for column in ["robot", "prox_0", "prox_6", "target_left", "target_right"] {
            assert!(integers.iter().any(|c| c == column), "{format}: {column}");
        }
        let numeric = table("status")["numeric"].as_array().unwrap();
        assert!(!numeric.iter().any(|c| c == "mode"));
    }
    // The poses are the recording's, and the velocity is the difference to the previous sample.
    let frame = |k: usize| rec.poses[k].robots.iter().find(|(id, _)| *id == 0).unwrap();
    let (t0, t1) = (rec.poses[0].time, rec.poses[1].time);
    let (p0, p1) = (frame(0).1, frame(1).1);
    let first = report["robot0_first_two"].as_array().unwrap();
    assert_eq!(first[0][0], t0);
    assert_eq!(first[0][1], p0.x);
    assert_eq!(first[1][2], p1.y);
    assert!(first[0][3].is_null(), "no velocity at the first sample");
    let vx = first[1][3].as_f64().unwrap();
    assert!(((p1.x - p0.x) / (t1 - t0) - vx).abs() < 1e-12, "{vx}");
    assert!(
        report["status_modes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|m| m == "vision")
    );
    let dtypes = &report["status_dtypes"];
    assert_eq!(dtypes["mode"], "String");
    assert_eq!(dtypes["touching_wall"], "Boolean");
    assert_eq!(dtypes["prox_0"], "Int64");
}

#[test]
fn outputs_already_there_and_files_that_are_not_recordings_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert_ok(&vswarm(&["run", "--duration", "1", "--out", "run.mcap"], d));
    assert_ok(&vswarm(&["export", "run.mcap", "--out", "t"], d));
    let before = std::fs::read(d.join("t/poses.csv")).unwrap();
    let o = vswarm(&["export", "run.mcap", "--out", "t"], d);
    assert_refused_output(&o, "export again", "t/poses.csv already exists", d, "none");
    assert_eq!(std::fs::read(d.join("t/poses.csv")).unwrap(), before);
    assert_ok(&vswarm(&["export", "run.mcap", "--out", "t", "--force"], d));
    // Parquet beside CSV is no clash.
    assert_ok(&vswarm(
        &["export", "run.mcap", "--out", "t", "--format", "parquet"],
        d,
    ));

    // Another recording's tables do not join a directory that describes a different run.
    assert_ok(&vswarm(
        &[
            "run",
            "--duration",
            "1",
            "--seed",
            "1",
            "--out",
            "other.mcap",
        ],
        d,
    ));
    let o = vswarm(
        &["export", "other.mcap", "--out", "t", "--format", "parquet"],
        d,
    );
    assert_refused_output(
        &o,
        "another run",
        "t/poses.parquet already exists",
        d,
        "none",
    );
    for table in ["poses", "status", "vision", "detections"] {
        std::fs::remove_file(d.join(format!("t/{table}.parquet"))).unwrap();
    }
    let o = vswarm(
        &["export", "other.mcap", "--out", "t", "--format", "parquet"],
        d,
    );
    assert_refused_output(&o, "another run", "t/run.json already exists", d, "none");

    std::fs::write(d.join("notes.mcap"), "not a recording").unwrap();
    let o = vswarm(&["export", "notes.mcap", "--out", "u"], d);
    assert_refused_output(&o, "a text file", "notes.mcap", d, "none");
    assert!(!d.join("u").exists(), "nothing written for a bad recording");
}
