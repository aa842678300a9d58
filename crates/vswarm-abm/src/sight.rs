//! What one agent sees of the others: their blobs on its retina, found without a libm call for
//! most pairs and exactly as [`Retina::blob`] finds them for all.
//!
//! A blob's half width `floor(n atan(R / d) / 2 pi)` changes only where the distance crosses
//! `R / tan(2 pi k / n)`; those distances are tabled (squared), so a pair's half width is a table
//! search on `dx^2 + dy^2` instead of `hypot` and `atan`. Its centre sample is the bearing times
//! the samples per radian instead of divided by the sample width. Within a relative 1e-9 of a
//! tabled distance, or of a rounding boundary of the centre, the pair takes the exact path instead,
//! so every blob is the one the reference draws.
//!
//! The centre sample needs no `atan2` either: the displacement is turned into the viewer's frame
//! (one `sin_cos` per viewer), a polynomial guesses its angle to about 1e-5 rad, and two cross
//! products with the tabled directions of the guessed sample's edges confirm it, with a margin of
//! 1e-9 rad; a guess that fails (a pair about a thousandth of the time) takes the path with `atan2`.

use crate::agent::Agent;
use crate::boundary::Boundary;
use crate::field::BitField;
use crate::retina::{Blob, Retina};

/// Relative distance to a tabled width change within which a pair takes the exact path.
const EXACT_WITHIN: f64 = 1e-9;

/// Angle, rad, to an edge between samples within which a pair's centre is left to `atan2`.
const EDGE_MARGIN: f64 = 1e-9;

/// A retina with the distances at which a disc of the agents' radius changes width.
#[derive(Clone, Debug)]
pub struct Sight {
    retina: Retina,
    radius: f64,
    /// The exact path's vision range, `Retina::vision_range(radius)`.
    range: f64,
    range_squared: f64,
    /// `changes_squared[k - 1]`: the square of the distance below which a disc is at least `k`
    /// samples wide each side (decreasing in `k`).
    changes_squared: Vec<f64>,
    /// `radius n / 2 pi`, the small-angle approximation of `k` times the `k`th change's distance.
    first_change: f32,
    /// `1 / bin_width`.
    samples_per_radian: f64,
    /// `edges[k]` and `edges[k + 1]`: unit vectors, in the viewer's frame, along the edges of the
    /// directions whose centre sample is `k` (the first at `-pi`, the last at `pi`).
    edges: Vec<[f64; 2]>,
}

impl Sight {
    /// The sight of agents of `radius` through `retina`.
    pub fn new(retina: Retina, radius: f64) -> Self {
        let n = retina.len();
        let changes_squared = (1..)
            .take_while(|&k| 4 * k < n)
            .map(|k| (radius / (std::f64::consts::TAU * k as f64 / n as f64).tan()).powi(2))
            .collect();
        let range = retina.vision_range(radius);
        let edges = (0..=n)
            .map(|k| {
                use std::f64::consts::PI;
                let angle = match k {
                    0 => -PI,
                    k if k == n => PI,
                    k => (k as f64 - 0.5) * retina.bin_width() - PI,
                };
                let (sin, cos) = angle.sin_cos();
                [cos, sin]
            })
            .collect();
        Self {
            edges,
            range,
            range_squared: range * range,
            first_change: (radius * n as f64 / std::f64::consts::TAU) as f32,
            samples_per_radian: 1.0 / retina.bin_width(),
            retina,
            radius,
            changes_squared,
        }
    }

    /// The retina seen through.
    pub fn retina(&self) -> &Retina {
        &self.retina
    }

    /// Draws into `field` the blobs of every agent but `viewer`, seen from `viewer`.
    pub fn look(
        &self,
        viewer: usize,
        agents: &[Agent],
        boundary: Boundary,
        size: f64,
        field: &mut BitField,
    ) {
        let me = agents[viewer];
        let facing = Facing::of(me.heading);
        let reach = self.range * (1.0 + EXACT_WITHIN);
        let reach_squared = reach * reach;
        field.clear();
        for (j, other) in agents.iter().enumerate() {
            if j == viewer {
                continue;
            }
            let [dx, dy] = boundary.displacement(size, me.position(), other.position());
            let squared = dx * dx + dy * dy;
            if squared > reach_squared {
                continue;
            }
            if let Some(blob) = self.blob(dx, dy, squared, facing) {
                field.draw(blob);
            }
        }
    }

