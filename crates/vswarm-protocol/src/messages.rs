//! The messages of the protocol.

use serde::{Deserialize, Serialize};
use vswarm_controller::{Detection, StepOutput};

/// The version of this protocol; both sides refuse any other.
pub const PROTOCOL_VERSION: u32 = 2;

/// The largest message either side accepts: a raw 320 x 200 RGB frame with room to spare.
pub const MAX_MESSAGE_BYTES: usize = 4 << 20;

/// From the robot to the twin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum RobotMessage {
    /// The first message on a connection.
    Hello {
        robot_id: u32,
        protocol_version: u32,
        binary_version: String,
    },
    /// The answer to one [`Tick`].
    Reply(Reply),
}

/// From the twin to the robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum TwinMessage {
    /// The robot may run; the twin's protocol version.
    Welcome {
        protocol_version: u32,
    },
    /// The robot must not run, and why.
    Refused {
        reason: String,
    },
    Tick(Tick),
    Shutdown,
}

/// What the robot's hardware delivers at one controller tick.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tick {
    /// Simulated time, s: the robot's only clock.
    pub time: f64,
    /// The seven horizontal prox values.
    pub prox: [i32; 7],
    /// A new camera delivery, when one is due.
    pub camera: Option<CameraInput>,
}

/// A camera delivery.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum CameraInput {
    /// The detector's output for the frame, computed by the twin (oracle vision): the robot runs
    /// its post-processing and controller on it.
    Detections(Vec<Detection>),
    /// A raw camera frame (RGB, row-major): the robot unwarps it and runs its detector.
    Frame {
        width: u32,
        height: u32,
        rgb: Vec<u8>,
    },
}

/// The robot's answer to one tick.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reply {
    /// The controller's step: motor targets, mode and diagnostics.
    pub step: StepOutput,
    /// The detections the controller got this tick (after the detector, for frames).
    pub detections: Option<Vec<Detection>>,
    /// The visual projection field after this tick, as half-open runs of set samples, and its
    /// length.
    pub field_runs: Vec<[u32; 2]>,
    pub field_len: u32,
    /// Log lines written since the last reply.
    pub log: Vec<String>,
}

impl Reply {
    /// The runs of set samples of `field`, as [`Reply::field_runs`] holds them.
    pub fn runs_of(field: &[bool]) -> Vec<[u32; 2]> {
        vswarm_controller::vpf::set_runs(field)
            .into_iter()
            .map(|[a, b]| [a as u32, b as u32])
            .collect()
    }

    /// The field the reply describes (runs reaching past its length are cut there).
    pub fn field(&self) -> Vec<bool> {
        let mut field = vec![false; self.field_len as usize];
        for &[a, b] in &self.field_runs {
            let (a, b) = (a as usize, (b as usize).min(field.len()));
            if a < b {
                field[a..b].fill(true);
            }
        }
        field
    }
}
