//! Fitting a perception model to a detector: the oracle's true boxes of each rendered frame
//! against the detector's selected boxes, tallied by the features the oracle can compute (box
//! height and aspect, truncation, visible fraction), then turned into a [`FittedPerception`].
//!
//! The same tally of the fitted oracle's own boxes on fresh frames is how the fit is checked
//! ([`check_fit`]).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use vswarm_controller::{DetectionConfig, PixelBox};
use vswarm_detector::{DetectorError, DetectorPool};
use vswarm_physics::Pose2;
use vswarm_render::iou;
use vswarm_sim::{Oracle, OracleBox};
use vswarm_spec::{
    DetectionCell, DetectionTable, FITTED_PERCEPTION_FORMAT, FalsePositiveCause, FalsePositives,
    FittedPerception, HeightBin, Provenance, RobotModel, bin_of, grid,
};

use crate::matching::match_boxes;
use crate::report::{IOU_THRESHOLD, ON_ROBOT_IOU, mostly_distractor};
use crate::stream::{SceneFrame, SceneStream};

/// Lower edges of the height bins, px: about logarithmic from the few-pixel robots at the far
/// wall to robots close enough to fill the frame's height.
pub const HEIGHT_FROM_PX: [f64; 11] = [0.0, 3.0, 4.0, 6.0, 8.0, 11.0, 16.0, 22.0, 32.0, 45.0, 64.0];
/// Lower edges of the width-over-height bins: slivers, narrow, whole robots, wide boxes.
pub const ASPECT_FROM: [f64; 4] = [0.0, 0.5, 0.8, 1.2];
/// Lower edges of the visible-fraction bins: mostly hidden, partly hidden, in full view.
pub const VISIBLE_FROM: [f64; 3] = [0.0, 0.5, 0.95];
/// Boxes a cell's rate counts as much as its height bin's: cells with fewer lean towards it.
const PRIOR_BOXES: f64 = 5.0;
/// Matched detections a height bin needs to have offsets, scores and classes of its own (else
/// those of all bins are used).
const MIN_MATCHED: usize = 20;
/// False-positive boxes kept per cause for the oracle to place.
const KEPT_BOXES: usize = 400;

/// Running counts of a fit.
#[derive(Clone, Debug)]
pub struct FitTally {
    frames: usize,
    /// The bins, without cells.
    table: DetectionTable,
    /// Per cell of [`grid`]: (boxes, found by either class).
    cells: Vec<(usize, usize)>,
    heights: Vec<HeightTally>,
    all_matched: HeightTally,
    duplicate: CauseTally,
    misplaced: CauseTally,
    beyond_walls: CauseTally,
    background: CauseTally,
    matched: usize,
    boxes: usize,
}

#[derive(Clone, Debug, Default)]
struct HeightTally {
    boxes: usize,
    robots_found: usize,
    feet: usize,
    misplaced: usize,
    /// Per matched detection: edge offsets (x in true widths, y in heights), and score.
    offsets: Vec<[f64; 4]>,
    scores: Vec<f64>,
}

#[derive(Clone, Debug, Default)]
struct CauseTally {
    feet: usize,
    scores: Vec<f64>,
    boxes: Vec<[f64; 4]>,
}

fn table() -> DetectionTable {
    DetectionTable {
        height_from_px: HEIGHT_FROM_PX.to_vec(),
        aspect_from: ASPECT_FROM.to_vec(),
        visible_from: VISIBLE_FROM.to_vec(),
        cells: Vec::new(),
    }
}

fn rect(b: &OracleBox) -> [f64; 4] {
    [b.xmin, b.ymin, b.xmax, b.ymax]
}

/// Offsets of `d`'s edges from `truth`'s, x in `truth`'s widths and y in its heights.
fn relative(d: [f64; 4], truth: [f64; 4]) -> [f64; 4] {
    let (w, h) = (
        (truth[2] - truth[0]).max(1e-9),
        (truth[3] - truth[1]).max(1e-9),
    );
    let size = [w, h, w, h];
    [0, 1, 2, 3].map(|k| (d[k] - truth[k]) / size[k])
}

