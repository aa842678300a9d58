//! Rendering the scenes, detecting, matching, and adding up the figures.

use serde::Serialize;
use vswarm_controller::{DetectionConfig, PixelBox};
use vswarm_detector::{DetectorError, DetectorPool};
use vswarm_render::{Instance, LabelledView, Look, RobotCamera, Scene};
use vswarm_spec::Arena;

use crate::matching::match_boxes;
use crate::stream::SceneStream;

/// IoU at which a detection counts as finding a robot.
pub const IOU_THRESHOLD: f64 = 0.5;
/// Distance bands of the report, m (the last is open).
pub const BANDS_M: [(f64, f64); 4] = [(0.0, 1.0), (1.0, 2.0), (2.0, 4.0), (4.0, f64::INFINITY)];
/// Range of the realism target's recall of robots in full view, m.
pub const NEAR_M: f64 = 2.0;
/// Share of its unoccluded pixels a robot untouched by the frame's edge shows to count as in
/// full view (neither other robots, the walls nor people hide more of it).
pub const FULL_VIEW_FRACTION: f64 = 0.95;
/// True boxes with fewer visible pixels are not counted (too small for anyone to label).
pub const MIN_TRUTH_PIXELS: usize = 4;
/// IoU with a true box from which an unmatched detection counts as a poorly placed box on that
/// robot rather than one on the background.
pub const ON_ROBOT_IOU: f64 = 0.1;

/// Counts behind precision, recall and IoU.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Tally {
    pub true_positives: usize,
    pub false_positives: usize,
    pub false_negatives: usize,
    pub iou_sum: f64,
}

impl Tally {
    pub fn precision(&self) -> Option<f64> {
        let n = self.true_positives + self.false_positives;
        (n > 0).then(|| self.true_positives as f64 / n as f64)
    }
    pub fn recall(&self) -> Option<f64> {
        let n = self.true_positives + self.false_negatives;
        (n > 0).then(|| self.true_positives as f64 / n as f64)
    }
    pub fn mean_iou(&self) -> Option<f64> {
        (self.true_positives > 0).then(|| self.iou_sum / self.true_positives as f64)
    }
}

/// Unmatched robot detections by what they lie on, counted in this order.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FalsePositiveCauses {
    /// A second box on a robot another detection already found (IoU >= 0.5 with it).
    pub duplicate: usize,
    /// Mostly on people beyond the walls.
    pub beyond_walls: usize,
    /// On a robot in full view (IoU from [`ON_ROBOT_IOU`] up to 0.5 with its true box).
    pub misplaced_on_robot_in_full_view: usize,
    /// On a robot cut by the frame's edge or partly hidden.
    pub misplaced_on_robot_partly_seen: usize,
    /// On no robot: floor, walls, the room.
    pub background: usize,
}

impl FalsePositiveCauses {
    /// Counts one unmatched detection: `nearest` is its best IoU with a true box and whether
    /// that robot is in full view; `distractor` whether it lies mostly on people beyond the walls.
    fn count(&mut self, nearest: Option<(f64, bool)>, distractor: bool) {
        let cause = match nearest {
            Some((v, _)) if v >= IOU_THRESHOLD => &mut self.duplicate,
            _ if distractor => &mut self.beyond_walls,
            Some((v, true)) if v >= ON_ROBOT_IOU => &mut self.misplaced_on_robot_in_full_view,
            Some((v, false)) if v >= ON_ROBOT_IOU => &mut self.misplaced_on_robot_partly_seen,
            _ => &mut self.background,
        };
        *cause += 1;
    }

    fn add(&mut self, other: &Self) {
        self.duplicate += other.duplicate;
        self.beyond_walls += other.beyond_walls;
        self.misplaced_on_robot_in_full_view += other.misplaced_on_robot_in_full_view;
        self.misplaced_on_robot_partly_seen += other.misplaced_on_robot_partly_seen;
        self.background += other.background;
    }
}

/// The figures of one distance band or truncation class.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BandReport {
    pub from_m: f64,
    /// `null` for the open last band.
    pub to_m: Option<f64>,
    pub precision: Option<f64>,
    pub recall: Option<f64>,
    pub mean_iou: Option<f64>,
    /// True robot boxes in the band.
    pub count: usize,
}

/// The whole evaluation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EvalReport {
    pub scenes: usize,
    pub seed: u64,
    pub precision: Option<f64>,
    pub recall: Option<f64>,
    pub mean_iou: Option<f64>,
    pub bands: Vec<BandReport>,
    /// Robots cut by the frame's edge, and the others.
    pub truncated: BandReport,
    pub untruncated: BandReport,
    /// Robots in full view (untruncated, at least [`FULL_VIEW_FRACTION`] of them visible)
    /// closer than [`NEAR_M`]: the realism target's figure.
    pub whole_within_2m: BandReport,
    /// False positives lying mostly on people beyond the walls (`false_positive_causes`'s
    /// `beyond_walls`), per frame.
    pub false_positives_beyond_walls_per_frame: f64,
    /// Detections of the second class (feet), per frame.
    pub feet_detections_per_frame: f64,
    pub false_positive_causes: FalsePositiveCauses,
    pub totals: Tally,
}

