//! The IR collision-avoidance routine as a state machine driven by the time passed in.
//!
//! A back trigger stops both wheels for a while. A front trigger turns the robot (90 degrees right
//! without interruption when the obstacle is straight ahead and symmetric, else 40 degrees away from
//! the stronger side) and then drives a short step forward. A new trigger during a 40 degree turn
//! restarts the routine with the new readings; the other manoeuvres run to their end. Durations come
//! from the motor calibration, as the onboard code computes them.

use serde::{Deserialize, Serialize};

use crate::motors::{MotorCalibration, MotorTargets};
use crate::sentinel::Trigger;

/// Settings of the avoidance routine (the onboard values by default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AvoidanceConfig {
    /// Wheel target magnitude while turning in place.
    pub turn_units: i32,
    /// Wheel target while stepping forward.
    pub forward_units: i32,
    /// Length of the forward step after a turn, mm.
    pub forward_mm: f64,
    /// Turn away from the stronger side, degrees.
    pub side_turn_deg: f64,
    /// The blind turn to the right for a symmetric obstacle ahead, degrees.
    pub blind_turn_deg: f64,
    /// How long a back trigger stops the wheels, seconds.
    pub back_stop_s: f64,
    /// `|L - R|` below this counts as symmetric (L, R the means of sensors 0-1 and 3-4).
    pub symmetry_margin: f64,
    /// The blind turn is taken only while the centre sensor reads below this.
    pub centre_limit: i32,
}

impl Default for AvoidanceConfig {
    fn default() -> Self {
        Self {
            turn_units: 125,
            forward_units: 125,
            forward_mm: 20.0,
            side_turn_deg: 40.0,
            blind_turn_deg: 90.0,
            back_stop_s: 0.5,
            symmetry_margin: 500.0,
            centre_limit: 3000,
        }
    }
}

/// One manoeuvre of the avoidance routine.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Manoeuvre {
    /// Both wheels stopped after a back trigger.
    BackStop,
    /// The uninterruptible 90 degree turn to the right.
    BlindTurnRight,
    /// A 40 degree turn to the right, restarted by a new trigger.
    TurnRight,
    /// A 40 degree turn to the left, restarted by a new trigger.
    TurnLeft,
    /// The forward step after a turn.
    Forward,
}

impl Manoeuvre {
    /// Whether a new trigger restarts the routine during this manoeuvre.
    pub fn interruptible(self) -> bool {
        matches!(self, Manoeuvre::TurnRight | Manoeuvre::TurnLeft)
    }

    fn targets(self, config: &AvoidanceConfig) -> MotorTargets {
        let turn = config.turn_units;
        match self {
            Manoeuvre::BackStop => MotorTargets::STOP,
            Manoeuvre::BlindTurnRight | Manoeuvre::TurnRight => MotorTargets {
                left: turn,
                right: -turn,
            },
            Manoeuvre::TurnLeft => MotorTargets {
                left: -turn,
                right: turn,
            },
            Manoeuvre::Forward => MotorTargets {
                left: config.forward_units,
                right: config.forward_units,
            },
        }
    }
}

/// The routine's state: idle, or a manoeuvre with the time it ends.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Avoidance {
    current: Option<(Manoeuvre, f64)>,
}

impl Avoidance {
    /// The manoeuvre under way, if any.
    pub fn manoeuvre(&self) -> Option<Manoeuvre> {
        self.current.map(|(m, _)| m)
    }

    /// The wheel targets of the manoeuvre under way.
    pub fn targets(&self, config: &AvoidanceConfig) -> Option<MotorTargets> {
        self.manoeuvre().map(|m| m.targets(config))
    }

    /// Ends manoeuvres whose time is over at `time`, chaining a turn into the forward step.
    ///
    /// Each next manoeuvre starts at the scheduled end of the previous one, so durations do not
    /// depend on how often the controller is stepped.
    pub fn advance(&mut self, config: &AvoidanceConfig, calibration: &MotorCalibration, time: f64) {
        while let Some((manoeuvre, end)) = self.current {
            if time < end {
                return;
            }
            self.current = match manoeuvre {
                Manoeuvre::BlindTurnRight | Manoeuvre::TurnRight | Manoeuvre::TurnLeft => {
                    let step = calibration
                        .forward_duration(config.forward_mm, config.forward_units as f64);
                    Some((Manoeuvre::Forward, end + step))
                }
                Manoeuvre::BackStop | Manoeuvre::Forward => None,
            };
        }
    }

