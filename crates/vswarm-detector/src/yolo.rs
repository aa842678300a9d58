//! Detectors trained with Ultralytics YOLO and exported to TFLite (`yolo export format=tflite`),
//! such as one trained on the twin's frames (datasets/train.md): the frame prepared as Ultralytics
//! prepares it (letterboxed into the square input with grey 114, RGB, scaled to 0-1, float32,
//! channels last or first as the export has them), the
//! output decoded either as the raw head ([1, 4 + classes, anchors]: centre, size, then each
//! class's score) with class-wise non-maximum suppression, or as the head exported with
//! `nms=True` ([1, slots, 6]: corners, score, class). Boxes come out normalised to the frame, as
//! the SSD detector's do.

use image::RgbImage;
use vswarm_controller::Detection;

use crate::preprocess::resize_bilinear;

/// Ultralytics' padding grey.
const PAD: u8 = 114;

/// Scores below this are not candidates (Ultralytics' `conf` floor for evaluation); the onboard
/// threshold applies later.
const CANDIDATE_SCORE: f32 = 0.001;

/// Ultralytics' IoU threshold of its non-maximum suppression at prediction.
const NMS_IOU: f64 = 0.7;

/// Ultralytics' most detections per image.
const MAX_DETECTIONS: usize = 300;

/// Where a YOLO model's input keeps its colour channels: last ([1, S, S, 3], onnx2tf's exports)
/// or first ([1, 3, S, S], as in PyTorch; Ultralytics' LiteRT exports through litert-torch).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channels {
    Last,
    First,
}

impl Channels {
    /// The layout and the side S of an input of shape `dims`, if it is a square RGB image.
    pub fn of(dims: &[usize]) -> Option<(Self, u32)> {
        match dims {
            [1, h, w, 3] if h == w => Some((Self::Last, *h as u32)),
            [1, 3, h, w] if h == w => Some((Self::First, *h as u32)),
            _ => None,
        }
    }
}

/// How a YOLO model's one output is laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum YoloHead {
    /// [1, 4 + classes, anchors]: cx, cy, w, h, then one score per class, per anchor.
    Raw { classes: usize, anchors: usize },
    /// [1, slots, 6]: x1, y1, x2, y2, score, class per slot (suppression done in the model).
    Suppressed { slots: usize },
}

impl YoloHead {
    /// The head a single output of shape `dims` is, if it is one.
    pub fn of(dims: &[usize]) -> Option<Self> {
        match dims {
            [1, slots, 6] if *slots > 6 => Some(Self::Suppressed { slots: *slots }),
            [1, rows, anchors] if *rows > 4 && anchors > rows => Some(Self::Raw {
                classes: rows - 4,
                anchors: *anchors,
            }),
            _ => None,
        }
    }
}

/// Where a frame sits in the model's square input: scaled by `scale` (never up, as Ultralytics'
/// letterbox with `scaleup` keeps a 320 x 200 frame at 1 in a 320 input) and centred.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Letterbox {
    size: u32,
    frame: (u32, u32),
    scaled: (u32, u32),
    pad: (u32, u32),
}

impl Letterbox {
    /// The letterbox of a `width x height` frame in a `size x size` input.
    pub fn new(size: u32, width: u32, height: u32) -> Self {
        let scale = (size as f64 / width as f64).min(size as f64 / height as f64);
        let scaled = (
            ((width as f64 * scale).round() as u32).min(size),
            ((height as f64 * scale).round() as u32).min(size),
        );
        // Ultralytics splits odd padding with round(d - 0.1) before and round(d + 0.1) after.
        let before = |total: u32| ((total as f64 / 2.0) - 0.1).round() as u32;
        Self {
            size,
            frame: (width, height),
            scaled,
            pad: (before(size - scaled.0), before(size - scaled.1)),
        }
    }

    /// The model's input: float32 RGB in 0-1, native byte order, `size x size` pixels of 3
    /// channels laid out as `channels` says.
    pub fn input(&self, frame: &RgbImage, channels: Channels) -> Vec<u8> {
        let scaled = if (frame.width(), frame.height()) == self.scaled {
            frame.clone()
        } else {
            resize_bilinear(frame, self.scaled.0, self.scaled.1)
        };
        let n = self.size as usize;
        let mut values = vec![0.0f32; n * n * 3];
        for y in 0..self.size {
            for x in 0..self.size {
                let (sx, sy) = (x.wrapping_sub(self.pad.0), y.wrapping_sub(self.pad.1));
                let pixel = if sx < self.scaled.0 && sy < self.scaled.1 {
                    scaled.get_pixel(sx, sy).0
                } else {
                    [PAD; 3]
                };
                let at = y as usize * n + x as usize;
                for (c, v) in pixel.into_iter().enumerate() {
                    let i = match channels {
                        Channels::Last => 3 * at + c,
                        Channels::First => c * n * n + at,
                    };
                    values[i] = f32::from(v) / 255.0;
                }
            }
        }
        values.iter().flat_map(|v| v.to_ne_bytes()).collect()
    }

