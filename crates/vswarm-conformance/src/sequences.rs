//! The vision loop over time: frames to per-frame speed, turn and wheel commands, through the
//! robot binary's onboard pipeline.

use std::collections::BTreeMap;

use vswarm_robot::{CameraFrame, Onboard, Sensed};

use crate::cases::{SequenceCase, controller_config};
use vswarm_controller::vpf::set_runs as runs;

use crate::compare::close;
use crate::report::CaseOutcome;

/// Runs one case of `sequences.jsonl`.
pub fn check(case: &SequenceCase) -> Result<CaseOutcome, String> {
    if case.frames.len() != case.expect.len() {
        return Err(format!(
            "{} frames but {} expectations",
            case.frames.len(),
            case.expect.len()
        ));
    }
    let config = controller_config(&case.params, &BTreeMap::new())?;
    let mut onboard = Onboard::new(config, None, None);
    let mut outcome = CaseOutcome::new(format!("seq {}", case.seq));
    for (j, (frame, expect)) in case.frames.iter().zip(&case.expect).enumerate() {
        let sensed = Sensed {
            time: frame.t_us as f64 / 1e6,
            prox: [0; 7],
            camera: Some(CameraFrame::Detections(frame.output.detections()?)),
        };
        let (step, _, _) = onboard.step(sensed)?;
        let at = || format!("frame {j} at {} us {:?}", frame.t_us, frame.output);
        let got_runs = runs(onboard.field());
        if got_runs != expect.v_runs {
            outcome.fail("field", || {
                format!(
                    "{}: expected V_runs {:?}, got {got_runs:?}",
                    at(),
                    expect.v_runs
                )
            });
        }
        let got = step.diagnostics.fate.map(|_| step.diagnostics.vision);
        match (&expect.cmd, got) {
            (None, None) => {}
            (Some(want), Some(got)) => {
                let pairs = [
                    ("v", want.v, got.v),
                    ("dv", want.dv, got.dv),
                    ("dpsi", want.dpsi, got.dpsi),
                    ("left", want.left, got.left),
                    ("right", want.right, got.right),
                ];
                for (kind, want, got) in pairs {
                    if !close(want, got) {
                        outcome.fail(kind, || {
                            format!("{}: expected {kind} {want}, got {got}", at())
                        });
                    }
                }
            }
            (want, got) => outcome.fail("command", || {
                format!("{}: expected command {want:?}, got {got:?}", at())
            }),
        }
    }
    Ok(outcome)
}
