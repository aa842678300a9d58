//! Settings of a twin run.

use serde::{Deserialize, Serialize};
use vswarm_controller::ControllerConfig;
use vswarm_faults::FaultConfig;

use crate::turning::IdealTurning;

vswarm_spec::named_enum! {
    /// Where the controller's boxes come from.
    pub enum VisionSource {
        /// Boxes computed from geometry through the camera model, with the robot model's
        /// optional detector-error model (fast).
        Oracle = "oracle",
        /// Frames rendered and unwarped; the controller gets the renderer's true visible boxes.
        RenderGt = "render+gt",
        /// Frames rendered, unwarped and passed through the real detector: the robot's full
        /// pipeline.
        RenderDetector = "render+detector",
    }
    // The names recordings made before the names were one.
    old names { "render-gt" => "render+gt", "render-detector" => "render+detector" }
}

/// The initial condition: a polarised group near a random point close to a wall (the paper's).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StartConfig {
    /// Distance from the chosen wall to the group's centre, m.
    pub wall_distance_m: f64,
    /// Spacing of the robots' grid, m.
    pub spacing_m: f64,
    /// Standard deviation of each robot's heading around the group's, degrees.
    pub heading_noise_deg: f64,
}

impl Default for StartConfig {
    fn default() -> Self {
        Self {
            wall_distance_m: 1.0,
            spacing_m: 0.4,
            heading_noise_deg: 10.0,
        }
    }
}

/// Everything about a run besides the arena and robot descriptions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    pub robots: usize,
    pub duration_s: f64,
    pub seed: u64,
    /// Physics substeps per second (at least 200).
    pub substep_hz: f64,
    /// Controller ticks per second (the onboard loop's resolution for avoidance timing).
    pub control_hz: f64,
    /// Camera frames per second; `None` takes the robot model's rate.
    pub camera_hz: Option<f64>,
    /// Time from a frame's capture to its boxes reaching the controller, s.
    pub latency_s: f64,
    /// Pose samples per second for recordings and metrics.
    pub record_hz: f64,
    /// Robot status samples per second (prox, motors, wheels, mode); must divide `record_hz`.
    pub status_hz: f64,
    pub vision: VisionSource,
    pub start: StartConfig,
    pub controller: ControllerConfig,
    /// Whether the IR sensors see other robots. `false` is an ablation: robots avoid walls only
    /// and meet each other by contact.
    pub ir_sees_robots: bool,
    /// When a condition of a robot's status becomes a fault.
    pub faults: FaultConfig,
    /// Ideal turning (an embodiment-ladder rung): `None`, the default, keeps the onboard mapping.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ideal_turning: Option<IdealTurning>,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            robots: 10,
            duration_s: 600.0,
            seed: 0,
            substep_hz: 200.0,
            control_hz: 50.0,
            camera_hz: None,
            latency_s: 0.0,
            record_hz: 30.0,
            status_hz: 10.0,
            vision: VisionSource::Oracle,
            start: StartConfig::default(),
            controller: ControllerConfig::default(),
            ir_sees_robots: true,
            faults: FaultConfig::default(),
            ideal_turning: None,
        }
    }
}
