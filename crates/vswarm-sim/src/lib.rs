//! The twin's run loop: ten (or any number of) simulated Thymios in the physics world, each driven by
//! its own instance of the unchanged onboard controller.
//!
//! One fixed clock drives everything: physics substeps, the controller's ticks, the IR sensors'
//! samples, camera frames (with an optional capture-to-command latency) and the recording samples.
//! No wall-clock time enters the simulated path, so the same seed gives the same run bit for bit.
//! Boxes come from a [`VisionSource`]: the `oracle` computes them from geometry, the rendered
//! sources from frames drawn by a [`RenderRig`].
//!
//! What this crate is not: the physics (`vswarm-physics`), the robot's brain (`vswarm-controller`) or
//! the recording format (`vswarm-record`, an [`Observer`] of runs).

mod brains;
mod config;
mod error;
mod fitted;
mod observer;
mod oracle;
mod rates;
mod simulation;
mod start;
mod truth_box;
mod turning;
mod vision;

pub use brains::{BrainInput, BrainOutput, Delivery, RemoteBrains};
pub use config::{SimConfig, StartConfig, VisionSource};
pub use error::SetupError;
pub use observer::{
    AvoidanceCause, FrameSample, NoObserver, Observer, PoseSample, RobotStatus, RunView,
    VisionSample,
};
pub use oracle::{Oracle, Scene};
pub use rates::Rates;
pub use simulation::{RunSummary, Simulation};
pub use start::place_robots;
pub use truth_box::OracleBox;
pub use turning::IdealTurning;
pub use vision::{FrameDetector, RenderRig, RenderedFrame};
