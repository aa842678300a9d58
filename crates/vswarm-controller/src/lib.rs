//! The onboard controller of a vision-based Thymio II swarm robot.
//!
//! This crate is the robot's brain and nothing else: it turns what the robot's hardware delivers
//! (detector boxes from the camera, the seven horizontal proximity values, the time) into what the
//! robot's hardware accepts (two motor targets) plus a status. It runs unchanged on the robot and in
//! the twin, so it knows nothing of simulation: no clock of its own, no I/O, no randomness.
//!
//! The path of one control cycle:
//! 1. [`detection`]: the detector's raw boxes are ranked, thresholded and (optionally) freed of
//!    overlaps as the onboard code does;
//! 2. [`vpf`]: the boxes become a binary visual projection field over a virtual field of view, in
//!    the onboard integer pixel arithmetic;
//! 3. [`vision`]: the Bastien & Romanczuk vision model turns the field into `dv` and `dpsi`
//!    (the same maths serves the idealised model in `vswarm-abm`);
//! 4. [`flocking`]: the per-cycle speed update and the mapping to wheel targets;
//! 5. [`sentinel`] and [`avoidance`]: the IR collision-avoidance routine that overrides vision.
//!
//! [`Controller`] ties these together behind one `step` call, with the timing of the robots'
//! processes (see its module). The crate is held case by case to the onboard reference vectors
//! (`vswarm-twin conformance`).

pub mod avoidance;
pub mod controller;
pub mod detection;
pub mod flocking;
pub mod motors;
pub mod params;
pub mod sentinel;
pub mod vision;
pub mod vpf;

pub use controller::{CommandFate, Controller, ControllerConfig, Diagnostics, Mode, StepOutput};
pub use detection::{Detection, DetectionConfig, FramePixels, PixelBox};
pub use params::{ParamError, VisionParams};

/// Number of horizontal proximity sensors on a Thymio II (0-4 front, left to right; 5-6 back).
pub const PROX_COUNT: usize = 7;

/// One reading of the horizontal proximity sensors, in the Thymio's raw units (0 to about 4500).
pub type Prox = [i32; PROX_COUNT];
