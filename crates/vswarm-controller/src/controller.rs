//! The whole onboard controller behind one `step` call.
//!
//! The robots run three processes that talk through queues: the IR sentinel, the behaviour
//! process (frames to vision commands) and the control process (commands and sentinel messages to
//! the wheels). This module is the control process's view of them on one clock:
//! - a sentinel sample is queued for the control process; only the latest queued message counts;
//! - a frame's command is read at once when no avoidance routine runs: if the latest sentinel
//!   message is a trigger, the routine runs instead of the command (the reaction to an obstacle
//!   waits for the next vision command, and a trigger followed by a clear sample is lost);
//! - while a routine runs it consumes the sentinel's messages, and commands queue up; when it ends
//!   both queues are dropped and the wheels hold the last manoeuvre's target until the next
//!   command.

use serde::{Deserialize, Serialize};

use crate::Prox;
use crate::avoidance::{Avoidance, AvoidanceConfig, Manoeuvre, RoutineEvent};
use crate::detection::{Detection, DetectionConfig};
use crate::flocking::{FlockingState, VisionCommand};
use crate::motors::{MotorCalibration, MotorTargets};
use crate::params::VisionParams;
use crate::sentinel::{Sentinel, SentinelConfig, Trigger};
use crate::vision::{Axis, EdgeRule, VisualTerms};
use crate::vpf::VpfConfig;

/// Everything that configures the controller; the default is the onboard state at revision
/// 232c91d with the paper's parameter convention.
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

impl ControllerConfig {
    /// One frame's vision path without the speed state: the onboard selection of `detections`,
    /// the field drawn into `field` (of `axis`'s length) and the model's terms of it. Returns the
    /// terms and how many boxes were drawn.
    pub fn perceive(
        &self,
        axis: &Axis,
        detections: &[Detection],
        field: &mut [bool],
    ) -> (VisualTerms, usize) {
        let boxes: Vec<_> = self
            .detection
            .select(detections)
            .into_iter()
            .map(|d| (d, self.detection.frame_pixels(&d)))
            .collect();
        self.vpf.draw_into(&boxes, field);
        let drawn = boxes
            .iter()
            .filter(|(d, p)| self.vpf.mask_columns(d, p).is_some())
            .count();
        (VisualTerms::of(axis, field, EdgeRule::Onboard), drawn)
    }
}

/// What drives the wheels after a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    /// The vision model's latest command (or nothing yet).
    Vision,
    /// A manoeuvre of the IR avoidance routine.
    Avoiding(Manoeuvre),
    /// The routine is over; the wheels hold this last manoeuvre's target until the next command.
    Holding(Manoeuvre),
}

impl Mode {
    /// Whether an avoidance routine is under way.
    pub fn is_avoiding(self) -> bool {
        matches!(self, Mode::Avoiding(_))
    }
}

/// What became of a frame's vision command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum CommandFate {
    /// Read by the control process and written to the wheels.
    Wheels,
    /// Read, but the latest sentinel message was a trigger: the avoidance routine ran instead.
    Avoid,
    /// Queued while a routine runs; dropped when it ends.
    Queued,
}

/// Quantities worth logging from one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// The latest vision command (from this step if `vision_cycle` and `fate` is set).
    pub vision: VisionCommand,
    /// Whether a frame's detections were processed this step.
    pub vision_cycle: bool,
    /// What became of this step's command; `None` without one (no frame, or the first frame,
    /// which only sizes the angle axis).
    pub fate: Option<CommandFate>,
    /// Boxes drawn into the field in the latest vision cycle.
    pub boxes_used: usize,
    /// Fraction of field samples set in the latest vision cycle.
    pub field_fill: f64,
    /// Whether the sentinel took a sample this step.
    pub sampled: bool,
    /// The trigger that sample raised, acted on or not.
    pub trigger: Option<Trigger>,
    /// A manoeuvre that started this step (a new one, or the same one afresh).
    pub started: Option<Manoeuvre>,
}

