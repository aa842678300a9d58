//! The whole onboard controller behind one `step` call.

use serde::{Deserialize, Serialize};

use crate::Prox;
use crate::avoidance::{Avoidance, AvoidanceConfig, Manoeuvre};
use crate::detection::{Detection, DetectionConfig};
use crate::flocking::{FlockingState, VisionCommand};
use crate::motors::{MotorCalibration, MotorTargets};
use crate::params::VisionParams;
use crate::sentinel::{Sentinel, SentinelConfig, Trigger};
use crate::vision::{Axis, VisualTerms};
use crate::vpf::VpfConfig;

/// Everything that configures the controller; the default is the final onboard state with the
/// paper's parameter convention.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    pub vision: VisionParams,
    pub detection: DetectionConfig,
    pub vpf: VpfConfig,
    pub sentinel: SentinelConfig,
    pub avoidance: AvoidanceConfig,
    pub motors: MotorCalibration,
}

/// What drives the wheels this step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    /// The vision model (its latest command, or stopped until the first one after avoidance).
    Vision,
    /// A manoeuvre of the IR avoidance routine.
    Avoiding(Manoeuvre),
}

/// Quantities worth logging from one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// The latest vision cycle's decision (from this step if `vision_cycle`).
    pub vision: VisionCommand,
    /// Whether a new set of detections was processed this step.
    pub vision_cycle: bool,
    /// Boxes drawn into the field in the latest vision cycle.
    pub boxes_used: usize,
    /// Fraction of field samples set in the latest vision cycle.
    pub field_fill: f64,
    /// An avoidance trigger raised this step, taken or not.
    pub trigger: Option<Trigger>,
}

/// The result of one step: wheel targets, what produced them, and diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepOutput {
    pub targets: MotorTargets,
    pub mode: Mode,
    pub diagnostics: Diagnostics,
}

/// The onboard controller: vision loop and IR avoidance side by side.
///
/// Call [`step`](Controller::step) as often as the hardware loop runs, with non-decreasing times;
/// pass detections only on steps where the camera pipeline delivered a new frame's boxes.
#[derive(Clone, Debug)]
pub struct Controller {
    config: ControllerConfig,
    axis: Axis,
    field: Vec<bool>,
    flocking: FlockingState,
    sentinel: Sentinel,
    avoidance: Avoidance,
    vision_targets: MotorTargets,
    last: Diagnostics,
}

impl Controller {
    /// A controller in its start-up state.
    pub fn new(config: ControllerConfig) -> Self {
        let axis = config.vpf.axis();
        let field = vec![false; axis.len()];
        Self {
            config,
            axis,
            field,
            flocking: FlockingState::default(),
            sentinel: Sentinel::default(),
            avoidance: Avoidance::default(),
            vision_targets: MotorTargets::STOP,
            last: Diagnostics::default(),
        }
    }

    /// The configuration this controller runs with.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// The visual projection field of the latest vision cycle.
    pub fn field(&self) -> &[bool] {
        &self.field
    }

    /// The field's sampling angles.
    pub fn axis(&self) -> &Axis {
        &self.axis
    }

    /// Advances the controller to `time` (seconds) with this step's proximity reading and, when a
    /// new camera frame was processed, its raw detections.
    pub fn step(&mut self, time: f64, prox: &Prox, detections: Option<&[Detection]>) -> StepOutput {
        let cfg = &self.config;
        self.avoidance.advance(&cfg.avoidance, &cfg.motors, time);
        let was_avoiding = self.avoidance.manoeuvre().is_some();

        self.last.trigger = self.sentinel.observe(&cfg.sentinel, time, prox);
        if let Some(trigger) = &self.last.trigger {
            self.avoidance
                .on_trigger(&cfg.avoidance, &cfg.motors, time, trigger);
        }
        let avoiding = self.avoidance.manoeuvre().is_some();
        if was_avoiding || avoiding {
            // Vision commands queued during avoidance are dropped when it ends.
            self.vision_targets = MotorTargets::STOP;
        }

        self.last.vision_cycle = false;
        if let Some(detections) = detections {
            let command = self.vision_cycle(time, detections);
            if !avoiding {
                self.vision_targets = MotorTargets::from_commands(command.left, command.right);
            }
        }

        let cfg = &self.config;
        let (targets, mode) = match self.avoidance.manoeuvre() {
            Some(m) => (
                self.avoidance.targets(&cfg.avoidance).unwrap_or_default(),
                Mode::Avoiding(m),
            ),
            None => (self.vision_targets, Mode::Vision),
        };
        StepOutput {
            targets,
            mode,
            diagnostics: self.last,
        }
    }

