//! Reading a recording back.

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::path::Path;

use foxglove::Decode;
use foxglove::messages::FrameTransforms;
use vswarm_physics::Pose2;

use mcap::records::Record;

use crate::error::RecordError;
use crate::events::FaultEventMessage;
use crate::messages::{AvoidanceMessage, FaultMessage, LogMessage, StatusMessage, VisionMessage};
use crate::salvage::{ScanEnd, scan};
use crate::scene::heading_of;
use crate::{
    AVOIDANCE_TOPIC, FAULT_EVENTS_TOPIC, FAULTS_TOPIC, RUN_END_METADATA, RUN_METADATA, TF_TOPIC,
};

/// The robots' ground-truth poses at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseFrame {
    pub time: f64,
    pub robots: Vec<(usize, Pose2)>,
}

/// Everything in a recording, decoded.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    /// The run metadata record.
    pub metadata: BTreeMap<String, String>,
    /// The record written as the run ended (empty for a run that was killed, or recorded before
    /// there was one).
    pub run_end: BTreeMap<String, String>,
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
    /// For a file whose run did not finish: where the readable part ended.
    pub partial: Option<ScanEnd>,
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
    pub fn read(path: &Path) -> Result<Self, RecordError> {
        let bytes = std::fs::read(path)
            .map_err(|e| RecordError(format!("{}: cannot read: {e}", path.display())))?;
        Self::from_bytes(&bytes).map_err(|e| RecordError(format!("{}: {}", path.display(), e.0)))
    }

    /// Decodes a recording held in memory. A file whose run never finished is read up to its
    /// last complete chunk, and [`partial`](Self::partial) says where that was.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, RecordError> {
        let mut rec = Recording::default();
        let mut topics: HashMap<u16, String> = HashMap::new();
        let end = scan(bytes, |record| {
            match record {
                Record::Channel(c) => {
                    topics.insert(c.id, c.topic.clone());
                }
                Record::Metadata(m) if m.name == RUN_METADATA => {
                    rec.metadata = m.metadata.clone();
                }
                Record::Metadata(m) if m.name == RUN_END_METADATA => {
                    rec.run_end = m.metadata.clone();
                }
                Record::Message { header, data } => {
                    let topic = topics.get(&header.channel_id).ok_or_else(|| {
                        format!(
                            "message on channel {} before the channel",
                            header.channel_id
                        )
                    })?;
                    rec.take(topic, header.log_time, data)?;
                }
                _ => {}
            }
            Ok(())
        })
        .map_err(|e| RecordError(format!("not a valid MCAP recording: {e}")))?;
        if !end.complete {
            // A chunk closed by size may split a sample: keep the samples that are whole.
            let whole = rec.poses.len().min(rec.avoidance.len());
            rec.poses.truncate(whole);
            rec.avoidance.truncate(whole);
            rec.partial = Some(end);
        }
        if rec.poses.is_empty() {
            return Err(RecordError(format!(
                "no ground-truth poses on {TF_TOPIC}: not a vswarm-twin recording"
            )));
        }
        Ok(rec)
    }

    /// Decodes one message of `topic` logged at `log_time` ns.
    fn take(&mut self, topic: &str, log_time: u64, data: &[u8]) -> Result<(), String> {
        let bad = |e: &dyn fmt::Display| format!("{topic} at {log_time} ns: {e}");
        *self.topic_counts.entry(topic.to_string()).or_default() += 1;
        let time = log_time as f64 / 1e9;
        if topic == TF_TOPIC {
            let tf = FrameTransforms::decode(data).map_err(|e| bad(&e))?;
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
            self.poses.push(PoseFrame { time, robots });
        } else if topic == AVOIDANCE_TOPIC {
            self.avoidance
                .push(serde_json::from_slice(data).map_err(|e| bad(&e))?);
        } else if let Some(id) = robot_of(topic, "/status") {
            let s: StatusMessage = serde_json::from_slice(data).map_err(|e| bad(&e))?;
            self.status.entry(id).or_default().push(s);
        } else if topic == FAULT_EVENTS_TOPIC {
            self.fault_events
                .push(serde_json::from_slice(data).map_err(|e| bad(&e))?);
        } else if topic == FAULTS_TOPIC {
            self.faults
                .push(serde_json::from_slice(data).map_err(|e| bad(&e))?);
        } else if let Some(id) = robot_of(topic, "/log") {
            let l: LogMessage = serde_json::from_slice(data).map_err(|e| bad(&e))?;
            self.logs.entry(id).or_default().push(l);
        } else if let Some(id) = robot_of(topic, "/vision") {
            let v: VisionMessage = serde_json::from_slice(data).map_err(|e| bad(&e))?;
            self.vision.entry(id).or_default().push(v);
        }
        Ok(())
    }
}
