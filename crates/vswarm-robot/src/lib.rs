//! The onboard program of a swarm robot, `vswarm-robot`: each control instant it takes the prox
//! values and, when the camera delivered, a frame (unwarped with this robot's maps and run through
//! the detector) or ready detections, steps the unchanged controller, and sets the motors.
//!
//! Its hardware sits behind [`Hardware`], chosen at start-up by `--backend`: [`SimLink`] speaks the
//! twin's lockstep protocol (all timing from the simulated clock). The real robot's backend
//! (Aseba over D-Bus, the Pi camera) is not built yet.

mod config;
mod hardware;
mod onboard;
mod sim_link;

pub use config::{Backend, Fault, RobotArgs, run_robot};
pub use hardware::{Actuation, CameraFrame, Hardware, HardwareError, Sensed};
pub use onboard::Onboard;
pub use sim_link::SimLink;