    /// The blob of an agent at displacement `(dx, dy)` (`squared` its square length) from a viewer
    /// facing `facing`: the same as the exact path's for every input.
    fn blob(&self, dx: f64, dy: f64, squared: f64, facing: Facing) -> Option<Blob> {
        let Some(half) = self.half_width(squared) else {
            return self.exact_blob(dx, dy, facing.heading);
        };
        if half == 0 {
            return None;
        }
        let centre = self
            .centre_in_frame(facing.turn(dx, dy))
            .or_else(|| self.centre_sample(dy.atan2(dx) - facing.heading));
        let Some(centre) = centre else {
            return self.exact_blob(dx, dy, facing.heading);
        };
        self.retina.blob_around(centre, half)
    }

    /// The centre sample of the direction `(u, v)` in the viewer's frame, or `None` when it lies
    /// within [`EDGE_MARGIN`] of the guessed sample's edges (or the guess is wrong).
    fn centre_in_frame(&self, [u, v]: [f64; 2]) -> Option<usize> {
        use std::f64::consts::PI;
        let n = self.retina.len();
        let relative = approximate_atan2(v, u) + PI;
        let guess = ((relative * self.samples_per_radian + 0.5) as usize).min(n - 1);
        let ([lo_x, lo_y], [hi_x, hi_y]) = (self.edges[guess], self.edges[guess + 1]);
        let margin = EDGE_MARGIN * (u.abs() + v.abs());
        let past_low = lo_x * v - lo_y * u;
        let before_high = u * hi_y - v * hi_x;
        (past_low > margin && before_high > margin).then_some(guess)
    }

    /// The half width at square distance `squared` from the table, or `None` when it lies too
    /// close to a change (or the vision range) to tell.
    fn half_width(&self, squared: f64) -> Option<usize> {
        let near = |change: f64| (squared - change).abs() <= 2.0 * EXACT_WITHIN * change;
        let changes = &self.changes_squared;
        if near(self.range_squared) {
            return None;
        }
        if squared > self.range_squared {
            return Some(0);
        }
        // A change's distance is about `first_change / k`, so that guess (in single precision, as
        // it is only a guess) is off by a sample or two.
        let guess = self.first_change / (squared as f32).sqrt();
        let mut half = (guess as usize).min(changes.len());
        while half > 0 && changes[half - 1] < squared {
            half -= 1;
        }
        while half < changes.len() && changes[half] >= squared {
            half += 1;
        }
        let below = half.checked_sub(1).map(|k| changes[k]);
        let above = changes.get(half).copied();
        if below.is_some_and(near) || above.is_some_and(near) || above.is_none() {
            return None;
        }
        Some(half)
    }

    /// [`Retina::centre_of`] by a multiplication instead of a division and without libm's `fmod`
    /// and `round`, for bearings in `(-3 pi, pi]` (those of a heading in `[0, 2 pi)`); `None` where
    /// the product lies too close to a rounding boundary to be sure of the same sample.
    fn centre_sample(&self, bearing: f64) -> Option<usize> {
        use std::f64::consts::{PI, TAU};
        let shifted = bearing + PI;
        if shifted.abs() >= TAU {
            return None;
        }
        let relative = if shifted < 0.0 {
            shifted + TAU
        } else {
            shifted
        };
        let position = relative * self.samples_per_radian;
        let whole = position as i64 as f64;
        if (position - whole - 0.5).abs() <= 1e-9 {
            return None;
        }
        let nearest = if position - whole > 0.5 {
            whole + 1.0
        } else {
            whole
        };
        Some((nearest as usize).min(self.retina.len() - 1))
    }

    /// The blob as the reference computes it: `hypot`, the vision range, `atan`.
    fn exact_blob(&self, dx: f64, dy: f64, heading: f64) -> Option<Blob> {
        let distance = dx.hypot(dy);
        if distance > self.range {
            return None;
        }
        self.retina
            .blob(dy.atan2(dx) - heading, distance, self.radius)
    }
}

/// A viewer's heading with its sine and cosine, to turn displacements into its frame.
#[derive(Clone, Copy, Debug)]
struct Facing {
    heading: f64,
    sin: f64,
    cos: f64,
}

impl Facing {
    fn of(heading: f64) -> Self {
        let (sin, cos) = heading.sin_cos();
        Self { heading, sin, cos }
    }

    /// The displacement `(dx, dy)` in the viewer's frame (x ahead, y to the left).
    fn turn(self, dx: f64, dy: f64) -> [f64; 2] {
        [dx * self.cos + dy * self.sin, dy * self.cos - dx * self.sin]
    }
}