    /// A point of the input, in input pixels, normalised to the frame (clamped to it).
    fn frame_point(&self, x: f64, y: f64) -> (f64, f64) {
        let fx = (x - self.pad.0 as f64) / self.scaled.0 as f64;
        let fy = (y - self.pad.1 as f64) / self.scaled.1 as f64;
        (fx.clamp(0.0, 1.0), fy.clamp(0.0, 1.0))
    }

    /// A box of the input (corners, in input pixels) as a detection on the frame.
    fn detection(&self, corners: [f64; 4], score: f32, class: u32) -> Detection {
        let (xmin, ymin) = self.frame_point(corners[0], corners[1]);
        let (xmax, ymax) = self.frame_point(corners[2], corners[3]);
        Detection {
            ymin,
            xmin,
            ymax,
            xmax,
            score: score as f64,
            class,
        }
    }
}

/// Intersection over union of two corner boxes.
fn iou(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let w = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let h = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let inter = w * h;
    let area = |r: &[f64; 4]| (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0);
    let union = area(a) + area(b) - inter;
    if union > 0.0 { inter / union } else { 0.0 }
}

/// Input pixels per unit of the head's coordinates, as Ultralytics' LiteRT backend reads them:
/// the raw head's are normalised to the input in every TFLite export; the suppressed head's are
/// normalised by onnx2tf (channels last) and left in pixels by litert-torch (channels first).
fn unit(head: YoloHead, channels: Channels, size: u32) -> f64 {
    match (head, channels) {
        (YoloHead::Suppressed { .. }, Channels::First) => 1.0,
        _ => size as f64,
    }
}

/// The detections of the model's output `values` (laid out as `head`, from an input with its
/// `channels`), best first.
pub fn decode(
    head: YoloHead,
    channels: Channels,
    values: &[f32],
    letterbox: &Letterbox,
) -> Vec<Detection> {
    let unit = unit(head, channels, letterbox.size);
    match head {
        YoloHead::Raw { classes, anchors } => {
            let at = |row: usize, anchor: usize| values[row * anchors + anchor];
            let mut candidates: Vec<([f64; 4], f32, u32)> = Vec::new();
            for a in 0..anchors {
                let (class, score) = (0..classes)
                    .map(|c| (c, at(4 + c, a)))
                    .fold((0, f32::MIN), |best, c| if c.1 > best.1 { c } else { best });
                if score < CANDIDATE_SCORE {
                    continue;
                }
                let (cx, cy) = (at(0, a) as f64 * unit, at(1, a) as f64 * unit);
                let (w, h) = (at(2, a) as f64 * unit, at(3, a) as f64 * unit);
                let corners = [cx - w / 2.0, cy - h / 2.0, cx + w / 2.0, cy + h / 2.0];
                candidates.push((corners, score, class as u32));
            }
            suppress(candidates)
                .into_iter()
                .map(|(corners, score, class)| letterbox.detection(corners, score, class))
                .collect()
        }
        YoloHead::Suppressed { slots } => {
            let mut out: Vec<Detection> = (0..slots)
                .map(|s| &values[6 * s..6 * s + 6])
                .filter(|v| v[4] >= CANDIDATE_SCORE)
                .map(|v| {
                    let corners = [0, 1, 2, 3].map(|i| v[i] as f64 * unit);
                    letterbox.detection(corners, v[4], v[5].round().max(0.0) as u32)
                })
                .collect();
            out.sort_by(|a, b| b.score.total_cmp(&a.score));
            out
        }
    }
}

