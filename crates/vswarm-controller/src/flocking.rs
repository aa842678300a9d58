//! The vision controller's per-cycle state: speed integration and wheel commands.

use serde::{Deserialize, Serialize};

use crate::motors::wheel_commands;
use crate::params::VisionParams;
use crate::vision::VisualTerms;

/// The speed limit applied to the integrated speed before each update, in motor units.
pub const SPEED_CLAMP: f64 = 400.0;

/// What one vision cycle decided.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct VisionCommand {
    /// Speed after this cycle's update, motor units.
    pub v: f64,
    /// This cycle's speed change rate (per second).
    pub dv: f64,
    /// This cycle's turning command (sent as is, not integrated).
    pub dpsi: f64,
    /// Wheel commands before conversion to integer targets.
    pub left: f64,
    pub right: f64,
}

/// Speed state of the onboard vision loop (the behaviour process).
///
/// The first frame only sizes the angle axis: no cycle runs and nothing is sent. The next frame is
/// the first cycle: it records its time and sends `v = 0, dpsi = 0`. Every later cycle computes
/// `dv` and `dpsi` from the current speed, clamps the speed to +-[`SPEED_CLAMP`], then adds
/// `dv * dt` with `dt` the seconds since the previous cycle.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FlockingState {
    v: f64,
    axis_sized: bool,
    last_cycle_time: Option<f64>,
}

impl FlockingState {
    /// Handles one frame's field terms at `time` (seconds); `None` for the frame that only sizes
    /// the axis.
    pub fn cycle(
        &mut self,
        params: &VisionParams,
        terms: &VisualTerms,
        time: f64,
    ) -> Option<VisionCommand> {
        if !std::mem::replace(&mut self.axis_sized, true) {
            return None;
        }
        let Some(last) = self.last_cycle_time.replace(time) else {
            return Some(VisionCommand {
                v: self.v,
                ..VisionCommand::default()
            });
        };
        let dt = (time - last).max(0.0);
        let dv = params.dv(self.v, terms);
        let dpsi = params.dpsi(terms);
        self.v = self.v.clamp(-SPEED_CLAMP, SPEED_CLAMP) + dv * dt;
        let (left, right) = wheel_commands(params.kap, self.v, dpsi);
        Some(VisionCommand {
            v: self.v,
            dv,
            dpsi,
            left,
            right,
        })
    }

    /// The current integrated speed.
    pub fn speed(&self) -> f64 {
        self.v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_frame_sizes_the_axis_and_second_sends_nothing_moving() {
        let params = VisionParams::paper(0.9, 1.25);
        let terms = VisualTerms::default();
        let mut state = FlockingState::default();
        assert_eq!(state.cycle(&params, &terms, 2.8), None);
        let first = state.cycle(&params, &terms, 3.0);
        assert_eq!(first, Some(VisionCommand::default()));
        // Empty field: dv = GAM * V0 = 9 per second; 0.2 s later v = 1.8.
        let second = state.cycle(&params, &terms, 3.2).unwrap();
        assert!((second.dv - 9.0).abs() < 1e-12);
        assert!((second.v - 1.8).abs() < 1e-12);
        assert_eq!((second.left, second.right), (second.v, second.v));
    }

    #[test]
    fn clamp_applies_before_the_update() {
        // A strong pull to a high preferred speed: the speed passes 400 by dv * dt and is clamped
        // only at the start of the next cycle.
        let params = VisionParams {
            gam: 1.0,
            v0: 10_000.0,
            ..VisionParams::default()
        };
        let terms = VisualTerms::default();
        let mut state = FlockingState::default();
        state.cycle(&params, &terms, -0.1);
        state.cycle(&params, &terms, 0.0);
        let a = state.cycle(&params, &terms, 0.1).unwrap(); // v = 0 + 10000 * 0.1 = 1000
        assert!((a.v - 1000.0).abs() < 1e-9);
        let b = state.cycle(&params, &terms, 0.2).unwrap();
        // dv from the unclamped 1000: 9000; then 400 + 9000 * 0.1 = 1300.
        assert!((b.dv - 9000.0).abs() < 1e-9);
        assert!((b.v - 1300.0).abs() < 1e-9);
    }
}
