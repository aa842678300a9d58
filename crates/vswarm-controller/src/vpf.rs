//! Boxes in the camera frame to the robot's binary visual projection field (VPF).
//!
//! Onboard, the selected boxes are drawn into a mask of the frame's 200 rows whose columns are the
//! 320 image columns padded by 200 on each side. All of it is integer arithmetic on the truncated
//! pixels of [`FramePixels`]: a box cut by the image's left or right edge is first widened
//! outward by `height - width` ("robots are cubes"), and a box is drawn only if it is then wider
//! than 5 px. One pixel is cropped at every border and the column-wise maximum is the field: 718
//! samples spread over a *virtual* field of view of 8.5 rad, wider than the lens.

use std::ops::Range;

use serde::{Deserialize, Serialize};

use crate::detection::{Detection, FramePixels};
use crate::vision::Axis;

/// Geometry of the projection from boxes to the field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VpfConfig {
    /// Image width in pixels.
    pub image_width: usize,
    /// Image height in pixels (mask rows).
    pub image_height: usize,
    /// Columns of padding on each side of the image.
    pub padding: usize,
    /// A box whose left column is at most this is an edge box widened to the left; else one whose
    /// right column is at least `image_width - edge_margin_px` is widened to the right.
    pub edge_margin_px: i64,
    /// Boxes whose widened width is not above this many pixels are not drawn.
    pub min_width_px: i64,
    /// Class id drawn into the field (0 = thymio).
    pub target_class: u32,
    /// Boxes scored above this are not drawn (1.0 onboard).
    pub max_score: f64,
    /// The angle spanned by the field's samples, in radians (8.5 on the real robots).
    pub virtual_fov_rad: f64,
}

impl Default for VpfConfig {
    fn default() -> Self {
        Self {
            image_width: 320,
            image_height: 200,
            padding: 200,
            edge_margin_px: 2,
            min_width_px: 5,
            target_class: 0,
            max_score: 1.0,
            virtual_fov_rad: 8.5,
        }
    }
}

impl VpfConfig {
    /// Columns of the padded mask.
    pub fn mask_width(&self) -> usize {
        self.image_width + 2 * self.padding
    }

    /// Samples of the field: the mask less one column at each border (718 by default).
    pub fn field_len(&self) -> usize {
        self.mask_width().saturating_sub(2)
    }

    /// The field's angles: `linspace(-F/2, F/2, field_len)`; negative angles are the image's left.
    pub fn axis(&self) -> Axis {
        let half = self.virtual_fov_rad / 2.0;
        Axis::linspace(-half, half, self.field_len())
    }

    /// The mask columns `[start, end)` of a box after edge widening, in padded coordinates, or
    /// `None` if the box is not drawn (wrong class, score above the maximum, too narrow).
    pub fn mask_columns(&self, d: &Detection, p: &FramePixels) -> Option<(i64, i64)> {
        if d.class != self.target_class || d.score > self.max_score {
            return None;
        }
        let pad = self.padding as i64;
        let (mut left, mut right) = (p.xmin + pad, p.xmax + pad);
        let extension = (p.ymax - p.ymin) - (p.xmax - p.xmin);
        if p.xmin <= self.edge_margin_px {
            left -= extension;
        } else if p.xmax >= self.image_width as i64 - self.edge_margin_px {
            right += extension;
        }
        (right - left > self.min_width_px).then_some((left, right))
    }

    /// Draws the selected boxes (with their onboard pixels) into `field`, which is cleared first
    /// and must have [`field_len`](Self::field_len) samples.
    pub fn draw_into(&self, boxes: &[(Detection, FramePixels)], field: &mut [bool]) {
        assert_eq!(field.len(), self.field_len(), "field of the wrong length");
        field.fill(false);
        let rows = self.image_height as i64;
        let columns = self.mask_width() as i64;
        for (d, p) in boxes {
            let Some((left, right)) = self.mask_columns(d, p) else {
                continue;
            };
            let row_span = numpy_slice(p.ymin, p.ymax, rows);
            // The field keeps mask rows 1..rows-1 and columns 1..columns-1.
            let kept_rows = row_span.start.max(1)..row_span.end.min(rows as usize - 1);
            if kept_rows.is_empty() {
                continue;
            }
            let col_span = numpy_slice(left, right, columns);
            let kept_cols = col_span.start.max(1)..col_span.end.min(columns as usize - 1);
            for column in kept_cols {
                field[column - 1] = true;
            }
        }
        let n = field.len();
        if n >= 2 {
            if !field[0] && field[1] {
                field[0] = true;
            }
            if !field[n - 1] && field[n - 2] {
                field[n - 1] = true;
            }
        }
    }
}

