//! Single frames: detector outputs to the field and the model's `dv`, `dpsi`.

use crate::cases::{VpfCase, controller_config};
use vswarm_controller::vpf::set_runs as runs;

use crate::compare::close;
use crate::report::CaseOutcome;

/// Runs one case of `vpf.jsonl` or `vpf_overlap.jsonl`.
pub fn check(case: &VpfCase) -> Result<CaseOutcome, String> {
    let config = controller_config(&case.params, &case.onboard)?;
    let detections = case.output.detections()?;
    let axis = config.vpf.axis();
    let mut field = vec![false; axis.len()];
    let (terms, _) = config.perceive(&axis, &detections, &mut field);
    let dv = config.vision.dv(case.v, &terms);
    let dpsi = config.vision.dpsi(&terms);

    let mut outcome = CaseOutcome::new(format!("id {}", case.id));
    let inputs = || {
        format!(
            "boxes {:?} scores {:?} classes {:?} v {} params {:?}",
            case.output.boxes, case.output.scores, case.output.classes, case.v, case.params
        )
    };
    let got_runs = runs(&field);
    let ones = field.iter().filter(|&&s| s).count();
    if got_runs != case.expect.v_runs || ones != case.expect.v_ones {
        outcome.fail("field", || {
            format!(
                "{}; expected V_runs {:?}, got {:?}",
                inputs(),
                case.expect.v_runs,
                got_runs
            )
        });
    }
    if !close(dv, case.expect.dv) {
        outcome.fail("dv", || {
            format!("{}; expected dv {}, got {dv}", inputs(), case.expect.dv)
        });
    }
    if !close(dpsi, case.expect.dpsi) {
        outcome.fail("dpsi", || {
            format!(
                "{}; expected dpsi {}, got {dpsi}",
                inputs(),
                case.expect.dpsi
            )
        });
    }
    Ok(outcome)
}
