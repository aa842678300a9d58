//! The stand-off measure: how much of the swarm is stopped in front of another robot without
//! avoiding it, the trap of a controller whose turning scales with its speed.
//!
//! A robot stands off at a sample when it is not avoiding anything, its forward speed (its
//! displacement since the previous sample along its heading, over the time between them) is below
//! `max_speed` in magnitude, and another robot's centre lies within `half_angle` of its heading and
//! closer than `range`.

use serde::{Deserialize, Serialize};

use crate::space::Space;

/// The thresholds of the measure, in the units of the positions and of the samples' times.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StandOffRule {
    pub max_speed: f64,
    /// rad.
    pub half_angle: f64,
    pub range: f64,
}

impl StandOffRule {
    /// The twin's rule, in m and s: slower than 5 mm/s (a sixth of the paper's cruising speed,
    /// V0 = 90 motor units at 0.36 mm/s each), another robot within 45 degrees and 1.5 m.
    pub const ROBOTS: Self = Self {
        max_speed: 0.005,
        half_angle: std::f64::consts::FRAC_PI_4,
        range: 1.5,
    };

    /// The idealised model's rule for agents of `radius` cruising at `v0` per step, scaled as the
    /// twin's: a sixth of the cruising speed, within 45 degrees and 27 radii (1.5 m for the
    /// Thymio's 5.5 cm).
    pub fn agents(radius: f64, v0: f64) -> Self {
        Self {
            max_speed: v0 / 6.0,
            half_angle: std::f64::consts::FRAC_PI_4,
            range: 27.0 * radius,
        }
    }
}

/// One sample of the swarm for the measure.
#[derive(Clone, Copy, Debug)]
pub struct StandOffSample<'a> {
    pub time: f64,
    pub positions: &'a [[f64; 2]],
    pub headings: &'a [f64],
    /// Whether each robot is avoiding (a wall or a robot) at the sample; a robot without an entry
    /// counts as avoiding.
    pub avoiding: &'a [bool],
}

/// Percent of robots standing off at `now`, given the `previous` sample's positions (the same
/// robots in the same order). No previous sample, another set of robots, or no time between them
/// gives 0: no speed is known.
pub fn stand_off_percent(
    rule: &StandOffRule,
    space: &Space,
    previous: Option<(f64, &[[f64; 2]])>,
    now: &StandOffSample,
) -> f64 {
    let n = now.positions.len();
    let Some((then, before)) = previous else {
        return 0.0;
    };
    let dt = now.time - then;
    if n == 0 || before.len() != n || dt <= 0.0 {
        return 0.0;
    }
    let cos_half_angle = rule.half_angle.cos();
    let standing = (0..n)
        .filter(|&i| {
            let heading = now.headings[i];
            let (c, s) = (heading.cos(), heading.sin());
            let speed = speed_along([c, s], space.displacement(before[i], now.positions[i]), dt);
            let avoiding = now.avoiding.get(i).copied().unwrap_or(true);
            let someone_ahead = || {
                (0..n).filter(|&j| j != i).any(|j| {
                    let offset = space.displacement(now.positions[i], now.positions[j]);
                    let distance = crate::hypot::hypot(offset[0], offset[1]);
                    distance < rule.range && cosine_to([c, s], offset, distance) >= cos_half_angle
                })
            };
            // The pairwise search only for robots that are stopped and not avoiding.
            !avoiding && speed.abs() < rule.max_speed && someone_ahead()
        })
        .count();
    100.0 * standing as f64 / n as f64
}

/// The speed along the unit heading `[cos, sin]` of a `displacement` made in `dt`.
fn speed_along([c, s]: [f64; 2], [dx, dy]: [f64; 2], dt: f64) -> f64 {
    (dx * c + dy * s) / dt
}

