//! The plane the agents live in: bounded or periodic.

use serde::{Deserialize, Serialize};

/// A rectangular arena, either bounded (distances are Euclidean) or a torus (distances through the
/// closest periodic copy).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Space {
    Bounded { width: f64, height: f64 },
    Torus { width: f64, height: f64 },
}

impl Space {
    /// The displacement from `a` to `b` (the minimum image on the torus).
    pub fn displacement(&self, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        let d = [b[0] - a[0], b[1] - a[1]];
        match *self {
            Space::Bounded { .. } => d,
            Space::Torus { width, height } => [
                d[0] - width * (d[0] / width).round(),
                d[1] - height * (d[1] / height).round(),
            ],
        }
    }

    /// The distance between `a` and `b`.
    pub fn distance(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        let [dx, dy] = self.displacement(a, b);
        crate::hypot::hypot(dx, dy)
    }

    /// The largest possible distance: the diagonal, or half of it on the torus.
    pub fn max_distance(&self) -> f64 {
        match *self {
            Space::Bounded { width, height } => width.hypot(height),
            Space::Torus { width, height } => width.hypot(height) / 2.0,
        }
    }

    /// Positions unwrapped into one plane: on the torus each point becomes its periodic copy closest
    /// to the swarm's circular-mean centre; bounded positions are returned unchanged.
    pub fn unwrapped(&self, positions: &[[f64; 2]]) -> Vec<[f64; 2]> {
        match *self {
            Space::Bounded { .. } => positions.to_vec(),
            Space::Torus { width, height } => {
                let centre = [
                    circular_mean(positions.iter().map(|p| p[0]), width),
                    circular_mean(positions.iter().map(|p| p[1]), height),
                ];
                positions
                    .iter()
                    .map(|&p| {
                        let [dx, dy] = self.displacement(centre, p);
                        [centre[0] + dx, centre[1] + dy]
                    })
                    .collect()
            }
        }
    }
}

/// The mean of periodic coordinates in [0, period), as the angle of the mean unit vector.
fn circular_mean(values: impl Iterator<Item = f64>, period: f64) -> f64 {
    let (mut s, mut c) = (0.0, 0.0);
    for v in values {
        let angle = v / period * std::f64::consts::TAU;
        s += angle.sin();
        c += angle.cos();
    }
    (s.atan2(c) / std::f64::consts::TAU * period).rem_euclid(period)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Known answers, found missing by cargo-mutants (docs/testing.md).
    #[test]
    fn the_circular_mean_wraps_around_the_period() {
        let near = |got: f64, want: f64, period: f64| {
            let d = (got - want).rem_euclid(period);
            d.min(period - d) < 1e-9
        };
        let mean = |v: &[f64], period: f64| circular_mean(v.iter().copied(), period);
        assert!(near(mean(&[2.0, 4.0], 10.0), 3.0, 10.0));
        assert!(near(mean(&[7.0, 9.0], 10.0), 8.0, 10.0));
        assert!(near(mean(&[9.0, 1.0], 10.0), 0.0, 10.0));
        assert!(near(mean(&[9.5, 0.5, 1.5], 10.0), 0.5, 10.0));
        assert!(near(mean(&[3.0], 6.0), 3.0, 6.0));
        let m = mean(&[5.5, 5.9], 6.0);
        assert!((0.0..6.0).contains(&m) && near(m, 5.7, 6.0), "{m}");
    }

    #[test]
    fn torus_unwrap_joins_a_group_split_by_the_seam() {
        let torus = Space::Torus {
            width: 900.0,
            height: 900.0,
        };
        let split = [[890.0, 450.0], [10.0, 450.0], [30.0, 460.0]];
        let u = torus.unwrapped(&split);
        let span = u.iter().map(|p| p[0]).fold(f64::MIN, f64::max)
            - u.iter().map(|p| p[0]).fold(f64::MAX, f64::min);
        assert!((span - 40.0).abs() < 1e-9, "{u:?}");
        assert!((torus.distance(split[0], split[1]) - 20.0).abs() < 1e-9);
        assert!((torus.max_distance() - 900.0 * 2f64.sqrt() / 2.0).abs() < 1e-9);
    }

    /// Known answers, found missing by cargo-mutants (docs/testing.md).
    #[test]
    fn the_torus_wraps_both_axes_and_unwraps_around_the_centre() {
        let torus = Space::Torus {
            width: 10.0,
            height: 10.0,
        };
        let d = torus.displacement([1.0, 1.0], [2.0, 9.0]);
        assert!(
            (d[0] - 1.0).abs() < 1e-12 && (d[1] + 2.0).abs() < 1e-12,
            "{d:?}"
        );
        // Across the x seam, the circular-mean centre is x = 0 (or its copy 10; y = 5): the
        // points land 0.5 either side of it, in their order.
        let u = torus.unwrapped(&[[0.5, 4.0], [9.5, 6.0]]);
        assert!((u[0][0] - u[1][0] - 1.0).abs() < 1e-9, "{u:?}");
        assert!((u[0][0].rem_euclid(10.0) - 0.5).abs() < 1e-9, "{u:?}");
        assert!(
            (u[0][1] - 4.0).abs() < 1e-9 && (u[1][1] - 6.0).abs() < 1e-9,
            "{u:?}"
        );
    }
}
