//! The `dataset` subcommand end to end: exports read by independent readers (pycocotools, the
//! `tfrecord` package), YOLO files against the COCO boxes, determinism across thread counts,
//! resuming after a kill, `dataset eval` against pycocotools' COCOeval with the real detector,
//! and bad specs refused with nothing written.

mod common;

use common::{assert_ok, kill_once_written, python_with, vswarm};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use vswarm_spec::models::models_for_test;

const MODEL: &str = "thymio_ssd_fpnlite320_unwarped_uint8.tflite";

const SPEC: &str = "name = \"t\"\nseed = 4\nframes = 24\nvariants = [\"unwarped\", \"raw\"]\n\
    split = [0.6, 0.2, 0.2]\n";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn make(dir: &Path, spec: &str, out: &str, extra: &[&str]) -> PathBuf {
    std::fs::write(dir.join("spec.toml"), spec).unwrap();
    let mut args = vec!["dataset", "spec.toml", "--out", out, "--no-progress"];
    args.extend(extra);
    assert_ok(&vswarm(&args, dir));
    dir.join(out)
}

fn python(script: &str, dir: &Path) -> Value {
    let o = Command::new("python3")
        .args(["-c", script])
        .current_dir(dir)
        .output()
        .unwrap();
    assert_ok(&o);
    serde_json::from_slice(&o.stdout).unwrap()
}

fn coco(dir: &Path, split: &str) -> Value {
    serde_json::from_slice(&std::fs::read(dir.join(format!("coco/{split}.json"))).unwrap()).unwrap()
}

