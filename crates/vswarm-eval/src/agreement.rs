//! How far two detector runtimes agree on rendered frames: per frame, whether the detections above
//! the onboard threshold are the same set (one-to-one, same class, IoU >= 0.5), and for the
//! detections they share, how much scores and boxes move.

use serde::Serialize;
use vswarm_controller::{DetectionConfig, PixelBox};
use vswarm_detector::{DetectorError, DetectorPool};
use vswarm_render::{Look, RobotCamera, Scene};
use vswarm_spec::Arena;

use crate::matching::match_boxes;
use crate::stream::SceneStream;

/// Overlap at which two runtimes' boxes are the same detection.
pub const AGREEMENT_IOU: f64 = 0.5;

/// The comparison of runtime `a` against runtime `b`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AgreementReport {
    pub a: String,
    pub b: String,
    pub frames: usize,
    pub seed: u64,
    pub score_threshold: f64,
    pub iou_threshold: f64,
    /// Frames in which both runtimes give the same set of detections.
    pub frames_agreeing: usize,
    /// `frames_agreeing / frames`.
    pub agreement: f64,
    pub detections_a: usize,
    pub detections_b: usize,
    /// Detections both give (same class, IoU >= `iou_threshold`).
    pub matched: usize,
    /// Pairs that overlap as much but carry different classes.
    pub class_flips: usize,
    /// Mean |score a - score b| over the matched detections.
    pub mean_score_difference: Option<f64>,
    /// Largest move of a box side between the runtimes, over the matched detections, px.
    pub max_box_shift_px: Option<f64>,
}

/// What two runtimes' detections in one frame have in common.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameAgreement {
    pub same_set: bool,
    pub matched: usize,
    pub class_flips: usize,
    pub score_differences: Vec<f64>,
    pub max_box_shift_px: f64,
}

/// Compares two frames' detections (already post-processed).
pub fn compare_frame(a: &[PixelBox], b: &[PixelBox]) -> FrameAgreement {
    let corners = |p: &PixelBox| [p.xmin, p.ymin, p.xmax, p.ymax];
    let mut out = FrameAgreement::default();
    let (mut used_a, mut used_b) = (vec![false; a.len()], vec![false; b.len()]);
    let mut classes: Vec<u32> = a.iter().chain(b).map(|p| p.class).collect();
    classes.sort_unstable();
    classes.dedup();
    for class in classes {
        let ia: Vec<usize> = (0..a.len()).filter(|&i| a[i].class == class).collect();
        let ib: Vec<usize> = (0..b.len()).filter(|&i| b[i].class == class).collect();
        let dets: Vec<([f64; 4], f64)> = ia.iter().map(|&i| (corners(&a[i]), a[i].score)).collect();
        let truth: Vec<[f64; 4]> = ib.iter().map(|&i| corners(&b[i])).collect();
        for m in match_boxes(&dets, &truth, AGREEMENT_IOU) {
            let (pa, pb) = (&a[ia[m.detection]], &b[ib[m.truth]]);
            used_a[ia[m.detection]] = true;
            used_b[ib[m.truth]] = true;
            out.matched += 1;
            out.score_differences.push((pa.score - pb.score).abs());
            let shift = corners(pa)
                .iter()
                .zip(corners(pb))
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            out.max_box_shift_px = out.max_box_shift_px.max(shift);
        }
    }
    let rest_a: Vec<usize> = (0..a.len()).filter(|&i| !used_a[i]).collect();
    let rest_b: Vec<usize> = (0..b.len()).filter(|&i| !used_b[i]).collect();
    let dets: Vec<([f64; 4], f64)> = rest_a
        .iter()
        .map(|&i| (corners(&a[i]), a[i].score))
        .collect();
    let truth: Vec<[f64; 4]> = rest_b.iter().map(|&i| corners(&b[i])).collect();
    out.class_flips = match_boxes(&dets, &truth, AGREEMENT_IOU).len();
    out.same_set = out.matched == a.len() && out.matched == b.len();
    out
}

