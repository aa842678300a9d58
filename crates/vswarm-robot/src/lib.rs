//! The onboard program of a swarm robot, `vswarm-robot`: each control instant it takes the prox
//! values and, when the camera delivered, a frame (unwarped with this robot's maps and run through
//! the detector) or ready detections, steps the unchanged controller, and sets the motors.
//!
//! Its hardware sits behind [`Hardware`], chosen at start-up by `--backend`: [`SimLink`] speaks the
//! twin's lockstep protocol (all timing from the simulated clock); with the `thymio` feature,
//! `ThymioHardware` drives the real robot (Aseba over D-Bus, the Pi camera through `rpicam-vid`).

mod camera_stream;
mod config;
mod error;
mod hardware;
mod onboard;
mod sim_link;
#[cfg(feature = "thymio")]
mod thymio;

pub use camera_stream::{i420_frame_bytes, i420_to_rgb, read_i420_frame};
pub use config::{Backend, RobotArgs, run_robot};
pub use error::HardwareError;
pub use hardware::{Actuation, CameraFrame, Hardware, Sensed};
pub use onboard::Onboard;
pub use sim_link::{Fault, SimLink};
#[cfg(feature = "thymio")]
pub use thymio::{AsebaLink, PiCamera, ThymioHardware};
