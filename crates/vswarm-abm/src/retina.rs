//! The agents' one-dimensional binary retina over the full circle.

use std::f64::consts::{PI, TAU};

use vswarm_controller::vision::Axis;

/// A retina of `n = int(visible_px / fov)` samples at `linspace(-pi, pi, n)`, of which those within
/// `fov * pi` of the heading are visible. Angles are relative to the heading, positive to the left
/// (counter-clockwise).
#[derive(Clone, Debug)]
pub struct Retina {
    axis: Axis,
    half_fov: f64,
    bin_width: f64,
}

impl Retina {
    /// The retina for a field of view `fov` (fraction of the circle) keeping `visible_px` inside it.
    pub fn new(fov: f64, visible_px: usize) -> Self {
        let n = (visible_px as f64 / fov).floor() as usize;
        Self {
            axis: Axis::linspace(-PI, PI, n),
            half_fov: fov * PI,
            bin_width: TAU / (n - 1) as f64,
        }
    }

    /// Number of samples over the full circle.
    pub fn len(&self) -> usize {
        self.axis.len()
    }

    /// Whether the retina has no samples.
    pub fn is_empty(&self) -> bool {
        self.axis.is_empty()
    }

    /// The sampling angles.
    pub fn axis(&self) -> &Axis {
        &self.axis
    }

    /// The distance beyond which a disc of `radius` covers less than 2 samples and is not drawn.
    pub fn vision_range(&self, radius: f64) -> f64 {
        radius / (2.0 * PI / self.len() as f64).tan()
    }

    /// Draws (ORs) the blob of a disc of `radius` at `distance` and relative `bearing` into `field`.
    ///
    /// The disc spans `2 atan(R / d)`, i.e. `w = n atan(R/d) / pi` samples; as in the reference,
    /// `2 floor(w / 2)` samples are set around the sample nearest the bearing (so blobs narrower than
    /// 2 samples vanish, which acts as a vision range). A blob is kept whole if either end lies in the
    /// field of view and dropped if both lie outside. Returns whether anything was drawn.
    pub fn draw_blob(&self, field: &mut [bool], bearing: f64, distance: f64, radius: f64) -> bool {
        let Some(blob) = self.blob(bearing, distance, radius) else {
            return false;
        };
        let n = self.len();
        for k in 0..blob.samples {
            field[(blob.first + k) % n] = true;
        }
        true
    }

    /// The samples [`draw_blob`](Retina::draw_blob) sets, if any.
    pub fn blob(&self, bearing: f64, distance: f64, radius: f64) -> Option<Blob> {
        self.blob_around(self.centre_of(bearing), self.half_width(distance, radius))
    }

    /// Half the number of samples a disc of `radius` at `distance` covers, `floor(w / 2)`.
    pub fn half_width(&self, distance: f64, radius: f64) -> usize {
        let width = self.len() as f64 * (radius / distance).atan() / PI;
        (width / 2.0).floor() as usize
    }

    /// The sample nearest the relative `bearing`.
    pub fn centre_of(&self, bearing: f64) -> usize {
        let relative = (bearing + PI).rem_euclid(TAU);
        ((relative / self.bin_width).round() as usize).min(self.len() - 1)
    }

    /// The blob of `2 half` samples around sample `centre` (below [`len`](Retina::len)), if
    /// `half > 0` and one of its ends is in the field of view.
    pub fn blob_around(&self, centre: usize, half: usize) -> Option<Blob> {
        debug_assert!(
            centre < self.len(),
            "centre sample {centre} beyond the retina"
        );
        if half == 0 {
            return None;
        }
        let n = self.len();
        let half = half.min(n / 2);
        let wrap = |i: usize| if i >= n { i - n } else { i };
        let first = wrap(centre + n - half);
        let last = wrap(centre + half - 1);
        let angles = self.axis.angles();
        let visible = |i: usize| angles[i].abs() <= self.half_fov;
        (visible(first) || visible(last)).then_some(Blob {
            first,
            samples: 2 * half,
        })
    }

