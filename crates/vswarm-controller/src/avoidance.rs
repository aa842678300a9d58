//! The IR collision-avoidance routine, as the robots' control process runs it.
//!
//! A routine starts from a triggering proximity reading. If any back sensor of that reading is
//! over the threshold the robot stops for a while and does not turn, even on a front trigger.
//! Otherwise it turns (90 degrees right, blind, when the obstacle is straight ahead and symmetric;
//! else 40 degrees away from the stronger side) and then steps forward.
//!
//! During a manoeuvre the routine reads the sentinel's messages: the turns and the forward step
//! check their elapsed time only when a sample arrives, so they end at the first sample at or
//! after their nominal duration, whatever that sample says. Before that, a trigger during a 40 degree turn makes a new decision on its
//! reading: a stop decision ends the turn (the routine goes on to its forward step, without
//! stopping), otherwise a fresh turn starts from that reading. A trigger during the forward step
//! starts a whole new routine. Triggers during the blind turn are ignored, and the stop is a busy
//! wait that reads nothing.
//!
//! [`AvoidanceFix`] holds candidate repairs of the back-stop deadlock the twin found (a robot
//! with an obstacle behind it stops again at every vision command while its back sensor stays
//! over the threshold). They are off by default: the default is the onboard code.

use serde::{Deserialize, Serialize};

use crate::Prox;
use crate::motors::{MotorCalibration, MotorTargets};
use crate::sentinel::Trigger;

/// Slack for comparing elapsed times built from floating-point clocks.
const TIME_TOLERANCE_S: f64 = 1e-9;

/// Settings of the avoidance routine (the onboard values by default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AvoidanceConfig {
    /// Wheel target magnitude while turning in place.
    pub turn_units: i32,
    /// Wheel target while stepping forward.
    pub forward_units: i32,
    /// Length of the forward step after a turn, mm.
    pub forward_mm: f64,
    /// Turn away from the stronger side, degrees.
    pub side_turn_deg: f64,
    /// The blind turn to the right for a symmetric obstacle ahead, degrees.
    pub blind_turn_deg: f64,
    /// How long a stop lasts, seconds.
    pub back_stop_s: f64,
    /// A reading with a back sensor (5-6) above this decides a stop.
    pub back_threshold: i32,
    /// `|L - R|` below this counts as symmetric (L, R the means of sensors 0-1 and 3-4).
    pub symmetry_margin: f64,
    /// The blind turn is taken only while the centre sensor reads below this.
    pub centre_limit: i32,
    /// A candidate repair of the back-stop deadlock; `onboard` (the default) is the robots' code.
    pub fix: AvoidanceFix,
}

/// Candidate repairs of the back-stop deadlock, as a robot team might try them. Each changes only
/// what a reading with a back sensor over the threshold (and no front sensor over it) leads to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AvoidanceFix {
    /// The onboard code: such a reading decides a stop.
    #[default]
    Onboard,
    /// When the vision command that finds such a trigger drives forward (v > 0), the command goes
    /// to the wheels instead of a stop; a reversing command still stops.
    PassForward,
    /// Such a reading decides the forward step (the routine's 20 mm at 125) instead of a stop.
    StepForward,
}

impl AvoidanceFix {
    /// Every fix, the onboard code first.
    pub const ALL: [AvoidanceFix; 3] = [
        AvoidanceFix::Onboard,
        AvoidanceFix::PassForward,
        AvoidanceFix::StepForward,
    ];

    /// The name used on the command line, in study files and in reports.
    pub fn name(self) -> &'static str {
        match self {
            AvoidanceFix::Onboard => "onboard",
            AvoidanceFix::PassForward => "pass-forward",
            AvoidanceFix::StepForward => "step-forward",
        }
    }

    /// The fix of this name, or the error listing the names.
    pub fn from_name(name: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|f| f.name() == name)
            .ok_or_else(|| {
                let names: Vec<_> = Self::ALL.iter().map(|f| f.name()).collect();
                format!(
                    "unknown avoidance fix `{name}` (expected one of {})",
                    names.join(", ")
                )
            })
    }
}

