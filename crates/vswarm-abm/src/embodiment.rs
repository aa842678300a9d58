//! The robots' embodiment brought into the idealised model one part at a time, for the embodiment
//! ladder of the sim-to-real study: the robots' timing (vision at the camera's rate, the onboard
//! speed update in seconds, an optional latency) and their kinematics (the onboard motor mapping,
//! where turning is proportional to forward speed, and wheel saturation). Both are off by default,
//! so the model stays the paper's.
//!
//! Units: the idealised model's lengths are px (1 px = 1 cm in the robot studies) and its time is
//! steps. With the agents' preferred speed of 1 px/step standing for the robots' 90 motor units
//! (32.4 mm/s), a step is 10 mm / 32.4 mm/s = 0.3086 s.

use serde::{Deserialize, Serialize};
use vswarm_spec::Range;

use crate::error::ConfigError;

/// Seconds a step stands for: 1 px (10 mm) at 90 motor units of 0.36 mm/s each.
pub const ROBOT_STEP_S: f64 = 10.0 / (90.0 * 0.36);

/// How far the model is made robot-like; see the module docs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Embodiment {
    /// Seconds one step stands for (used by `timing` and `kinematics`).
    pub step_s: f64,
    /// The robots' timing; `None` is the paper's: every agent decides at every step.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing: Option<RobotTiming>,
    /// The robots' kinematics; `None` is the paper's: heading and speed change as commanded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kinematics: Option<RobotKinematics>,
    /// The turn-rate multiplier k of the dose-response study: every turn, idealised or through
    /// the kinematics, times k (1, the paper's, is left out of serialised configurations).
    #[serde(skip_serializing_if = "is_one")]
    pub turn_scale: f64,
}

fn is_one(x: &f64) -> bool {
    *x == 1.0
}

impl Default for Embodiment {
    fn default() -> Self {
        Self {
            step_s: ROBOT_STEP_S,
            timing: None,
            kinematics: None,
            turn_scale: 1.0,
        }
    }
}

/// The onboard loop's timing: a frame every `camera_period_s`, its command taking effect
/// `latency_s` after the capture, and the onboard speed update `v += dv dt` with `dt` the seconds
/// since the last cycle (the idealised model adds `dv` once per step). The command holds until
/// the next: its turn is a rate (rad per step), its speed the integrated one, clamped to
/// `max_speed` before each update as onboard.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotTiming {
    /// Seconds between camera frames (0.2: the robots' 5 Hz).
    pub camera_period_s: f64,
    /// Seconds from capture to the command (0: the twin's default).
    pub latency_s: f64,
    /// The onboard speed clamp, px/step (400 units / 90 units per px/step).
    pub max_speed: f64,
}

impl Default for RobotTiming {
    fn default() -> Self {
        Self {
            camera_period_s: 0.2,
            latency_s: 0.0,
            max_speed: 400.0 / 90.0,
        }
    }
}

/// The onboard motor mapping and the Thymio's motors: wheels at `V (1 +- dpsi / pi)` with
/// `V = units_per_speed * v` motor units, truncated to integers and saturated at
/// `saturation_units`; the agent moves at the wheels' mean speed and turns at their difference,
/// both through the robots' measured calibration. An agent at rest cannot turn.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotKinematics {
    /// Motor units per px/step of model speed (90: v0 = 1 px/step is the robots' 90 units).
    pub units_per_speed: f64,
    /// Wheel speed per forward unit, mm/s.
    pub forward_mm_s_per_unit: f64,
    /// Wheel speed per backward unit, mm/s.
    pub backward_mm_s_per_unit: f64,
    /// Spin rate per unit with wheels (n, -n), deg/s.
    pub spin_deg_s_per_unit: f64,
    /// Wheel targets are clamped to +-this.
    pub saturation_units: f64,
    /// Millimetres per px.
    pub mm_per_px: f64,
}

impl Default for RobotKinematics {
    fn default() -> Self {
        Self {
            units_per_speed: 90.0,
            forward_mm_s_per_unit: 0.36,
            backward_mm_s_per_unit: 0.325,
            spin_deg_s_per_unit: 0.386,
            saturation_units: 500.0,
            mm_per_px: 10.0,
        }
    }
}

/// How an agent moves under a command: forward speed (px/step) and turning rate (rad/step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    pub speed: f64,
    pub turn: f64,
}

impl RobotKinematics {
    /// The motion of the wheels commanded by speed `v` (px/step) and turn `dpsi` (rad, positive
    /// counter-clockwise as in the idealised model), over steps of `step_s` seconds.
    pub fn motion(&self, v: f64, dpsi: f64, step_s: f64) -> Motion {
        let drive = self.units_per_speed * v;
        let wheel = |sign: f64| {
            let units = (drive * (1.0 + sign * dpsi / std::f64::consts::PI)).trunc();
            units.clamp(-self.saturation_units, self.saturation_units)
        };
        // The outer wheel of a counter-clockwise turn is the right one.
        let (outer, inner) = (wheel(1.0), wheel(-1.0));
        let mm_s = |units: f64| {
            units
                * if units >= 0.0 {
                    self.forward_mm_s_per_unit
                } else {
                    self.backward_mm_s_per_unit
                }
        };
        let forward_mm_s = (mm_s(outer) + mm_s(inner)) / 2.0;
        let turn_rad_s = ((outer - inner) / 2.0 * self.spin_deg_s_per_unit).to_radians();
        Motion {
            speed: forward_mm_s / self.mm_per_px * step_s,
            turn: turn_rad_s * step_s,
        }
    }
}

