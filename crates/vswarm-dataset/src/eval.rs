//! `dataset eval`: the real detector over a dataset's unwarped frames, scored COCO-style (AP@0.5,
//! AP@[.5:.95], recall by box size) and by the robots' distance, with its detections written as a
//! COCO results file so that any COCO tool can score them again.

use std::path::Path;

use serde::Serialize;
use vswarm_detector::DetectorPool;

use crate::coco::CocoFile;
use crate::cocoeval::{AREAS, Detection, GroundTruth, evaluate};
use crate::frames::Split;
use crate::spec::Variant;
use vswarm_output::write_atomically;

/// Distance bands of the report, m.
pub const BANDS_M: [(f64, f64); 4] = [(0.0, 1.0), (1.0, 2.0), (2.0, 4.0), (4.0, f64::INFINITY)];

/// One COCO results entry.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResultEntry {
    pub image_id: u64,
    pub category_id: u32,
    pub bbox: [f64; 4],
    pub score: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BandRecall {
    pub from_m: f64,
    pub to_m: f64,
    /// Share of the band's (non-ignored) robots found at IoU 0.5.
    pub recall: Option<f64>,
    pub count: usize,
}

/// What `dataset eval` reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DatasetEval {
    pub splits: Vec<String>,
    pub images: usize,
    /// Class `thymio`, area "all", up to 100 detections an image.
    pub ap50: Option<f64>,
    pub ap: Option<f64>,
    /// Recall averaged over IoU 0.5:0.95 per COCO area range (all, small, medium, large).
    pub recall_by_size: Vec<(String, Option<f64>)>,
    pub recall_by_distance: Vec<BandRecall>,
    /// Class `feet`, AP@0.5.
    pub feet_ap50: Option<f64>,
    pub detections_file: String,
}

fn read_coco(dir: &Path, split: Split) -> Result<CocoFile, String> {
    let path = dir.join("coco").join(format!("{}.json", split.name()));
    let text = std::fs::read(&path).map_err(|e| {
        format!(
            "{}: {e} (is {} a dataset written by `vswarm-twin dataset`?)",
            path.display(),
            dir.display()
        )
    })?;
    serde_json::from_slice(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs the detector of `pool` on the unwarped frames of `splits` of the dataset in `dir`, keeps
/// every detection it returns (up to its 10, any score), writes them to
/// `dir/eval/detections.json` and scores them.
pub fn eval_dataset(
    dir: &Path,
    splits: &[Split],
    pool: &DetectorPool,
    mut progress: impl FnMut(usize, usize),
) -> Result<DatasetEval, String> {
    let mut images = Vec::new();
    let mut gts = Vec::new();
    for &split in splits {
        let coco = read_coco(dir, split)?;
        let unwarped: Vec<_> = coco
            .images
            .iter()
            .filter(|i| i.variant == Variant::Unwarped)
            .cloned()
            .collect();
        let ids: std::collections::HashSet<u64> = unwarped.iter().map(|i| i.id).collect();
        gts.extend(
            coco.annotations
                .iter()
                .filter(|a| ids.contains(&a.image_id))
                .cloned(),
        );
        images.extend(unwarped);
    }
    if images.is_empty() {
        return Err(format!(
            "{}: no unwarped images in {:?}; the detector reads unwarped frames",
            dir.display(),
            splits.iter().map(|s| s.name()).collect::<Vec<_>>()
        ));
    }
    images.sort_by_key(|i| i.id);
    let batch = pool.workers().max(1) * 4;
    let mut results = Vec::new();
    for (done, chunk) in images.chunks(batch).enumerate() {
        let frames = chunk
            .iter()
            .map(|i| {
                let path = dir.join("images").join(&i.file_name);
                image::open(&path)
                    .map(|im| im.to_rgb8())
                    .map_err(|e| format!("{}: {e}", path.display()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let refs: Vec<&image::RgbImage> = frames.iter().collect();
        let detections = pool.detect_all(&refs).map_err(|e| e.to_string())?;
        for (image, dets) in chunk.iter().zip(detections) {
            let (w, h) = (f64::from(image.width), f64::from(image.height));
            for d in dets {
                if d.class > 1 {
                    continue;
                }
                let x0 = (d.xmin * w).clamp(0.0, w);
                let y0 = (d.ymin * h).clamp(0.0, h);
                let x1 = (d.xmax * w).clamp(0.0, w);
                let y1 = (d.ymax * h).clamp(0.0, h);
                results.push(ResultEntry {
                    image_id: image.id,
                    category_id: d.class + 1,
                    bbox: [x0, y0, x1 - x0, y1 - y0],
                    score: d.score,
                });
            }
        }
        progress(((done + 1) * batch).min(images.len()), images.len());
    }
    std::fs::create_dir_all(dir.join("eval")).map_err(|e| format!("{}: {e}", dir.display()))?;
    let detections_file = dir.join("eval/detections.json");
    write_atomically(
        &detections_file,
        &serde_json::to_vec(&results).expect("results serialise"),
    )?;

    let truth: Vec<GroundTruth> = gts
        .iter()
        .map(|a| GroundTruth {
            id: a.id,
            image: a.image_id,
            category: a.category_id,
            bbox: a.bbox,
            area: a.area,
            crowd: a.iscrowd != 0,
        })
        .collect();
    let dets: Vec<Detection> = results
        .iter()
        .map(|r| Detection {
            image: r.image_id,
            category: r.category_id,
            bbox: r.bbox,
            score: r.score,
        })
        .collect();
    let ids: Vec<u64> = images.iter().map(|i| i.id).collect();
    let robots = evaluate(&ids, &truth, &dets, 1);
    let found_robots: std::collections::HashSet<u64> =
        robots.matched_at_half.iter().copied().collect();
    let feet = evaluate(&ids, &truth, &dets, 2);
    let recall_by_distance = BANDS_M
        .iter()
        .map(|&(from, to)| {
            let band: Vec<&crate::coco::CocoAnnotation> = gts
                .iter()
                .filter(|a| a.category_id == 1 && a.iscrowd == 0)
                .filter(|a| a.distance_m.is_some_and(|d| d >= from && d < to))
                .collect();
            let found = band.iter().filter(|a| found_robots.contains(&a.id)).count();
            BandRecall {
                from_m: from,
                to_m: to,
                recall: (!band.is_empty()).then(|| found as f64 / band.len() as f64),
                count: band.len(),
            }
        })
        .collect();
    Ok(DatasetEval {
        splits: splits.iter().map(|s| s.name().to_string()).collect(),
        images: images.len(),
        ap50: robots.ap50,
        ap: robots.ap,
        recall_by_size: AREAS
            .iter()
            .zip(&robots.recall_by_area)
            .map(|((name, _, _), r)| (name.to_string(), *r))
            .collect(),
        recall_by_distance,
        feet_ap50: feet.ap50,
        detections_file: detections_file.display().to_string(),
    })
}
