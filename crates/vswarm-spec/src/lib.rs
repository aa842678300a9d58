//! Descriptions of the things the twin simulates: the swarm robot (`robot_models/*.toml`) and the
//! arena (`arenas/*.toml`).
//!
//! Plain data, read from TOML with every key required and unknown keys refused, then validated for
//! physical sense; an error names the file, the key and what is allowed. Units are SI (metres,
//! kilograms, seconds, radians) unless a key's name says otherwise.

mod arena;
mod calibration;
mod error;
mod fitted;
mod load;
mod message_error;
pub mod models;
mod names;
mod perception;
mod range;
mod robot;
mod scenario;

pub use arena::{Arena, Floor, Wall};
pub use calibration::RobotCalibration;
pub use error::SpecError;
pub use fitted::{
    DetectionCell, DetectionTable, FITTED_PERCEPTION_FORMAT, FalsePositiveCause, FalsePositives,
    FittedPerception, HeightBin, Provenance, bin_of, grid, load_fitted_perception,
    parse_fitted_perception,
};
pub use load::{
    load_arena, load_calibration, load_robot_model, load_scenario, parse_arena, parse_calibration,
    parse_robot_model, parse_scenario, toml_error,
};
pub use names::Named;
pub use perception::Perception;
pub use range::{Bound, Range, parse_whole_number, parse_whole_number_between};
pub use robot::{
    Body, CameraMount, CameraSpec, ContactSpec, DetectorErrorSpec, DetectorReachSpec, DetectorSpec,
    IrResponse, IrSensorPose, IrSpec, MotorSpec, Projection, RobotModel, WheelSpec,
};
pub use scenario::{PlacedRobot, Scenario, ScenarioEvent};

#[doc(hidden)]
pub use serde as __serde;