/// The result of one step: wheel targets, what produced them, and diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepOutput {
    /// The integer targets the Thymio gets (the written command truncated toward zero).
    pub targets: MotorTargets,
    /// The real-valued wheel command last written, `None` before the first write.
    pub command: Option<[f64; 2]>,
    pub mode: Mode,
    pub diagnostics: Diagnostics,
}

/// The onboard controller: vision loop and IR avoidance side by side.
///
/// Call [`step`](Controller::step) as often as the hardware loop runs, with non-decreasing times;
/// pass detections only on steps where the camera pipeline delivered a new frame's boxes. The
/// sentinel samples the proximity values passed in on its own 0.1 s schedule, before the frame.
#[derive(Clone, Debug)]
pub struct Controller {
    config: ControllerConfig,
    axis: Axis,
    field: Vec<bool>,
    flocking: FlockingState,
    sentinel: Sentinel,
    /// The latest sentinel message the control process has not read (a trigger or not).
    unread: Option<Option<Trigger>>,
    avoidance: Avoidance,
    written: Option<[f64; 2]>,
    held: Option<Manoeuvre>,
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
            unread: None,
            avoidance: Avoidance::default(),
            written: None,
            held: None,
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

    /// Advances the controller to `time` (seconds) with the latest proximity reading and, when a
    /// new camera frame was processed, its raw detections.
    pub fn step(&mut self, time: f64, prox: &Prox, detections: Option<&[Detection]>) -> StepOutput {
        self.last = Diagnostics {
            vision_cycle: false,
            fate: None,
            sampled: false,
            trigger: None,
            started: None,
            ..self.last
        };
        self.end_stop_if_over(time);
        if let Some(message) = self.sentinel.observe(&self.config.sentinel, time, prox) {
            self.on_sentinel_message(time, message);
        }
        if let Some(detections) = detections {
            self.on_frame(time, detections);
        }
        StepOutput {
            targets: self.written.map_or(MotorTargets::STOP, |[l, r]| {
                MotorTargets::from_commands(l, r)
            }),
            command: self.written,
            mode: self.mode(),
            diagnostics: self.last,
        }
    }

    /// What drives the wheels now.
    pub fn mode(&self) -> Mode {
        match (self.avoidance.manoeuvre(), self.held) {
            (Some(m), _) => Mode::Avoiding(m),
            (None, Some(m)) => Mode::Holding(m),
            (None, None) => Mode::Vision,
        }
    }

    fn end_stop_if_over(&mut self, time: f64) {
        let cfg = &self.config;
        if let RoutineEvent::Finished(m) = self.avoidance.advance(&cfg.avoidance, &cfg.motors, time)
        {
            self.routine_over(m);
        }
    }

    fn on_sentinel_message(&mut self, time: f64, message: Option<Trigger>) {
        self.last.sampled = true;
        self.last.trigger = message;
        let cfg = &self.config;
        match self.avoidance.manoeuvre() {
            // The stop busy-waits: the message stays queued and is dropped when it ends.
            None | Some(Manoeuvre::BackStop) => self.unread = Some(message),
            Some(_) => {
                let event =
                    self.avoidance
                        .on_sample(&cfg.avoidance, &cfg.motors, time, message.as_ref());
                match event {
                    RoutineEvent::Continues => {}
                    RoutineEvent::Started(m) => self.begin_manoeuvre(m),
                    RoutineEvent::Finished(m) => self.routine_over(m),
                }
            }
        }
    }

