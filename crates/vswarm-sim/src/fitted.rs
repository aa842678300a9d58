//! The oracle's detections drawn from a perception model fitted to the real detector: each true
//! box found with its cell's probability, its edges offset and its score drawn as fitted, and
//! false positives added by cause.

use rand::Rng;
use rand_distr::{Distribution, Poisson, StandardNormal};
use vswarm_camera::FrameCamera;
use vswarm_controller::Detection;
use vswarm_render::iou;
use vswarm_spec::{FalsePositiveCause, FittedPerception};

use crate::truth_box::OracleBox;

/// Draws of the offsets before a found box falls back to its true box: the fit only saw found
/// boxes overlapping their robot by the IoU threshold, so draws below it are redrawn.
const OFFSET_DRAWS: usize = 16;

/// A detection of the fitted model, in pixels, before it is normalised.
struct PixelDetection {
    rect: [f64; 4],
    score: f64,
    feet: bool,
}

/// The detector's output for the true boxes `truth` of one frame, drawn from `fitted` with `rng`.
pub fn draw_fitted(
    fitted: &FittedPerception,
    truth: &[OracleBox],
    camera: &FrameCamera,
    rng: &mut impl Rng,
) -> Vec<Detection> {
    let (w, h) = (camera.width as f64, camera.height as f64);
    let threshold = fitted.provenance.iou_threshold;
    let fp = &fitted.false_positives;
    let mut out: Vec<PixelDetection> = Vec::new();
    for b in truth {
        let rect = [b.xmin, b.ymin, b.xmax, b.ymax];
        let (width, height) = (b.xmax - b.xmin, b.ymax - b.ymin);
        let cell = fitted.cell(b.truncated, b.visible_fraction, width, height);
        if rng.random::<f64>() < cell.found {
            let bin = &fitted.by_height[fitted.height_bin(height)];
            let found = offset_box(rect, bin.offset_mean, bin.offset_sd, [w, h], threshold, rng);
            out.push(PixelDetection {
                rect: found,
                score: quantile_draw(&bin.score_quantiles, rng),
                feet: rng.random::<f64>() < bin.feet,
            });
            if rng.random::<f64>() < fp.duplicate.rate {
                out.push(placed_on(&fp.duplicate, rect, [w, h], rng));
            }
        }
        let misplaced = fitted.by_height[fitted.height_bin(height)].misplaced;
        if rng.random::<f64>() < misplaced {
            out.push(placed_on(&fp.misplaced, rect, [w, h], rng));
        }
    }
    for cause in [&fp.beyond_walls, &fp.background] {
        for _ in 0..poisson(cause.rate, rng) {
            out.push(placed_in_frame(cause, [w, h], rng));
        }
    }
    out.into_iter()
        .map(|d| Detection {
            xmin: d.rect[0] / w,
            ymin: d.rect[1] / h,
            xmax: d.rect[2] / w,
            ymax: d.rect[3] / h,
            score: d.score,
            class: u32::from(d.feet),
        })
        .collect()
}

/// `truth` with each edge moved by a normal draw in units of its size (x in its width, y in its
/// height), clipped to the frame; redrawn while it overlaps `truth` by less than `threshold`.
fn offset_box(
    truth: [f64; 4],
    mean: [f64; 4],
    sd: [f64; 4],
    frame: [f64; 2],
    threshold: f64,
    rng: &mut impl Rng,
) -> [f64; 4] {
    let size = box_size(truth);
    for _ in 0..OFFSET_DRAWS {
        let mut edges = [0.0; 4];
        for k in 0..4 {
            let noise: f64 = StandardNormal.sample(rng);
            edges[k] = truth[k] + (mean[k] + sd[k] * noise) * size[k];
        }
        let rect = clipped(edges, frame);
        if iou(rect, truth) >= threshold {
            return rect;
        }
    }
    truth
}

/// A false positive of `cause` on the robot whose true box is `truth`.
fn placed_on(
    cause: &FalsePositiveCause,
    truth: [f64; 4],
    frame: [f64; 2],
    rng: &mut impl Rng,
) -> PixelDetection {
    let offsets = cause.boxes[rng.random_range(0..cause.boxes.len())];
    let size = box_size(truth);
    let edges = [0, 1, 2, 3].map(|k| truth[k] + offsets[k] * size[k]);
    PixelDetection {
        rect: clipped(edges, frame),
        score: quantile_draw(&cause.score_quantiles, rng),
        feet: rng.random::<f64>() < cause.feet,
    }
}

/// A false positive of `cause` somewhere in the frame, at one of the fit's places.
fn placed_in_frame(
    cause: &FalsePositiveCause,
    frame: [f64; 2],
    rng: &mut impl Rng,
) -> PixelDetection {
    let f = cause.boxes[rng.random_range(0..cause.boxes.len())];
    PixelDetection {
        rect: clipped(
            [
                f[0] * frame[0],
                f[1] * frame[1],
                f[2] * frame[0],
                f[3] * frame[1],
            ],
            frame,
        ),
        score: quantile_draw(&cause.score_quantiles, rng),
        feet: rng.random::<f64>() < cause.feet,
    }
}

/// The unit of each edge's offset: the box's width for x edges, its height for y edges.
pub(crate) fn box_size(b: [f64; 4]) -> [f64; 4] {
    let (w, h) = (b[2] - b[0], b[3] - b[1]);
    [w, h, w, h]
}

/// Edges put in order and kept in the frame.
fn clipped(e: [f64; 4], [w, h]: [f64; 2]) -> [f64; 4] {
    [
        e[0].min(e[2]).clamp(0.0, w),
        e[1].min(e[3]).clamp(0.0, h),
        e[0].max(e[2]).clamp(0.0, w),
        e[1].max(e[3]).clamp(0.0, h),
    ]
}

/// A draw from the distribution whose quantiles at 0, 0.1, ..., 1 are `q`, linear between them.
fn quantile_draw(q: &[f64], rng: &mut impl Rng) -> f64 {
    let u = rng.random::<f64>() * (q.len() - 1) as f64;
    let k = (u as usize).min(q.len() - 2);
    q[k] + (q[k + 1] - q[k]) * (u - k as f64)
}

fn poisson(rate: f64, rng: &mut impl Rng) -> usize {
    if rate <= 0.0 {
        return 0;
    }
    Poisson::new(rate).map_or(0, |p| p.sample(rng) as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn quantile_draws_stay_between_the_extremes_and_follow_the_median() {
        let q = [0.4, 0.5, 0.55, 0.6, 0.62, 0.65, 0.7, 0.72, 0.75, 0.8, 0.9];
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let draws: Vec<f64> = (0..20_000).map(|_| quantile_draw(&q, &mut rng)).collect();
        assert!(draws.iter().all(|&s| (0.4..=0.9).contains(&s)));
        let below = draws.iter().filter(|&&s| s < 0.65).count() as f64 / draws.len() as f64;
        assert!((below - 0.5).abs() < 0.02, "{below}");
    }

    #[test]
    fn offset_boxes_overlap_their_robot_by_the_threshold() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let truth = [100.0, 80.0, 106.0, 88.0];
        for _ in 0..1000 {
            let b = offset_box(
                truth,
                [-0.1, 0.2, 0.1, 0.0],
                [0.3; 4],
                [320.0, 200.0],
                0.5,
                &mut rng,
            );
            assert!(iou(b, truth) >= 0.5, "{b:?}");
        }
    }
}
