//! The dataset card, `README.md`: counts by split and class, ignored and truncated boxes, box
//! size and distance histograms (PNG under `card/`), the spec and its seed.

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;

use crate::frames::{CLASSES, FrameRecord, Split};
use crate::spec::{DatasetSpec, Variant};
use vswarm_output::write_atomically;

/// Writes `README.md` and `card/*.png` into `dir`.
pub fn write_card(spec: &DatasetSpec, dir: &Path, records: &[FrameRecord]) -> Result<(), String> {
    std::fs::create_dir_all(dir.join("card")).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut md = String::new();
    let _ = writeln!(md, "# {}\n", spec.name);
    let _ = writeln!(
        md,
        "Synthetic camera frames of the vswarm twin (320 x 200, PNG) with exact labels from the \
         renderer's instance buffer: the robots' detector classes `thymio` and `feet` (people \
         beyond the arena's walls). Seed {}; {} scenes; variants: {}.\n",
        spec.seed,
        records.len(),
        spec.variants
            .iter()
            .map(|v| v.name())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        md,
        "Layout: `images/{{split}}/` frames, `coco/{{split}}.json` (COCO; ignored boxes as \
         `iscrowd: 1`), `labels/{{split}}/` and `data.yaml` (YOLO; ignored boxes left out), \
         `tfrecord/{{split}}.tfrecord` with `label_map.pbtxt` (TensorFlow object detection API), \
         `frames/` (one record per scene), `spec.toml`.\n"
    );
    let _ = writeln!(
        md,
        "| split | scenes | images | thymio boxes | feet boxes | ignored | truncated |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|");
    for &split in Split::ALL {
        let scenes: Vec<&FrameRecord> = records.iter().filter(|r| r.split == split).collect();
        let images: Vec<_> = scenes.iter().flat_map(|r| &r.images).collect();
        let objects: Vec<_> = images.iter().flat_map(|i| &i.objects).collect();
        let count = |f: &dyn Fn(&&crate::frames::ObjectLabel) -> bool| {
            objects.iter().filter(|o| f(o)).count()
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} |",
            split.name(),
            scenes.len(),
            images.len(),
            count(&|o| o.class == 0),
            count(&|o| o.class == 1),
            count(&|o| o.ignore),
            count(&|o| o.truncated)
        );
    }
    let unwarped_robots: Vec<&crate::frames::ObjectLabel> = records
        .iter()
        .flat_map(|r| &r.images)
        .filter(|i| i.variant == Variant::Unwarped)
        .flat_map(|i| &i.objects)
        .filter(|o| o.class == 0)
        .collect();
    let heights: Vec<f64> = unwarped_robots.iter().map(|o| o.bbox[3]).collect();
    let distances: Vec<f64> = unwarped_robots
        .iter()
        .filter_map(|o| o.distance_m)
        .collect();
    histogram(
        &dir.join("card/box_heights.png"),
        "thymio box heights in the unwarped frames (px)",
        &heights,
        0.0,
        200.0,
        25,
    )?;
    histogram(
        &dir.join("card/distances.png"),
        "distance of labelled robots from the camera (m)",
        &distances,
        0.0,
        8.0,
        32,
    )?;
    let _ = writeln!(
        md,
        "\n![box heights](card/box_heights.png)\n\n![distances](card/distances.png)\n"
    );
    let _ = writeln!(md, "Classes: {}.\n", CLASSES.join(", "));
    let spec_toml = toml::to_string(spec).map_err(|e| e.to_string())?;
    let _ = writeln!(md, "## Spec\n\n```toml\n{spec_toml}```");
    write_atomically(&dir.join("README.md"), md.as_bytes())
}

fn histogram(
    path: &Path,
    title: &str,
    values: &[f64],
    lo: f64,
    hi: f64,
    bins: usize,
) -> Result<(), String> {
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0u32; bins];
    for &v in values {
        let k = (((v - lo) / width).floor().max(0.0) as usize).min(bins - 1);
        counts[k] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(0).max(1);
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(path, (640, 360)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(lo..hi, 0u32..top + top / 10 + 1)?;
        chart.configure_mesh().y_desc("boxes").draw()?;
        chart.draw_series(counts.iter().enumerate().map(|(k, &c)| {
            let x0 = lo + k as f64 * width;
            Rectangle::new([(x0, 0), (x0 + width * 0.9, c)], BLUE.mix(0.7).filled())
        }))?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| format!("{}: {e}", path.display()))
}
