//! What the onboard program needs of its hardware: a clock, prox values and camera frames in, motor
//! targets and status out.

use crate::error::HardwareError;
use image::RgbImage;
use vswarm_controller::{Detection, Prox, StepOutput};

/// One control instant's inputs.
pub struct Sensed {
    /// Seconds on the robot's clock.
    pub time: f64,
    pub prox: Prox,
    /// A camera delivery, when one is new.
    pub camera: Option<CameraFrame>,
}

/// What the camera pipeline delivered.
pub enum CameraFrame {
    /// A raw camera frame: the robot unwarps it and runs its detector.
    Raw(RgbImage),
    /// Detections already made (the twin's oracle).
    Detections(Vec<Detection>),
}

/// One control instant's outputs.
pub struct Actuation<'a> {
    pub step: &'a StepOutput,
    /// The detections the controller got this instant, if the robot ran its detector.
    pub detections: Option<&'a [Detection]>,
    /// The visual projection field after the step.
    pub field: &'a [bool],
    /// Log lines since the last instant.
    pub log: Vec<String>,
}

/// A robot's hardware.
pub trait Hardware {
    /// Waits for the next control instant; `None` when the robot is told to stop.
    fn sense(&mut self) -> Result<Option<Sensed>, HardwareError>;

    /// Sets the motors and reports the instant's status.
    fn actuate(&mut self, actuation: &Actuation) -> Result<(), HardwareError>;
}