impl Default for FitTally {
    fn default() -> Self {
        let table = table();
        Self {
            frames: 0,
            cells: vec![(0, 0); grid(&table).len()],
            table,
            heights: vec![HeightTally::default(); HEIGHT_FROM_PX.len()],
            all_matched: HeightTally::default(),
            duplicate: CauseTally::default(),
            misplaced: CauseTally::default(),
            beyond_walls: CauseTally::default(),
            background: CauseTally::default(),
            matched: 0,
            boxes: 0,
        }
    }
}

impl FitTally {
    /// Adds one frame: the oracle's true boxes, the selected detections (pixels of a `frame`
    /// sized image) and whether a box lies mostly on people beyond the walls.
    pub fn add_frame(
        &mut self,
        truth: &[OracleBox],
        detections: &[PixelBox],
        frame: [f64; 2],
        beyond_walls: impl Fn([f64; 4]) -> bool,
    ) {
        self.frames += 1;
        self.boxes += truth.len();
        let rects: Vec<[f64; 4]> = truth.iter().map(rect).collect();
        let of_class = |class: u32| -> Vec<(usize, ([f64; 4], f64))> {
            detections
                .iter()
                .enumerate()
                .filter(|(_, d)| (d.class == 0) == (class == 0))
                .map(|(k, d)| (k, ([d.xmin, d.ymin, d.xmax, d.ymax], d.score)))
                .collect()
        };
        // Robots first, as vision-eval matches them; feet boxes then take what is left.
        let mut taken = vec![false; truth.len()];
        let mut matched_detection = vec![false; detections.len()];
        for class in [0, 1] {
            let candidates = of_class(class);
            let free: Vec<usize> = (0..truth.len()).filter(|&t| !taken[t]).collect();
            let free_rects: Vec<[f64; 4]> = free.iter().map(|&t| rects[t]).collect();
            let boxes: Vec<([f64; 4], f64)> = candidates.iter().map(|c| c.1).collect();
            for m in match_boxes(&boxes, &free_rects, IOU_THRESHOLD) {
                let t = free[m.truth];
                let (k, (d, score)) = candidates[m.detection];
                taken[t] = true;
                matched_detection[k] = true;
                self.matched += 1;
                let bin = bin_of(&HEIGHT_FROM_PX, rects[t][3] - rects[t][1]);
                for tally in [&mut self.heights[bin], &mut self.all_matched] {
                    tally.offsets.push(relative(d, rects[t]));
                    tally.scores.push(score);
                    tally.feet += usize::from(class == 1);
                }
                if class == 0 {
                    self.heights[bin].robots_found += 1;
                }
            }
        }
        for (t, b) in truth.iter().enumerate() {
            let (width, height) = (b.xmax - b.xmin, b.ymax - b.ymin);
            let cell =
                &mut self.cells[self
                    .table
                    .index(b.truncated, b.visible_fraction, width, height)];
            cell.0 += 1;
            cell.1 += usize::from(taken[t]);
            self.heights[bin_of(&HEIGHT_FROM_PX, b.ymax - b.ymin)].boxes += 1;
        }
        for (k, d) in detections.iter().enumerate() {
            if matched_detection[k] {
                continue;
            }
            let r = [d.xmin, d.ymin, d.xmax, d.ymax];
            let nearest = rects
                .iter()
                .map(|&t| (iou(r, t), t))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            let (cause, placed) = match nearest {
                Some((v, t)) if v >= IOU_THRESHOLD => (&mut self.duplicate, relative(r, t)),
                _ if beyond_walls(r) => (&mut self.beyond_walls, fractions(r, frame)),
                Some((v, t)) if v >= ON_ROBOT_IOU => {
                    self.heights[bin_of(&HEIGHT_FROM_PX, t[3] - t[1])].misplaced += 1;
                    (&mut self.misplaced, relative(r, t))
                }
                _ => (&mut self.background, fractions(r, frame)),
            };
            cause.feet += usize::from(d.class != 0);
            cause.scores.push(d.score);
            if cause.boxes.len() < KEPT_BOXES {
                cause.boxes.push(placed);
            }
        }
    }

