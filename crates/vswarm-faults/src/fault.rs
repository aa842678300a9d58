//! Faults: what was found, where, for how long, on which evidence and by which rule.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::config::FaultConfig;

/// The conditions the monitor looks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultKind {
    /// No vision command reaches the wheels: the robot stays in the avoidance routine (or holds
    /// its last target) at every status sample.
    HeldInAvoidance,
    /// The wheel targets command motion but neither wheel moves over the floor.
    Stalled,
    /// The body touches a wall or another robot.
    Pressed,
    /// The vision model's speed, dv or dpsi is not a finite number.
    NonFinite,
}

impl FaultKind {
    /// Every kind, in report order.
    pub const ALL: [FaultKind; 4] = [
        FaultKind::HeldInAvoidance,
        FaultKind::Stalled,
        FaultKind::Pressed,
        FaultKind::NonFinite,
    ];

    /// The name in reports, JSON and table columns.
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::HeldInAvoidance => "held-in-avoidance",
            FaultKind::Stalled => "stalled",
            FaultKind::Pressed => "pressed",
            FaultKind::NonFinite => "non-finite",
        }
    }

    /// The rule that holds a fault of this kind, in words.
    pub fn rule(self, config: &FaultConfig) -> String {
        let after = config.after_s;
        match self {
            FaultKind::HeldInAvoidance => format!(
                "mode other than `vision` at every status sample for {after} s or more \
                 (no vision command reached the wheels)"
            ),
            FaultKind::Stalled => format!(
                "a wheel target of {} units or more while both wheels move over the floor \
                 slower than {} mm/s, for {after} s or more",
                config.command_units, config.still_mm_s
            ),
            FaultKind::Pressed => {
                format!("body touching a wall or another robot for {after} s or more")
            }
            FaultKind::NonFinite => "v, dv or dpsi not a finite number".to_string(),
        }
    }

    /// Whether the condition is a fault from its first sample (no waiting time).
    pub(crate) fn immediate(self) -> bool {
        self == FaultKind::NonFinite
    }
}

impl fmt::Display for FaultKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One fault of one robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fault {
    /// The robot's id.
    pub robot: usize,
    /// The condition that lasted.
    pub kind: FaultKind,
    /// Time of the first sample with the condition, s.
    pub start_s: f64,
    /// Time of the first sample without it, s; `None` if it held to the end of the run.
    pub end_s: Option<f64>,
    /// From the first to the last sample with the condition, s.
    pub duration_s: f64,
    /// Where the robot was at the start, m.
    pub place_m: [f64; 2],
    /// The IR values at the start and at the last sample with the condition.
    pub prox_at_start: [i32; 7],
    pub prox_at_end: [i32; 7],
    /// Wheel targets and the vision model's speed at the last sample with the condition.
    pub targets_at_end: [i32; 2],
    pub v_at_end: f64,
    /// Share of the fault's samples in each mode, largest first (`vision`, a manoeuvre, `hold`).
    pub modes: Vec<(String, f64)>,
    /// What the body touched during the fault (`wall`, `robot N`).
    pub touching: Vec<String>,
    /// The rule that holds it.
    pub rule: String,
}

impl Fault {
    /// The mode the fault spent most of its samples in.
    pub fn main_mode(&self) -> Option<&str> {
        self.modes.first().map(|(m, _)| m.as_str())
    }

    /// One line for logs and reports.
    pub fn describe(&self) -> String {
        let end = match self.end_s {
            Some(t) => format!("until {t:.1} s"),
            None => "to the end".to_string(),
        };
        let modes: Vec<String> = self
            .modes
            .iter()
            .map(|(m, share)| format!("{m} {:.0} %", 100.0 * share))
            .collect();
        let touching = if self.touching.is_empty() {
            String::new()
        } else {
            format!(", touching {}", self.touching.join(" and "))
        };
        format!(
            "robot {} {} from {:.1} s {end} (lasting {:.1} s) at ({:.2}, {:.2}) m; modes {}{touching}; \
             IR {:?} at the start, {:?} at the end; targets {:?}, v {:.1} at the end",
            self.robot,
            self.kind,
            self.start_s,
            self.duration_s,
            self.place_m[0],
            self.place_m[1],
            modes.join(", "),
            self.prox_at_start,
            self.prox_at_end,
            self.targets_at_end,
            self.v_at_end,
        )
    }
}

/// A run's faults and how much of the robots' time they took.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FaultReport {
    /// In order of start time, then robot, then kind.
    pub faults: Vec<Fault>,
    /// Share of robot-time (status samples) in at least one fault, 0-1.
    pub robot_time_share: f64,
    /// Share of robot-time in each kind, in the order of [`FaultKind::ALL`].
    pub share_by_kind: Vec<(FaultKind, f64)>,
    /// Robots with at least one fault.
    pub robots_with_faults: usize,
    /// Status samples seen, over all robots.
    pub samples: usize,
}

impl FaultReport {
    /// Share of robot-time in faults of `kind`.
    pub fn share_of(&self, kind: FaultKind) -> f64 {
        self.share_by_kind
            .iter()
            .find(|(k, _)| *k == kind)
            .map_or(0.0, |(_, s)| *s)
    }

    /// Number of faults of `kind`.
    pub fn count_of(&self, kind: FaultKind) -> usize {
        self.faults.iter().filter(|f| f.kind == kind).count()
    }
}
