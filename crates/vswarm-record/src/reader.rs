//! Reading a recording back.

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use foxglove::Decode;
use foxglove::messages::FrameTransforms;
use vswarm_physics::Pose2;

use crate::events::FaultEventMessage;
use crate::messages::{AvoidanceMessage, FaultMessage, LogMessage, StatusMessage, VisionMessage};
use crate::scene::heading_of;
use crate::{AVOIDANCE_TOPIC, FAULT_EVENTS_TOPIC, FAULTS_TOPIC, RUN_METADATA, TF_TOPIC};

/// The robots' ground-truth poses at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseFrame {
    pub time: f64,
    pub robots: Vec<(usize, Pose2)>,
}

/// A file that is not a readable recording of this project.
#[derive(Debug)]
pub struct ReadError(pub String);

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ReadError {}

/// Everything in a recording, decoded.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    /// The run metadata record.
    pub metadata: BTreeMap<String, String>,
    /// Ground-truth poses, in time order.
    pub poses: Vec<PoseFrame>,
    /// The avoidance state at each pose sample, in time order.
    pub avoidance: Vec<AvoidanceMessage>,
    /// Status messages per robot id, in time order.
    pub status: BTreeMap<usize, Vec<StatusMessage>>,
    /// Vision messages per robot id, in time order.
    pub vision: BTreeMap<usize, Vec<VisionMessage>>,
    /// Number of messages on each topic.
    pub topic_counts: BTreeMap<String, usize>,
    /// Robots whose programs stopped answering (software in the loop).
    pub faults: Vec<FaultMessage>,
    /// Each robot program's log lines (software in the loop).
    pub logs: BTreeMap<usize, Vec<LogMessage>>,
    /// Behavioural faults found and ended during the run, in time order.
    pub fault_events: Vec<FaultEventMessage>,
}

fn robot_of(topic: &str, suffix: &str) -> Option<usize> {
    topic
        .strip_prefix("/robot")?
        .strip_suffix(suffix)?
        .parse()
        .ok()
}

impl Recording {
    /// Reads and decodes a recording file.
    pub fn read(path: &Path) -> Result<Self, ReadError> {
        let bytes = std::fs::read(path)
            .map_err(|e| ReadError(format!("{}: cannot read: {e}", path.display())))?;
        Self::from_bytes(&bytes).map_err(|e| ReadError(format!("{}: {}", path.display(), e.0)))
    }

    /// Decodes a recording held in memory.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, ReadError> {
        let bad = |e: &dyn fmt::Display| ReadError(format!("not a valid MCAP recording: {e}"));
        let mut rec = Recording::default();
        if let Some(summary) = mcap::Summary::read(bytes).map_err(|e| bad(&e))? {
            for index in &summary.metadata_indexes {
                if index.name == RUN_METADATA {
                    let m = mcap::read::metadata(bytes, index).map_err(|e| bad(&e))?;
                    rec.metadata = m.metadata;
                }
            }
        }
        for message in mcap::MessageStream::new(bytes).map_err(|e| bad(&e))? {
            let message = message.map_err(|e| bad(&e))?;
            let topic = message.channel.topic.as_str();
            *rec.topic_counts.entry(topic.to_string()).or_default() += 1;
            let time = message.log_time as f64 / 1e9;
            if topic == TF_TOPIC {
                let tf = FrameTransforms::decode(message.data.as_ref()).map_err(|e| bad(&e))?;
                let robots = tf
                    .transforms
                    .iter()
                    .filter_map(|t| {
                        let id = t.child_frame_id.strip_prefix("robot")?.parse().ok()?;
                        let p = t.translation?;
                        let q = t.rotation?;
                        Some((id, Pose2::new(p.x, p.y, heading_of(&q))))
                    })
                    .collect();
                rec.poses.push(PoseFrame { time, robots });
            } else if topic == AVOIDANCE_TOPIC {
                let a: AvoidanceMessage =
                    serde_json::from_slice(&message.data).map_err(|e| bad(&e))?;
                rec.avoidance.push(a);
            } else if let Some(id) = robot_of(topic, "/status") {
                let s: StatusMessage =
                    serde_json::from_slice(&message.data).map_err(|e| bad(&e))?;
                rec.status.entry(id).or_default().push(s);
            } else if topic == FAULT_EVENTS_TOPIC {
                let f: FaultEventMessage =
                    serde_json::from_slice(&message.data).map_err(|e| bad(&e))?;
                rec.fault_events.push(f);
            } else if topic == FAULTS_TOPIC {
                let f: FaultMessage = serde_json::from_slice(&message.data).map_err(|e| bad(&e))?;
                rec.faults.push(f);
            } else if let Some(id) = robot_of(topic, "/log") {
                let l: LogMessage = serde_json::from_slice(&message.data).map_err(|e| bad(&e))?;
                rec.logs.entry(id).or_default().push(l);
            } else if let Some(id) = robot_of(topic, "/vision") {
                let v: VisionMessage =
                    serde_json::from_slice(&message.data).map_err(|e| bad(&e))?;
                rec.vision.entry(id).or_default().push(v);
            }
        }
        if rec.poses.is_empty() {
            return Err(ReadError(format!(
                "no ground-truth poses on {TF_TOPIC}: not a vswarm-twin recording"
            )));
        }
        Ok(rec)
    }
}