    /// The width of one sample, rad.
    pub fn bin_width(&self) -> f64 {
        self.bin_width
    }
}

/// The samples one disc covers on a retina: `samples` from `first` on, wrapping past the last.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Blob {
    pub first: usize,
    pub samples: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(field: &[bool]) -> Vec<usize> {
        (0..field.len()).filter(|&i| field[i]).collect()
    }

    #[test]
    fn sizes_follow_the_fov() {
        assert_eq!(Retina::new(1.0, 320).len(), 320);
        assert_eq!(Retina::new(0.5, 320).len(), 640);
        assert_eq!(Retina::new(0.75, 320).len(), 426);
        assert_eq!(Retina::new(0.25, 320).len(), 1280);
    }

    #[test]
    fn blob_width_and_position() {
        let r = Retina::new(1.0, 320);
        let mut f = vec![false; 320];
        // R = 5.5 at d = 20: w = 320 atan(0.275) / pi = 27.3 samples, so 2 * 13 = 26 are set
        // around the centre sample, which for bearing 0 is round(pi / (2 pi / 319)) = 160.
        assert!(r.draw_blob(&mut f, 0.0, 20.0, 5.5));
        assert_eq!(set(&f), (147..173).collect::<Vec<_>>());
    }

    #[test]
    fn far_blobs_vanish_at_the_vision_range() {
        let r = Retina::new(1.0, 320);
        let mut f = vec![false; 320];
        // w >= 2 needs atan(R/d) >= 2 pi / 320: d <= 5.5 / tan(0.0196) = 280 px.
        assert!(r.draw_blob(&mut f, 0.3, 270.0, 5.5));
        let mut g = vec![false; 320];
        assert!(!r.draw_blob(&mut g, 0.3, 290.0, 5.5));
        assert!(set(&g).is_empty());
        let range = r.vision_range(5.5);
        assert!((range - 280.0).abs() < 1.0, "{range}");
        assert!(r.draw_blob(&mut g, 0.3, range * (1.0 - 1e-9), 5.5));
        assert!(!r.draw_blob(&mut g, 0.3, range * (1.0 + 1e-9), 5.5));
    }

    #[test]
    fn blobs_wrap_around_the_back_and_positive_bearing_is_left() {
        let r = Retina::new(1.0, 320);
        let mut f = vec![false; 320];
        r.draw_blob(&mut f, PI - 0.01, 20.0, 5.5);
        // Centre sample round((2 pi - 0.01) / (2 pi / 319)) = 318, 13 samples each side.
        assert_eq!(
            set(&f),
            [(0..11).collect::<Vec<_>>(), (305..320).collect()].concat()
        );
        let mut left = vec![false; 320];
        r.draw_blob(&mut left, 1.0, 50.0, 5.5);
        assert!(set(&left).iter().all(|&i| r.axis().angles()[i] > 0.0));
    }

    #[test]
    fn limited_fov_keeps_a_blob_whole_if_one_end_is_visible() {
        let r = Retina::new(0.25, 320); // visible: |phi| <= pi / 4
        let n = r.len();
        let mut straddling = vec![false; n];
        // Centred just outside pi/4, wide enough for its near end to be inside.
        assert!(r.draw_blob(&mut straddling, PI / 4.0 + 0.05, 30.0, 5.5));
        let outside = set(&straddling)
            .into_iter()
            .filter(|&i| r.axis().angles()[i].abs() > PI / 4.0)
            .count();
        assert!(outside > 0, "the part outside the FOV is kept");
        let mut behind = vec![false; n];
        assert!(!r.draw_blob(&mut behind, PI / 2.0, 30.0, 5.5));
        assert!(set(&behind).is_empty());
    }

    #[test]
    fn occlusion_is_an_or() {
        let r = Retina::new(1.0, 320);
        let mut f = vec![false; 320];
        r.draw_blob(&mut f, 0.0, 20.0, 5.5);
        let near = set(&f);
        r.draw_blob(&mut f, 0.0, 60.0, 5.5); // hidden behind the nearer one
        assert_eq!(set(&f), near);
    }
}
