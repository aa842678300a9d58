//! The detector's boxes as the onboard code selects them before drawing the field.
//!
//! Onboard order, per frame: rank by score and keep the 9 highest; keep those scored above the
//! threshold; optionally (`OVERLAP_REMOVAL=1`) remove boxes that overlap others horizontally.
//! Everything after that (the per-box tests and the drawing) is in [`crate::vpf`].

use serde::{Deserialize, Serialize};

/// One raw detection as the SSD detector reports it: a box in normalised image coordinates
/// (`0..1` of the detector's input), a score and a class id (0 = thymio, 1 = feet).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    pub ymin: f64,
    pub xmin: f64,
    pub ymax: f64,
    pub xmax: f64,
    pub score: f64,
    pub class: u32,
}

/// A detection scaled to the unwarped camera frame, in pixels, clipped to the frame on both sides.
///
/// This is the evaluation view of a box (vision-eval, recordings, pictures); the field is drawn
/// from the onboard integer pixels of [`FramePixels`] instead.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PixelBox {
    pub xmin: f64,
    pub ymin: f64,
    pub xmax: f64,
    pub ymax: f64,
    pub score: f64,
    pub class: u32,
}

impl PixelBox {
    /// Width in pixels.
    pub fn width(&self) -> f64 {
        self.xmax - self.xmin
    }

    /// Height in pixels.
    pub fn height(&self) -> f64 {
        self.ymax - self.ymin
    }
}

/// A box's pixel rows and columns as the onboard code computes them: scaled to the frame, the
/// left and top clamped at 0 from below only, the right and bottom at the frame size from above
/// only, then truncated toward zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FramePixels {
    pub ymin: i64,
    pub xmin: i64,
    pub ymax: i64,
    pub xmax: i64,
}

impl FramePixels {
    /// The onboard pixels of `d` in a `width` x `height` frame.
    pub fn of(d: &Detection, width: f64, height: f64) -> Self {
        Self {
            ymin: truncate((d.ymin * height).max(0.0)),
            xmin: truncate((d.xmin * width).max(0.0)),
            ymax: truncate((d.ymax * height).min(height)),
            xmax: truncate((d.xmax * width).min(width)),
        }
    }

    /// Number of whole columns `[xmin, xmax)`; 0 when the right column is not beyond the left.
    pub fn columns(&self) -> i64 {
        (self.xmax - self.xmin).max(0)
    }

    /// Columns shared with `other`.
    pub fn shared_columns(&self, other: &FramePixels) -> i64 {
        (self.xmax.min(other.xmax) - self.xmin.max(other.xmin)).max(0)
    }
}

/// Truncation toward zero as Python's `int()`; NaN becomes 0, infinities saturate.
fn truncate(x: f64) -> i64 {
    x.trunc() as i64
}

/// How the onboard code selects the detector's boxes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectionConfig {
    /// Keep at most this many boxes, the highest scores first (before the threshold).
    pub max_detections: usize,
    /// Keep boxes whose score is strictly above this (0.32 on the final robots, 0.25 in 2022-23).
    pub score_threshold: f64,
    /// Width of the unwarped frame the boxes are scaled to, in pixels.
    pub frame_width: f64,
    /// Height of the unwarped frame the boxes are scaled to, in pixels.
    pub frame_height: f64,
    /// The onboard overlap filter (`OVERLAP_REMOVAL=1`; off by default at revision 232c91d).
    pub overlap_removal: bool,
    /// A pair overlapping by strictly more than this loses its lower-scored box (0.5 onboard).
    pub overlap_threshold: f64,
}

impl Default for DetectionConfig {
    fn default() -> Self {
        Self {
            max_detections: 9,
            score_threshold: 0.32,
            frame_width: 320.0,
            frame_height: 200.0,
            overlap_removal: false,
            overlap_threshold: 0.5,
        }
    }
}

/// The onboard environment variable that switches the overlap filter on.
pub const OVERLAP_REMOVAL_ENV: &str = "OVERLAP_REMOVAL";

impl DetectionConfig {
    /// Applies the onboard environment variables of the selection, looked up through `lookup`
    /// (the robot binary passes `std::env::var`): `OVERLAP_REMOVAL`, an integer, 0 for off and
    /// anything else for on, as the onboard code reads it.
    pub fn apply_onboard_env(
        &mut self,
        lookup: impl Fn(&str) -> Option<String>,
    ) -> Result<(), String> {
        if let Some(text) = lookup(OVERLAP_REMOVAL_ENV) {
            let value: i64 = text.trim().parse().map_err(|_| {
                format!("{OVERLAP_REMOVAL_ENV} = `{text}`: expected an integer (0 off, 1 on)")
            })?;
            self.overlap_removal = value != 0;
        }
        Ok(())
    }