impl Embodiment {
    /// Whether this is the default (left out of serialised configurations, so that theirs stay
    /// what they were before the embodiment existed).
    pub fn is_idealised_default(&self) -> bool {
        *self == Self::default()
    }

    /// The motion commanded by speed `v` and turn `dpsi`, its turn times [`Self::turn_scale`].
    pub fn motion(&self, v: f64, dpsi: f64) -> Motion {
        let motion = match &self.kinematics {
            Some(k) => k.motion(v, dpsi, self.step_s),
            None => Motion {
                speed: v,
                turn: dpsi,
            },
        };
        Motion {
            turn: motion.turn * self.turn_scale,
            ..motion
        }
    }

    /// Checks every setting; the error names it.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let positive = |key: &'static str, v: f64| ConfigError::check(key, v, Range::POSITIVE);
        positive("embodiment.step_s", self.step_s)?;
        positive("embodiment.turn_scale", self.turn_scale)?;
        if let Some(t) = &self.timing {
            positive("embodiment.timing.camera_period_s", t.camera_period_s)?;
            positive("embodiment.timing.max_speed", t.max_speed)?;
            ConfigError::check(
                "embodiment.timing.latency_s",
                t.latency_s,
                Range::NON_NEGATIVE,
            )?;
        }
        if let Some(k) = &self.kinematics {
            positive("embodiment.kinematics.units_per_speed", k.units_per_speed)?;
            positive(
                "embodiment.kinematics.forward_mm_s_per_unit",
                k.forward_mm_s_per_unit,
            )?;
            positive(
                "embodiment.kinematics.backward_mm_s_per_unit",
                k.backward_mm_s_per_unit,
            )?;
            positive(
                "embodiment.kinematics.spin_deg_s_per_unit",
                k.spin_deg_s_per_unit,
            )?;
            positive("embodiment.kinematics.saturation_units", k.saturation_units)?;
            positive("embodiment.kinematics.mm_per_px", k.mm_per_px)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cruising_straight_is_one_px_per_step_and_at_rest_there_is_no_turn() {
        let k = RobotKinematics::default();
        let straight = k.motion(1.0, 0.0, ROBOT_STEP_S);
        assert!((straight.speed - 1.0).abs() < 1e-12, "{straight:?}");
        assert_eq!(straight.turn, 0.0);
        assert_eq!(k.motion(0.0, 2.0, ROBOT_STEP_S).turn, 0.0);
    }

    #[test]
    fn turning_follows_the_onboard_mapping_and_saturates() {
        let k = RobotKinematics::default();
        // v = 1 (90 units), dpsi = 1 rad: wheels 118 and 61 units after truncation, a
        // difference of 57 units: 28.5 * 0.386 deg/s = 0.192 rad/s, 0.0592 rad a step.
        let m = k.motion(1.0, 1.0, ROBOT_STEP_S);
        let expected = (28.5f64 * 0.386).to_radians() * ROBOT_STEP_S;
        assert!((m.turn - expected).abs() < 1e-12, "{m:?}");
        // The same turn command at half the speed turns about half as fast.
        let half = k.motion(0.5, 1.0, ROBOT_STEP_S);
        assert!((half.turn / m.turn - 0.5).abs() < 0.05, "{half:?}");
        // Backwards the turn reverses, and the wheels are slower per unit.
        let back = k.motion(-1.0, 1.0, ROBOT_STEP_S);
        assert!(
            back.turn < 0.0 && back.speed > -1.0 && back.speed < -0.85,
            "{back:?}"
        );
        // 400 units with dpsi = pi asks for 800 and 0: the outer wheel stops at 500.
        let fast = k.motion(400.0 / 90.0, std::f64::consts::PI, ROBOT_STEP_S);
        let saturated = (250.0f64 * 0.386).to_radians() * ROBOT_STEP_S;
        assert!((fast.turn - saturated).abs() < 1e-12, "{fast:?}");
    }

    #[test]
    fn bad_settings_are_named() {
        let mut e = Embodiment {
            timing: Some(RobotTiming {
                latency_s: -1.0,
                ..RobotTiming::default()
            }),
            ..Embodiment::default()
        };
        assert_eq!(e.validate().unwrap_err().key, "embodiment.timing.latency_s");
        e.timing = None;
        e.kinematics = Some(RobotKinematics {
            saturation_units: 0.0,
            ..RobotKinematics::default()
        });
        assert_eq!(
            e.validate().unwrap_err().key,
            "embodiment.kinematics.saturation_units"
        );
        assert!(Embodiment::default().validate().is_ok());
        assert!(Embodiment::default().is_idealised_default());
        let quarter = Embodiment {
            turn_scale: 0.25,
            ..Embodiment::default()
        };
        assert_eq!(quarter.motion(1.0, 0.4).turn, 0.1);
        assert_eq!(quarter.motion(1.0, 0.4).speed, 1.0);
        for bad in [0.0, -1.0, f64::NAN] {
            let e = Embodiment {
                turn_scale: bad,
                ..Embodiment::default()
            };
            assert_eq!(e.validate().unwrap_err().key, "embodiment.turn_scale");
        }
    }
}
