//! The dose-response test of the turning-gain reading: studies that differ only in the turn-rate
//! multiplier k. If the optimal gain were set by the turning rate alone, the optimum at k would be
//! the reference's times `k_ref / k`. Each point's ratio of fitted optima gets a bootstrap
//! interval (paired over the repetitions the two share, else each resampled on its own), and the
//! verdict says whether the predicted ratio lies inside it; a point or a reference without a
//! detectable effect of the gain has no optimum, and is not tested.

use serde::Serialize;

use crate::report::ladder::DoseResponse;
use crate::report::summary::{FITTED, Interval, StudySummary};
use crate::report::sweep::{Sweep1d, shared_repetitions};
use crate::stats::bootstrap::interval;

/// One study of a dose-response series.
#[derive(Clone, Debug, Serialize)]
pub struct DosePoint {
    pub rung: String,
    pub turn_scale: f64,
    /// The permutation test's p of the study's effect of the gain.
    pub effect_p: Option<f64>,
    pub fitted_optimum: f64,
    pub ci: Interval,
    /// This optimum over the reference's, with its interval.
    pub ratio: f64,
    pub ratio_ci: Interval,
    /// What the turning-gain reading predicts: `k_ref / k`.
    pub predicted: f64,
    pub paired: bool,
    /// "consistent with 1/k" (the predicted ratio inside the interval), "moves more than 1/k",
    /// "moves less than 1/k", or why it is not tested.
    pub verdict: String,
}

/// A dose-response series as the report gives it.
#[derive(Clone, Debug, Serialize)]
pub struct DoseSeries {
    pub name: String,
    pub points: Vec<DosePoint>,
}

/// The series `dose` of the ladder, its rungs' studies `ids[rung]`.
pub fn dose_series(
    dose: &DoseResponse,
    rung_names: &[String],
    ids: &[usize],
    sweeps: &[Sweep1d],
    summaries: &[StudySummary],
) -> DoseSeries {
    let reference = ids[dose.rungs[0]];
    let k_ref = dose.turn_scale[0];
    let (b, b_summary) = (&sweeps[reference], &summaries[reference]);
    let points = dose
        .rungs
        .iter()
        .zip(&dose.turn_scale)
        .map(|(&rung, &k)| {
            let id = ids[rung];
            let (a, a_summary) = (&sweeps[id], &summaries[id]);
            let (draws, paired) = ratio_draws(a, b);
            let ratio_ci = interval(&draws);
            let predicted = k_ref / k;
            let verdict = match (a_summary.headline_optimum, b_summary.headline_optimum) {
                (None, _) => "not tested: no detectable effect of the gain here".to_string(),
                (_, None) => "not tested: no detectable effect in the reference".to_string(),
                _ if rung == dose.rungs[0] => "the reference".to_string(),
                _ => match ratio_ci {
                    Some((lo, _)) if predicted < lo => "moves more than 1/k".into(),
                    Some((_, hi)) if predicted > hi => "moves less than 1/k".into(),
                    Some(_) => "consistent with 1/k".into(),
                    None => "no repetitions to resample".into(),
                },
            };
            DosePoint {
                rung: rung_names[rung].clone(),
                turn_scale: k,
                effect_p: a_summary.tests.effect_test.as_ref().map(|t| t.p),
                fitted_optimum: a_summary.optimum.fitted,
                ci: a_summary.optimum.ci,
                ratio: a_summary.optimum.fitted / b_summary.optimum.fitted,
                ratio_ci,
                predicted,
                paired,
                verdict,
            }
        })
        .collect();
    DoseSeries {
        name: dose.name.clone(),
        points,
    }
}

/// The resampled ratios of `a`'s fitted optimum to `b`'s, and whether they are paired.
fn ratio_draws(a: &Sweep1d, b: &Sweep1d) -> (Vec<f64>, bool) {
    let stream = b.stream(FITTED);
    let (a_draws, b_draws, paired) = match shared_repetitions(a, b) {
        Some(n) => (
            a.resampled_fitted_optima_of_first(n, stream),
            b.resampled_fitted_optima_of_first(n, stream),
            true,
        ),
        None => (
            a.resampled_fitted_optima(a.stream(FITTED)),
            b.resampled_fitted_optima(stream),
            false,
        ),
    };
    let ratios = a_draws
        .iter()
        .zip(&b_draws)
        .map(|(x, y)| if *y > 0.0 { x / y } else { f64::NAN })
        .collect();
    (ratios, paired)
}
