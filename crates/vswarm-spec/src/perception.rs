//! How the oracle's boxes stand for the detector: `exact` geometry, the robot model's
//! `estimated` detector (its reach, and its error model where enabled), or a model fitted to the
//! real detector (a `fit-detector` file).

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use crate::RobotModel;

/// The oracle's perception model.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum Perception {
    /// Every visible robot at its geometric box: no reach, no widening, no errors.
    Exact,
    /// The robot model's `detector.reach` and `detector.errors` as they are (the default).
    #[default]
    Estimated,
    /// Detections drawn from a fitted perception file.
    Fitted(PathBuf),
}

/// Range beyond any arena's diagonal (the largest `detector.reach.max_range_m` allowed).
const UNLIMITED_RANGE_M: f64 = 1000.0;

impl Perception {
    /// The robot-model settings this perception stands for, as (path, value) pairs: none for
    /// `estimated`.
    pub fn robot_settings(&self) -> Vec<(&'static str, toml::Value)> {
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
            Perception::Fitted(path) => vec![(
                "robot.detector.fitted",
                toml::Value::String(path.to_string_lossy().into_owned()),
            )],
        }
    }

    /// `model` with this perception's settings.
    pub fn apply(&self, model: &mut RobotModel) {
        match self {
            Perception::Exact => {
                model.detector.reach.max_range_m = UNLIMITED_RANGE_M;
                model.detector.reach.min_box_px = 0.0;
                model.detector.errors.enabled = false;
            }
            Perception::Estimated => {}
            Perception::Fitted(path) => model.detector.fitted = Some(path.clone()),
        }
    }

    /// The same perception with a fitted file's relative path taken from `base`.
    pub fn relative_to(self, base: &std::path::Path) -> Self {
        match self {
            Perception::Fitted(path) if path.is_relative() => Perception::Fitted(base.join(path)),
            other => other,
        }
    }
}

impl FromStr for Perception {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "exact" => Ok(Perception::Exact),
            "estimated" => Ok(Perception::Estimated),
            file if file.ends_with(".toml") => Ok(Perception::Fitted(PathBuf::from(file))),
            other => Err(format!(
                "unknown perception '{other}': expected exact, estimated or a fitted perception \
                 file (FILE.toml, from fit-detector)"
            )),
        }
    }
}

impl fmt::Display for Perception {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Perception::Exact => f.write_str("exact"),
            Perception::Estimated => f.write_str("estimated"),
            Perception::Fitted(path) => write!(f, "{}", path.display()),
        }
    }
}