/// The cosine of the angle between the unit heading `[cos, sin]` and an `offset` of length
/// `distance` (0 for no offset).
fn cosine_to([c, s]: [f64; 2], [x, y]: [f64; 2], distance: f64) -> f64 {
    (x * c + y * s) / distance.max(f64::MIN_POSITIVE)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPACE: Space = Space::Bounded {
        width: 9.0,
        height: 6.0,
    };

    fn percent(before: &[[f64; 2]], now: &[[f64; 2]], headings: &[f64], avoiding: &[bool]) -> f64 {
        let sample = StandOffSample {
            time: 1.0,
            positions: now,
            headings,
            avoiding,
        };
        stand_off_percent(&StandOffRule::ROBOTS, &SPACE, Some((0.0, before)), &sample)
    }

    #[test]
    fn two_stopped_robots_facing_each_other_stand_off_and_moving_or_avoiding_ones_do_not() {
        let facing = [[2.0, 3.0], [2.6, 3.0]];
        let headings = [0.0, std::f64::consts::PI];
        assert_eq!(percent(&facing, &facing, &headings, &[false, false]), 100.0);
        // Robot 0 moved 1 cm forward in a second: faster than 5 mm/s.
        let moved = [[2.01, 3.0], [2.6, 3.0]];
        assert_eq!(percent(&facing, &moved, &headings, &[false, false]), 50.0);
        assert_eq!(percent(&facing, &facing, &headings, &[true, false]), 50.0);
        // Back to back: nobody ahead.
        assert_eq!(
            percent(&facing, &facing, &[std::f64::consts::PI, 0.0], &[false; 2]),
            0.0
        );
        // Facing, but 2 m apart.
        let far = [[2.0, 3.0], [4.0, 3.0]];
        assert_eq!(percent(&far, &far, &headings, &[false; 2]), 0.0);
    }

    #[test]
    fn without_a_known_speed_nobody_stands_off() {
        let p = [[2.0, 3.0], [2.6, 3.0]];
        let sample = StandOffSample {
            time: 1.0,
            positions: &p,
            headings: &[0.0, 3.0],
            avoiding: &[false; 2],
        };
        let rule = StandOffRule::ROBOTS;
        assert_eq!(stand_off_percent(&rule, &SPACE, None, &sample), 0.0);
        assert_eq!(
            stand_off_percent(&rule, &SPACE, Some((0.0, &p[..1])), &sample),
            0.0
        );
        assert_eq!(
            stand_off_percent(&rule, &SPACE, Some((1.0, &p)), &sample),
            0.0
        );
    }

    /// Known answers, found missing by cargo-mutants (docs/testing.md).
    #[test]
    fn speed_and_bearing_are_taken_along_the_heading() {
        let (s, c) = (std::f64::consts::PI / 3.0).sin_cos();
        assert!(
            (speed_along([c, s], [0.3, 0.4], 2.0) - (0.15 + 0.2 * 3f64.sqrt()) / 2.0).abs() < 1e-15
        );
        assert!((cosine_to([c, s], [1.0, 0.0], 1.0) - 0.5).abs() < 1e-15);
        assert!((cosine_to([c, s], [1.0, 3f64.sqrt()], 2.0) - 1.0).abs() < 1e-15);
        assert!((cosine_to([1.0, 0.0], [1.0, 3f64.sqrt()], 2.0) - 0.5).abs() < 1e-15);
        assert_eq!(cosine_to([1.0, 0.0], [0.0, 0.0], 0.0), 0.0);
    }

    #[test]
    fn the_range_and_the_speed_limit_are_strict() {
        // A neighbour exactly at the range is not within it.
        let at_range = [[2.0, 3.0], [3.5, 3.0]];
        let facing = [0.0, std::f64::consts::PI];
        assert_eq!(percent(&at_range, &at_range, &facing, &[false; 2]), 0.0);
        // Moving exactly at the speed limit is not stopped (0.25 m in 1 s, exact in binary).
        let rule = StandOffRule {
            max_speed: 0.25,
            ..StandOffRule::ROBOTS
        };
        let before = [[2.0, 3.0], [2.5, 3.0]];
        let now = [[2.25, 3.0], [2.5, 3.0]];
        let sample = StandOffSample {
            time: 1.0,
            positions: &now,
            headings: &facing,
            avoiding: &[false; 2],
        };
        assert_eq!(
            stand_off_percent(&rule, &SPACE, Some((0.0, &before)), &sample),
            50.0
        );
    }

    #[test]
    fn the_agents_rule_scales_with_cruising_speed_and_radius() {
        let rule = StandOffRule::agents(0.055, 0.6);
        assert!((rule.max_speed - 0.1).abs() < 1e-15);
        assert!((rule.range - 1.485).abs() < 1e-12);
        assert_eq!(rule.half_angle, std::f64::consts::FRAC_PI_4);
    }
}
