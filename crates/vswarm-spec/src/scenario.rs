//! Scenario files (`scenarios/*.toml`): robots entering and leaving the arena at given times, as
//! in the paper's videos.

use serde::{Deserialize, Serialize};

use crate::error::{SpecError, check_range};

/// Events of a run, in time order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    #[serde(default, rename = "event")]
    pub events: Vec<ScenarioEvent>,
}

/// One event: a robot put down at a pose, or a robot (by id) taken out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioEvent {
    /// Simulated time, s.
    pub time_s: f64,
    #[serde(default)]
    pub add: Option<PlacedRobot>,
    /// Id of the robot to take out (robots are numbered 0, 1, ... in the order they entered).
    #[serde(default)]
    pub remove: Option<usize>,
}

/// Where a robot is put down.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlacedRobot {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_deg: f64,
}

impl Scenario {
    /// Checks every event: one action each, finite times in order, finite poses.
    pub fn validate(&self) -> Result<(), SpecError> {
        let mut previous = 0.0;
        for (k, e) in self.events.iter().enumerate() {
            let key = |field: &str| format!("event[{k}].{field}");
            check_range(&key("time_s"), e.time_s, 0.0, 1e9)?;
            if e.time_s < previous {
                return Err(SpecError::invalid(
                    &key("time_s"),
                    format!(
                        "{} comes before the previous event's {previous}: events must be in time order",
                        e.time_s
                    ),
                ));
            }
            previous = e.time_s;
            match (&e.add, &e.remove) {
                (Some(p), None) => {
                    check_range(&key("add.x_m"), p.x_m, -1e6, 1e6)?;
                    check_range(&key("add.y_m"), p.y_m, -1e6, 1e6)?;
                    check_range(&key("add.heading_deg"), p.heading_deg, -1e6, 1e6)?;
                }
                (None, Some(_)) => {}
                _ => {
                    return Err(SpecError::invalid(
                        &format!("event[{k}]"),
                        "expected exactly one of `add = { x_m, y_m, heading_deg }` or `remove = ID`",
                    ));
                }
            }
        }
        Ok(())
    }
}