    /// The fitted model, with `provenance`.
    pub fn finish(&self, provenance: Provenance) -> FittedPerception {
        let mut detection = self.table.clone();
        let height_rate: Vec<Option<f64>> = (0..HEIGHT_FROM_PX.len())
            .map(|h| {
                let (n, k) = grid(&detection)
                    .iter()
                    .zip(&self.cells)
                    .filter(|(key, _)| bin_of(&HEIGHT_FROM_PX, key.2) == h)
                    .fold((0, 0), |acc, (_, c)| (acc.0 + c.0, acc.1 + c.1));
                (n > 0).then(|| k as f64 / n as f64)
            })
            .collect();
        let overall = {
            let (n, k) = self
                .cells
                .iter()
                .fold((0, 0), |acc, c| (acc.0 + c.0, acc.1 + c.1));
            if n > 0 { k as f64 / n as f64 } else { 0.0 }
        };
        detection.cells = grid(&detection)
            .iter()
            .zip(&self.cells)
            .map(|(&(truncated, v, h, a), &(n, k))| {
                let prior = height_rate[bin_of(&HEIGHT_FROM_PX, h)].unwrap_or(overall);
                DetectionCell {
                    truncated,
                    visible_from: v,
                    height_from_px: h,
                    aspect_from: a,
                    boxes: n,
                    found: (k as f64 + PRIOR_BOXES * prior) / (n as f64 + PRIOR_BOXES),
                }
            })
            .collect();
        let by_height = HEIGHT_FROM_PX
            .iter()
            .zip(&self.heights)
            .map(|(&from, t)| {
                let source = if t.offsets.len() >= MIN_MATCHED {
                    t
                } else {
                    &self.all_matched
                };
                let (offset_mean, offset_sd) = mean_sd(&source.offsets);
                HeightBin {
                    height_from_px: from,
                    boxes: t.boxes,
                    recall: ratio(t.robots_found, t.boxes),
                    matched: t.offsets.len(),
                    feet: ratio(source.feet, source.offsets.len()),
                    misplaced: ratio(t.misplaced, t.boxes),
                    offset_mean,
                    offset_sd,
                    score_quantiles: deciles(&source.scores),
                }
            })
            .collect();
        let frames = self.frames;
        FittedPerception {
            format: FITTED_PERCEPTION_FORMAT,
            provenance,
            detection,
            by_height,
            false_positives: FalsePositives {
                duplicate: self.duplicate.finish(self.matched),
                misplaced: self.misplaced.finish(self.boxes),
                beyond_walls: self.beyond_walls.finish(frames),
                background: self.background.finish(frames),
            },
        }
    }

    pub fn frames(&self) -> usize {
        self.frames
    }
}

impl CauseTally {
    fn finish(&self, per: usize) -> FalsePositiveCause {
        let count = self.scores.len();
        FalsePositiveCause {
            count,
            rate: if per > 0 {
                count as f64 / per as f64
            } else {
                0.0
            },
            feet: ratio(self.feet, count),
            score_quantiles: deciles(&self.scores),
            boxes: self.boxes.clone(),
        }
    }
}

fn ratio(k: usize, n: usize) -> f64 {
    if n > 0 { k as f64 / n as f64 } else { 0.0 }
}

fn fractions(r: [f64; 4], [w, h]: [f64; 2]) -> [f64; 4] {
    [r[0] / w, r[1] / h, r[2] / w, r[3] / h]
}