#[test]
fn yolo_files_hold_the_coco_boxes_that_are_not_ignored() {
    let tmp = tempfile::tempdir().unwrap();
    let out = make(tmp.path(), SPEC, "ds", &[]);
    let mut checked = 0;
    for split in ["train", "val", "test"] {
        let c = coco(&out, split);
        for image in c["images"].as_array().unwrap() {
            let (w, h) = (
                image["width"].as_f64().unwrap(),
                image["height"].as_f64().unwrap(),
            );
            let file = image["file_name"].as_str().unwrap().replace(".png", ".txt");
            let text = std::fs::read_to_string(out.join("labels").join(&file)).unwrap();
            let yolo: Vec<Vec<f64>> = text
                .lines()
                .map(|l| l.split(' ').map(|x| x.parse().unwrap()).collect())
                .collect();
            let boxes: Vec<&Value> = c["annotations"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|a| a["image_id"] == image["id"] && a["iscrowd"] == 0)
                .collect();
            assert_eq!(yolo.len(), boxes.len(), "{file}");
            for (y, a) in yolo.iter().zip(&boxes) {
                let b: Vec<f64> = a["bbox"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                assert_eq!(y[0], a["category_id"].as_f64().unwrap() - 1.0);
                let expected = [
                    (b[0] + b[2] / 2.0) / w,
                    (b[1] + b[3] / 2.0) / h,
                    b[2] / w,
                    b[3] / h,
                ];
                for k in 0..4 {
                    assert!(
                        (y[k + 1] - expected[k]).abs() < 1e-6,
                        "{file}: {y:?} vs {b:?}"
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 50, "{checked} boxes checked");
}

#[test]
fn pycocotools_and_a_tfrecord_reader_read_the_exports() {
    if python_with("pycocotools, tfrecord").is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let out = make(tmp.path(), SPEC, "ds", &[]);
    let script = r#"
import contextlib, io, json
from pycocotools.coco import COCO
from tfrecord.reader import tfrecord_loader
keys = {
    "image/height": "int", "image/width": "int", "image/filename": "byte",
    "image/source_id": "byte", "image/encoded": "byte", "image/format": "byte",
    "image/object/bbox/xmin": "float", "image/object/bbox/xmax": "float",
    "image/object/bbox/ymin": "float", "image/object/bbox/ymax": "float",
    "image/object/class/text": "byte", "image/object/class/label": "int",
}
report = {}
for split in ["train", "val", "test"]:
    with contextlib.redirect_stdout(io.StringIO()):
        coco = COCO(f"coco/{split}.json")
    records = list(tfrecord_loader(f"tfrecord/{split}.tfrecord", None, keys))
    boxes = {}
    for r in records:
        name = bytes(r["image/filename"]).decode()
        w, h = int(r["image/width"][0]), int(r["image/height"][0])
        assert bytes(r["image/encoded"][:8]) == b"\x89PNG\r\n\x1a\n"
        boxes[name] = [[float(a) * w, float(b) * h, float(c) * w, float(d) * h, int(l)]
                       for a, b, c, d, l in zip(r["image/object/bbox/xmin"], r["image/object/bbox/ymin"],
                                                r["image/object/bbox/xmax"], r["image/object/bbox/ymax"],
                                                r["image/object/class/label"])]
    report[split] = {"images": len(coco.getImgIds()), "annotations": len(coco.getAnnIds()),
                     "thymio": len(coco.getAnnIds(catIds=[1])), "records": len(records), "boxes": boxes}
print(json.dumps(report))
"#;
    let report = python(script, &out);
    let mut total = 0;
    for split in ["train", "val", "test"] {
        let c = coco(&out, split);
        let r = &report[split];
        assert_eq!(
            r["images"].as_u64().unwrap() as usize,
            c["images"].as_array().unwrap().len()
        );
        assert_eq!(
            r["records"], r["images"],
            "{split}: one TFRecord example per image"
        );
        assert_eq!(
            r["annotations"].as_u64().unwrap() as usize,
            c["annotations"].as_array().unwrap().len()
        );
        // Every COCO box is in its image's example, as the same pixels.
        for image in c["images"].as_array().unwrap() {
            let tf = r["boxes"][image["file_name"].as_str().unwrap()]
                .as_array()
                .unwrap();
            let ours: Vec<&Value> = c["annotations"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|a| a["image_id"] == image["id"])
                .collect();
            assert_eq!(tf.len(), ours.len());
            for (t, a) in tf.iter().zip(&ours) {
                let b: Vec<f64> = a["bbox"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                let t: Vec<f64> = t
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                let expected = [
                    b[0],
                    b[1],
                    b[0] + b[2],
                    b[1] + b[3],
                    a["category_id"].as_f64().unwrap(),
                ];
                for k in 0..5 {
                    assert!((t[k] - expected[k]).abs() < 1e-3, "{t:?} vs {expected:?}");
                }
            }
            total += ours.len();
        }
    }
    assert!(
        total > 50 && report["train"]["thymio"].as_u64().unwrap() > 10,
        "{total} boxes"
    );
}

#[test]
fn the_same_spec_gives_the_same_dataset_at_any_thread_count_and_after_a_kill() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = SPEC.replace("frames = 24", "frames = 160");
    let one = make(tmp.path(), &spec, "one", &["--threads", "1"]);
    let two = make(tmp.path(), &spec, "two", &["--threads", "2"]);
    let stored = kill_once_written(
        &[
            "dataset",
            "spec.toml",
            "--out",
            "resumed",
            "--threads",
            "1",
            "--no-progress",
        ],
        tmp.path(),
        &tmp.path().join("resumed/frames"),
        5,
    );
    assert!((5..160).contains(&stored), "{stored} frames when killed");
    let o = vswarm(
        &["dataset", "spec.toml", "--out", "resumed", "--no-progress"],
        tmp.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "a non-empty directory needs --resume"
    );
    let resumed = make(tmp.path(), &spec, "resumed", &["--resume"]);
    for file in [
        "coco/train.json",
        "coco/test.json",
        "tfrecord/train.tfrecord",
        "images/val/000002_raw.png",
        "labels/train/000000_unwarped.txt",
    ] {
        let a = std::fs::read(one.join(file)).ok();
        if a.is_none() {
            continue;
        }
        assert_eq!(a, std::fs::read(two.join(file)).ok(), "{file}: threads");
        assert_eq!(a, std::fs::read(resumed.join(file)).ok(), "{file}: resumed");
    }
    assert_eq!(
        std::fs::read(one.join("coco/train.json")).unwrap(),
        std::fs::read(resumed.join("coco/train.json")).unwrap()
    );
}

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn dataset_eval_gives_pycocotools_ap_for_the_real_detector() {
    let Some(models) = models_for_test(root(), MODEL, "dataset eval") else {
        return;
    };
    if python_with("pycocotools").is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    // Close robots, so that the detector finds some.
    let spec = SPEC
        .replace("frames = 24", "frames = 40")
        .replace("split = [0.6, 0.2, 0.2]", "split = [1, 0, 0]")
        + "[scene]\ndistance_m = [0.3, 1.5]\nrobots = [1, 3]\n";
    let out = make(tmp.path(), &spec, "ds", &[]);
    let model = models.join(MODEL);
    let o = vswarm(
        &[
            "dataset",
            "eval",
            "ds",
            "--split",
            "train",
            "--json",
            "--model",
            model.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert_ok(&o);
    let ours: Value = serde_json::from_slice(&o.stdout).unwrap();
    let script = r#"
import json, contextlib, io
from pycocotools.coco import COCO
from pycocotools.cocoeval import COCOeval
with contextlib.redirect_stdout(io.StringIO()):
    gt = COCO("coco/train.json")
    ids = [i["id"] for i in gt.dataset["images"] if i["variant"] == "unwarped"]
    dets = [d for d in json.load(open("eval/detections.json")) if d["image_id"] in set(ids)]
    dt = gt.loadRes(dets)
    e = COCOeval(gt, dt, "bbox")
    e.params.catIds = [1]
    e.params.imgIds = ids
    e.evaluate(); e.accumulate(); e.summarize()
print(json.dumps({"ap": e.stats[0], "ap50": e.stats[1], "ar_small": e.stats[9], "detections": len(dets)}))
"#;
    let theirs = python(script, &out);
    assert!(theirs["detections"].as_u64().unwrap() > 0);
    let (a, b) = (
        ours["ap50"].as_f64().unwrap(),
        theirs["ap50"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 1e-9, "AP@0.5 ours {a}, pycocotools {b}");
    let (a, b) = (ours["ap"].as_f64().unwrap(), theirs["ap"].as_f64().unwrap());
    assert!((a - b).abs() < 1e-9, "AP ours {a}, pycocotools {b}");
    assert!(a > 0.0, "the detector finds nothing near: {ours}");
    let small = ours["recall_by_size"][1][1].as_f64().unwrap_or(-1.0);
    assert!(
        (small - theirs["ar_small"].as_f64().unwrap()).abs() < 1e-9,
        "{ours} {theirs}"
    );
}

#[test]
fn bad_specs_and_occupied_outputs_are_refused_with_nothing_written() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for (k, (spec, needle)) in [
        ("frames = 0\n", "key `frames` = 0: expected at least 1"),
        ("frames = 5\nlighting = 2\n", "unknown field `lighting`"),
        ("frames = 5\n[scene]\nrobots = [4, 2]\n", "scene.robots"),
    ]
    .iter()
    .enumerate()
    {
        let name = format!("bad{k}.toml");
        std::fs::write(d.join(&name), spec).unwrap();
        let out = format!("out{k}");
        let o = vswarm(&["dataset", &name, "--out", &out], d);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{spec}: {err}");
        assert!(err.contains(&name) && err.contains(needle), "{spec}: {err}");
        assert!(!d.join(&out).exists(), "{spec}: output written");
    }
    std::fs::create_dir(d.join("full")).unwrap();
    std::fs::write(d.join("full/keep.txt"), b"mine").unwrap();
    std::fs::write(d.join("ok.toml"), "frames = 2\n").unwrap();
    let o = vswarm(&["dataset", "ok.toml", "--out", "full"], d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--out full: the directory is not empty"),
        "{err}"
    );
    let left: Vec<_> = std::fs::read_dir(d.join("full"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(left.len(), 1, "{left:?}");
}
