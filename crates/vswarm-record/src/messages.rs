//! The project's own message types, stored as JSON with a JSON schema.

use serde::{Deserialize, Deserializer, Serialize};
use vswarm_controller::PixelBox;
use vswarm_faults::{Activity, StatusSample};

/// A number that JSON wrote as `null` because it was not finite reads back as NaN.
fn null_as_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A robot's sensors, actuators and controller state at one instant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StatusMessage {
    /// Simulated time, s.
    pub time: f64,
    /// The seven IR proximity values handed to the controller.
    pub prox: [i32; 7],
    /// Motor targets (left, right), Thymio units.
    pub targets: [i32; 2],
    /// Regulated wheel surface speeds (left, right), mm/s to 0.001 mm/s.
    pub wheel_speed_mm_s: [f64; 2],
    /// Wheel contact speeds over the floor (left, right), mm/s to 0.001 mm/s.
    pub ground_speed_mm_s: [f64; 2],
    /// `vision`, the avoidance manoeuvre (`back-stop`, `blind-turn-right`, `turn-right`,
    /// `turn-left`, `forward`), or `hold` (the routine is over and the wheels keep its last
    /// target until the next vision command).
    pub mode: String,
    /// While avoiding: `robot` or `wall`.
    pub avoidance_cause: Option<String>,
    /// The vision model's speed (motor units) and latest dv, dpsi; `null` if not finite.
    #[serde(deserialize_with = "null_as_nan")]
    pub v: f64,
    #[serde(deserialize_with = "null_as_nan")]
    pub dv: f64,
    #[serde(deserialize_with = "null_as_nan")]
    pub dpsi: f64,
    /// The robot's position (wheel axle's middle), m to the micrometre, and heading, rad.
    #[serde(default)]
    pub position_m: [f64; 2],
    #[serde(default)]
    pub heading_rad: f64,
    /// Whether the body touches a wall, and which robots it touches.
    #[serde(default)]
    pub touching_wall: bool,
    #[serde(default)]
    pub touching_robots: Vec<usize>,
}

impl StatusMessage {
    /// The message of a status sample, with the regulated wheel speeds (mm/s) and heading that
    /// the sample does not carry.
    pub fn of(sample: &StatusSample, wheel_speed_mm_s: [f64; 2], heading_rad: f64) -> Self {
        Self {
            time: sample.time,
            prox: sample.prox,
            targets: sample.targets,
            wheel_speed_mm_s,
            ground_speed_mm_s: sample.ground_speed_mm_s,
            mode: sample.activity.name().into(),
            avoidance_cause: None,
            v: sample.v,
            dv: sample.dv,
            dpsi: sample.dpsi,
            position_m: sample.position_m,
            heading_rad,
            touching_wall: sample.touching_wall,
            touching_robots: sample.touching_robots.clone(),
        }
    }

    /// The status sample of robot `robot` this message records; `None` for an unknown mode.
    pub fn sample(&self, robot: usize) -> Option<StatusSample> {
        Some(StatusSample {
            robot,
            time: self.time,
            position_m: self.position_m,
            prox: self.prox,
            targets: self.targets,
            ground_speed_mm_s: self.ground_speed_mm_s,
            activity: Activity::from_name(&self.mode)?,
            v: self.v,
            dv: self.dv,
            dpsi: self.dpsi,
            touching_wall: self.touching_wall,
            touching_robots: self.touching_robots.clone(),
        })
    }
}

/// Which robots are in collision avoidance, and why, at one pose sample.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AvoidanceMessage {
    pub time: f64,
    /// Robot ids, in the order of the pose sample.
    pub robots: Vec<usize>,
    /// `robot`, `wall` or null for each.
    pub causes: Vec<Option<String>>,
}

/// The swarm's state at one pose sample: what a live plot follows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwarmMessage {
    pub time: f64,
    /// Polarization of the robots' headings, 0-1.
    pub polarization: f64,
    /// Robots avoiding a wall or a robot.
    pub avoiding: usize,
}