impl std::fmt::Display for AvoidanceFix {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Default for AvoidanceConfig {
    fn default() -> Self {
        Self {
            turn_units: 125,
            forward_units: 125,
            forward_mm: 20.0,
            side_turn_deg: 40.0,
            blind_turn_deg: 90.0,
            back_stop_s: 0.5,
            back_threshold: 2000,
            symmetry_margin: 500.0,
            centre_limit: 3000,
            fix: AvoidanceFix::Onboard,
        }
    }
}

/// One manoeuvre of the avoidance routine.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Manoeuvre {
    /// Both wheels stopped (a back sensor over the threshold).
    BackStop,
    /// The 90 degree turn to the right that ignores triggers.
    BlindTurnRight,
    /// A 40 degree turn to the right (clockwise), restarted by a new trigger.
    TurnRight,
    /// A 40 degree turn to the left, restarted by a new trigger.
    TurnLeft,
    /// The forward step after a turn; a new trigger starts a new routine.
    Forward,
}

impl Manoeuvre {
    /// The wheel targets of this manoeuvre.
    pub fn targets(self, config: &AvoidanceConfig) -> MotorTargets {
        let turn = config.turn_units;
        match self {
            Manoeuvre::BackStop => MotorTargets::STOP,
            Manoeuvre::BlindTurnRight | Manoeuvre::TurnRight => MotorTargets {
                left: turn,
                right: -turn,
            },
            Manoeuvre::TurnLeft => MotorTargets {
                left: -turn,
                right: turn,
            },
            Manoeuvre::Forward => MotorTargets {
                left: config.forward_units,
                right: config.forward_units,
            },
        }
    }

    /// How long this manoeuvre runs at least, seconds.
    fn duration(self, config: &AvoidanceConfig, calibration: &MotorCalibration) -> f64 {
        let turn = config.turn_units as f64;
        match self {
            Manoeuvre::BackStop => config.back_stop_s,
            Manoeuvre::BlindTurnRight => calibration.turn_duration(config.blind_turn_deg, turn),
            Manoeuvre::TurnRight | Manoeuvre::TurnLeft => {
                calibration.turn_duration(config.side_turn_deg, turn)
            }
            Manoeuvre::Forward => {
                calibration.forward_duration(config.forward_mm, config.forward_units as f64)
            }
        }
    }
}

/// What a routine does with a reading: stop, or turn (then step forward) with this manoeuvre.
fn decide(config: &AvoidanceConfig, reading: &Prox) -> Manoeuvre {
    if !config.back_over(reading) {
        turn_for(config, reading)
    } else if config.fix == AvoidanceFix::StepForward && !config.front_over(reading) {
        Manoeuvre::Forward
    } else {
        Manoeuvre::BackStop
    }
}

impl AvoidanceConfig {
    /// Whether a back sensor (5-6) of `reading` is over the back threshold.
    pub fn back_over(&self, reading: &Prox) -> bool {
        reading[5] > self.back_threshold || reading[6] > self.back_threshold
    }

    /// Whether a front sensor (0-4) of `reading` is over the back threshold (the fixes' test for
    /// an obstacle ahead too).
    pub fn front_over(&self, reading: &Prox) -> bool {
        reading[..5].iter().any(|&p| p > self.back_threshold)
    }

    /// Whether, under [`AvoidanceFix::PassForward`], a vision command of speed `v` that finds a
    /// trigger on `reading` goes to the wheels instead of starting the routine.
    pub fn passes_forward(&self, reading: &Prox, v: f64) -> bool {
        self.fix == AvoidanceFix::PassForward
            && v > 0.0
            && self.back_over(reading)
            && !self.front_over(reading)
    }
}

/// The turn a reading asks for.
fn turn_for(config: &AvoidanceConfig, reading: &Prox) -> Manoeuvre {
    let left = (reading[0] + reading[1]) as f64 / 2.0;
    let right = (reading[3] + reading[4]) as f64 / 2.0;
    if (left - right).abs() < config.symmetry_margin && reading[2] < config.centre_limit {
        Manoeuvre::BlindTurnRight
    } else if left > right {
        Manoeuvre::TurnRight
    } else {
        Manoeuvre::TurnLeft
    }
}