fn mean_sd(samples: &[[f64; 4]]) -> ([f64; 4], [f64; 4]) {
    let n = samples.len();
    if n == 0 {
        return ([0.0; 4], [0.0; 4]);
    }
    let mean = [0, 1, 2, 3].map(|k| samples.iter().map(|s| s[k]).sum::<f64>() / n as f64);
    let sd = [0, 1, 2, 3].map(|k| {
        let ss: f64 = samples.iter().map(|s| (s[k] - mean[k]).powi(2)).sum();
        (ss / (n.max(2) - 1) as f64).sqrt()
    });
    (mean, sd)
}

/// Quantiles at 0, 0.1, ..., 1 (linear between order statistics); empty for no samples.
fn deciles(samples: &[f64]) -> Vec<f64> {
    if samples.is_empty() {
        return Vec::new();
    }
    let mut s = samples.to_vec();
    s.sort_by(f64::total_cmp);
    (0..=10)
        .map(|k| {
            let at = k as f64 / 10.0 * (s.len() - 1) as f64;
            let (i, f) = (at.floor() as usize, at.fract());
            let next = s[(i + 1).min(s.len() - 1)];
            s[i] + (next - s[i]) * f
        })
        .collect()
}

/// The oracle of one camera: the robot model with that camera's unwarped projection.
fn camera_oracle(model: &RobotModel, camera: &vswarm_render::RobotCamera) -> Oracle {
    let mut model = model.clone();
    model.camera.unwarped = camera.unwarped.projection;
    Oracle::new(&model)
}

/// The oracle's true boxes of a frame (the camera robot is the first).
fn frame_truth(oracle: &Oracle, frame: &SceneFrame) -> Vec<OracleBox> {
    let poses: Vec<(usize, Pose2)> = frame
        .layout
        .robots
        .iter()
        .enumerate()
        .map(|(k, r)| (k, Pose2::new(r[0], r[1], r[2])))
        .collect();
    oracle.truth(0, &poses)
}

/// The detector a fit or a check runs: the robot model (for the oracle's boxes), the detector
/// pool and the onboard selection of its boxes.
pub struct DetectorSetup<'a> {
    pub model: &'a RobotModel,
    pub pool: &'a DetectorPool,
    pub onboard: &'a DetectionConfig,
}

/// Renders `frames` scenes from `stream` in batches, detects them, and hands each frame with its
/// selected detections to `each`.
fn detect_frames(
    stream: &mut SceneStream,
    setup: &DetectorSetup,
    frames: usize,
    mut each: impl FnMut(&SceneFrame, Vec<PixelBox>),
    mut progress: impl FnMut(usize),
) -> Result<(), DetectorError> {
    let batch = setup.pool.workers().max(1) * 4;
    let mut done = 0;
    while done < frames {
        let batch_frames = stream.next_batch(batch.min(frames - done));
        let unwarped: Vec<_> = batch_frames.iter().map(|f| &f.view.view.unwarped).collect();
        let raw = setup.pool.detect_all(&unwarped)?;
        for (frame, detections) in batch_frames.iter().zip(raw) {
            each(frame, setup.onboard.postprocess(&detections));
        }
        done += batch_frames.len();
        progress(done);
    }
    Ok(())
}

fn frame_size(frame: &SceneFrame) -> [f64; 2] {
    let image = &frame.view.view.unwarped;
    [image.width() as f64, image.height() as f64]
}

/// Renders `frames` scenes from `stream`, detects them, and tallies the detector against the
/// oracle's boxes.
pub fn fit_detector(
    mut stream: SceneStream,
    setup: &DetectorSetup,
    frames: usize,
    progress: impl FnMut(usize),
) -> Result<FitTally, DetectorError> {
    let oracles: Vec<Oracle> = stream
        .cameras()
        .iter()
        .map(|c| camera_oracle(setup.model, c))
        .collect();
    let mut tally = FitTally::default();
    detect_frames(
        &mut stream,
        setup,
        frames,
        |frame, boxes| {
            let truth = frame_truth(&oracles[frame.camera], frame);
            tally.add_frame(&truth, &boxes, frame_size(frame), |r| {
                mostly_distractor(&frame.view.view, r)
            });
        },
        progress,
    )?;
    Ok(tally)
}

