//! Behavioural faults of swarm robots, found in their status samples.
//!
//! A robot's status (mode, IR, wheel targets and speeds, the vision model's values, what its body
//! touches) is sampled at a fixed rate. A [`FaultMonitor`] watches those samples for conditions
//! that should not last: a robot held in collision avoidance, not moving while its wheels are
//! told to, pressed against a wall or another robot, or a controller value that is not a number.
//! A condition that holds for the configured time becomes a [`Fault`], reported as it is found
//! and when it ends.
//!
//! The monitor sees only recorded quantities, at the recording's precision ([`precision`]), so a
//! run and the analysis of its recording find the same faults.

mod config;
mod fault;
mod monitor;
pub mod precision;
mod sample;

pub use config::{FaultConfig, FaultConfigError};
pub use fault::{Fault, FaultKind, FaultReport};
pub use monitor::{FaultEvent, FaultMonitor};
pub use sample::{Activity, StatusSample};