    /// The boxes the onboard code hands to the field, in ranked order (highest score first).
    pub fn select(&self, detections: &[Detection]) -> Vec<Detection> {
        let mut ranked: Vec<Detection> = rank(detections)
            .into_iter()
            .take(self.max_detections)
            .filter(|d| d.score > self.score_threshold)
            .collect();
        if self.overlap_removal {
            let kept = self.overlap_survivors(&ranked);
            let mut k = kept.iter();
            ranked.retain(|_| *k.next().expect("one flag a box"));
        }
        ranked
    }

    /// The selected boxes scaled to the frame and clipped on both sides, for evaluation.
    pub fn postprocess(&self, detections: &[Detection]) -> Vec<PixelBox> {
        self.select(detections)
            .iter()
            .map(|d| self.to_pixels(d))
            .collect()
    }

    /// The onboard integer pixels of `d`.
    pub fn frame_pixels(&self, d: &Detection) -> FramePixels {
        FramePixels::of(d, self.frame_width, self.frame_height)
    }

    fn to_pixels(&self, d: &Detection) -> PixelBox {
        let clip_x = |x: f64| (x * self.frame_width).clamp(0.0, self.frame_width);
        let clip_y = |y: f64| (y * self.frame_height).clamp(0.0, self.frame_height);
        PixelBox {
            xmin: clip_x(d.xmin),
            ymin: clip_y(d.ymin),
            xmax: clip_x(d.xmax),
            ymax: clip_y(d.ymax),
            score: d.score,
            class: d.class,
        }
    }

    /// Which of the `ranked` boxes the onboard overlap filter keeps.
    ///
    /// Each box not yet removed takes a turn as the first of a pair with every other box not yet
    /// removed, in ranked order. The overlap is the shared whole columns over the second box's
    /// columns; above the threshold the lower-scored box goes (the second on equal scores). A box
    /// removed during its own turn finishes that turn.
    fn overlap_survivors(&self, ranked: &[Detection]) -> Vec<bool> {
        let pixels: Vec<FramePixels> = ranked.iter().map(|d| self.frame_pixels(d)).collect();
        let mut kept = vec![true; ranked.len()];
        for first in 0..ranked.len() {
            if !kept[first] {
                continue;
            }
            for second in 0..ranked.len() {
                if second == first || !kept[second] {
                    continue;
                }
                let columns = pixels[second].columns();
                if columns == 0 {
                    continue;
                }
                let shared = pixels[first].shared_columns(&pixels[second]);
                if shared as f64 / columns as f64 > self.overlap_threshold {
                    let loser = if ranked[first].score < ranked[second].score {
                        first
                    } else {
                        second
                    };
                    kept[loser] = false;
                }
            }
        }
        kept
    }
}