/// One camera cycle of a robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VisionMessage {
    /// When the frame was captured and when its boxes reached the controller, s.
    pub capture_time: f64,
    pub time: f64,
    /// The boxes the controller got, in pixels of the unwarped frame to 0.001 px.
    pub detections: Vec<PixelBox>,
    /// Ground-truth boxes, likewise.
    pub truth: Vec<PixelBox>,
    /// The visual projection field as half-open runs `[start, end)` of set samples.
    pub field_runs: Vec<[usize; 2]>,
    /// Samples in the field.
    pub field_len: usize,
    pub dv: f64,
    pub dpsi: f64,
}

/// A log line of a robot's program.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogMessage {
    pub time: f64,
    pub line: String,
}

/// A robot whose program stopped answering, and why; its motors are held at 0 from then on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FaultMessage {
    pub time: f64,
    pub robot: usize,
    pub reason: String,
}

pub(crate) const LOG_SCHEMA: &str = r#"{
  "type": "object",
  "title": "vswarm.RobotLog",
  "properties": {"time": {"type": "number"}, "line": {"type": "string"}}
}"#;

pub(crate) const FAULT_SCHEMA: &str = r#"{
  "type": "object",
  "title": "vswarm.RobotFault",
  "properties": {
    "time": {"type": "number"},
    "robot": {"type": "integer"},
    "reason": {"type": "string"}
  }
}"#;

pub(crate) const AVOIDANCE_SCHEMA: &str = r#"{
  "type": "object",
  "title": "vswarm.Avoidance",
  "properties": {
    "time": {"type": "number"},
    "robots": {"type": "array", "items": {"type": "integer"}},
    "causes": {"type": "array", "items": {"type": ["string", "null"]}}
  }
}"#;

pub(crate) const SWARM_SCHEMA: &str = r#"{
  "type": "object",
  "title": "vswarm.Swarm",
  "properties": {
    "time": {"type": "number", "description": "simulated time, s"},
    "polarization": {"type": "number", "description": "polarization of the headings, 0-1"},
    "avoiding": {"type": "integer", "description": "robots avoiding a wall or a robot"}
  }
}"#;

pub(crate) const STATUS_SCHEMA: &str = r#"{
  "type": "object",
  "title": "vswarm.RobotStatus",
  "properties": {
    "time": {"type": "number", "description": "simulated time, s"},
    "prox": {"type": "array", "items": {"type": "integer"}, "description": "IR proximity values 0-6"},
    "targets": {"type": "array", "items": {"type": "integer"}, "description": "motor targets left, right"},
    "wheel_speed_mm_s": {"type": "array", "items": {"type": "number"}},
    "ground_speed_mm_s": {"type": "array", "items": {"type": "number"}},
    "mode": {"type": "string"},
    "avoidance_cause": {"type": ["string", "null"]},
    "v": {"type": "number"},
    "dv": {"type": "number"},
    "dpsi": {"type": "number"},
    "position_m": {"type": "array", "items": {"type": "number"}, "description": "x, y, m"},
    "heading_rad": {"type": "number"},
    "touching_wall": {"type": "boolean"},
    "touching_robots": {"type": "array", "items": {"type": "integer"}}
  }
}"#;

pub(crate) const VISION_SCHEMA: &str = r##"{
  "type": "object",
  "title": "vswarm.VisionCycle",
  "properties": {
    "capture_time": {"type": "number"},
    "time": {"type": "number"},
    "detections": {"type": "array", "items": {"$ref": "#/$defs/box"}},
    "truth": {"type": "array", "items": {"$ref": "#/$defs/box"}},
    "field_runs": {"type": "array", "items": {"type": "array", "items": {"type": "integer"}}},
    "field_len": {"type": "integer"},
    "dv": {"type": "number"},
    "dpsi": {"type": "number"}
  },
  "$defs": {
    "box": {
      "type": "object",
      "properties": {
        "xmin": {"type": "number"}, "ymin": {"type": "number"},
        "xmax": {"type": "number"}, "ymax": {"type": "number"},
        "score": {"type": "number"}, "class": {"type": "integer"}
      }
    }
  }
}"##;
