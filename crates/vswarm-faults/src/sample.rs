//! One robot's status at one instant, as the fault monitor sees it.

use vswarm_controller::Mode;
use vswarm_controller::avoidance::Manoeuvre;

/// What drives a robot's wheels, as recordings name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Activity {
    /// The vision model's latest command.
    Vision,
    /// A manoeuvre of the IR avoidance routine.
    Avoiding(Manoeuvre),
    /// The routine is over; the wheels hold its last target until the next vision command.
    Holding,
}

const MANOEUVRES: [(Manoeuvre, &str); 5] = [
    (Manoeuvre::BackStop, "back-stop"),
    (Manoeuvre::BlindTurnRight, "blind-turn-right"),
    (Manoeuvre::TurnRight, "turn-right"),
    (Manoeuvre::TurnLeft, "turn-left"),
    (Manoeuvre::Forward, "forward"),
];

impl Activity {
    /// The name in recordings and reports: `vision`, a manoeuvre (`back-stop`,
    /// `blind-turn-right`, `turn-right`, `turn-left`, `forward`) or `hold`.
    pub fn name(self) -> &'static str {
        match self {
            Activity::Vision => "vision",
            Activity::Holding => "hold",
            Activity::Avoiding(m) => MANOEUVRES
                .iter()
                .find(|(k, _)| *k == m)
                .map(|(_, name)| *name)
                .expect("every manoeuvre is named"),
        }
    }

    /// The activity of a recorded name.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "vision" => Some(Activity::Vision),
            "hold" => Some(Activity::Holding),
            _ => MANOEUVRES
                .iter()
                .find(|(_, n)| *n == name)
                .map(|(m, _)| Activity::Avoiding(*m)),
        }
    }
}

impl From<Mode> for Activity {
    fn from(mode: Mode) -> Self {
        match mode {
            Mode::Vision => Activity::Vision,
            Mode::Avoiding(m) => Activity::Avoiding(m),
            Mode::Holding(_) => Activity::Holding,
        }
    }
}

/// One robot's recorded status at one instant (quantities at [`crate::precision`]).
#[derive(Clone, Debug, PartialEq)]
pub struct StatusSample {
    /// The robot's id.
    pub robot: usize,
    /// Simulated time, s.
    pub time: f64,
    /// The robot's position (wheel axle's middle), m.
    pub position_m: [f64; 2],
    /// The seven IR proximity values handed to the controller.
    pub prox: [i32; 7],
    /// Motor targets (left, right), Thymio units.
    pub targets: [i32; 2],
    /// Wheel contact speeds over the floor (left, right), mm/s.
    pub ground_speed_mm_s: [f64; 2],
    /// What drives the wheels.
    pub activity: Activity,
    /// The vision model's speed (motor units) and latest dv, dpsi.
    pub v: f64,
    pub dv: f64,
    pub dpsi: f64,
    /// Whether the body touches a wall, and which robots it touches.
    pub touching_wall: bool,
    pub touching_robots: Vec<usize>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_activity_has_one_name() {
        let all = [
            Activity::Vision,
            Activity::Holding,
            Activity::Avoiding(Manoeuvre::BackStop),
            Activity::Avoiding(Manoeuvre::BlindTurnRight),
            Activity::Avoiding(Manoeuvre::TurnRight),
            Activity::Avoiding(Manoeuvre::TurnLeft),
            Activity::Avoiding(Manoeuvre::Forward),
        ];
        for a in all {
            assert_eq!(Activity::from_name(a.name()), Some(a));
        }
        assert_eq!(Activity::from_name("backstop"), None);
        assert_eq!(
            Activity::from(Mode::Holding(Manoeuvre::Forward)),
            Activity::Holding
        );
    }
}
