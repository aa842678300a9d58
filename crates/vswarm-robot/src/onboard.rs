//! The onboard pipeline: raw frame -> unwarp -> detector -> controller.

use vswarm_camera::RemapPlan;
use vswarm_controller::{Controller, ControllerConfig, Detection, Mode, StepOutput};
use vswarm_detector::Detector;

use crate::hardware::{CameraFrame, Sensed};

/// One control instant's outcome: the controller's step, the detections it got when the robot ran
/// its detector, and log lines.
pub type Outcome = (StepOutput, Option<Vec<Detection>>, Vec<String>);

/// The robot's brain with its camera pipeline.
pub struct Onboard {
    controller: Controller,
    unwarp: Option<RemapPlan>,
    detector: Option<Detector>,
    last_mode: Option<Mode>,
}

impl Onboard {
    /// A brain running `config`; raw frames need `unwarp` (this robot's maps) and `detector`.
    pub fn new(
        config: ControllerConfig,
        unwarp: Option<RemapPlan>,
        detector: Option<Detector>,
    ) -> Self {
        Self {
            controller: Controller::new(config),
            unwarp,
            detector,
            last_mode: None,
        }
    }

    /// One control instant: the controller's step, the detections it got if the robot ran its
    /// detector, and log lines (mode changes).
    pub fn step(&mut self, sensed: Sensed) -> Result<Outcome, String> {
        let (detections, ran_detector) = match sensed.camera {
            None => (None, false),
            Some(CameraFrame::Detections(d)) => (Some(d), false),
            Some(CameraFrame::Raw(raw)) => {
                let (Some(plan), Some(detector)) = (&self.unwarp, self.detector.as_mut()) else {
                    return Err(
                        "a raw frame arrived, but the robot has no calibration or detector model"
                            .into(),
                    );
                };
                let unwarped = plan.apply(&raw);
                let d = detector.detect(&unwarped).map_err(|e| e.to_string())?;
                (Some(d), true)
            }
        };
        let step = self
            .controller
            .step(sensed.time, &sensed.prox, detections.as_deref());
        let mut log = Vec::new();
        if self.last_mode != Some(step.mode) {
            log.push(format!("t {:.3} s: mode {:?}", sensed.time, step.mode));
            self.last_mode = Some(step.mode);
        }
        Ok((step, detections.filter(|_| ran_detector), log))
    }

    /// The visual projection field after the latest step.
    pub fn field(&self) -> &[bool] {
        self.controller.field()
    }
}
