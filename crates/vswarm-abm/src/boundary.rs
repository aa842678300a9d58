//! The arena's boundary: a periodic torus or reflective walls.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

vswarm_spec::named_enum! {
    /// How the square arena ends.
    pub enum Boundary {
        /// Periodic in both axes; agents see each other through the closest periodic copy.
        Torus = "torus",
        /// Invisible walls (paper eq. 7-9): an agent reaching one is put back inside and its
        /// heading is turned by +-pi/2, whichever makes it move back into the arena.
        Walls = "walls",
    }
    default Torus
}

impl Boundary {
    /// The displacement from `from` to `to`: the minimum image on the torus.
    pub fn displacement(self, size: f64, from: [f64; 2], to: [f64; 2]) -> [f64; 2] {
        let mut d = [to[0] - from[0], to[1] - from[1]];
        if self == Boundary::Torus {
            for c in &mut d {
                // Below 0.4 sizes `c / size` rounds to zero: no division needed.
                if c.abs() >= 0.4 * size {
                    *c -= size * crate::rounding::round(*c / size);
                }
            }
        }
        d
    }

    /// Applies the boundary to an agent that has just moved: wraps it on the torus; on walls puts a
    /// disc of `radius` that crossed one back inside and turns its heading.
    ///
    /// A wall turn picks the +-pi/2 rotation whose direction of motion (the heading, reversed when
    /// the speed is negative) points back into the arena; in a corner, where both axes are crossed,
    /// the heading is reversed.
    pub fn confine(
        self,
        size: f64,
        radius: f64,
        position: &mut [f64; 2],
        heading: &mut f64,
        speed: f64,
    ) {
        match self {
            Boundary::Torus => {
                for c in position.iter_mut() {
                    *c = c.rem_euclid(size);
                }
            }
            Boundary::Walls => {
                let (lo, hi) = (radius, size - radius);
                // +1 where the agent must move towards larger coordinates, -1 towards smaller.
                let inward = position.map(|c| {
                    if c < lo {
                        1.0
                    } else if c > hi {
                        -1.0
                    } else {
                        0.0
                    }
                });
                if inward == [0.0, 0.0] {
                    return;
                }
                for c in position.iter_mut() {
                    *c = c.clamp(lo, hi);
                }
                let motion_sign = if speed < 0.0 { -1.0 } else { 1.0 };
                *heading = if inward[0] != 0.0 && inward[1] != 0.0 {
                    *heading + PI
                } else {
                    let axis = if inward[0] != 0.0 { 0 } else { 1 };
                    let component = |h: f64| if axis == 0 { h.cos() } else { h.sin() };
                    let left = *heading + FRAC_PI_2;
                    if motion_sign * component(left) * inward[axis] > 0.0 {
                        left
                    } else {
                        *heading - FRAC_PI_2
                    }
                }
                .rem_euclid(TAU);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torus_displacement_is_the_minimum_image() {
        let d = Boundary::Torus.displacement(900.0, [10.0, 890.0], [880.0, 20.0]);
        assert!((d[0] + 30.0).abs() < 1e-12 && (d[1] - 30.0).abs() < 1e-12);
        let w = Boundary::Walls.displacement(900.0, [10.0, 890.0], [880.0, 20.0]);
        assert_eq!(w, [870.0, -870.0]);
    }

    #[test]
    fn torus_wraps_exactly() {
        let mut p = [-0.5, 900.25];
        let mut h = 1.0;
        Boundary::Torus.confine(900.0, 5.5, &mut p, &mut h, 1.0);
        assert_eq!(p, [899.5, 0.25]);
        assert_eq!(h, 1.0);
    }

    #[test]
    fn wall_turns_by_a_quarter_towards_the_inside() {
        // Heading -10 degrees into the right wall: +pi/2 (80 degrees) would still point outward,
        // so the turn is -pi/2 (-100 degrees).
        let mut p = [896.0, 300.0];
        let mut h = (-10.0f64).to_radians().rem_euclid(TAU);
        Boundary::Walls.confine(900.0, 5.5, &mut p, &mut h, 1.0);
        assert_eq!(p, [894.5, 300.0]);
        assert!(h.cos() < 0.0, "heading {h}");
        assert!((h - (-100.0f64).to_radians().rem_euclid(TAU)).abs() < 1e-12);

        // Moving backwards into the bottom wall (heading up, negative speed).
        let mut p = [300.0, 2.0];
        let mut h = 80.0f64.to_radians();
        Boundary::Walls.confine(900.0, 5.5, &mut p, &mut h, -1.0);
        assert_eq!(p, [300.0, 5.5]);
        // The motion direction -n(h) must now point up: sin(h) < 0.
        assert!(h.sin() < 0.0, "heading {h}");
    }

    #[test]
    fn corner_reverses_and_inside_is_untouched() {
        let mut p = [1.0, 899.0];
        let mut h = 2.0;
        Boundary::Walls.confine(900.0, 5.5, &mut p, &mut h, 1.0);
        assert_eq!(p, [5.5, 894.5]);
        assert!((h - (2.0 + PI)).abs() < 1e-12);
        let mut q = [100.0, 100.0];
        let mut g = 2.0;
        Boundary::Walls.confine(900.0, 5.5, &mut q, &mut g, 1.0);
        assert_eq!((q, g), ([100.0, 100.0], 2.0));
    }
}
