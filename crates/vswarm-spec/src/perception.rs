//! How the oracle's boxes stand for the detector: `exact` geometry, or the robot model's
//! `estimated` detector (its reach, and its error model where enabled).

use std::fmt;
use std::str::FromStr;

use crate::RobotModel;

/// The oracle's perception model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Perception {
    /// Every visible robot at its geometric box: no reach, no widening, no errors.
    Exact,
    /// The robot model's `detector.reach` and `detector.errors` as they are (the default).
    #[default]
    Estimated,
}

/// Range beyond any arena's diagonal (the largest `detector.reach.max_range_m` allowed).
const UNLIMITED_RANGE_M: f64 = 1000.0;

impl Perception {
    /// The robot-model settings this perception stands for, as (path, value) pairs: none for
    /// `estimated`.
    pub fn robot_settings(self) -> Vec<(&'static str, toml::Value)> {
        match self {
            Perception::Exact => vec![
                (
                    "robot.detector.reach.max_range_m",
                    toml::Value::Float(UNLIMITED_RANGE_M),
                ),
                ("robot.detector.reach.min_box_px", toml::Value::Float(0.0)),
                ("robot.detector.errors.enabled", toml::Value::Boolean(false)),
            ],
            Perception::Estimated => Vec::new(),
        }
    }

    /// `model` with this perception's settings.
    pub fn apply(self, model: &mut RobotModel) {
        if self == Perception::Exact {
            model.detector.reach.max_range_m = UNLIMITED_RANGE_M;
            model.detector.reach.min_box_px = 0.0;
            model.detector.errors.enabled = false;
        }
    }
}

impl FromStr for Perception {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "exact" => Ok(Perception::Exact),
            "estimated" => Ok(Perception::Estimated),
            other => Err(format!(
                "unknown perception '{other}': expected exact or estimated"
            )),
        }
    }
}

impl fmt::Display for Perception {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Perception::Exact => "exact",
            Perception::Estimated => "estimated",
        })
    }
}