    fn vision_cycle(&mut self, time: f64, detections: &[Detection]) -> VisionCommand {
        let cfg = &self.config;
        let boxes = cfg.detection.postprocess(detections);
        cfg.vpf.draw_into(&boxes, &mut self.field);
        let terms = VisualTerms::of(&self.axis, &self.field);
        let command = self.flocking.cycle(&cfg.vision, &terms, time);
        let set = self.field.iter().filter(|&&s| s).count();
        self.last.vision = command;
        self.last.vision_cycle = true;
        self.last.boxes_used = boxes.len();
        self.last.field_fill = set as f64 / self.field.len().max(1) as f64;
        command
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLEAR: Prox = [0; 7];

    /// A detection centred in the 320 x 200 frame, `width_px` wide and as tall.
    fn centred(width_px: f64) -> Detection {
        box_at(160.0, width_px)
    }

    fn box_at(centre_px: f64, width_px: f64) -> Detection {
        let half = width_px / 2.0;
        Detection {
            xmin: (centre_px - half) / 320.0,
            xmax: (centre_px + half) / 320.0,
            ymin: (100.0 - half.min(99.0)) / 200.0,
            ymax: (100.0 + half.min(99.0)) / 200.0,
            score: 0.9,
            class: 0,
        }
    }

    /// Runs the first (silent) cycle and a second one 0.2 s later; returns the second's output.
    fn second_cycle(detections: &[Detection]) -> StepOutput {
        let mut c = Controller::new(ControllerConfig::default());
        let first = c.step(0.0, &CLEAR, Some(detections));
        assert_eq!(first.targets, MotorTargets::STOP);
        c.step(0.2, &CLEAR, Some(detections))
    }

    /// Hand-worked dv for a centred run of field samples [a, b]: with dphi = 8.5 / 717 the mass
    /// term is -dphi * sum cos(phi_i), the edge term ALP1 (cos phi_{a-1} + cos phi_b).
    fn expected_dv(a: usize, b: usize) -> f64 {
        let p = VisionParams::default();
        let dphi = 8.5 / 717.0;
        let phi = |i: usize| -4.25 + dphi * i as f64;
        let mass: f64 = -(a..=b).map(|i| phi(i).cos()).sum::<f64>() * dphi;
        let edges = phi(a - 1).cos() + phi(b).cos();
        p.gam * p.v0 + p.alp0 * (mass + p.alp1 * edges)
    }

    #[test]
    fn robot_far_ahead_speeds_up_without_turning() {
        // 10 px wide at image columns 155..165: field samples 354..363.
        let out = second_cycle(&[centred(10.0)]);
        let d = out.diagnostics.vision;
        let expected = expected_dv(354, 363);
        assert!(
            (d.dv - expected).abs() < 1e-9,
            "dv {} vs {}",
            d.dv,
            expected
        );
        // Far: the edge attraction (0.09 * 2) exceeds the 0.12 rad of mass: dv > GAM V0 = 9,
        // about 9 + 81 (0.18 - 0.12) = 14.
        assert!(d.dv > 12.0 && d.dv < 16.0, "dv {}", d.dv);
        assert!(d.dpsi.abs() < 1e-2, "dpsi {}", d.dpsi);
        assert_eq!(out.mode, Mode::Vision);
        assert!((d.v - 0.2 * d.dv).abs() < 1e-12);
    }

    #[test]
    fn robot_near_ahead_slows_down_without_turning() {
        // 120 px wide at image columns 100..220: field samples 299..418.
        let out = second_cycle(&[centred(120.0)]);
        let d = out.diagnostics.vision;
        let expected = expected_dv(299, 418);
        assert!(
            (d.dv - expected).abs() < 1e-9,
            "dv {} vs {}",
            d.dv,
            expected
        );
        // 1.42 rad of mass outweighs the edges: ALP0 (-1.3 + 0.17) + 9 is about -81.
        assert!(d.dv < -70.0, "dv {}", d.dv);
        assert!(d.dpsi.abs() < 1e-2, "dpsi {}", d.dpsi);
    }

    #[test]
    fn box_on_the_right_steers_right_when_far_and_left_when_near() {
        // Far (8 px) on the image's right: the edge term attracts, dpsi > 0 turns right, so the
        // left wheel runs faster.
        let mut c = Controller::new(ControllerConfig::default());
        c.step(0.0, &CLEAR, Some(&[]));
        c.step(2.0, &CLEAR, Some(&[])); // build up speed on an empty field
        let far = c.step(2.2, &CLEAR, Some(&[box_at(260.0, 8.0)]));
        assert!(far.diagnostics.vision.dpsi > 0.0);
        assert!(far.targets.left > far.targets.right, "{:?}", far.targets);
        // Near (80 px wide) on the right: the mass term repels, dpsi < 0 turns left.
        let near = c.step(2.4, &CLEAR, Some(&[box_at(240.0, 80.0)]));
        assert!(near.diagnostics.vision.dpsi < 0.0);
        assert!(near.targets.left < near.targets.right, "{:?}", near.targets);
    }

    #[test]
    fn steps_without_detections_keep_the_last_command() {
        let mut c = Controller::new(ControllerConfig::default());
        c.step(0.0, &CLEAR, Some(&[]));
        let cycle = c.step(1.0, &CLEAR, Some(&[]));
        assert_eq!(cycle.targets.left, 9); // v = 9 per second * 1 s
        let between = c.step(1.1, &CLEAR, None);
        assert_eq!(between.targets, cycle.targets);
        assert!(!between.diagnostics.vision_cycle);
    }

    #[test]
    fn avoidance_overrides_vision_and_drops_queued_commands() {
        let mut c = Controller::new(ControllerConfig::default());
        c.step(0.0, &CLEAR, Some(&[]));
        c.step(1.0, &CLEAR, Some(&[]));
        let wall: Prox = [3000, 3000, 2500, 2900, 2900, 0, 0];
        let mut t = 1.0;
        let mut out = c.step(t, &wall, None);
        // Samples are due every 0.1 s from the first step at 0.0; those at 1.1, 1.2 and 1.3 see
        // the wall, so the trigger comes at 1.3.
        while out.mode == Mode::Vision {
            t += 0.05;
            out = c.step(t, &wall, Some(&[]));
        }
        assert!((t - 1.3).abs() < 1e-9, "triggered at {t}");
        assert_eq!(out.mode, Mode::Avoiding(Manoeuvre::BlindTurnRight));
        assert_eq!(
            out.targets,
            MotorTargets {
                left: 125,
                right: -125
            }
        );
        // Vision cycles during the manoeuvre still integrate but do not reach the wheels.
        let during = c.step(1.5, &CLEAR, Some(&[]));
        assert!(during.diagnostics.vision_cycle);
        assert_eq!(
            during.targets,
            MotorTargets {
                left: 125,
                right: -125
            }
        );
        // After turn and forward step (1.3 + 1.865 + 0.444 = 3.609 s) the wheels stop until the
        // next vision cycle.
        let still = c.step(3.6, &CLEAR, None);
        assert_eq!(still.mode, Mode::Avoiding(Manoeuvre::Forward));
        let after = c.step(3.62, &CLEAR, None);
        assert_eq!(after.mode, Mode::Vision);
        assert_eq!(after.targets, MotorTargets::STOP);
        let resumed = c.step(3.7, &CLEAR, Some(&[]));
        assert!(resumed.targets.left > 0);
    }
}
