//! Recordings of twin runs as MCAP files, and reading them back.
//!
//! A recording holds the ground-truth poses of every robot (Foxglove `FrameTransforms` and
//! `PosesInFrame`, the twin's motion capture), a `SceneUpdate` with the arena and robot shapes for
//! Foxglove's 3D panel, and per robot its sensors, actuators and controller state (`/robotN/status`)
//! and each camera cycle's boxes and visual field (`/robotN/vision`) as JSON with a JSON schema.
//! The run's configuration, seed and program version are MCAP metadata, written first.
//!
//! A recording is written as `OUT.partial` and renamed to `OUT` when the run ends. Its chunks
//! close every simulated second, so a run that is killed leaves a partial file whose complete
//! chunks [`recover`] turns into a whole recording and [`Recording::read`] reads as it is.
//! [`tables`] flattens a recording into per-sample tables for export.

mod error;
mod events;
mod frames;
mod live;
mod messages;
mod reader;
mod salvage;
mod scene;
mod tables;
mod worker;
mod writer;

pub use error::RecordError;
pub use events::FaultEventMessage;
pub use frames::{annotations_topic, calibration_topic, raw_image_topic, unwarped_image_topic};
pub use live::LiveServer;
pub use messages::{
    AvoidanceMessage, FaultMessage, LogMessage, StatusMessage, SwarmMessage, VisionMessage,
};
pub use reader::{PoseFrame, Recording};
pub use salvage::{Recovery, ScanEnd, recover, recover_bytes};
pub use tables::{TABLE_NAMES, tables};
pub use writer::{Compression, McapRecorder, RecordingOptions, RunMetadata};

/// Topic of the robots' ground-truth transforms.
pub const TF_TOPIC: &str = "/tf";
/// Topic of the robots' ground-truth poses.
pub const POSES_TOPIC: &str = "/robots/poses";
/// Topic of the robots' avoidance state at every pose sample.
pub const AVOIDANCE_TOPIC: &str = "/robots/avoidance";
/// Topic of the swarm's polarization and avoidance count at every pose sample.
pub const SWARM_TOPIC: &str = "/swarm";
/// Topic of the arena and robot shapes.
pub const SCENE_TOPIC: &str = "/scene";
/// Name of the MCAP metadata record describing the run.
pub const RUN_METADATA: &str = "vswarm-run";
/// Name of the MCAP metadata record written as the run ends: how it ended and the settings of its
/// summary (`transient_s`), so that `analyze` summarises the recording as the run did.
pub const RUN_END_METADATA: &str = "vswarm-run-end";

/// Topic of robot `id`'s status messages.
pub fn status_topic(id: usize) -> String {
    format!("/robot{id}/status")
}

/// Topic of robot `id`'s vision messages.
pub fn vision_topic(id: usize) -> String {
    format!("/robot{id}/vision")
}

/// A robot program's log lines (software in the loop).
pub fn log_topic(id: usize) -> String {
    format!("/robot{id}/log")
}

/// Robots whose programs stopped answering (software in the loop).
pub const FAULTS_TOPIC: &str = "/sil/faults";

/// Behavioural faults found in the robots' status, as log lines (Foxglove's Log panel).
pub const EVENTS_TOPIC: &str = "/events";
/// Markers at the places of the faults under way (Foxglove's 3D panel).
pub const EVENT_MARKERS_TOPIC: &str = "/events/markers";
/// Behavioural faults found and ended, whole, as JSON.
pub const FAULT_EVENTS_TOPIC: &str = "/events/faults";

/// The frame id of robot `id` in transforms and the scene.
pub fn robot_frame(id: usize) -> String {
    format!("robot{id}")
}