/// The manoeuvre under way and when it started.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Running {
    manoeuvre: Manoeuvre,
    start: f64,
}

/// What a routine did with an input.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RoutineEvent {
    /// The manoeuvre under way goes on.
    Continues,
    /// A manoeuvre started (a new one, or the same one afresh).
    Started(Manoeuvre),
    /// The routine is over; its last manoeuvre was this one.
    Finished(Manoeuvre),
}

/// The routine's state: idle, or a manoeuvre under way.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Avoidance {
    current: Option<Running>,
}

impl Avoidance {
    /// The manoeuvre under way, if any.
    pub fn manoeuvre(&self) -> Option<Manoeuvre> {
        self.current.map(|r| r.manoeuvre)
    }

    /// Starts a routine at `time` on the triggering `reading`; returns its first manoeuvre.
    pub fn start(&mut self, config: &AvoidanceConfig, time: f64, reading: &Prox) -> Manoeuvre {
        self.begin(decide(config, reading), time)
    }

    fn begin(&mut self, manoeuvre: Manoeuvre, start: f64) -> Manoeuvre {
        self.current = Some(Running { manoeuvre, start });
        manoeuvre
    }

    /// The clock reached `time` with no sample: only a stop can end this way (it busy-waits on
    /// the clock). An input at the very instant the stop ends still comes during it.
    pub fn advance(
        &mut self,
        config: &AvoidanceConfig,
        calibration: &MotorCalibration,
        time: f64,
    ) -> RoutineEvent {
        match self.current {
            Some(Running {
                manoeuvre: Manoeuvre::BackStop,
                start,
            }) if time > start + Manoeuvre::BackStop.duration(config, calibration) => {
                self.current = None;
                RoutineEvent::Finished(Manoeuvre::BackStop)
            }
            _ => RoutineEvent::Continues,
        }
    }

