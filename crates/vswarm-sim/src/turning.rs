//! Ideal turning, a rung of the embodiment ladder: the twin's robots turn at the idealised model's
//! rate whatever their speed, with no wheel saturation. Off by default; the onboard controller is
//! unchanged, the twin rewrites the wheel targets of its vision commands.
//!
//! Onboard, `left/right = KAP v (1 +- dpsi / pi)`: the wheels differ by `2 KAP v dpsi / pi`, so
//! the turning rate grows with the speed and a robot at rest cannot turn. The idealised agent
//! turns by `dpsi` per step whatever its speed, and a step stands for `step_s` seconds. Here the
//! wheels keep the command's mean `KAP v` and differ by what turns the robot at `dpsi / step_s`
//! rad/s on its wheel track.
//!
//! Two settings make the rungs between ideal turning and the onboard mapping, for the
//! dose-response study: `turn_scale` multiplies the rate (k = 1/17 is the onboard mapping's
//! cruising ratio, without its dependence on speed), and `proportional_to_speed` scales it by the
//! command's mean over the cruising `KAP V0` (the onboard mapping's dependence on speed, at the
//! idealised gain).

use serde::{Deserialize, Serialize};
use vswarm_controller::motors::MotorTargets;
use vswarm_spec::{Range, RobotModel};

/// The wheel saturation ideal turning sets: far above any command (the motor registers' range).
pub const UNSATURATED_UNITS: f64 = 32767.0;

/// The settings of ideal turning.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdealTurning {
    /// Seconds one idealised step stands for (1 px/step = 90 units = 32.4 mm/s, 1 px = 1 cm).
    pub step_s: f64,
    /// The turn-rate multiplier k (1 is the idealised rate; left out of serialised configs).
    #[serde(skip_serializing_if = "is_one")]
    pub turn_scale: f64,
    /// Whether the rate is also scaled by the command's mean speed over the cruising `KAP V0`.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub proportional_to_speed: bool,
}

fn is_one(x: &f64) -> bool {
    *x == 1.0
}

impl Default for IdealTurning {
    fn default() -> Self {
        Self {
            step_s: 10.0 / (90.0 * 0.36),
            turn_scale: 1.0,
            proportional_to_speed: false,
        }
    }
}

impl IdealTurning {
    /// The wheel targets that drive forward at the mean of `command` (the onboard wheel command)
    /// and turn right at `k dpsi / step_s` rad/s for `dpsi > 0`, as the onboard mapping's sign;
    /// with `proportional_to_speed`, times the mean over `cruise_units` (the onboard `KAP V0`).
    pub fn targets(
        &self,
        command: [f64; 2],
        dpsi: f64,
        cruise_units: f64,
        model: &RobotModel,
    ) -> MotorTargets {
        let forward = (command[0] + command[1]) / 2.0;
        let mut rate = dpsi / self.step_s;
        if self.turn_scale != 1.0 {
            rate *= self.turn_scale;
        }
        if self.proportional_to_speed {
            rate *= forward / cruise_units;
        }
        let wheel_m_s = rate * model.wheels.track_m / 2.0;
        let units = wheel_m_s * 1000.0 / model.motors.forward_mm_s_per_unit;
        MotorTargets::from_commands(forward + units, forward - units)
    }

    /// The robot model the physics runs: `model` without wheel saturation.
    pub fn unsaturated(model: &RobotModel) -> RobotModel {
        let mut lifted = model.clone();
        lifted.motors.saturation_units = UNSATURATED_UNITS;
        lifted
    }

    /// Checks the settings; the error names the key.
    pub fn validate(&self) -> Result<(), String> {
        for (key, value) in [("step_s", self.step_s), ("turn_scale", self.turn_scale)] {
            Range::POSITIVE
                .check(value)
                .map_err(|e| format!("ideal_turning.{key}: {e}"))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> RobotModel {
        let root = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
        vswarm_spec::load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap()
    }

    #[test]
    fn the_turn_does_not_depend_on_the_speed_and_a_robot_at_rest_turns() {
        let model = model();
        let ideal = IdealTurning::default();
        // At rest the onboard command is (0, 0); ideal turning still spins the robot.
        let spin = ideal.targets([0.0, 0.0], 0.5, 90.0, &model);
        assert!(spin.left > 0 && spin.right == -spin.left, "{spin:?}");
        // The wheels' difference gives dpsi / step_s on the track.
        let rate = (spin.left - spin.right) as f64 * model.motors.forward_mm_s_per_unit
            / 1000.0
            / model.wheels.track_m;
        assert!((rate - 0.5 / ideal.step_s).abs() < 0.01, "{rate}");
        // At cruising speed the same difference rides on the command's mean.
        let cruise = ideal.targets([100.0, 80.0], 0.5, 90.0, &model);
        assert_eq!(cruise.left - cruise.right, spin.left - spin.right);
        assert_eq!(cruise.left + cruise.right, 180);
        assert_eq!(
            IdealTurning::unsaturated(&model).motors.saturation_units,
            32767.0
        );
        let bad = |step_s, turn_scale| IdealTurning {
            step_s,
            turn_scale,
            ..IdealTurning::default()
        };
        assert!(
            bad(0.0, 1.0)
                .validate()
                .unwrap_err()
                .contains("ideal_turning.step_s")
        );
        for k in [0.0, -0.5, f64::NAN] {
            assert!(
                bad(1.0, k)
                    .validate()
                    .unwrap_err()
                    .contains("ideal_turning.turn_scale")
            );
        }
    }

    #[test]
    fn the_ladders_rungs_scale_the_turn_and_tie_it_to_the_speed() {
        let model = model();
        let ideal = IdealTurning::default();
        let difference = |t: MotorTargets| t.left - t.right;
        let full = difference(ideal.targets([90.0, 90.0], 0.5, 90.0, &model));
        let seventeenth = IdealTurning {
            turn_scale: 1.0 / 17.0,
            ..ideal.clone()
        };
        let scaled = difference(seventeenth.targets([90.0, 90.0], 0.5, 90.0, &model));
        assert!(
            (f64::from(scaled) - f64::from(full) / 17.0).abs() <= 1.0,
            "{scaled} {full}"
        );
        // The same at rest (but for each wheel's truncation to whole units): the scaled turn
        // does not depend on the speed.
        let at_rest = difference(seventeenth.targets([0.0, 0.0], 0.5, 90.0, &model));
        assert!((at_rest - scaled).abs() <= 1, "{at_rest} {scaled}");
        let proportional = IdealTurning {
            proportional_to_speed: true,
            ..ideal.clone()
        };
        // At the cruising speed the idealised rate, at half of it half, at rest none.
        assert_eq!(
            difference(proportional.targets([90.0, 90.0], 0.5, 90.0, &model)),
            full
        );
        let half = difference(proportional.targets([45.0, 45.0], 0.5, 90.0, &model));
        assert!(
            (f64::from(half) - f64::from(full) / 2.0).abs() <= 1.0,
            "{half} {full}"
        );
        assert_eq!(
            difference(proportional.targets([0.0, 0.0], 0.5, 90.0, &model)),
            0
        );
    }
}