    fn on_frame(&mut self, time: f64, detections: &[Detection]) {
        let cfg = &self.config;
        let (terms, drawn) = cfg.perceive(&self.axis, detections, &mut self.field);
        let set = self.field.iter().filter(|&&s| s).count();
        self.last.vision_cycle = true;
        self.last.boxes_used = drawn;
        self.last.field_fill = set as f64 / self.field.len().max(1) as f64;
        let Some(command) = self.flocking.cycle(&cfg.vision, &terms, time) else {
            return;
        };
        self.last.vision = command;
        if self.avoidance.manoeuvre().is_some() {
            self.last.fate = Some(CommandFate::Queued);
            return;
        }
        self.held = None;
        match self.unread.take() {
            Some(Some(trigger)) if !cfg.avoidance.passes_forward(trigger.reading(), command.v) => {
                let m = self
                    .avoidance
                    .start(&cfg.avoidance, time, trigger.reading());
                self.begin_manoeuvre(m);
                self.last.fate = Some(CommandFate::Avoid);
            }
            _ => {
                self.written = Some([command.left, command.right]);
                self.last.fate = Some(CommandFate::Wheels);
            }
        }
    }

    fn begin_manoeuvre(&mut self, m: Manoeuvre) {
        let t = m.targets(&self.config.avoidance);
        self.written = Some([t.left as f64, t.right as f64]);
        self.last.started = Some(m);
    }