/// Renders `frames` random scenes (seeded by `seed`), detects each with both pools, and compares
/// their post-processed detections. `progress` is told how many frames are done.
#[allow(clippy::too_many_arguments)]
pub fn agreement(
    arena: &Arena,
    scene: &Scene,
    cameras: &[RobotCamera],
    look: &Look,
    a: &DetectorPool,
    b: &DetectorPool,
    onboard: &DetectionConfig,
    frames: usize,
    seed: u64,
    mut progress: impl FnMut(usize),
) -> Result<AgreementReport, DetectorError> {
    let mut stream = SceneStream::new(arena, scene, cameras, look, seed);
    let batch = a.workers().max(b.workers()).max(1) * 4;
    let mut per_frame = Vec::with_capacity(frames);
    let (mut detections_a, mut detections_b) = (0, 0);
    while per_frame.len() < frames {
        let batch = stream.next_batch(batch.min(frames - per_frame.len()));
        let unwarped: Vec<_> = batch.iter().map(|f| &f.view.view.unwarped).collect();
        let raw_a = a.detect_all(&unwarped)?;
        let raw_b = b.detect_all(&unwarped)?;
        for (da, db) in raw_a.iter().zip(&raw_b) {
            let (pa, pb) = (onboard.postprocess(da), onboard.postprocess(db));
            detections_a += pa.len();
            detections_b += pb.len();
            per_frame.push(compare_frame(&pa, &pb));
        }
        progress(per_frame.len());
    }
    let differences: Vec<f64> = per_frame
        .iter()
        .flat_map(|f| f.score_differences.iter().copied())
        .collect();
    let matched: usize = per_frame.iter().map(|f| f.matched).sum();
    let frames_agreeing = per_frame.iter().filter(|f| f.same_set).count();
    Ok(AgreementReport {
        a: a.options().to_string(),
        b: b.options().to_string(),
        frames: per_frame.len(),
        seed,
        score_threshold: onboard.score_threshold,
        iou_threshold: AGREEMENT_IOU,
        frames_agreeing,
        agreement: frames_agreeing as f64 / per_frame.len().max(1) as f64,
        detections_a,
        detections_b,
        matched,
        class_flips: per_frame.iter().map(|f| f.class_flips).sum(),
        mean_score_difference: (!differences.is_empty())
            .then(|| differences.iter().sum::<f64>() / differences.len() as f64),
        max_box_shift_px: (matched > 0).then(|| {
            per_frame
                .iter()
                .map(|f| f.max_box_shift_px)
                .fold(0.0, f64::max)
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pb(x: f64, score: f64, class: u32) -> PixelBox {
        PixelBox {
            xmin: x,
            ymin: 50.0,
            xmax: x + 40.0,
            ymax: 90.0,
            score,
            class,
        }
    }

    #[test]
    fn the_same_boxes_agree_and_a_missing_or_reclassed_one_does_not() {
        let a = [pb(10.0, 0.9, 0), pb(100.0, 0.5, 0)];
        let same = [pb(12.0, 0.8, 0), pb(100.0, 0.55, 0)];
        let f = compare_frame(&a, &same);
        assert!(f.same_set);
        assert_eq!(f.matched, 2);
        assert_eq!(f.max_box_shift_px, 2.0);
        assert!((f.score_differences[0] - 0.1).abs() < 1e-12);

        let missing = compare_frame(&a, &same[..1]);
        assert!(!missing.same_set);
        assert_eq!(missing.matched, 1);

        let flipped = compare_frame(&a, &[pb(10.0, 0.9, 0), pb(100.0, 0.5, 1)]);
        assert!(!flipped.same_set);
        assert_eq!((flipped.matched, flipped.class_flips), (1, 1));

        let apart = compare_frame(&a[..1], &[pb(40.0, 0.9, 0)]);
        assert!(!apart.same_set, "IoU 0.2 is another detection");
        assert!(compare_frame(&[], &[]).same_set);
    }
}
