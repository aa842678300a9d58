//! Where the robots' onboard controllers run when not in this process: the hook through which
//! software-in-the-loop runs hand each tick's inputs to the robots' own processes.

use image::RgbImage;
use vswarm_controller::{Detection, Prox, StepOutput};

/// One robot's inputs at a controller tick.
pub struct BrainInput<'a> {
    pub robot: usize,
    /// Simulated time, s.
    pub time: f64,
    pub prox: &'a Prox,
    /// A camera delivery due at this tick.
    pub camera: Option<Delivery<'a>>,
}

/// What the camera pipeline delivers to a robot.
#[derive(Clone, Copy)]
pub enum Delivery<'a> {
    /// The detector's output (oracle or the twin's own detector).
    Detections(&'a [Detection]),
    /// The raw camera frame, for a robot that runs its own unwarping and detector.
    Frame(&'a RgbImage),
}

/// What a robot answered.
#[derive(Clone, Debug, PartialEq)]
pub struct BrainOutput {
    pub step: StepOutput,
    /// The detections its controller got, when it ran its own detector.
    pub detections: Option<Vec<Detection>>,
    /// Its visual projection field after the step.
    pub field: Vec<bool>,
    /// Log lines it wrote.
    pub log: Vec<String>,
}

/// Controllers running elsewhere, stepped together in lockstep.
pub trait RemoteBrains {
    /// Steps every robot of `inputs` and returns, in the same order, its answer or why it has
    /// none (the robot is then dead for the rest of the run).
    fn step_all(&mut self, inputs: &[BrainInput]) -> Vec<Result<BrainOutput, String>>;

    /// Whether the robots want raw frames (they run the detector) rather than detections.
    fn wants_frames(&self) -> bool;

    /// Brings up the brain of robot `robot`, which has just entered the arena.
    fn add_robot(&mut self, robot: usize) -> Result<(), String>;

    /// Shuts down the brain of robot `robot`, which has just left the arena.
    fn remove_robot(&mut self, robot: usize);
}