/// The detections highest score first; among equal scores the one listed later ranks first (a
/// stable ascending sort reversed, as the robots' numpy 1.20 sorts arrays this short).
pub fn rank(detections: &[Detection]) -> Vec<Detection> {
    let mut order: Vec<usize> = (0..detections.len()).collect();
    order.sort_by(|&a, &b| {
        detections[b]
            .score
            .total_cmp(&detections[a].score)
            .then(b.cmp(&a))
    });
    order.into_iter().map(|i| detections[i]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn det(x0: f64, x1: f64, score: f64) -> Detection {
        Detection {
            ymin: 0.2,
            xmin: x0,
            ymax: 0.8,
            xmax: x1,
            score,
            class: 0,
        }
    }

    fn px(x0: f64, x1: f64, score: f64) -> Detection {
        det(x0 / 320.0, x1 / 320.0, score)
    }

    fn overlap_on() -> DetectionConfig {
        DetectionConfig {
            overlap_removal: true,
            ..DetectionConfig::default()
        }
    }

    fn scores(boxes: &[Detection]) -> Vec<f64> {
        boxes.iter().map(|b| b.score).collect()
    }

    #[test]
    fn keeps_top_nine_then_applies_the_threshold() {
        let mut raw: Vec<Detection> = (0..12)
            .map(|i| {
                det(
                    0.05 * i as f64,
                    0.05 * i as f64 + 0.04,
                    0.3 + 0.05 * i as f64,
                )
            })
            .collect();
        raw.push(det(-0.1, 1.2, 0.2));
        let boxes = DetectionConfig::default().postprocess(&raw);
        assert_eq!(boxes.len(), 9);
        assert!((boxes[0].score - 0.85).abs() < 1e-12);
        assert!((boxes[0].xmin - 0.55 * 320.0).abs() < 1e-9);
        let clipped = DetectionConfig::default().postprocess(&[det(-0.1, 1.2, 0.9)]);
        assert_eq!((clipped[0].xmin, clipped[0].xmax), (0.0, 320.0));

        let one = DetectionConfig {
            max_detections: 1,
            ..DetectionConfig::default()
        };
        assert!(one.select(&[det(0.1, 0.2, 0.32)]).is_empty());
        // The top-1 cut comes first: the 0.33 box is not kept although it passes the threshold.
        assert_eq!(
            scores(&one.select(&[det(0.1, 0.2, 0.33), det(0.5, 0.6, 0.9)])),
            [0.9]
        );
    }

    #[test]
    fn equal_scores_rank_the_later_box_first() {
        let a = px(10.0, 20.0, 0.5);
        let b = px(30.0, 40.0, 0.5);
        assert_eq!(rank(&[a, b]), vec![b, a]);
    }

    #[test]
    fn pixels_are_clamped_on_one_side_and_truncated() {
        let d = Detection {
            ymin: -0.1,
            xmin: -0.5,
            ymax: 1.5,
            xmax: -0.01,
            score: 0.9,
            class: 0,
        };
        let p = FramePixels::of(&d, 320.0, 200.0);
        // xmax = -3.2 is only lowered to 320, then truncated toward zero.
        assert_eq!(
            p,
            FramePixels {
                ymin: 0,
                xmin: 0,
                ymax: 200,
                xmax: -3
            }
        );
        assert_eq!(p.columns(), 0);
        let f = FramePixels::of(&px(100.9, 140.2, 0.9), 320.0, 200.0);
        assert_eq!((f.xmin, f.xmax), (100, 140));
    }

    #[test]
    fn overlap_compares_whole_columns_and_half_is_kept() {
        // 100.9-140.2 and 120.1-160.9 are columns 100-139 and 120-159: 20 of 40 shared, kept.
        let kept = overlap_on().select(&[px(100.9, 140.2, 0.9), px(120.1, 160.9, 0.8)]);
        assert_eq!(kept.len(), 2);
        let kept = overlap_on().select(&[px(100.0, 140.0, 0.9), px(119.0, 160.0, 0.8)]);
        assert_eq!(scores(&kept), [0.9]);
    }

    #[test]
    fn a_wide_low_box_covering_a_narrow_high_one_goes() {
        // 20 columns inside 80: 0.25 one way, 1 the other; the lower-scored wide box goes.
        let kept = overlap_on().select(&[px(110.0, 130.0, 0.9), px(100.0, 180.0, 0.8)]);
        assert_eq!(scores(&kept), [0.9]);
    }

    #[test]
    fn a_box_removed_in_its_own_turn_still_removes() {
        // T 100-119 (0.9), M 105-164 (0.8), L 150-174 (0.7): in M's turn M goes, then L.
        let t = px(100.0, 120.0, 0.9);
        let m = px(105.0, 165.0, 0.8);
        let l = px(150.0, 175.0, 0.7);
        assert_eq!(scores(&overlap_on().select(&[t, m, l])), [0.9]);
        // With T at 100-159 and M at 130-169, T's turn removes M and L stays.
        let t = px(100.0, 160.0, 0.9);
        let m = px(130.0, 170.0, 0.8);
        assert_eq!(scores(&overlap_on().select(&[t, m, l])), [0.9, 0.7]);
    }

    #[test]
    fn the_filter_is_off_by_default_and_switched_by_the_onboard_variable() {
        let boxes = [px(100.0, 140.0, 0.9), px(100.0, 140.0, 0.8)];
        let mut cfg = DetectionConfig::default();
        assert_eq!(cfg.select(&boxes).len(), 2);
        cfg.apply_onboard_env(|k| (k == "OVERLAP_REMOVAL").then(|| "1".into()))
            .unwrap();
        assert_eq!(cfg.select(&boxes).len(), 1);
        cfg.apply_onboard_env(|_| Some("0".into())).unwrap();
        assert!(!cfg.overlap_removal);
        let err = cfg.apply_onboard_env(|_| Some("yes".into())).unwrap_err();
        assert!(
            err.contains("OVERLAP_REMOVAL") && err.contains("yes"),
            "{err}"
        );
    }
}
