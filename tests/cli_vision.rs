//! Rendered vision from the command line: `run --vision render+gt | render+detector` and
//! `vision-eval`, their recordings, reports and refusals.

mod common;

use std::path::Path;

use common::{assert_refused, json, vswarm};
use vswarm_record::Recording;
use vswarm_spec::models::models_for_test;

const MODEL: &str = "thymio_ssd_fpnlite320_unwarped_uint8.tflite";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn render_gt_runs_are_reproducible_and_record_camera_frames() {
    let dir = tempfile::tempdir().unwrap();
    let args = |out: &'static str| {
        vec![
            "run",
            "--vision",
            "render+gt",
            "--duration",
            "2",
            "--robots",
            "4",
            "--out",
            out,
            "--json",
        ]
    };
    let a = json(&vswarm(&args("a.mcap"), dir.path()));
    json(&vswarm(&args("b.mcap"), dir.path()));
    assert_eq!(a["simulated_s"], 2.0);
    let (a_bytes, b_bytes) = (
        std::fs::read(dir.path().join("a.mcap")).unwrap(),
        std::fs::read(dir.path().join("b.mcap")).unwrap(),
    );
    assert_eq!(a_bytes, b_bytes, "same seed, same recording");
    let text = String::from_utf8_lossy(&a_bytes);
    for topic in [
        "/robot3/camera/raw",
        "/robot3/camera/unwarped",
        "/robot3/camera/annotations",
        "/robot3/camera/calibration",
        "foxglove.CompressedImage",
        "foxglove.ImageAnnotations",
        "foxglove.CameraCalibration",
    ] {
        assert!(text.contains(topic), "no {topic} in the recording");
    }
}

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn render_detector_runs_the_real_model_in_the_loop() {
    let Some(models) = models_for_test(root(), MODEL, "render+detector run") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = models.join(MODEL);
    let o = vswarm(
        &[
            "run",
            "--vision",
            "render+detector",
            "--model",
            model.to_str().unwrap(),
            "--duration",
            "1",
            "--robots",
            "3",
            "--out",
            "d.mcap",
            "--json",
        ],
        dir.path(),
    );
    let report = json(&o);
    assert_eq!(report["simulated_s"], 1.0);
    let r = Recording::read(&dir.path().join("d.mcap")).unwrap();
    let cycles: Vec<_> = r.vision.values().flatten().collect();
    assert!(cycles.len() >= 3, "every robot saw: {}", cycles.len());
    let in_view: usize = cycles.iter().map(|c| c.truth.len()).sum();
    let found: usize = cycles.iter().map(|c| c.detections.len()).sum();
    assert!(in_view > 0, "the robots see each other");
    assert!(
        found > 0 && cycles.iter().any(|c| !c.field_runs.is_empty()),
        "the detector found nothing of {in_view} robots in view"
    );
}

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn vision_eval_reports_precision_recall_and_iou_by_band() {
    let Some(models) = models_for_test(root(), MODEL, "vision-eval") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = models.join(MODEL);
    let o = vswarm(
        &[
            "vision-eval",
            "--scenes",
            "6",
            "--seed",
            "3",
            "--model",
            model.to_str().unwrap(),
            "--json",
        ],
        dir.path(),
    );
    let r = json(&o);
    assert_eq!(r["scenes"], 6);
    let bands = r["bands"].as_array().unwrap();
    assert_eq!(bands.len(), 4);
    let edges: Vec<(f64, Option<f64>)> = bands
        .iter()
        .map(|b| (b["from_m"].as_f64().unwrap(), b["to_m"].as_f64()))
        .collect();
    assert_eq!(
        edges,
        [
            (0.0, Some(1.0)),
            (1.0, Some(2.0)),
            (2.0, Some(4.0)),
            (4.0, None)
        ]
    );
    let robots: u64 = bands.iter().map(|b| b["count"].as_u64().unwrap()).sum();
    let totals = &r["totals"];
    assert_eq!(
        robots,
        totals["true_positives"].as_u64().unwrap() + totals["false_negatives"].as_u64().unwrap()
    );
    assert!(robots > 6, "scenes place robots in view: {r}");
    assert!(
        totals["true_positives"].as_u64().unwrap() > 0,
        "the detector finds some of the {robots} robots: {r}"
    );
    let causes = &r["false_positive_causes"];
    let by_cause: u64 = [
        "duplicate",
        "beyond_walls",
        "misplaced_on_robot_in_full_view",
        "misplaced_on_robot_partly_seen",
        "background",
    ]
    .iter()
    .map(|k| causes[k].as_u64().unwrap())
    .sum();
    assert_eq!(by_cause, totals["false_positives"].as_u64().unwrap(), "{r}");
    // The realism target's figure: robots in full view within 2 m, a subset of both rows it
    // narrows.
    let near = &r["whole_within_2m"];
    assert_eq!(near["to_m"], 2.0);
    let near_count = near["count"].as_u64().unwrap();
    let within_2m = bands[0]["count"].as_u64().unwrap() + bands[1]["count"].as_u64().unwrap();
    assert!(near_count > 0 && near_count <= within_2m, "{r}");
    assert!(near["recall"].as_f64().unwrap() > 0.0, "{r}");
    assert!(
        near_count <= r["untruncated"]["count"].as_u64().unwrap(),
        "{r}"
    );
    for key in ["precision", "recall", "mean_iou"] {
        let v = &r[key];
        assert!(
            v.is_null() || (0.0..=1.0).contains(&v.as_f64().unwrap()),
            "{key}: {v}"
        );
    }
}