    /// The routine ended: queued commands and sentinel messages are dropped, the wheels hold.
    fn routine_over(&mut self, last: Manoeuvre) {
        self.unread = None;
        self.held = Some(last);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::avoidance::AvoidanceConfig;

    const CLEAR: Prox = [0; 7];
    const WALL_AHEAD: Prox = [3000, 3000, 2500, 2900, 2900, 0, 0];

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

    /// Sizes the axis, runs the first (silent) cycle and a third frame 0.2 s later; returns the
    /// third's output.
    fn third_frame(detections: &[Detection]) -> StepOutput {
        let mut c = Controller::new(ControllerConfig::default());
        let sizing = c.step(-0.2, &CLEAR, Some(detections));
        assert_eq!(sizing.diagnostics.fate, None);
        assert_eq!(sizing.command, None);
        let first = c.step(0.0, &CLEAR, Some(detections));
        assert_eq!(first.command, Some([0.0, 0.0]));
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
        let out = third_frame(&[centred(10.0)]);
        let d = out.diagnostics.vision;
        let expected = expected_dv(354, 363);
        assert!(
            (d.dv - expected).abs() < 1e-9,
            "dv {} vs {}",
            d.dv,
            expected
        );
        // Far: the edge attraction (0.09 * 2) exceeds the 0.12 rad of mass: dv > GAM V0 = 9.
        assert!(d.dv > 12.0 && d.dv < 16.0, "dv {}", d.dv);
        assert!(d.dpsi.abs() < 1e-2, "dpsi {}", d.dpsi);
        assert_eq!(out.mode, Mode::Vision);
        assert_eq!(out.diagnostics.fate, Some(CommandFate::Wheels));
        assert!((d.v - 0.2 * d.dv).abs() < 1e-12);
    }

    #[test]
    fn robot_near_ahead_slows_down_without_turning() {
        // 120 px wide at image columns 100..220: field samples 299..418.
        let out = third_frame(&[centred(120.0)]);
        let d = out.diagnostics.vision;
        assert!((d.dv - expected_dv(299, 418)).abs() < 1e-9);
        assert!(d.dv < -70.0, "dv {}", d.dv);
        assert!(d.dpsi.abs() < 1e-2, "dpsi {}", d.dpsi);
    }

    #[test]
    fn box_on_the_right_steers_right_when_far_and_left_when_near() {
        let mut c = Controller::new(ControllerConfig::default());
        c.step(-0.2, &CLEAR, Some(&[]));
        c.step(0.0, &CLEAR, Some(&[]));
        c.step(2.0, &CLEAR, Some(&[])); // build up speed on an empty field
        // Far (8 px) on the image's right: the edge term attracts, dpsi > 0 turns right.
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
        c.step(-0.2, &CLEAR, Some(&[]));
        c.step(0.0, &CLEAR, Some(&[]));
        let cycle = c.step(1.0, &CLEAR, Some(&[]));
        assert_eq!(cycle.targets.left, 9); // v = 9 per second * 1 s
        let between = c.step(1.1, &CLEAR, None);
        assert_eq!(between.targets, cycle.targets);
        assert!(!between.diagnostics.vision_cycle);
    }

    /// A controller driving at 9 units after frames at -0.2, 0.0 and 1.0 s.
    fn cruising() -> Controller {
        let mut c = Controller::new(ControllerConfig::default());
        c.step(-0.2, &CLEAR, Some(&[]));
        c.step(0.0, &CLEAR, Some(&[]));
        c.step(1.0, &CLEAR, Some(&[]));
        c
    }

    #[test]
    fn a_trigger_is_acted_on_only_when_the_next_command_arrives() {
        let mut c = cruising();
        // Samples at 1.1, 1.2, 1.3 see the wall: the sentinel triggers at 1.3, but the wheels
        // keep the vision command until the next frame.
        let mut t = 1.0;
        let mut out = c.step(t, &WALL_AHEAD, None);
        while out.diagnostics.trigger.is_none() {
            t += 0.05;
            out = c.step(t, &WALL_AHEAD, None);
        }
        assert!((t - 1.3).abs() < 1e-9, "triggered at {t}");
        assert_eq!(out.mode, Mode::Vision);
        let acted = c.step(1.32, &WALL_AHEAD, Some(&[]));
        assert_eq!(acted.diagnostics.fate, Some(CommandFate::Avoid));
        assert_eq!(acted.mode, Mode::Avoiding(Manoeuvre::BlindTurnRight));
        assert_eq!(
            acted.targets,
            MotorTargets {
                left: 125,
                right: -125
            }
        );
    }

    const WALL_BEHIND: Prox = [0, 0, 0, 0, 0, 2150, 2150];

    /// Runs a cruising controller for `seconds` from 1.0 s at 50 Hz with frames at 5 Hz and
    /// `prox` throughout; returns the fate of every frame's command and every step's output.
    fn hold_reading(
        config: ControllerConfig,
        prox: Prox,
        seconds: f64,
    ) -> (Vec<CommandFate>, Vec<StepOutput>) {
        let mut c = Controller::new(config);
        c.step(-0.2, &CLEAR, Some(&[]));
        c.step(0.0, &CLEAR, Some(&[]));
        c.step(1.0, &CLEAR, Some(&[]));
        let (mut fates, mut outputs) = (Vec::new(), Vec::new());
        for k in 51..=50 + (seconds * 50.0) as u64 {
            let frame = k.is_multiple_of(10);
            let out = c.step(k as f64 * 0.02, &prox, frame.then_some(&[][..]));
            fates.extend(out.diagnostics.fate);
            outputs.push(out);
        }
        (fates, outputs)
    }

    #[test]
    fn a_lasting_obstacle_behind_stops_the_onboard_robot_at_every_command() {
        // The deadlock: the back sensors stay over 2000, the sliding window triggers at every
        // sample, and every vision command finds a trigger and stops the robot for 0.5 s.
        let (fates, outputs) = hold_reading(ControllerConfig::default(), WALL_BEHIND, 20.0);
        // The frame at 1.2 s comes before the third sample over the threshold (1.3 s); every
        // command after it finds a trigger or queues behind the stop.
        assert_eq!(fates[0], CommandFate::Wheels);
        assert_eq!(fates[1], CommandFate::Avoid);
        assert!(!fates[1..].contains(&CommandFate::Wheels), "{fates:?}");
        assert!(fates.len() > 90);
        let last_second = &outputs[outputs.len() - 50..];
        assert!(last_second.iter().all(|o| o.mode != Mode::Vision));
        assert!(last_second.iter().all(|o| o.targets == MotorTargets::STOP));
        // The controller's own speed keeps relaxing towards V0 meanwhile: it wants to go.
        assert!(last_second[49].diagnostics.vision.v > 0.0);
    }

    #[test]
    fn the_fixes_free_a_robot_with_a_lasting_obstacle_behind() {
        use crate::avoidance::AvoidanceFix;
        let with = |fix| ControllerConfig {
            avoidance: AvoidanceConfig {
                fix,
                ..AvoidanceConfig::default()
            },
            ..ControllerConfig::default()
        };
        // pass-forward: every command drives forward (v > 0) and goes to the wheels.
        let (fates, outputs) = hold_reading(with(AvoidanceFix::PassForward), WALL_BEHIND, 5.0);
        assert!(fates.iter().all(|&f| f == CommandFate::Wheels), "{fates:?}");
        assert!(outputs.iter().all(|o| o.mode == Mode::Vision));
        assert!(outputs.last().unwrap().targets.left > 0);
        // step-forward: the routine steps forward at 125/125 instead of stopping.
        let (_, outputs) = hold_reading(with(AvoidanceFix::StepForward), WALL_BEHIND, 5.0);
        assert!(
            outputs
                .iter()
                .any(|o| o.mode == Mode::Avoiding(Manoeuvre::Forward))
        );
        assert!(
            outputs
                .iter()
                .all(|o| o.mode != Mode::Avoiding(Manoeuvre::BackStop))
        );
        // With an obstacle ahead as well, both keep the onboard stop.
        let sandwiched: Prox = [0, 0, 2600, 0, 0, 2150, 2150];
        for fix in [AvoidanceFix::PassForward, AvoidanceFix::StepForward] {
            let (_, outputs) = hold_reading(with(fix), sandwiched, 3.0);
            assert!(
                outputs
                    .iter()
                    .any(|o| o.mode == Mode::Avoiding(Manoeuvre::BackStop)),
                "{fix}"
            );
        }
    }

    #[test]
    fn a_trigger_followed_by_a_clear_sample_is_lost() {
        let mut c = cruising();
        for k in 1..=3 {
            c.step(1.0 + 0.1 * k as f64, &WALL_AHEAD, None);
        }
        c.step(1.4, &CLEAR, None);
        let out = c.step(1.45, &CLEAR, Some(&[]));
        assert_eq!(out.diagnostics.fate, Some(CommandFate::Wheels));
        assert_eq!(out.mode, Mode::Vision);
    }

    #[test]
    fn after_a_routine_commands_are_dropped_and_the_wheels_hold() {
        let mut c = cruising();
        for k in 1..=3 {
            c.step(1.0 + 0.1 * k as f64, &WALL_AHEAD, None);
        }
        c.step(1.32, &WALL_AHEAD, Some(&[]));
        // Commands during the manoeuvre queue up and never reach the wheels.
        let during = c.step(1.5, &CLEAR, Some(&[]));
        assert_eq!(during.diagnostics.fate, Some(CommandFate::Queued));
        assert_eq!(
            during.targets,
            MotorTargets {
                left: 125,
                right: -125
            }
        );
        // 90 deg take 1.865 s from 1.32: the turn ends with the sample at 3.2, the forward step
        // (0.444 s) with the sample at 3.7. Then the wheels hold 125/125.
        let mut t = 1.6;
        let mut out = c.step(t, &CLEAR, None);
        while out.mode.is_avoiding() {
            t += 0.1;
            out = c.step(t, &CLEAR, None);
        }
        assert!((t - 3.7).abs() < 1e-9, "routine over at {t}");
        assert_eq!(out.mode, Mode::Holding(Manoeuvre::Forward));
        assert_eq!(
            out.targets,
            MotorTargets {
                left: 125,
                right: 125
            }
        );
        let resumed = c.step(3.75, &CLEAR, Some(&[]));
        assert_eq!(resumed.mode, Mode::Vision);
        assert_eq!(resumed.diagnostics.fate, Some(CommandFate::Wheels));
        assert!(resumed.targets.left < 125);
    }
}