/// One height bin of a check: the detector's and the fitted oracle's figures on the same frames.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckBin {
    pub height_from_px: f64,
    pub boxes: usize,
    pub detector_recall: f64,
    pub fitted_recall: f64,
    pub detector_offset_mean: [f64; 4],
    pub fitted_offset_mean: [f64; 4],
}

/// The detector against the oracle driven by a fitted model, on the same fresh frames.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitCheck {
    /// Where the checked model came from.
    pub fitted: Provenance,
    pub frames: usize,
    pub seed: u64,
    pub bins: Vec<CheckBin>,
    /// False positives per frame, detector and fitted oracle.
    pub detector_false_positives_per_frame: f64,
    pub fitted_false_positives_per_frame: f64,
}

impl FitCheck {
    /// The largest recall difference over bins holding at least `min_boxes` true boxes.
    pub fn worst_recall_gap(&self, min_boxes: usize) -> Option<f64> {
        self.bins
            .iter()
            .filter(|b| b.boxes >= min_boxes)
            .map(|b| (b.detector_recall - b.fitted_recall).abs())
            .max_by(f64::total_cmp)
    }
}

/// Renders `frames` fresh scenes, detects them, draws the oracle's detections of the same
/// scenes from `fitted` (seeded by `seed`), and compares the two tallies bin by bin.
pub fn check_fit(
    mut stream: SceneStream,
    setup: &DetectorSetup,
    fitted: &FittedPerception,
    frames: usize,
    seed: u64,
    progress: impl FnMut(usize),
) -> Result<FitCheck, DetectorError> {
    let shared = std::sync::Arc::new(fitted.clone());
    let oracles: Vec<Oracle> = stream
        .cameras()
        .iter()
        .map(|c| camera_oracle(setup.model, c).with_fitted(shared.clone()))
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x05ee_df17);
    let (mut detector, mut oracle) = (FitTally::default(), FitTally::default());
    detect_frames(
        &mut stream,
        setup,
        frames,
        |frame, boxes| {
            let o = &oracles[frame.camera];
            let truth = frame_truth(o, frame);
            let drawn = setup.onboard.postprocess(&o.detections(&truth, &mut rng));
            let beyond = |r| mostly_distractor(&frame.view.view, r);
            detector.add_frame(&truth, &boxes, frame_size(frame), beyond);
            oracle.add_frame(&truth, &drawn, frame_size(frame), beyond);
        },
        progress,
    )?;
    let bins = detector
        .heights
        .iter()
        .zip(&oracle.heights)
        .zip(HEIGHT_FROM_PX)
        .map(|((d, o), from)| CheckBin {
            height_from_px: from,
            boxes: d.boxes,
            detector_recall: ratio(d.robots_found, d.boxes),
            fitted_recall: ratio(o.robots_found, o.boxes),
            detector_offset_mean: mean_sd(&d.offsets).0,
            fitted_offset_mean: mean_sd(&o.offsets).0,
        })
        .collect();
    let false_positives = |t: &FitTally| {
        let n = t.duplicate.scores.len()
            + t.misplaced.scores.len()
            + t.beyond_walls.scores.len()
            + t.background.scores.len();
        ratio(n, t.frames)
    };
    Ok(FitCheck {
        fitted: fitted.provenance.clone(),
        frames: detector.frames(),
        seed,
        bins,
        detector_false_positives_per_frame: false_positives(&detector),
        fitted_false_positives_per_frame: false_positives(&oracle),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deciles_interpolate_between_order_statistics() {
        let q = deciles(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]);
        assert_eq!(q, (0..=10).map(f64::from).collect::<Vec<_>>());
        assert_eq!(deciles(&[0.5]), vec![0.5; 11]);
        assert!(deciles(&[]).is_empty());
    }
}
