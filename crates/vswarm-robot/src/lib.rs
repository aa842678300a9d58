//! The onboard program of a swarm robot, `vswarm-robot`: each control instant it takes the prox
//! values and, when the camera delivered, a frame (unwarped with this robot's maps and run through
//! the detector) or ready detections, steps the unchanged controller, and sets the motors.
//!
//! Its hardware sits behind [`Hardware`], chosen at start-up by `--backend`: [`SimLink`] speaks the
//! twin's lockstep protocol (all timing from the simulated clock); with the `thymio` feature,
//! `ThymioHardware` drives the real robot (Aseba over D-Bus, the Pi camera through `rpicam-vid`).

#[cfg(feature = "thymio")]
mod aseba;
mod camera_stream;
mod config;
mod error;
mod hardware;
#[cfg(feature = "thymio")]
mod mode_leds;
mod onboard;
#[cfg(feature = "thymio")]
mod pi_camera;
mod sim_link;
#[cfg(feature = "thymio")]
mod thymio;
#[cfg(feature = "thymio")]
mod ticker;

#[cfg(feature = "thymio")]
pub use aseba::AsebaLink;
pub use camera_stream::{i420_frame_bytes, i420_to_rgb, read_i420_frame, rgb_to_i420};
pub use config::{Backend, RobotArgs, run_robot};
pub use error::HardwareError;
pub use hardware::{Actuation, CameraFrame, Hardware, Sensed};
#[cfg(feature = "thymio")]
pub use mode_leds::{LED_EVENT, LED_SHOWN_VARIABLE, led_script};
pub use onboard::Onboard;
#[cfg(feature = "thymio")]
pub use pi_camera::PiCamera;
pub use sim_link::{Fault, SimLink};
#[cfg(feature = "thymio")]
pub use thymio::ThymioHardware;
