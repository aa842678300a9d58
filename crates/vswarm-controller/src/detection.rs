//! The detector's boxes as the onboard code post-processes them.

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

/// A detection scaled to the unwarped camera frame, in pixels, clipped to the frame.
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

/// How the onboard code filters the detector's output.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectionConfig {
    /// Keep at most this many boxes, the highest scores first.
    pub max_detections: usize,
    /// Keep boxes whose score is strictly above this (0.32 on the final robots, 0.25 in 2022-23).
    pub score_threshold: f64,
    /// Width of the unwarped frame the boxes are scaled to, in pixels.
    pub frame_width: f64,
    /// Height of the unwarped frame the boxes are scaled to, in pixels.
    pub frame_height: f64,
    /// Optional filter (off onboard by default): drop a box that overlaps a higher-scored box by more
    /// than half of its own width horizontally.
    pub drop_horizontal_overlaps: bool,
    /// Optional filter (off onboard by default): drop boxes narrower than this many pixels
    /// (the onboard option uses 3); 0 disables it.
    pub min_width_px: f64,
}

impl Default for DetectionConfig {
    fn default() -> Self {
        Self {
            max_detections: 9,
            score_threshold: 0.32,
            frame_width: 320.0,
            frame_height: 200.0,
            drop_horizontal_overlaps: false,
            min_width_px: 0.0,
        }
    }
}

impl DetectionConfig {
    /// Sorts by score, keeps the top boxes above the threshold, scales them to the frame and clips.
    pub fn postprocess(&self, detections: &[Detection]) -> Vec<PixelBox> {
        let mut sorted: Vec<&Detection> = detections.iter().collect();
        sorted.sort_by(|a, b| b.score.total_cmp(&a.score));
        let mut boxes: Vec<PixelBox> = sorted
            .into_iter()
            .take(self.max_detections)
            .filter(|d| d.score > self.score_threshold)
            .map(|d| self.to_pixels(d))
            .collect();
        if self.min_width_px > 0.0 {
            boxes.retain(|b| b.width() >= self.min_width_px);
        }
        if self.drop_horizontal_overlaps {
            boxes = drop_horizontal_overlaps(boxes);
        }
        boxes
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
}

/// Keeps boxes in score order, dropping any whose horizontal overlap with an already kept box
/// exceeds half its own width.
fn drop_horizontal_overlaps(boxes: Vec<PixelBox>) -> Vec<PixelBox> {
    let mut kept: Vec<PixelBox> = Vec::with_capacity(boxes.len());
    for b in boxes {
        let overlapped = kept.iter().any(|k| {
            let overlap = b.xmax.min(k.xmax) - b.xmin.max(k.xmin);
            overlap > 0.5 * b.width()
        });
        if !overlapped {
            kept.push(b);
        }
    }
    kept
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

    #[test]
    fn keeps_top_nine_above_threshold_scaled_and_clipped() {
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
        assert!(boxes.windows(2).all(|w| w[0].score >= w[1].score));
        assert!((boxes[0].score - 0.85).abs() < 1e-12);
        assert!((boxes[0].xmin - 0.55 * 320.0).abs() < 1e-9);
        assert!((boxes[0].ymax - 0.8 * 200.0).abs() < 1e-9);

        let clipped = DetectionConfig::default().postprocess(&[det(-0.1, 1.2, 0.9)]);
        assert_eq!((clipped[0].xmin, clipped[0].xmax), (0.0, 320.0));
    }

    #[test]
    fn threshold_is_strict_and_applied_after_top_k() {
        let cfg = DetectionConfig {
            max_detections: 1,
            ..DetectionConfig::default()
        };
        assert!(cfg.postprocess(&[det(0.1, 0.2, 0.32)]).is_empty());
        let boxes = cfg.postprocess(&[det(0.1, 0.2, 0.33), det(0.5, 0.6, 0.9)]);
        assert_eq!(boxes.len(), 1);
        assert_eq!(boxes[0].score, 0.9);
    }

    #[test]
    fn optional_filters_drop_narrow_and_overlapping_boxes() {
        let cfg = DetectionConfig {
            drop_horizontal_overlaps: true,
            min_width_px: 3.0,
            ..DetectionConfig::default()
        };
        let raw = [
            det(0.10, 0.20, 0.9),
            det(0.12, 0.21, 0.8),  // overlaps the first by 8 of its 9.6 px
            det(0.50, 0.505, 0.7), // 1.6 px wide
            det(0.18, 0.30, 0.6),  // overlaps the first by 6.4 of 38.4 px: kept
        ];
        let boxes = cfg.postprocess(&raw);
        let scores: Vec<f64> = boxes.iter().map(|b| b.score).collect();
        assert_eq!(scores, vec![0.9, 0.6]);
    }
}