/// Writes an `.npz` of float32 arrays `map1` and `map2` of the given shapes (rows, columns).
fn write_maps(path: &Path, shape_x: [u64; 2], shape_y: [u64; 2]) {
    use npyz::WriterBuilder;
    let mut npz = npyz::npz::NpzWriter::create(path).unwrap();
    for (name, shape) in [("map1", shape_x), ("map2", shape_y)] {
        let mut array = npz
            .array::<f32>(name, Default::default())
            .unwrap()
            .default_dtype()
            .shape(&shape)
            .begin_nd()
            .unwrap();
        array
            .extend((0..shape[0] * shape[1]).map(|k| k as f32 % 7.0))
            .unwrap();
        array.finish().unwrap();
    }
}

#[test]
fn unwarp_maps_of_the_wrong_shape_are_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    std::fs::create_dir_all(models.join("calibration")).unwrap();
    let maps = models.join("calibration/robot1_unwarp_maps.npz");
    let run = [
        "run",
        "--vision",
        "render+gt",
        "--duration",
        "0.5",
        "--out",
        "z.mcap",
        "--models",
        models.to_str().unwrap(),
    ];
    write_maps(&maps, [10, 16], [10, 16]);
    assert_refused(
        &run,
        &[],
        "robot1_unwarp_maps.npz: maps are 16 x 10, the camera 320 x 200",
        dir.path(),
        "mcap",
    );
    write_maps(&maps, [200, 320], [200, 319]);
    assert_refused(
        &run,
        &[],
        "robot1_unwarp_maps.npz: map1 [200, 320] and map2 [200, 319] must be 2D arrays of the same shape",
        dir.path(),
        "mcap",
    );
}

#[test]
fn rendered_vision_refuses_a_missing_model_and_bad_counts() {
    let dir = tempfile::tempdir().unwrap();
    let missing = ["--model", "/nonexistent/detector.tflite"];
    let run = [
        "run",
        "--vision",
        "render+detector",
        "--duration",
        "1",
        "--out",
        "x.mcap",
    ];
    assert_refused(
        &run,
        &missing,
        "/nonexistent/detector.tflite: no such model file",
        dir.path(),
        "mcap",
    );
    let eval = ["vision-eval", "--scenes", "2"];
    assert_refused(
        &eval,
        &missing,
        "/nonexistent/detector.tflite",
        dir.path(),
        "mcap",
    );
    assert_refused(
        &["vision-eval"],
        &["--scenes", "0"],
        "--scenes",
        dir.path(),
        "mcap",
    );
    let calibrations = ["--calibrations", "/nonexistent"];
    // Without calibrations the generic camera serves every robot; a bad one is refused.
    let bad = dir.path().join("bad");
    std::fs::create_dir(&bad).unwrap();
    std::fs::write(bad.join("robot1.toml"), "robot = 1\n").unwrap();
    let run_gt = [
        "run",
        "--vision",
        "render+gt",
        "--duration",
        "0.5",
        "--out",
        "y.mcap",
    ];
    let o = vswarm(&[&run_gt[..], &calibrations[..]].concat(), dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_file(dir.path().join("y.mcap")).unwrap();
    assert_refused(
        &run_gt,
        &["--calibrations", bad.to_str().unwrap()],
        "robot1.toml",
        dir.path(),
        "mcap",
    );
}

#[test]
fn view_writes_the_raw_and_annotated_unwarped_frames() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = vswarm(
        &["view", "--seed", "4", "--no-detector", "--out-dir", out],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("truth robot"), "{stdout}");
    for name in ["raw.png", "unwarped.png"] {
        let image = image::open(dir.path().join(name)).unwrap();
        assert_eq!((image.width(), image.height()), (320, 200), "{name}");
    }
    assert_refused(
        &["view", "--no-detector"],
        &["--out-dir", "/nonexistent"],
        "--out-dir /nonexistent",
        dir.path(),
        "none",
    );
}