fn band(from: f64, to: f64, t: &Tally) -> BandReport {
    BandReport {
        from_m: from,
        to_m: to.is_finite().then_some(to),
        precision: t.precision(),
        recall: t.recall(),
        mean_iou: t.mean_iou(),
        count: t.true_positives + t.false_negatives,
    }
}

/// One frame's detections and truth, reduced to what the report needs.
struct FrameOutcome {
    bands: [Tally; 4],
    truncated: Tally,
    untruncated: Tally,
    whole_near: Tally,
    total: Tally,
    feet: usize,
    causes: FalsePositiveCauses,
}

/// Renders `scenes` random scenes (seeded by `seed`), detects with `pool` through the onboard
/// post-processing `onboard`, and scores robot detections against the truth. `progress` is told
/// how many scenes are done.
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    arena: &Arena,
    scene: &Scene,
    cameras: &[RobotCamera],
    look: &Look,
    pool: &DetectorPool,
    onboard: &DetectionConfig,
    scenes: usize,
    seed: u64,
    mut progress: impl FnMut(usize),
) -> Result<EvalReport, DetectorError> {
    let mut stream = SceneStream::new(arena, scene, cameras, look, seed);
    let batch = pool.workers().max(1) * 4;
    let mut outcomes = Vec::with_capacity(scenes);
    while outcomes.len() < scenes {
        let frames = stream.next_batch(batch.min(scenes - outcomes.len()));
        let unwarped: Vec<_> = frames.iter().map(|f| &f.view.view.unwarped).collect();
        let raw = pool.detect_all(&unwarped)?;
        for (frame, detections) in frames.iter().zip(raw) {
            let boxes = onboard.postprocess(&detections);
            outcomes.push(score_frame(&frame.view, &boxes, &frame.layout.robots));
        }
        progress(outcomes.len());
    }
    let mut bands = [Tally::default(); 4];
    let (mut truncated, mut untruncated, mut whole_near, mut total) = Default::default();
    let mut feet = 0;
    let mut causes = FalsePositiveCauses::default();
    for o in &outcomes {
        causes.add(&o.causes);
        for (b, t) in bands.iter_mut().zip(&o.bands) {
            add(b, t);
        }
        add(&mut truncated, &o.truncated);
        add(&mut untruncated, &o.untruncated);
        add(&mut whole_near, &o.whole_near);
        add(&mut total, &o.total);
        feet += o.feet;
    }
    let frames = outcomes.len().max(1) as f64;
    Ok(EvalReport {
        scenes: outcomes.len(),
        seed,
        precision: total.precision(),
        recall: total.recall(),
        mean_iou: total.mean_iou(),
        bands: BANDS_M
            .iter()
            .zip(&bands)
            .map(|(&(from, to), t)| band(from, to, t))
            .collect(),
        truncated: band(0.0, f64::INFINITY, &truncated),
        untruncated: band(0.0, f64::INFINITY, &untruncated),
        whole_within_2m: band(0.0, NEAR_M, &whole_near),
        false_positives_beyond_walls_per_frame: causes.beyond_walls as f64 / frames,
        feet_detections_per_frame: feet as f64 / frames,
        false_positive_causes: causes,
        totals: total,
    })
}

fn add(a: &mut Tally, b: &Tally) {
    a.true_positives += b.true_positives;
    a.false_positives += b.false_positives;
    a.false_negatives += b.false_negatives;
    a.iou_sum += b.iou_sum;
}

