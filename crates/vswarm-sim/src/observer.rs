//! What a run reports as it goes, for recordings and live views.

use vswarm_controller::{Detection, Mode, Prox, motors::MotorTargets};
use vswarm_faults::{FaultEvent, StatusSample, precision};
use vswarm_physics::{Pose2, Touching, WheelState};

use serde::{Deserialize, Serialize};
use vswarm_spec::{Arena, RobotModel};

use crate::config::SimConfig;
use crate::vision::RenderedFrame;

/// What made a robot start avoiding.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AvoidanceCause {
    Robot,
    Wall,
}

/// What an observer is shown of the run at its start and when robots enter or leave.
#[derive(Clone, Copy, Debug)]
pub struct RunView<'a> {
    pub config: &'a SimConfig,
    pub arena: &'a Arena,
    pub model: &'a RobotModel,
    /// (robot id, pose) of each robot present.
    pub robots: &'a [(usize, Pose2)],
    /// Simulated time, s.
    pub time: f64,
}

/// Ground-truth poses of every robot in the arena at one instant (the twin's motion capture).
#[derive(Clone, Copy, Debug)]
pub struct PoseSample<'a> {
    pub time: f64,
    /// (robot id, pose) of each robot present.
    pub robots: &'a [(usize, Pose2)],
    /// Why each of those robots is avoiding, if it is (same order).
    pub avoidance: &'a [Option<AvoidanceCause>],
}

/// One robot's sensors, actuators and controller state at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotStatus {
    pub robot: usize,
    pub time: f64,
    pub pose: Pose2,
    /// The latest IR reading handed to the controller.
    pub prox: Prox,
    pub targets: MotorTargets,
    pub wheels: WheelState,
    pub mode: Mode,
    /// Why the robot is avoiding, while it is.
    pub avoidance_cause: Option<AvoidanceCause>,
    /// The vision model's speed and its latest dv, dpsi.
    pub v: f64,
    pub dv: f64,
    pub dpsi: f64,
    /// What the body touches.
    pub touching: Touching,
}

impl RobotStatus {
    /// The status as recorded (at [`precision`]) and as the fault monitor sees it.
    pub fn sample(&self) -> StatusSample {
        StatusSample {
            robot: self.robot,
            time: self.time,
            position_m: [
                precision::position_m(self.pose.x),
                precision::position_m(self.pose.y),
            ],
            prox: self.prox,
            targets: [self.targets.left, self.targets.right],
            ground_speed_mm_s: self.wheels.ground.map(precision::speed_mm_s),
            activity: self.mode.into(),
            v: precision::controller_value(self.v),
            dv: precision::controller_value(self.dv),
            dpsi: precision::controller_value(self.dpsi),
            touching_wall: self.touching.wall,
            touching_robots: self.touching.robots.clone(),
        }
    }
}

/// One robot's camera cycle: the boxes it got and the field it drew from them.
#[derive(Clone, Copy, Debug)]
pub struct VisionSample<'a> {
    pub robot: usize,
    /// When the frame was captured, s.
    pub capture_time: f64,
    /// When the boxes reached the controller, s.
    pub time: f64,
    pub detections: &'a [Detection],
    /// Ground-truth boxes (without detector errors) in pixels: xmin, ymin, xmax, ymax.
    pub truth: &'a [[f64; 4]],
    pub field: &'a [bool],
    pub dv: f64,
    pub dpsi: f64,
}

/// One robot's rendered camera frame (render vision sources only).
#[derive(Clone, Copy)]
pub struct FrameSample<'a> {
    pub robot: usize,
    /// Capture time, s.
    pub time: f64,
    pub frame: &'a RenderedFrame,
}

/// Receives a run's samples; every method has a do-nothing default.
pub trait Observer {
    /// Called once before the first step.
    fn start(&mut self, _run: &RunView) {}
    /// Called at the recording rate.
    fn poses(&mut self, _sample: &PoseSample) {}
    /// Called at the status rate for each robot (at a subset of the pose samples' times).
    fn status(&mut self, _status: &RobotStatus) {}
    /// A behavioural fault was found, or ended (called after the status sample that did it).
    fn behaviour_fault(&mut self, _event: &FaultEvent) {}
    /// Called when a robot's controller processes a frame's boxes.
    fn vision(&mut self, _sample: &VisionSample) {}
    /// Called at each camera frame of a rendered vision source, for each robot.
    fn frame(&mut self, _sample: &FrameSample) {}
    /// Robots entered or left the arena (scenario events); `run` holds the new set.
    fn robots_changed(&mut self, _run: &RunView) {}
    /// Robot `robot`'s brain stopped answering at `time` (software in the loop), and why.
    fn fault(&mut self, _robot: usize, _time: f64, _reason: &str) {}
    /// A log line robot `robot`'s brain wrote (software in the loop).
    fn log(&mut self, _robot: usize, _time: f64, _line: &str) {}
}

/// An observer that ignores everything.
pub struct NoObserver;

impl Observer for NoObserver {}
