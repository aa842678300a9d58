//! `fit-detector` and `perception-check` end to end: a fit of the real detector writes a valid
//! perception file with its provenance, the check compares it with the detector on fresh frames,
//! and bad arguments are refused without leaving a file.

mod common;

use std::path::Path;

use common::{assert_refused, json, vswarm};
use vswarm_spec::load_fitted_perception;
use vswarm_spec::models::models_for_test;

const MODEL: &str = "thymio_ssd_fpnlite320_unwarped_uint8.tflite";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn a_fit_of_the_real_detector_writes_a_checked_perception_file() {
    let Some(models) = models_for_test(root(), MODEL, "fit-detector") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = models.join(MODEL);
    let model = model.to_str().unwrap();
    let o = vswarm(
        &[
            "fit-detector",
            "--scenes",
            "60",
            "--seed",
            "3",
            "--out",
            "fit.toml",
            "--model",
            model,
        ],
        dir.path(),
    );
    common::assert_ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("fit-detector: 60 frames (seed 3"), "{text}");
    let fitted = load_fitted_perception(&dir.path().join("fit.toml")).unwrap();
    let p = &fitted.provenance;
    assert_eq!((p.frames, p.seed), (60, 3));
    assert_eq!(p.model_file, MODEL);
    assert_eq!(p.model_sha256.len(), 64);
    assert!(p.runtime.starts_with("litert"), "{}", p.runtime);
    let boxes: usize = fitted.by_height.iter().map(|b| b.boxes).sum();
    let found: usize = fitted
        .by_height
        .iter()
        .map(|b| (b.recall * b.boxes as f64).round() as usize)
        .sum();
    assert!(boxes > 60, "{boxes} true boxes in 60 frames");
    assert!(found > 0 && found < boxes, "{found} of {boxes} found");

    let check = json(&vswarm(
        &[
            "perception-check",
            "fit.toml",
            "--scenes",
            "20",
            "--seed",
            "4",
            "--json",
            "--model",
            model,
        ],
        dir.path(),
    ));
    assert_eq!(check["frames"], 20);
    assert_eq!(
        check["bins"].as_array().unwrap().len(),
        fitted.by_height.len()
    );
    assert!(check["detector_false_positives_per_frame"].is_f64());
}

#[test]
fn fit_detector_refuses_bad_arguments_without_a_file() {
    let dir = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (
            &["--out", "fit.txt"][..],
            "--out fit.txt: expected a .toml file",
        ),
        (&["--out", "f.toml", "--scenes", "0"], "--scenes"),
        (
            &["--out", "f.toml", "--model", "missing.tflite"],
            "missing.tflite",
        ),
    ] {
        assert_refused(&["fit-detector"], args, needle, dir.path(), ".toml");
    }
    assert_refused(
        &["perception-check"],
        &["absent.toml"],
        "absent.toml: cannot read",
        dir.path(),
        ".md",
    );
}

/// SIGTERM during a fit ends it at once with exit status 1, saying so, and writes nothing.
#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn sigterm_ends_a_fit_with_nothing_written() {
    let Some(models) = models_for_test(root(), MODEL, "fit-detector under SIGTERM") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = models.join(MODEL);
    let child = common::spawn(
        &[
            "fit-detector",
            "--scenes",
            "100000",
            "--out",
            "fit.toml",
            "--model",
            model.to_str().unwrap(),
        ],
        dir.path(),
    );
    // The signal handler's thread is the first the command starts.
    let tasks = format!("/proc/{}/task", child.id());
    assert!(common::wait_until(|| std::fs::read_dir(&tasks)
        .map_or(0, |t| t.count())
        >= 2));
    common::signal(child.id(), "TERM");
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("interrupted by a signal; nothing written to fit.toml"),
        "{stderr}"
    );
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}