/// A field as half-open runs `[start, end)` of set samples, ascending (how recordings, the lockstep
/// protocol and the reference vectors write fields).
pub fn set_runs(field: &[bool]) -> Vec<[usize; 2]> {
    let mut runs = Vec::new();
    let mut start = None;
    for (i, &set) in field.iter().enumerate() {
        match (set, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                runs.push([s, i]);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        runs.push([s, field.len()]);
    }
    runs
}

/// The indices `a[start:end]` selects of an array of `len` elements: negative ends count from the
/// far end, and both are then limited to `0..=len`.
fn numpy_slice(start: i64, end: i64, len: i64) -> Range<usize> {
    let bound = |i: i64| if i < 0 { (i + len).max(0) } else { i.min(len) } as usize;
    let (s, e) = (bound(start), bound(end));
    s..e.max(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box in pixels of the 320 x 200 frame, scored 0.9, class 0.
    fn pbox(xmin: f64, xmax: f64, ymin: f64, ymax: f64) -> Detection {
        Detection {
            xmin: xmin / 320.0,
            xmax: xmax / 320.0,
            ymin: ymin / 200.0,
            ymax: ymax / 200.0,
            score: 0.9,
            class: 0,
        }
    }

    fn field(cfg: &VpfConfig, boxes: &[Detection]) -> Vec<bool> {
        let with_pixels: Vec<(Detection, FramePixels)> = boxes
            .iter()
            .map(|d| (*d, FramePixels::of(d, 320.0, 200.0)))
            .collect();
        let mut field = vec![false; cfg.field_len()];
        cfg.draw_into(&with_pixels, &mut field);
        field
    }

    fn set_samples(field: &[bool]) -> Vec<usize> {
        (0..field.len()).filter(|&i| field[i]).collect()
    }

    #[test]
    fn runs_are_half_open() {
        assert_eq!(set_runs(&[true, true, false, true]), vec![[0, 2], [3, 4]]);
        assert!(set_runs(&[false; 3]).is_empty());
    }

    #[test]
    fn default_geometry_matches_the_robots() {
        let cfg = VpfConfig::default();
        assert_eq!(cfg.mask_width(), 720);
        assert_eq!(cfg.field_len(), 718);
        let axis = cfg.axis();
        assert!((axis.angles()[0] + 4.25).abs() < 1e-12);
        assert!((axis.angles()[717] - 4.25).abs() < 1e-12);
    }

    #[test]
    fn interior_box_maps_to_padded_columns() {
        // Image columns 100..110 are mask columns 300..310, field samples 299..309.
        let f = field(&VpfConfig::default(), &[pbox(100.0, 110.0, 50.0, 120.0)]);
        assert_eq!(set_samples(&f), (299..309).collect::<Vec<_>>());
        // Fractional pixels are truncated first: 100.9..110.9 is columns 100..110 too.
        let f = field(&VpfConfig::default(), &[pbox(100.9, 110.9, 50.0, 120.0)]);
        assert_eq!(set_samples(&f), (299..309).collect::<Vec<_>>());
    }

    #[test]
    fn edge_boxes_are_widened_outward_by_height_minus_width() {
        let cfg = VpfConfig::default();
        // xmin = 1 <= 2: width 9, height 40, so xmin becomes 1 - 31 = -30.
        let left = field(&cfg, &[pbox(1.0, 10.0, 60.0, 100.0)]);
        assert_eq!(set_samples(&left), (169..209).collect::<Vec<_>>());
        // 2.9 truncates to 2: still a left edge box.
        let near = field(&cfg, &[pbox(2.9, 10.0, 60.0, 100.0)]);
        assert_eq!(set_samples(&near), (169..209).collect::<Vec<_>>());
        // xmax = 319 >= 318: xmax becomes 350.
        let right = field(&cfg, &[pbox(310.0, 319.0, 60.0, 100.0)]);
        assert_eq!(set_samples(&right), (509..549).collect::<Vec<_>>());
        // A box wider than tall at the edge is narrowed: 60 wide, 40 tall, xmin 0 becomes 20.
        let wide = field(&cfg, &[pbox(0.0, 60.0, 60.0, 100.0)]);
        assert_eq!(set_samples(&wide), (219..259).collect::<Vec<_>>());
    }

    #[test]
    fn a_negative_start_counts_from_the_far_end() {
        assert_eq!(numpy_slice(-5, 3, 10), 5..5);
        assert_eq!(numpy_slice(-5, 9, 10), 5..9);
        assert_eq!(numpy_slice(2, -1, 10), 2..9);
        assert_eq!(numpy_slice(-20, 4, 10), 0..4);
        assert_eq!(numpy_slice(4, 20, 10), 4..10);
    }

    #[test]
    fn end_fix_fills_the_outermost_samples() {
        let cfg = VpfConfig {
            padding: 0,
            ..VpfConfig::default()
        };
        let n = cfg.field_len();
        // Starts at column 3 (sample 2), no edge box: sample 0 stays empty.
        let gap = field(&cfg, &[pbox(3.0, 20.0, 50.0, 55.0)]);
        assert!(!gap[0] && !gap[1] && gap[2]);
        // Ends at column 318, square so the widening is zero: the fix sets the last sample.
        let right = field(&cfg, &[pbox(300.0, 318.0, 50.0, 68.0)]);
        assert!(right[n - 2] && right[n - 1]);
    }

    #[test]
    fn narrow_wrong_class_and_over_scored_boxes_are_not_drawn() {
        let cfg = VpfConfig::default();
        assert!(set_samples(&field(&cfg, &[pbox(100.0, 105.0, 50.0, 60.0)])).is_empty());
        // 105.5 truncates to 105: still 5 px.
        assert!(set_samples(&field(&cfg, &[pbox(100.0, 105.5, 50.0, 60.0)])).is_empty());
        assert_eq!(
            set_samples(&field(&cfg, &[pbox(100.0, 106.0, 50.0, 60.0)])).len(),
            6
        );
        let mut feet = pbox(100.0, 150.0, 50.0, 60.0);
        feet.class = 1;
        let mut over = pbox(100.0, 150.0, 50.0, 60.0);
        over.score = 1.01;
        assert!(set_samples(&field(&cfg, &[feet, over])).is_empty());
    }

    #[test]
    fn boxes_only_in_cropped_rows_vanish() {
        let cfg = VpfConfig::default();
        assert!(set_samples(&field(&cfg, &[pbox(100.0, 150.0, 0.0, 1.0)])).is_empty());
        assert!(set_samples(&field(&cfg, &[pbox(100.0, 150.0, 199.0, 200.0)])).is_empty());
        assert!(!set_samples(&field(&cfg, &[pbox(100.0, 150.0, 0.0, 2.0)])).is_empty());
    }
}
