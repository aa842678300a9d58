//! The run's clock: every rate as a whole number of substeps.

use crate::error::SetupError;

/// Periods of the run's activities in physics substeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rates {
    pub substep_hz: u32,
    pub substeps_per_control: u32,
    pub controls_per_ir: u32,
    pub controls_per_frame: u32,
    pub latency_controls: u32,
}

fn ratio(name: &str, fast: f64, slow_name: &str, slow: f64) -> Result<u32, SetupError> {
    let r = fast / slow;
    if !(slow > 0.0 && r >= 1.0 && (r - r.round()).abs() < 1e-9 && r.round() < 1e6) {
        return Err(SetupError(format!(
            "{slow_name} = {slow} Hz must divide {name} = {fast} Hz into a whole number of ticks"
        )));
    }
    Ok(r.round() as u32)
}

impl Rates {
    /// Checks and converts the rates; `latency_s` is rounded to whole controller ticks.
    pub fn new(
        substep_hz: f64,
        control_hz: f64,
        ir_hz: f64,
        camera_hz: f64,
        latency_s: f64,
    ) -> Result<Self, SetupError> {
        if !((200.0..=100_000.0).contains(&substep_hz) && substep_hz.fract() == 0.0) {
            return Err(SetupError(format!(
                "substep rate {substep_hz} Hz: expected a whole number of Hz from 200 to 100000"
            )));
        }
        if !(0.0..=10.0).contains(&latency_s) {
            return Err(SetupError(format!(
                "latency {latency_s} s: expected a number of seconds from 0 to 10"
            )));
        }
        Ok(Self {
            substep_hz: substep_hz as u32,
            substeps_per_control: ratio(
                "the substep rate",
                substep_hz,
                "the control rate",
                control_hz,
            )?,
            controls_per_ir: ratio("the control rate", control_hz, "the IR rate", ir_hz)?,
            controls_per_frame: ratio(
                "the control rate",
                control_hz,
                "the camera rate",
                camera_hz,
            )?,
            latency_controls: (latency_s * control_hz).round() as u32,
        })
    }

    /// Seconds per substep.
    pub fn dt(&self) -> f64 {
        1.0 / self.substep_hz as f64
    }

    /// The time of substep `k`, s.
    pub fn time_of(&self, substep: u64) -> f64 {
        substep as f64 / self.substep_hz as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_must_divide_the_clock() {
        let r = Rates::new(250.0, 50.0, 10.0, 5.0, 0.1).unwrap();
        assert_eq!(
            (
                r.substeps_per_control,
                r.controls_per_ir,
                r.controls_per_frame,
                r.latency_controls
            ),
            (5, 5, 10, 5)
        );
        assert!(Rates::new(100.0, 50.0, 10.0, 5.0, 0.0).is_err());
        assert!(Rates::new(250.0, 40.0, 10.0, 5.0, 0.0).is_err());
        assert!(Rates::new(250.0, 50.0, 10.0, 3.0, 0.0).is_err());
        assert!(Rates::new(250.0, 50.0, 10.0, 5.0, -1.0).is_err());
    }
}
