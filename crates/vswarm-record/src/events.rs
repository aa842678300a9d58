//! Behavioural faults as Foxglove sees them: a log line on `/events`, a marker at the place in
//! the 3D view on `/events/markers`, and the whole fault as JSON on `/events/faults`.

use foxglove::messages::{
    Color, CylinderPrimitive, Log, Pose, Quaternion, SceneEntity, SceneEntityDeletion, SceneUpdate,
    TextPrimitive, Vector3, log, scene_entity_deletion,
};
use serde::{Deserialize, Serialize};
use vswarm_faults::{Fault, FaultConfig, FaultEvent, FaultKind};

use crate::scene::{WORLD_FRAME, timestamp};

/// A fault found or ended, as recorded on `/events/faults`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FaultEventMessage {
    /// `found` (the condition has lasted long enough; `end_s` is null) or `ended`.
    pub event: String,
    /// The fault as it stood then.
    pub fault: Fault,
}

impl FaultEventMessage {
    /// The message of a monitor's event.
    pub fn of(event: &FaultEvent) -> Self {
        let name = match event {
            FaultEvent::Found(_) => "found",
            FaultEvent::Ended(_) => "ended",
        };
        Self {
            event: name.into(),
            fault: event.fault().clone(),
        }
    }
}

pub(crate) const FAULT_EVENT_SCHEMA: &str = r#"{
  "type": "object",
  "title": "vswarm.FaultEvent",
  "properties": {
    "event": {"type": "string", "description": "found or ended"},
    "fault": {
      "type": "object",
      "properties": {
        "robot": {"type": "integer"},
        "kind": {"type": "string", "description": "held-in-avoidance, stalled, pressed or non-finite"},
        "start_s": {"type": "number"},
        "end_s": {"type": ["number", "null"], "description": "null: still on"},
        "duration_s": {"type": "number"},
        "place_m": {"type": "array", "items": {"type": "number"}},
        "prox_at_start": {"type": "array", "items": {"type": "integer"}},
        "prox_at_end": {"type": "array", "items": {"type": "integer"}},
        "targets_at_end": {"type": "array", "items": {"type": "integer"}},
        "v_at_end": {"type": ["number", "null"]},
        "modes": {"type": "array", "items": {"type": "array"}},
        "touching": {"type": "array", "items": {"type": "string"}},
        "rule": {"type": "string"}
      }
    }
  }
}"#;

/// The first line on `/events`: what the run's fault monitor looks for.
pub(crate) fn monitor_line(config: &FaultConfig) -> Log {
    let rules: Vec<String> = FaultKind::ALL
        .iter()
        .map(|k| format!("{k}: {}", k.rule(config)))
        .collect();
    Log {
        timestamp: Some(timestamp(0)),
        level: log::Level::Info as i32,
        message: format!("fault monitor on; {}", rules.join("; ")),
        name: "faults".into(),
        file: String::new(),
        line: 0,
    }
}

/// The log line of an event: a warning when found, information when it ends.
pub(crate) fn log_line(event: &FaultEvent, nanos: u64) -> Log {
    let (level, what) = match event {
        FaultEvent::Found(_) => (log::Level::Warning, "fault found"),
        FaultEvent::Ended(_) => (log::Level::Info, "fault ended"),
    };
    let fault = event.fault();
    Log {
        timestamp: Some(timestamp(nanos)),
        level: level as i32,
        message: format!("{what}: {} (rule: {})", fault.describe(), fault.rule),
        name: format!("robot{}", fault.robot),
        file: String::new(),
        line: 0,
    }
}

fn marker_id(fault: &Fault) -> String {
    format!("fault-{}-{}-{}", fault.robot, fault.kind, fault.start_s)
}

/// A red cone and a label over the fault's place while it lasts; removed when it ends.
pub(crate) fn marker(event: &FaultEvent, nanos: u64) -> SceneUpdate {
    let fault = event.fault();
    if let FaultEvent::Ended(_) = event {
        return SceneUpdate {
            deletions: vec![SceneEntityDeletion {
                timestamp: Some(timestamp(nanos)),
                r#type: scene_entity_deletion::Type::MatchingId as i32,
                id: marker_id(fault),
            }],
            entities: Vec::new(),
        };
    }
    let [x, y] = fault.place_m;
    let at = |z: f64| Pose {
        position: Some(Vector3 { x, y, z }),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 1.0,
            z: 0.0,
            w: 0.0,
        }),
    };
    let red = Color {
        r: 0.9,
        g: 0.1,
        b: 0.1,
        a: 0.9,
    };
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![SceneEntity {
            timestamp: Some(timestamp(nanos)),
            frame_id: WORLD_FRAME.into(),
            id: marker_id(fault),
            cylinders: vec![CylinderPrimitive {
                pose: Some(at(0.35)),
                size: Some(Vector3 {
                    x: 0.12,
                    y: 0.12,
                    z: 0.2,
                }),
                bottom_scale: 1.0,
                top_scale: 0.0,
                color: Some(red),
            }],
            texts: vec![TextPrimitive {
                pose: Some(at(0.55)),
                billboard: true,
                font_size: 14.0,
                scale_invariant: true,
                color: Some(red),
                text: format!("robot {} {}", fault.robot, fault.kind),
            }],
            ..Default::default()
        }],
    }
}
