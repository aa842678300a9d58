//! Motor targets and the robots' measured motor calibration.

use serde::{Deserialize, Serialize};

/// Two wheel targets in Thymio motor units (the Thymio accepts integers and saturates at +-500).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct MotorTargets {
    pub left: i32,
    pub right: i32,
}

impl MotorTargets {
    /// Both wheels stopped.
    pub const STOP: MotorTargets = MotorTargets { left: 0, right: 0 };

    /// Targets from real-valued wheel commands, truncated towards zero as the onboard code's
    /// integer conversion does.
    pub fn from_commands(left: f64, right: f64) -> Self {
        Self {
            left: truncate(left),
            right: truncate(right),
        }
    }
}

fn truncate(x: f64) -> i32 {
    if x.is_nan() {
        0
    } else {
        x.trunc().clamp(i32::MIN as f64, i32::MAX as f64) as i32
    }
}

/// How motor units translate to motion, as measured on the swarm's robots.
///
/// The avoidance routine derives its turn and move durations from these numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotorCalibration {
    /// Forward speed per motor unit, mm/s.
    pub forward_mm_s_per_unit: f64,
    /// Backward speed per motor unit, mm/s.
    pub backward_mm_s_per_unit: f64,
    /// Rotation rate per motor unit when spinning in place with (n, -n), degrees per second.
    pub spin_deg_s_per_unit: f64,
}

impl Default for MotorCalibration {
    fn default() -> Self {
        Self {
            forward_mm_s_per_unit: 0.36,
            backward_mm_s_per_unit: 0.325,
            spin_deg_s_per_unit: 0.386,
        }
    }
}

impl MotorCalibration {
    /// Seconds to turn `degrees` in place at wheel targets (+-`units`).
    pub fn turn_duration(&self, degrees: f64, units: f64) -> f64 {
        degrees.abs() / (units.abs() * self.spin_deg_s_per_unit)
    }

    /// Seconds to drive `millimetres` forward at `units` on both wheels.
    pub fn forward_duration(&self, millimetres: f64, units: f64) -> f64 {
        millimetres.abs() / (units.abs() * self.forward_mm_s_per_unit)
    }
}

/// The onboard mapping from model speed and turn to wheel commands:
/// `left = KAP v (1 + dpsi/pi)`, `right = KAP v (1 - dpsi/pi)`; `dpsi > 0` turns right.
pub fn wheel_commands(kap: f64, v: f64, dpsi: f64) -> (f64, f64) {
    let turn = dpsi / std::f64::consts::PI;
    (kap * v * (1.0 + turn), kap * v * (1.0 - turn))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calibration_gives_the_onboard_timings() {
        let cal = MotorCalibration::default();
        // 125 units spin at 48.25 deg/s: 40 deg in 0.829 s, 90 deg in 1.865 s.
        assert!((cal.turn_duration(40.0, 125.0) - 40.0 / 48.25).abs() < 1e-12);
        assert!((cal.turn_duration(90.0, 125.0) - 1.8653).abs() < 1e-4);
        // 125 units forward is 45 mm/s: 20 mm in 0.444 s.
        assert!((cal.forward_duration(20.0, 125.0) - 20.0 / 45.0).abs() < 1e-12);
    }

    #[test]
    fn mapping_turns_right_for_positive_dpsi() {
        let (l, r) = wheel_commands(1.0, 100.0, std::f64::consts::PI / 2.0);
        assert_eq!((l, r), (150.0, 50.0));
        assert_eq!(wheel_commands(1.0, 0.0, 2.0), (0.0, 0.0));
    }

    #[test]
    fn targets_truncate_towards_zero() {
        assert_eq!(
            MotorTargets::from_commands(99.9, -99.9),
            MotorTargets {
                left: 99,
                right: -99
            }
        );
        assert_eq!(MotorTargets::from_commands(f64::NAN, 1e12).left, 0);
    }
}
