//! Ideal turning, a rung of the embodiment ladder: the twin's robots turn at the idealised model's
//! rate whatever their speed, with no wheel saturation. Off by default; the onboard controller is
//! unchanged, the twin rewrites the wheel targets of its vision commands.
//!
//! Onboard, `left/right = KAP v (1 +- dpsi / pi)`: the wheels differ by `2 KAP v dpsi / pi`, so
//! the turning rate grows with the speed and a robot at rest cannot turn. The idealised agent
//! turns by `dpsi` per step whatever its speed, and a step stands for `step_s` seconds. Here the
//! wheels keep the command's mean `KAP v` and differ by what turns the robot at `dpsi / step_s`
//! rad/s on its wheel track.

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
}

impl Default for IdealTurning {
    fn default() -> Self {
        Self {
            step_s: 10.0 / (90.0 * 0.36),
        }
    }
}

impl IdealTurning {
    /// The wheel targets that drive forward at the mean of `command` (the onboard wheel command)
    /// and turn right at `dpsi / step_s` rad/s for `dpsi > 0`, as the onboard mapping's sign.
    pub fn targets(&self, command: [f64; 2], dpsi: f64, model: &RobotModel) -> MotorTargets {
        let forward = (command[0] + command[1]) / 2.0;
        let rate = dpsi / self.step_s;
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
        Range::POSITIVE
            .check(self.step_s)
            .map(|_| ())
            .map_err(|e| format!("ideal_turning.step_s: {e}"))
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
        let spin = ideal.targets([0.0, 0.0], 0.5, &model);
        assert!(spin.left > 0 && spin.right == -spin.left, "{spin:?}");
        // The wheels' difference gives dpsi / step_s on the track.
        let rate = (spin.left - spin.right) as f64 * model.motors.forward_mm_s_per_unit
            / 1000.0
            / model.wheels.track_m;
        assert!((rate - 0.5 / ideal.step_s).abs() < 0.01, "{rate}");
        // At cruising speed the same difference rides on the command's mean.
        let cruise = ideal.targets([100.0, 80.0], 0.5, &model);
        assert_eq!(cruise.left - cruise.right, spin.left - spin.right);
        assert_eq!(cruise.left + cruise.right, 180);
        assert_eq!(
            IdealTurning::unsaturated(&model).motors.saturation_units,
            32767.0
        );
        assert!(IdealTurning { step_s: 0.0 }.validate().is_err());
    }
}