/// Class-wise non-maximum suppression (a box suppresses lower-scored boxes of its class that
/// overlap it by more than [`NMS_IOU`]), best first, at most [`MAX_DETECTIONS`]. Ties in score
/// keep the anchors' order, so the result does not depend on the sort's implementation.
fn suppress(mut candidates: Vec<([f64; 4], f32, u32)>) -> Vec<([f64; 4], f32, u32)> {
    candidates.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut kept: Vec<([f64; 4], f32, u32)> = Vec::new();
    for c in candidates {
        if kept.len() == MAX_DETECTIONS {
            break;
        }
        if kept
            .iter()
            .all(|k| k.2 != c.2 || iou(&k.0, &c.0) <= NMS_IOU)
        {
            kept.push(c);
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heads_are_told_by_shape() {
        assert_eq!(
            YoloHead::of(&[1, 6, 2100]),
            Some(YoloHead::Raw {
                classes: 2,
                anchors: 2100
            })
        );
        assert_eq!(
            YoloHead::of(&[1, 300, 6]),
            Some(YoloHead::Suppressed { slots: 300 })
        );
        assert_eq!(YoloHead::of(&[1, 10, 4]), None);
        assert_eq!(YoloHead::of(&[1, 10]), None);
    }

    #[test]
    fn a_320_by_200_frame_is_padded_60_rows_above_and_below_unscaled() {
        let lb = Letterbox::new(320, 320, 200);
        assert_eq!((lb.scaled, lb.pad), ((320, 200), (0, 60)));
        let frame = RgbImage::from_pixel(320, 200, image::Rgb([255, 0, 51]));
        let input = lb.input(&frame, Channels::Last);
        assert_eq!(input.len(), 320 * 320 * 3 * 4);
        let value = |x: usize, y: usize, c: usize| {
            let i = 4 * (3 * (y * 320 + x) + c);
            f32::from_ne_bytes(input[i..i + 4].try_into().unwrap())
        };
        assert_eq!(value(5, 59, 0), 114.0 / 255.0);
        assert_eq!((value(5, 60, 0), value(5, 60, 2)), (1.0, 0.2));
        assert_eq!(value(5, 260, 1), 114.0 / 255.0);
        // Channels first: the blue plane starts after two planes of 320 x 320.
        let planar = lb.input(&frame, Channels::First);
        let blue = |x: usize, y: usize| {
            let i = 4 * (2 * 320 * 320 + y * 320 + x);
            f32::from_ne_bytes(planar[i..i + 4].try_into().unwrap())
        };
        assert_eq!((blue(5, 60), blue(5, 59)), (0.2, 114.0 / 255.0));
        assert_eq!(
            Channels::of(&[1, 3, 160, 160]),
            Some((Channels::First, 160))
        );
        assert_eq!(Channels::of(&[1, 320, 320, 3]), Some((Channels::Last, 320)));
        assert_eq!(Channels::of(&[1, 3, 160, 120]), None);
        // The input's centre row 160 is the frame's row 100: half-way down.
        assert_eq!(lb.frame_point(160.0, 160.0), (0.5, 0.5));
        assert_eq!(lb.frame_point(0.0, 10.0), (0.0, 0.0));
    }

    #[test]
    fn raw_heads_decode_to_frame_boxes_and_overlaps_of_a_class_are_suppressed() {
        let anchors = 8;
        let mut v = vec![0.0f32; 6 * anchors];
        let mut set = |a: usize, b: [f32; 6]| {
            for (row, x) in b.into_iter().enumerate() {
                v[row * anchors + a] = x;
            }
        };
        // Normalised centre, size; thymio score, feet score.
        set(0, [0.5, 0.5, 0.25, 0.125, 0.9, 0.0]);
        set(1, [0.505, 0.5, 0.25, 0.125, 0.8, 0.0]); // overlaps anchor 0: suppressed
        set(2, [0.505, 0.5, 0.25, 0.125, 0.0, 0.7]); // same place, other class: kept
        set(3, [0.1, 0.18, 0.05, 0.05, 0.3, 0.0]);
        let lb = Letterbox::new(320, 320, 200);
        let d = decode(
            YoloHead::Raw {
                classes: 2,
                anchors,
            },
            Channels::First,
            &v,
            &lb,
        );
        assert_eq!(d.len(), 3, "{d:?}");
        assert_eq!((d[0].class, d[1].class, d[2].class), (0, 1, 0));
        // Anchor 0: x 120-200 of 320; y 140-180 of the input, 80-120 of the frame's 200.
        let b = &d[0];
        assert!(
            (b.xmin - 0.375).abs() < 1e-9 && (b.xmax - 0.625).abs() < 1e-9,
            "{b:?}"
        );
        assert!(
            (b.ymin - 0.4).abs() < 1e-9 && (b.ymax - 0.6).abs() < 1e-9,
            "{b:?}"
        );
        // Anchor 3 reaches into the top padding (y 49.6-65.6 of 320): clamped to the frame's edge.
        assert!(d[2].ymin == 0.0 && d[2].ymax > 0.0, "{:?}", d[2]);
    }

    #[test]
    fn suppressed_heads_are_read_as_they_are_best_first() {
        let mut v = vec![0.0f32; 6 * 8];
        v[..6].copy_from_slice(&[0.25, 0.25, 0.5, 0.5, 0.4, 1.0]);
        v[6..12].copy_from_slice(&[0.0, 0.1875, 0.5, 0.8125, 0.95, 0.0]);
        let lb = Letterbox::new(320, 320, 200);
        let d = decode(YoloHead::Suppressed { slots: 8 }, Channels::Last, &v, &lb);
        assert_eq!(d.len(), 2);
        assert_eq!((d[0].class, d[1].class), (0, 1));
        assert!((d[0].ymin - 0.0).abs() < 1e-9 && (d[0].ymax - 1.0).abs() < 1e-9);
        // litert-torch's suppressed head is in input pixels: the same box at 320 times the value.
        let pixels: Vec<f32> = v
            .chunks(6)
            .flat_map(|s| {
                [
                    s[0] * 320.0,
                    s[1] * 320.0,
                    s[2] * 320.0,
                    s[3] * 320.0,
                    s[4],
                    s[5],
                ]
            })
            .collect();
        let p = decode(
            YoloHead::Suppressed { slots: 8 },
            Channels::First,
            &pixels,
            &lb,
        );
        assert_eq!(p, d);
    }
}
