//! Boxes in the camera frame to the robot's binary visual projection field (VPF).
//!
//! Onboard, the boxes are drawn into a 200-row mask whose columns are the 320 image columns padded
//! by 200 on each side; boxes cut by the image edge are first extended outward by `height - width`
//! ("robots are cubes"). One pixel is cropped at every border and the column-wise maximum is the
//! field: 718 samples spread over a *virtual* field of view of 8.5 rad, wider than the lens.

use serde::{Deserialize, Serialize};

use crate::detection::PixelBox;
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
    /// A box touching the left edge (`xmin <= margin`) or right edge (`xmax >= width - margin`) is
    /// extended outward by `height - width`.
    pub edge_margin_px: f64,
    /// Boxes whose (extended) width is not above this are not drawn.
    pub min_width_px: f64,
    /// Class id drawn into the field (0 = thymio).
    pub target_class: u32,
    /// Only boxes scoring strictly above this are drawn.
    pub score_threshold: f64,
    /// The angle spanned by the field's samples, in radians (8.5 on the real robots).
    pub virtual_fov_rad: f64,
}

impl Default for VpfConfig {
    fn default() -> Self {
        Self {
            image_width: 320,
            image_height: 200,
            padding: 200,
            edge_margin_px: 2.0,
            min_width_px: 5.0,
            target_class: 0,
            score_threshold: 0.32,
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

    /// Draws `boxes` into a field of [`field_len`](Self::field_len) samples.
    pub fn field(&self, boxes: &[PixelBox]) -> Vec<bool> {
        let mut field = vec![false; self.field_len()];
        self.draw_into(boxes, &mut field);
        field
    }

    /// Draws `boxes` into `field`, which is cleared first and must have `field_len` samples.
    pub fn draw_into(&self, boxes: &[PixelBox], field: &mut [bool]) {
        assert_eq!(field.len(), self.field_len(), "field of the wrong length");
        field.fill(false);
        let mask_width = self.mask_width() as i64;
        let last_row = self.image_height as i64 - 1;
        for b in boxes {
            let scored = b.score > self.score_threshold;
            if b.class != self.target_class || !scored {
                continue;
            }
            let (xmin, xmax) = self.recover_edges(b);
            let wide_enough = xmax - xmin > self.min_width_px;
            if !wide_enough {
                continue;
            }
            // Rows [ymin, ymax) must reach inside the cropped rows 1..=height-2.
            let (row_start, row_end) = (b.ymin as i64, b.ymax as i64);
            if row_end <= 1 || row_start >= last_row || row_start >= row_end {
                continue;
            }
            let pad = self.padding as i64;
            let col_start = (xmin.floor() as i64 + pad).clamp(0, mask_width);
            let col_end = (xmax.floor() as i64 + pad).clamp(0, mask_width);
            // Mask column c is field sample c - 1 (one column cropped at the left).
            let first = col_start.max(1) - 1;
            let last = col_end.min(mask_width - 1) - 1;
            for sample in first..last {
                field[sample as usize] = true;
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

    /// The box's horizontal extent after edge recovery.
    fn recover_edges(&self, b: &PixelBox) -> (f64, f64) {
        let extension = b.height() - b.width();
        if b.xmin <= self.edge_margin_px {
            (b.xmin - extension, b.xmax)
        } else if b.xmax >= self.image_width as f64 - self.edge_margin_px {
            (b.xmin, b.xmax + extension)
        } else {
            (b.xmin, b.xmax)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pbox(xmin: f64, xmax: f64, ymin: f64, ymax: f64) -> PixelBox {
        PixelBox {
            xmin,
            ymin,
            xmax,
            ymax,
            score: 0.9,
            class: 0,
        }
    }

    fn set_samples(field: &[bool]) -> Vec<usize> {
        (0..field.len()).filter(|&i| field[i]).collect()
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
        let cfg = VpfConfig::default();
        // Image columns 100..110 are mask columns 300..310, field samples 299..309.
        let field = cfg.field(&[pbox(100.0, 110.0, 50.0, 120.0)]);
        assert_eq!(set_samples(&field), (299..309).collect::<Vec<_>>());
    }

    #[test]
    fn left_edge_box_is_extended_outward_by_height_minus_width() {
        let cfg = VpfConfig::default();
        // xmin = 1 <= 2: width 9, height 40, so xmin becomes 1 - 31 = -30.
        let field = cfg.field(&[pbox(1.0, 10.0, 60.0, 100.0)]);
        assert_eq!(set_samples(&field), (169..209).collect::<Vec<_>>());
    }

    #[test]
    fn right_edge_box_is_extended_outward_by_height_minus_width() {
        let cfg = VpfConfig::default();
        // xmax = 319 >= 318: width 9, height 40, so xmax becomes 350.
        let field = cfg.field(&[pbox(310.0, 319.0, 60.0, 100.0)]);
        assert_eq!(set_samples(&field), (509..549).collect::<Vec<_>>());
    }

    #[test]
    fn extension_can_reach_the_first_sample() {
        let cfg = VpfConfig::default();
        // Width 1, height 200: xmin becomes -199, mask column 1, the field's first sample.
        let field = cfg.field(&[pbox(0.0, 1.0, 0.0, 200.0)]);
        assert_eq!(set_samples(&field), (0..200).collect::<Vec<_>>());
    }

    #[test]
    fn end_fix_fills_the_outermost_samples() {
        // Without padding, field sample s is image column s + 1.
        let cfg = VpfConfig {
            padding: 0,
            ..VpfConfig::default()
        };
        let n = cfg.field_len();
        // Starts at column 2 (sample 1), not an edge box since 2.5 > 2: the fix sets sample 0.
        let left = cfg.field(&[pbox(2.5, 20.0, 50.0, 55.0)]);
        assert!(left[0] && left[1]);
        // Starts at column 3 (sample 2): sample 1 is empty, so sample 0 stays empty.
        let gap = cfg.field(&[pbox(3.0, 20.0, 50.0, 55.0)]);
        assert!(!gap[0] && !gap[1] && gap[2]);
        // Ends at column 318 (last sample n - 2), square so the edge extension is zero.
        let right = cfg.field(&[pbox(300.0, 318.0, 50.0, 68.0)]);
        assert!(right[n - 2] && right[n - 1]);
    }

    #[test]
    fn narrow_wrong_class_and_low_score_boxes_are_not_drawn() {
        let cfg = VpfConfig::default();
        assert!(set_samples(&cfg.field(&[pbox(100.0, 105.0, 50.0, 60.0)])).is_empty());
        assert_eq!(
            set_samples(&cfg.field(&[pbox(100.0, 105.5, 50.0, 60.0)])).len(),
            5
        );
        let mut feet = pbox(100.0, 150.0, 50.0, 60.0);
        feet.class = 1;
        let mut weak = pbox(100.0, 150.0, 50.0, 60.0);
        weak.score = 0.3;
        assert!(set_samples(&cfg.field(&[feet, weak])).is_empty());
    }

    #[test]
    fn boxes_only_in_cropped_rows_vanish() {
        let cfg = VpfConfig::default();
        assert!(set_samples(&cfg.field(&[pbox(100.0, 150.0, 0.0, 1.0)])).is_empty());
        assert!(set_samples(&cfg.field(&[pbox(100.0, 150.0, 199.0, 200.0)])).is_empty());
        assert!(!set_samples(&cfg.field(&[pbox(100.0, 150.0, 0.0, 2.0)])).is_empty());
    }
}
