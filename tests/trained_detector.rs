//! A detector trained by Ultralytics YOLO on the twin's frames runs in the twin: datasets/train.md's
//! recipe at toy scale (two dozen frames, a few epochs), made here because Ultralytics' licence
//! (AGPL-3.0) keeps trained weights out of this MIT/Apache project. The twin's preparation and
//! decoding of the export are held to Ultralytics' own predictor on the same frames, and the model
//! drives a run.

mod common;

use std::path::Path;
use std::process::Command;

use common::{assert_ok, json, python_with, root, vswarm};

/// The toy dataset: unwarped frames only, as the robots' detector sees them.
const SPEC: &str = "name = \"toy\"\nseed = 11\nframes = 24\nvariants = [\"unwarped\"]\n\
    split = [0.6, 0.2, 0.2]\nmin_box_px = 6\n";

/// Runs `python3` with `args` in `dir`, Ultralytics kept offline and its settings in `dir`.
fn python(args: &[&str], dir: &Path) -> std::process::Output {
    Command::new("python3")
        .args(args)
        .current_dir(dir)
        .env("YOLO_OFFLINE", "1")
        .env("YOLO_CONFIG_DIR", dir.join("ultralytics-settings"))
        .output()
        .expect("python3 runs")
}

#[test]
fn a_yolo_model_trained_on_the_twins_frames_detects_in_the_twin_as_ultralytics_does() {
    if python_with("ultralytics, litert_torch, ai_edge_litert").is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("toy.toml"), SPEC).unwrap();
    assert_ok(&vswarm(
        &["dataset", "toy.toml", "--out", "toy", "--no-progress"],
        dir,
    ));
    let data = dir.join("toy/data.yaml");
    // The recipe's training and export, at input size 160 so that the frame is also scaled
    // before it is letterboxed (the harder path of the preparation).
    let recipe = root().join("datasets/train_yolo.py");
    let trained = python(
        &[
            recipe.to_str().unwrap(),
            data.to_str().unwrap(),
            dir.join("runs").to_str().unwrap(),
            "160",
            "3",
            "8",
        ],
        dir,
    );
    assert_ok(&trained);
    let stdout = String::from_utf8_lossy(&trained.stdout);
    let model = stdout.lines().last().expect("the export's path").trim();
    assert!(model.ends_with(".tflite"), "{stdout}");

    // The twin loads it as a YOLO export and scores the test split with it.
    let report = json(&vswarm(
        &[
            "dataset", "eval", "toy", "--split", "test", "--model", model, "--json",
        ],
        dir,
    ));
    let test_split: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("toy/coco/test.json")).unwrap()).unwrap();
    assert_eq!(
        report["images"].as_u64(),
        Some(test_split["images"].as_array().unwrap().len() as u64),
        "{report}"
    );
    // Every one of Ultralytics' ten best boxes per test frame is one of the twin's: same class,
    // IoU of at least 0.95, score within 0.01.
    let script = root().join("datasets/compare_ultralytics.py");
    let compared = python(
        &[script.to_str().unwrap(), "toy", model, "160", "test", "10"],
        dir,
    );
    let line = String::from_utf8_lossy(&compared.stdout);
    assert!(
        compared.status.success(),
        "{line}{}",
        String::from_utf8_lossy(&compared.stderr)
    );
    // Ultralytics says on stdout which runtime it loads; the figures are the last line.
    let last = line.lines().last().unwrap_or_default();
    let figures: serde_json::Value = serde_json::from_str(last).unwrap();
    assert!(figures["compared"].as_u64().unwrap() >= 10, "{figures}");
    assert_eq!(figures["matched"], figures["compared"], "{figures}");

    // It drives the swarm in place of the robots' detector.
    let run = json(&vswarm(
        &[
            "run",
            "--vision",
            "render+detector",
            "--model",
            model,
            "--duration",
            "1",
            "--json",
            "--out",
            "toy.mcap",
        ],
        dir,
    ));
    assert!(
        run["detector"].as_str().unwrap().starts_with("litert"),
        "{run}"
    );
    assert!(run["steps"].as_u64().unwrap() > 0, "{run}");
    assert!(dir.join("toy.mcap").exists());
}
