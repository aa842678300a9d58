//! Writing a dataset: frames rendered on all cores, each kept as its images and a record file
//! (`frames/NNNNNN.json`, written last), so that an interrupted generation resumes; then the
//! exports and the card from the records.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use vswarm_output::write_atomically;

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ImageEncoder, RgbImage};
use rayon::prelude::*;
use vswarm_render::RobotCamera;
use vswarm_spec::{Arena, RobotModel};

use crate::coco::{coco_file, image_id};
use crate::frames::{FrameRecord, Split, plan_frame, render_frame};
use crate::spec::DatasetSpec;
use crate::{card, tfrecord, yolo};

/// A robot camera that a dataset may look through, with the robot's 1-based number.
pub struct DatasetCamera {
    pub robot: u32,
    pub camera: RobotCamera,
}

/// Where and how a dataset is written.
pub struct Target<'a> {
    pub dir: &'a Path,
    /// The spec file's text, kept as `spec.toml` (and compared on resume).
    pub spec_text: &'a str,
    pub threads: Option<usize>,
}

/// Told about the progress.
pub trait Progress: Sync {
    fn start(&self, total: u64, done: u64);
    fn frame_done(&self);
}

/// How a generation ended.
#[derive(Debug, PartialEq)]
pub enum End {
    Finished { frames: u64 },
    Interrupted { stored: u64, total: u64 },
}

/// Encodes `image` as PNG (fast compression: frames are many and small).
pub fn png_bytes(image: &RgbImage) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Sub)
        .write_image(
            image.as_raw(),
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| e.to_string())?;
    Ok(out)
}

fn record_path(dir: &Path, scene: u64) -> PathBuf {
    dir.join("frames").join(format!("{scene:06}.json"))
}

/// Renders every frame of `spec` not yet in `target.dir` (stopping early when `stop` is raised),
/// then writes the exports and the card.
pub fn generate(
    spec: &DatasetSpec,
    arena: &Arena,
    model: &RobotModel,
    cameras: &[DatasetCamera],
    target: &Target,
    progress: &dyn Progress,
    stop: &AtomicBool,
) -> Result<End, String> {
    let dir = target.dir;
    let usable: Vec<usize> = if spec.cameras.is_empty() {
        (0..cameras.len()).collect()
    } else {
        spec.cameras
            .iter()
            .map(|&n| {
                cameras.iter().position(|c| c.robot == n).ok_or_else(|| {
                    format!(
                        "key `cameras`: robot {n} has no calibration (robots {:?})",
                        cameras.iter().map(|c| c.robot).collect::<Vec<_>>()
                    )
                })
            })
            .collect::<Result<_, _>>()?
    };
    for sub in ["frames", "images/train", "images/val", "images/test"] {
        std::fs::create_dir_all(dir.join(sub))
            .map_err(|e| format!("output directory {}: {e}", dir.display()))?;
    }
    let spec_file = dir.join("spec.toml");
    match std::fs::read_to_string(&spec_file) {
        Ok(previous) if previous != target.spec_text => {
            return Err(format!(
                "{}: the dataset there was made from another spec; use --force to start over",
                dir.display()
            ));
        }
        Ok(_) => {}
        Err(_) => write_atomically(&spec_file, target.spec_text.as_bytes())?,
    }
    let pending: Vec<u64> = (0..spec.frames)
        .filter(|&s| !record_path(dir, s).exists())
        .collect();
    progress.start(spec.frames, spec.frames - pending.len() as u64);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(target.threads.unwrap_or(0))
        .build()
        .map_err(|e| format!("cannot start the worker threads: {e}"))?;
    let first_error: Mutex<Option<String>> = Mutex::new(None);
    pool.install(|| {
        pending.par_iter().for_each(|&scene| {
            if stop.load(Ordering::SeqCst) {
                return;
            }
            let result = (|| {
                let plan = plan_frame(spec, arena, &usable, scene);
                let camera = &cameras[plan.camera];
                let frame = render_frame(spec, &plan, model, &camera.camera, camera.robot);
                for (image, labels) in frame.images.iter().zip(&frame.record.images) {
                    write_atomically(&dir.join("images").join(&labels.file), &png_bytes(image)?)?;
                }
                let json = serde_json::to_vec(&frame.record).expect("records serialise");
                write_atomically(&record_path(dir, scene), &json)
            })();
            match result {
                Ok(()) => progress.frame_done(),
                Err(e) => {
                    first_error.lock().expect("no panics").get_or_insert(e);
                    stop.store(true, Ordering::SeqCst);
                }
            }
        })
    });
    if let Some(e) = first_error.into_inner().expect("no panics") {
        return Err(e);
    }
    let stored = (0..spec.frames)
        .filter(|&s| record_path(dir, s).exists())
        .count() as u64;
    if stored < spec.frames {
        return Ok(End::Interrupted {
            stored,
            total: spec.frames,
        });
    }
    let records = read_records(dir, spec.frames)?;
    export(spec, dir, &records)?;
    Ok(End::Finished {
        frames: spec.frames,
    })
}

/// The records of scenes `0..frames` in `dir`.
pub fn read_records(dir: &Path, frames: u64) -> Result<Vec<FrameRecord>, String> {
    (0..frames)
        .map(|s| {
            let path = record_path(dir, s);
            let text = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            serde_json::from_slice(&text).map_err(|e| format!("{}: {e}", path.display()))
        })
        .collect()
}

/// Writes COCO, YOLO, TFRecord and the card from `records`.
fn export(spec: &DatasetSpec, dir: &Path, records: &[FrameRecord]) -> Result<(), String> {
    let mkdir = |sub: &str| {
        std::fs::create_dir_all(dir.join(sub))
            .map_err(|e| format!("{}: {e}", dir.join(sub).display()))
    };
    for sub in [
        "coco",
        "tfrecord",
        "labels/train",
        "labels/val",
        "labels/test",
    ] {
        mkdir(sub)?;
    }
    for &split in Split::ALL {
        let coco = coco_file(&spec.name, records, split);
        let json = serde_json::to_vec_pretty(&coco).expect("COCO serialises");
        write_atomically(
            &dir.join("coco").join(format!("{}.json", split.name())),
            &json,
        )?;
        let mut tf = Vec::new();
        for record in records.iter().filter(|r| r.split == split) {
            for image in &record.images {
                let stem = image.file.trim_end_matches(".png");
                write_atomically(
                    &dir.join("labels").join(format!("{stem}.txt")),
                    yolo::label_text(image).as_bytes(),
                )?;
                let png_path = dir.join("images").join(&image.file);
                let png =
                    std::fs::read(&png_path).map_err(|e| format!("{}: {e}", png_path.display()))?;
                let example = tfrecord::example(image, image_id(record.scene, image.variant), png);
                tfrecord::append_record(&mut tf, &example);
            }
        }
        write_atomically(
            &dir.join("tfrecord")
                .join(format!("{}.tfrecord", split.name())),
            &tf,
        )?;
    }
    write_atomically(
        &dir.join("tfrecord/label_map.pbtxt"),
        tfrecord::label_map().as_bytes(),
    )?;
    let root = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
    write_atomically(
        &dir.join("data.yaml"),
        yolo::data_yaml(&root.display().to_string()).as_bytes(),
    )?;
    card::write_card(spec, dir, records)
}