/// `y.atan2(x)` to within about 1e-5 rad (a cubic in the octant's tangent); NaN at the origin.
fn approximate_atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    let t = ax.min(ay) / ax.max(ay);
    let t2 = t * t;
    let mut angle = ((-0.046_496_474_9 * t2 + 0.159_314_22) * t2 - 0.327_622_764) * t2 * t + t;
    if ay > ax {
        angle = FRAC_PI_2 - angle;
    }
    if x < 0.0 {
        angle = PI - angle;
    }
    if y < 0.0 { -angle } else { angle }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::{PI, TAU};

    use super::*;

    #[test]
    fn the_centre_sample_is_the_retinas_or_left_to_it() {
        let sight = Sight::new(Retina::new(1.0, 320), 5.5);
        let retina = sight.retina();
        let (w, n) = (retina.bin_width(), retina.len());
        let (mut decided, mut left) = (0, 0);
        let mut check = |b: f64| match sight.centre_sample(b) {
            Some(centre) => {
                assert_eq!(centre, retina.centre_of(b), "{b}");
                decided += 1;
            }
            None => left += 1,
        };
        for b in [-PI, PI, -3.0 * PI + 1e-16, PI - TAU, 0.0] {
            check(b);
        }
        let mut bearing = -3.0 * PI;
        while bearing <= PI {
            for b in [bearing, bearing.next_up()] {
                check(b);
            }
            bearing += 0.000_731;
        }
        // Half-sample boundaries, where rounding is decided: these are left to the exact path.
        for k in 0..n {
            let b = (k as f64 + 0.5) * w - PI;
            for b in [b, b.next_up(), b.next_down(), b - TAU] {
                check(b);
            }
        }
        assert!(
            left <= 4 * n + 10 && decided > 20_000,
            "{decided} decided, {left} left"
        );
    }

    #[test]
    fn the_centre_in_the_viewers_frame_is_the_retinas_or_left_to_it() {
        for (fov, px) in [(1.0, 320), (0.5, 320), (0.25, 100)] {
            let sight = Sight::new(Retina::new(fov, px), 5.5);
            let retina = sight.retina();
            let (w, n) = (retina.bin_width(), retina.len());
            // Whether the frame decided the centre; when it did, it must be the retina's.
            let decides = |dx: f64, dy: f64, heading: f64| {
                let facing = Facing::of(heading);
                sight
                    .centre_in_frame(facing.turn(dx, dy))
                    .inspect(|&centre| {
                        let bearing = dy.atan2(dx) - heading;
                        assert_eq!(centre, retina.centre_of(bearing), "{dx} {dy} {heading}");
                    })
                    .is_some()
            };
            let random_left = (0..200_000u32)
                .filter(|&k| {
                    let angle = f64::from(k) * 0.000_731 - 3.0;
                    let distance = 0.5 + f64::from(k % 97) * 3.1;
                    let heading = (f64::from(k) * 0.618_034).rem_euclid(TAU);
                    !decides(distance * angle.cos(), distance * angle.sin(), heading)
                })
                .count();
            assert!(
                random_left < 2_000,
                "fov {fov}: {random_left} of 200000 left to atan2"
            );
            // Directions on the edges between samples and on either side of them, and the axes.
            for k in 0..=n {
                let heading = (k as f64 * 0.37).rem_euclid(TAU);
                let edge = heading + (k as f64 - 0.5) * w - PI;
                for angle in [edge, edge.next_up(), edge.next_down(), edge + 1e-12] {
                    decides(7.0 * angle.cos(), 7.0 * angle.sin(), heading);
                }
            }
            for heading in [0.0, PI, TAU.next_down(), 1e-300] {
                for (dx, dy) in [(3.0, 0.0), (-3.0, 0.0), (-3.0, -0.0), (0.0, -2.0)] {
                    decides(dx, dy, heading);
                }
                assert!(!decides(0.0, 0.0, heading), "the origin has no direction");
            }
        }
    }

    #[test]
    fn every_blob_is_the_exact_paths_even_at_the_width_changes() {
        for (fov, px) in [(1.0, 320), (0.5, 320), (0.25, 100)] {
            let sight = Sight::new(Retina::new(fov, px), 5.5);
            let mut distances: Vec<f64> = vec![0.01, 1.0, 5.5, 6.0, sight.range];
            for c in sight.changes_squared.iter().map(|c| c.sqrt()) {
                distances.extend([c, c.next_up(), c.next_down(), c * (1.0 + 2e-9)]);
            }
            distances.extend((1..4000).map(|k| k as f64 * 0.0731));
            for (k, &d) in distances.iter().enumerate() {
                let angle = k as f64 * 0.618;
                let (dx, dy) = (d * angle.cos(), d * angle.sin());
                let heading = (k as f64 * 0.37).rem_euclid(TAU);
                assert_eq!(
                    sight.blob(dx, dy, dx * dx + dy * dy, Facing::of(heading)),
                    sight.exact_blob(dx, dy, heading),
                    "fov {fov}, d {d}"
                );
            }
        }
    }
}