    /// Starts the routine for `trigger` at `time` unless an uninterruptible manoeuvre is under way.
    /// Returns whether the trigger was taken.
    pub fn on_trigger(
        &mut self,
        config: &AvoidanceConfig,
        calibration: &MotorCalibration,
        time: f64,
        trigger: &Trigger,
    ) -> bool {
        if self.manoeuvre().is_some_and(|m| !m.interruptible()) {
            return false;
        }
        let turn_units = config.turn_units as f64;
        self.current = Some(match trigger {
            Trigger::Back(_) => (Manoeuvre::BackStop, time + config.back_stop_s),
            Trigger::Front(prox) => {
                let left = (prox[0] + prox[1]) as f64 / 2.0;
                let right = (prox[3] + prox[4]) as f64 / 2.0;
                if (left - right).abs() < config.symmetry_margin && prox[2] < config.centre_limit {
                    let duration = calibration.turn_duration(config.blind_turn_deg, turn_units);
                    (Manoeuvre::BlindTurnRight, time + duration)
                } else {
                    let duration = calibration.turn_duration(config.side_turn_deg, turn_units);
                    let away = if left > right {
                        Manoeuvre::TurnRight
                    } else {
                        Manoeuvre::TurnLeft
                    };
                    (away, time + duration)
                }
            }
        });
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (AvoidanceConfig, MotorCalibration, Avoidance) {
        (
            AvoidanceConfig::default(),
            MotorCalibration::default(),
            Avoidance::default(),
        )
    }

    /// Steps the routine at 100 Hz from `from` and returns (manoeuvre, start time) of each phase.
    fn phases(
        a: &mut Avoidance,
        cfg: &AvoidanceConfig,
        cal: &MotorCalibration,
        from: f64,
    ) -> Vec<(Option<Manoeuvre>, f64)> {
        let mut seen = vec![(a.manoeuvre(), from)];
        for k in 1..500 {
            let t = from + k as f64 * 0.001 * 10.0;
            a.advance(cfg, cal, t);
            if a.manoeuvre() != seen.last().unwrap().0 {
                seen.push((a.manoeuvre(), t));
            }
        }
        seen
    }

    #[test]
    fn back_trigger_stops_for_half_a_second() {
        let (cfg, cal, mut a) = setup();
        assert!(a.on_trigger(&cfg, &cal, 1.0, &Trigger::Back([0, 0, 0, 0, 0, 2500, 2500])));
        assert_eq!(a.targets(&cfg), Some(MotorTargets::STOP));
        let seen = phases(&mut a, &cfg, &cal, 1.0);
        assert_eq!(seen.len(), 2);
        assert_eq!(seen[1].0, None);
        assert!((seen[1].1 - 1.5).abs() < 0.011);
    }

    #[test]
    fn symmetric_obstacle_ahead_is_a_blind_right_turn_then_forward() {
        let (cfg, cal, mut a) = setup();
        let prox = [2100, 2100, 2500, 2000, 2000, 0, 0];
        a.on_trigger(&cfg, &cal, 0.0, &Trigger::Front(prox));
        assert_eq!(a.manoeuvre(), Some(Manoeuvre::BlindTurnRight));
        assert_eq!(
            a.targets(&cfg),
            Some(MotorTargets {
                left: 125,
                right: -125
            })
        );
        // Uninterruptible: a new trigger is refused.
        assert!(!a.on_trigger(
            &cfg,
            &cal,
            0.5,
            &Trigger::Front([3000, 3000, 0, 0, 0, 0, 0])
        ));
        let seen = phases(&mut a, &cfg, &cal, 0.0);
        let kinds: Vec<_> = seen.iter().map(|s| s.0).collect();
        assert_eq!(
            kinds,
            vec![
                Some(Manoeuvre::BlindTurnRight),
                Some(Manoeuvre::Forward),
                None
            ]
        );
        // 90 deg at 48.25 deg/s = 1.865 s, then 20 mm at 45 mm/s = 0.444 s.
        assert!((seen[1].1 - 1.865).abs() < 0.011, "{:?}", seen);
        assert!((seen[2].1 - (1.865 + 0.444)).abs() < 0.011, "{:?}", seen);
    }

    #[test]
    fn strong_centre_or_asymmetry_turns_forty_degrees_away() {
        let (cfg, cal, mut a) = setup();
        // Symmetric but the centre reads 3000 or more: not the blind turn; L == R turns left.
        a.on_trigger(
            &cfg,
            &cal,
            0.0,
            &Trigger::Front([2500, 2500, 3500, 2500, 2500, 0, 0]),
        );
        assert_eq!(a.manoeuvre(), Some(Manoeuvre::TurnLeft));
        // Obstacle on the left (L > R by 500 or more): turn right.
        let mut a = Avoidance::default();
        a.on_trigger(
            &cfg,
            &cal,
            0.0,
            &Trigger::Front([3000, 2600, 1000, 0, 0, 0, 0]),
        );
        assert_eq!(a.manoeuvre(), Some(Manoeuvre::TurnRight));
        let seen = phases(&mut a, &cfg, &cal, 0.0);
        assert!((seen[1].1 - 40.0 / 48.25).abs() < 0.011, "{:?}", seen);
        assert_eq!(seen[1].0, Some(Manoeuvre::Forward));
        // Obstacle on the right: turn left.
        let mut a = Avoidance::default();
        a.on_trigger(
            &cfg,
            &cal,
            0.0,
            &Trigger::Front([0, 0, 1000, 2600, 3000, 0, 0]),
        );
        assert_eq!(a.manoeuvre(), Some(Manoeuvre::TurnLeft));
        assert_eq!(
            a.targets(&cfg),
            Some(MotorTargets {
                left: -125,
                right: 125
            })
        );
    }

    #[test]
    fn a_trigger_during_a_side_turn_restarts_with_the_new_readings() {
        let (cfg, cal, mut a) = setup();
        a.on_trigger(
            &cfg,
            &cal,
            0.0,
            &Trigger::Front([3000, 2600, 1000, 0, 0, 0, 0]),
        );
        a.advance(&cfg, &cal, 0.5);
        assert_eq!(a.manoeuvre(), Some(Manoeuvre::TurnRight));
        assert!(a.on_trigger(
            &cfg,
            &cal,
            0.5,
            &Trigger::Front([0, 0, 1000, 2600, 3000, 0, 0])
        ));
        assert_eq!(a.manoeuvre(), Some(Manoeuvre::TurnLeft));
        // The restarted turn lasts its full 0.829 s from the restart.
        a.advance(&cfg, &cal, 0.5 + 0.82);
        assert_eq!(a.manoeuvre(), Some(Manoeuvre::TurnLeft));
        a.advance(&cfg, &cal, 0.5 + 0.84);
        assert_eq!(a.manoeuvre(), Some(Manoeuvre::Forward));
        // The forward step is not interruptible.
        assert!(!a.on_trigger(&cfg, &cal, 1.4, &Trigger::Back([0; 7])));
    }

    #[test]
    fn a_late_step_chains_phases_from_their_scheduled_ends() {
        let (cfg, cal, mut a) = setup();
        a.on_trigger(
            &cfg,
            &cal,
            0.0,
            &Trigger::Front([3000, 2600, 1000, 0, 0, 0, 0]),
        );
        // One step past the turn's end but before the forward step's end.
        a.advance(&cfg, &cal, 40.0 / 48.25 + 0.4);
        assert_eq!(a.manoeuvre(), Some(Manoeuvre::Forward));
        a.advance(&cfg, &cal, 40.0 / 48.25 + 20.0 / 45.0 + 1e-6);
        assert_eq!(a.manoeuvre(), None);
    }
}