    /// A sentinel message (`trigger` or none) arrives at `time` while the routine runs.
    pub fn on_sample(
        &mut self,
        config: &AvoidanceConfig,
        calibration: &MotorCalibration,
        time: f64,
        trigger: Option<&Trigger>,
    ) -> RoutineEvent {
        let Some(Running { manoeuvre, start }) = self.current else {
            return RoutineEvent::Continues;
        };
        let elapsed = time - start + TIME_TOLERANCE_S >= manoeuvre.duration(config, calibration);
        match (manoeuvre, trigger) {
            (Manoeuvre::BackStop, _) => RoutineEvent::Continues,
            (Manoeuvre::BlindTurnRight | Manoeuvre::TurnRight | Manoeuvre::TurnLeft, _)
                if elapsed =>
            {
                RoutineEvent::Started(self.begin(Manoeuvre::Forward, time))
            }
            (Manoeuvre::Forward, _) if elapsed => {
                self.current = None;
                RoutineEvent::Finished(Manoeuvre::Forward)
            }
            (Manoeuvre::TurnRight | Manoeuvre::TurnLeft, Some(t)) => {
                let next = match decide(config, t.reading()) {
                    Manoeuvre::BackStop => Manoeuvre::Forward,
                    _ => turn_for(config, t.reading()),
                };
                RoutineEvent::Started(self.begin(next, time))
            }
            (Manoeuvre::Forward, Some(t)) => {
                RoutineEvent::Started(self.start(config, time, t.reading()))
            }
            _ => RoutineEvent::Continues,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LEFT_OBSTACLE: Prox = [3000, 2600, 1000, 0, 0, 0, 0];
    const RIGHT_OBSTACLE: Prox = [0, 0, 1000, 2600, 3000, 0, 0];
    const AHEAD: Prox = [2100, 2100, 2500, 2000, 2000, 0, 0];
    const BEHIND: Prox = [0, 0, 0, 0, 0, 2500, 2500];

    fn setup() -> (AvoidanceConfig, MotorCalibration, Avoidance) {
        (
            AvoidanceConfig::default(),
            MotorCalibration::default(),
            Avoidance::default(),
        )
    }

    /// Feeds clear samples every 0.1 s from `from` and returns the time of each event.
    fn run_clear(
        a: &mut Avoidance,
        cfg: &AvoidanceConfig,
        cal: &MotorCalibration,
        from: f64,
    ) -> Vec<(RoutineEvent, f64)> {
        let mut events = Vec::new();
        for k in 1..60 {
            let t = from + 0.1 * k as f64;
            let e = a.advance(cfg, cal, t);
            if e != RoutineEvent::Continues {
                events.push((e, t));
            }
            let e = a.on_sample(cfg, cal, t, None);
            if e != RoutineEvent::Continues {
                events.push((e, t));
            }
            if a.manoeuvre().is_none() {
                break;
            }
        }
        events
    }

    /// Found missing by cargo-mutants (docs/testing.md): each manoeuvre's wheel signs, the
    /// thresholds' strictness (the onboard code compares with `>` and `<`), the fixes' names,
    /// and the time tolerance that lets a sample due exactly at a manoeuvre's end end it.
    #[test]
    fn manoeuvres_turn_the_right_way_at_the_onboard_units() {
        let cfg = AvoidanceConfig::default();
        let turn = cfg.turn_units;
        let targets = |m: Manoeuvre| {
            let t = m.targets(&cfg);
            (t.left, t.right)
        };
        assert_eq!(targets(Manoeuvre::TurnLeft), (-turn, turn));
        assert_eq!(targets(Manoeuvre::TurnRight), (turn, -turn));
        assert_eq!(targets(Manoeuvre::BlindTurnRight), (turn, -turn));
        let forward = cfg.forward_units;
        assert_eq!(targets(Manoeuvre::Forward), (forward, forward));
        assert_eq!(targets(Manoeuvre::BackStop), (0, 0));
    }

    #[test]
    fn thresholds_are_strict_as_onboard() {
        let cfg = AvoidanceConfig::default();
        let at = cfg.back_threshold;
        for sensor in [5, 6] {
            let mut reading = [0; 7];
            reading[sensor] = at;
            assert!(!cfg.back_over(&reading), "sensor {sensor} at the threshold");
            reading[sensor] = at + 1;
            assert!(cfg.back_over(&reading), "sensor {sensor} over it");
        }
        for sensor in 0..5 {
            let mut reading = [0; 7];
            reading[sensor] = at;
            assert!(
                !cfg.front_over(&reading),
                "sensor {sensor} at the threshold"
            );
            reading[sensor] = at + 1;
            assert!(cfg.front_over(&reading), "sensor {sensor} over it");
        }
        // Left and right differ by exactly the margin: not symmetric, so a side turn.
        let margin = cfg.symmetry_margin as i32;
        let reading = [1000 + margin, 1000 + margin, 0, 1000, 1000, 0, 0];
        assert_eq!(turn_for(&cfg, &reading), Manoeuvre::TurnRight);
        let reading = [1000 + margin - 1, 1000 + margin - 1, 0, 1000, 1000, 0, 0];
        assert_eq!(turn_for(&cfg, &reading), Manoeuvre::BlindTurnRight);
        // Symmetric with the centre exactly at its limit: not blind either.
        let reading = [1000, 1000, cfg.centre_limit, 1000, 1000, 0, 0];
        assert_eq!(turn_for(&cfg, &reading), Manoeuvre::TurnLeft);
        let reading = [1000, 1000, cfg.centre_limit - 1, 1000, 1000, 0, 0];
        assert_eq!(turn_for(&cfg, &reading), Manoeuvre::BlindTurnRight);
    }

    #[test]
    fn the_fixes_are_named_as_on_the_command_line() {
        for fix in AvoidanceFix::ALL {
            assert_eq!(fix.to_string(), fix.name());
            assert_eq!(AvoidanceFix::from_name(&fix.to_string()), Ok(fix));
        }
        assert_eq!(AvoidanceFix::PassForward.to_string(), "pass-forward");
    }

    #[test]
    fn a_sample_due_exactly_at_the_end_ends_the_manoeuvre_despite_rounding() {
        let (cfg, cal, _) = setup();
        let duration = Manoeuvre::TurnRight.duration(&cfg, &cal);
        // A start time at which `start + duration - start` rounds below `duration`.
        let start = (1..10_000)
            .map(|k| k as f64 * 0.1)
            .find(|&t| (t + duration) - t < duration)
            .expect("a start time where the sum rounds down");
        let mut a = Avoidance::default();
        assert_eq!(a.start(&cfg, start, &LEFT_OBSTACLE), Manoeuvre::TurnRight);
        assert_eq!(
            a.on_sample(&cfg, &cal, start + duration, None),
            RoutineEvent::Started(Manoeuvre::Forward)
        );
    }

    #[test]
    fn decisions_follow_the_reading() {
        let cfg = AvoidanceConfig::default();
        assert_eq!(decide(&cfg, &BEHIND), Manoeuvre::BackStop);
        assert_eq!(decide(&cfg, &AHEAD), Manoeuvre::BlindTurnRight);
        assert_eq!(decide(&cfg, &LEFT_OBSTACLE), Manoeuvre::TurnRight);
        assert_eq!(decide(&cfg, &RIGHT_OBSTACLE), Manoeuvre::TurnLeft);
        // Symmetric but the centre reads 3000 or more: a 40 degree turn, to the left when equal.
        assert_eq!(
            decide(&cfg, &[2500, 2500, 3500, 2500, 2500, 0, 0]),
            Manoeuvre::TurnLeft
        );
        // A front obstacle with a back sensor over the threshold: the back decides a stop.
        assert_eq!(
            decide(&cfg, &[3000, 3000, 0, 0, 0, 0, 2100]),
            Manoeuvre::BackStop
        );
    }

    #[test]
    fn manoeuvres_end_at_the_first_sample_after_their_duration() {
        let (cfg, cal, mut a) = setup();
        assert_eq!(a.start(&cfg, 0.05, &LEFT_OBSTACLE), Manoeuvre::TurnRight);
        let events = run_clear(&mut a, &cfg, &cal, 0.05);
        // 40 deg at 48.25 deg/s = 0.829 s: the turn ends with the sample at 0.95; the forward
        // step (0.444 s) with the sample at 1.45.
        assert_eq!(events[0].0, RoutineEvent::Started(Manoeuvre::Forward));
        assert!((events[0].1 - 0.95).abs() < 1e-9, "{events:?}");
        assert_eq!(events[1].0, RoutineEvent::Finished(Manoeuvre::Forward));
        assert!((events[1].1 - 1.45).abs() < 1e-9, "{events:?}");
    }

    #[test]
    fn the_stop_is_a_busy_wait_of_its_own_length() {
        let (cfg, cal, mut a) = setup();
        a.start(&cfg, 1.0, &BEHIND);
        assert_eq!(
            a.on_sample(&cfg, &cal, 1.1, Some(&Trigger::Front(LEFT_OBSTACLE))),
            RoutineEvent::Continues
        );
        assert_eq!(a.advance(&cfg, &cal, 1.5), RoutineEvent::Continues);
        assert_eq!(
            a.advance(&cfg, &cal, 1.5001),
            RoutineEvent::Finished(Manoeuvre::BackStop)
        );
    }

    #[test]
    fn a_trigger_during_a_side_turn_decides_afresh() {
        let (cfg, cal, mut a) = setup();
        a.start(&cfg, 0.0, &LEFT_OBSTACLE);
        // A front reading restarts the turn from that reading.
        let e = a.on_sample(&cfg, &cal, 0.5, Some(&Trigger::Front(RIGHT_OBSTACLE)));
        assert_eq!(e, RoutineEvent::Started(Manoeuvre::TurnLeft));
        // A back reading ends the turn without stopping: on to the forward step.
        let e = a.on_sample(&cfg, &cal, 0.6, Some(&Trigger::Back(BEHIND)));
        assert_eq!(e, RoutineEvent::Started(Manoeuvre::Forward));
        // A trigger during the forward step starts a whole new routine.
        let e = a.on_sample(&cfg, &cal, 0.7, Some(&Trigger::Back(BEHIND)));
        assert_eq!(e, RoutineEvent::Started(Manoeuvre::BackStop));
    }

    #[test]
    fn step_forward_replaces_the_stop_only_without_an_obstacle_ahead() {
        let cfg = AvoidanceConfig {
            fix: AvoidanceFix::StepForward,
            ..AvoidanceConfig::default()
        };
        // Back over 2000, front clear: the forward step (0.444 s at 125) instead of a stop.
        assert_eq!(decide(&cfg, &BEHIND), Manoeuvre::Forward);
        // Back and front over: sandwiched, the onboard stop.
        assert_eq!(
            decide(&cfg, &[3000, 3000, 0, 0, 0, 0, 2100]),
            Manoeuvre::BackStop
        );
        // Front only: the onboard turns, unchanged.
        assert_eq!(decide(&cfg, &LEFT_OBSTACLE), Manoeuvre::TurnRight);
        assert_eq!(decide(&cfg, &AHEAD), Manoeuvre::BlindTurnRight);
        // A back sensor at exactly the threshold is not over it.
        assert_eq!(
            decide(&cfg, &[0, 0, 0, 0, 0, 2000, 0]),
            Manoeuvre::BlindTurnRight
        );
        // A trigger during the forward step starts a new routine: forward again.
        let cal = MotorCalibration::default();
        let mut a = Avoidance::default();
        assert_eq!(a.start(&cfg, 0.0, &BEHIND), Manoeuvre::Forward);
        let e = a.on_sample(&cfg, &cal, 0.1, Some(&Trigger::Back(BEHIND)));
        assert_eq!(e, RoutineEvent::Started(Manoeuvre::Forward));
        // 20 mm at 125 units (0.36 mm/s per unit) take 0.444 s: over with the sample at 0.6.
        assert_eq!(a.on_sample(&cfg, &cal, 0.5, None), RoutineEvent::Continues);
        assert_eq!(
            a.on_sample(&cfg, &cal, 0.6, None),
            RoutineEvent::Finished(Manoeuvre::Forward)
        );
    }

    #[test]
    fn pass_forward_lets_only_forward_commands_through_a_back_trigger() {
        let cfg = AvoidanceConfig {
            fix: AvoidanceFix::PassForward,
            ..AvoidanceConfig::default()
        };
        assert!(cfg.passes_forward(&BEHIND, 76.0));
        // Reversing, or at rest: the onboard stop.
        assert!(!cfg.passes_forward(&BEHIND, -125.0));
        assert!(!cfg.passes_forward(&BEHIND, 0.0));
        // An obstacle ahead too, or none behind: not this fix's case.
        assert!(!cfg.passes_forward(&[2500, 0, 0, 0, 0, 2500, 0], 76.0));
        assert!(!cfg.passes_forward(&LEFT_OBSTACLE, 76.0));
        // The onboard code never passes.
        assert!(!AvoidanceConfig::default().passes_forward(&BEHIND, 76.0));
        // The decision itself is the onboard one.
        assert_eq!(decide(&cfg, &BEHIND), Manoeuvre::BackStop);
    }

    #[test]
    fn fixes_have_one_name_each() {
        for fix in AvoidanceFix::ALL {
            assert_eq!(AvoidanceFix::from_name(fix.name()), Ok(fix));
            let json = serde_json::to_string(&fix).unwrap();
            assert_eq!(json, format!("\"{}\"", fix.name()));
        }
        let err = AvoidanceFix::from_name("reverse").unwrap_err();
        assert!(
            err.contains("`reverse`") && err.contains("step-forward"),
            "{err}"
        );
        assert_eq!(AvoidanceConfig::default().fix, AvoidanceFix::Onboard);
    }

    #[test]
    fn the_blind_turn_ignores_triggers() {
        let (cfg, cal, mut a) = setup();
        assert_eq!(a.start(&cfg, 0.0, &AHEAD), Manoeuvre::BlindTurnRight);
        let e = a.on_sample(&cfg, &cal, 0.1, Some(&Trigger::Front(LEFT_OBSTACLE)));
        assert_eq!(e, RoutineEvent::Continues);
        let events = run_clear(&mut a, &cfg, &cal, 0.1);
        // 90 deg takes 1.865 s: ends with the sample at 1.9.
        assert!((events[0].1 - 1.9).abs() < 1e-9, "{events:?}");
    }
}
