//! The lockstep protocol between the twin and the onboard robot binary (`vswarm-robot` in its
//! `sim` mode), in one place.
//!
//! A connection carries length-delimited messages: a 4-byte little-endian length, then that many
//! bytes of a [postcard](https://docs.rs/postcard) encoding of [`RobotMessage`] (robot to twin) or
//! [`TwinMessage`] (twin to robot). The exchange:
//!
//! 1. The robot connects and sends [`RobotMessage::Hello`] with its id, the protocol version it
//!    speaks and its binary's version.
//! 2. The twin answers [`TwinMessage::Welcome`] with its own protocol version, or
//!    [`TwinMessage::Refused`] with the reason. Each side refuses a version other than its own.
//! 3. Every controller tick the twin sends [`TwinMessage::Tick`]: the simulated time, the seven
//!    prox values and, when a camera frame is due, what the camera delivered. The robot answers
//!    [`RobotMessage::Reply`]: its controller's step (motor targets, mode, diagnostics), the
//!    detections it used and log lines. The world advances only when every live robot answered.
//! 4. [`TwinMessage::Shutdown`] ends the run; the robot exits.
//!
//! Messages larger than [`MAX_MESSAGE_BYTES`] are refused unread.

mod framing;
mod messages;

pub use framing::{ProtocolError, read_message, write_message};
pub use messages::{
    CameraInput, MAX_MESSAGE_BYTES, PROTOCOL_VERSION, Reply, RobotMessage, Tick, TwinMessage,
};