/// Scores one frame: robot detections (class 0) against the visible robots' true boxes.
/// An unmatched detection counts against the band of the true box it overlaps most (if any).
/// A robot counts in full view when it is untruncated and shows [`FULL_VIEW_FRACTION`] of
/// itself.
fn score_frame(
    labelled: &LabelledView,
    boxes: &[PixelBox],
    robots: &[vswarm_render::FloorPose],
) -> FrameOutcome {
    let view = &labelled.view;
    let camera = robots[0];
    let shown = |code: u16| {
        labelled
            .coverage
            .iter()
            .find(|c| c.0 == code)
            .map_or(0.0, |&(_, seen, whole)| seen as f64 / whole.max(1) as f64)
    };
    // (box, distance, not in full view)
    let truth: Vec<_> = view
        .boxes
        .iter()
        .filter_map(|b| match b.instance {
            Instance::Robot(r) if b.pixels >= MIN_TRUTH_PIXELS => {
                let d = (robots[r][0] - camera[0]).hypot(robots[r][1] - camera[1]);
                let hidden = shown(b.instance.code()) < FULL_VIEW_FRACTION;
                Some(([b.xmin, b.ymin, b.xmax, b.ymax], d, b.truncated, hidden))
            }
            _ => None,
        })
        .collect();
    let robot_boxes: Vec<([f64; 4], f64)> = boxes
        .iter()
        .filter(|b| b.class == 0)
        .map(|b| ([b.xmin, b.ymin, b.xmax, b.ymax], b.score))
        .collect();
    let feet = boxes.iter().filter(|b| b.class == 1).count();
    let truth_boxes: Vec<[f64; 4]> = truth.iter().map(|t| t.0).collect();
    let in_full_view = |k: usize| !truth[k].2 && !truth[k].3;
    let matches = match_boxes(&robot_boxes, &truth_boxes, IOU_THRESHOLD);
    let band_of = |d: f64| {
        BANDS_M
            .iter()
            .position(|&(a, b)| d >= a && d < b)
            .unwrap_or(3)
    };
    let mut o = FrameOutcome {
        bands: [Tally::default(); 4],
        truncated: Tally::default(),
        untruncated: Tally::default(),
        whole_near: Tally::default(),
        total: Tally::default(),
        feet,
        causes: FalsePositiveCauses::default(),
    };
    let mut found = vec![false; truth.len()];
    for m in &matches {
        found[m.truth] = true;
        let (_, d, cut, _) = truth[m.truth];
        if in_full_view(m.truth) && d < NEAR_M {
            o.whole_near.true_positives += 1;
            o.whole_near.iou_sum += m.iou;
        }
        for t in [
            &mut o.bands[band_of(d)],
            if cut {
                &mut o.truncated
            } else {
                &mut o.untruncated
            },
            &mut o.total,
        ] {
            t.true_positives += 1;
            t.iou_sum += m.iou;
        }
    }
    for (k, &(_, d, cut, _)) in truth.iter().enumerate() {
        if !found[k] {
            o.bands[band_of(d)].false_negatives += 1;
            o.whole_near.false_negatives += usize::from(in_full_view(k) && d < NEAR_M);
            if cut {
                &mut o.truncated
            } else {
                &mut o.untruncated
            }
            .false_negatives += 1;
            o.total.false_negatives += 1;
        }
    }
    let matched: Vec<usize> = matches.iter().map(|m| m.detection).collect();
    for (k, (b, _)) in robot_boxes.iter().enumerate() {
        if matched.contains(&k) {
            continue;
        }
        o.total.false_positives += 1;
        let nearest = truth
            .iter()
            .enumerate()
            .map(|(k, t)| (crate::matching::iou(*b, t.0), t.1, t.2, k))
            .filter(|x| x.0 > 0.0)
            .max_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((_, d, cut, k)) = nearest {
            o.bands[band_of(d)].false_positives += 1;
            o.whole_near.false_positives += usize::from(in_full_view(k) && d < NEAR_M);
            if cut {
                &mut o.truncated
            } else {
                &mut o.untruncated
            }
            .false_positives += 1;
        }
        let distractor = mostly_distractor(view, *b);
        o.causes
            .count(nearest.map(|(v, _, _, k)| (v, in_full_view(k))), distractor);
    }
    o
}

/// Whether more than half of a box's labelled pixels belong to people beyond the walls.
pub(crate) fn mostly_distractor(view: &vswarm_render::View, b: [f64; 4]) -> bool {
    let w = view.unwarped.width() as usize;
    let h = view.unwarped.height() as usize;
    let (x0, x1) = (b[0].max(0.0) as usize, (b[2].ceil() as usize).min(w));
    let (y0, y1) = (b[1].max(0.0) as usize, (b[3].ceil() as usize).min(h));
    let (mut feet, mut robots) = (0usize, 0usize);
    for y in y0..y1 {
        for x in x0..x1 {
            match Instance::from_code(view.instances[y * w + x]) {
                Instance::Feet(_) => feet += 1,
                Instance::Robot(_) => robots += 1,
                Instance::Background => {}
            }
        }
    }
    feet > robots && feet > 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn false_positives_are_sorted_in_order_of_cause() {
        let mut c = FalsePositiveCauses::default();
        c.count(Some((0.6, false)), true);
        c.count(Some((0.3, true)), true);
        c.count(Some((0.3, true)), false);
        c.count(Some((0.3, false)), false);
        c.count(Some((0.05, true)), false);
        c.count(None, false);
        let expected = FalsePositiveCauses {
            duplicate: 1,
            beyond_walls: 1,
            misplaced_on_robot_in_full_view: 1,
            misplaced_on_robot_partly_seen: 1,
            background: 2,
        };
        assert_eq!(c, expected);
    }
}
