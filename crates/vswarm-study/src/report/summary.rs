//! What the report computes: each study's optima with their intervals and flatness, the shifts
//! between studies, the embodiment ladder and the named checks. The Markdown and the JSON are
//! both written from these.

use serde::Serialize;
use vswarm_metrics::{Better, Metric};

use crate::report::effects::{
    CompleteCase, ContrastFigure, EffectTests, RungContrast, WallFilter, study_effects,
};
use crate::report::format::num;
use crate::report::sweep::{BEST, ShiftDraws, Sweep1d, differences, shift_draws};
use crate::stats::bootstrap::{
    RESAMPLES, Resampler, fitted_optimum, interval, largest_difference, means_and_counts,
    resampled_statistic,
};
use crate::stats::{Verdict, sd};

/// A P difference whose interval lies under this is "flat within" it.
pub const FLAT_WITHIN: f64 = 0.05;

/// An interval as JSON writes it: `[lo, hi]`, or null without draws.
pub type Interval = Option<(f64, f64)>;

/// A study's optimum of P: the best grid mean and the fitted curve's argmax.
#[derive(Clone, Debug, Serialize)]
pub struct Optimum {
    pub grid: f64,
    pub fitted: f64,
    /// The fitted optimum's 95 % bootstrap interval.
    pub ci: Interval,
    /// The grid optimum's 95 % bootstrap interval.
    pub grid_ci: Interval,
}

/// How flat a study's P curve is.
#[derive(Clone, Debug, Serialize)]
pub struct Flatness {
    /// The largest difference of P's means across the grid.
    pub largest_difference: f64,
    pub ci: Interval,
    /// `FLAT_WITHIN` when the interval lies under it.
    pub within: Option<f64>,
}

/// One study's row.
#[derive(Clone, Debug, Serialize)]
pub struct StudySummary {
    pub label: String,
    pub repetitions: usize,
    /// Runs without a P: every time point of their window was filtered out (a robot avoiding a
    /// wall at each one, as a robot held by the back-stop deadlock is).
    pub runs_without_p: usize,
    /// "paired" or "hashed".
    pub seeds: &'static str,
    /// "twin" or "idealised".
    pub model: &'static str,
    pub optimum: Optimum,
    pub flat: Flatness,
    /// P's mean and sd over repetitions at the grid optimum.
    pub p_at_optimum: (f64, f64),
    /// The optima of the other metrics (grid means): name and value.
    pub other_optima: Vec<(String, f64)>,
    /// Percent of robot-time standing off at the grid P optimum.
    pub stand_off_at_optimum: f64,
    /// The standard deviation of the repetitions' own grid optima.
    pub optima_by_repetition_sd: f64,
    pub results: String,
    /// Whether P depends on the gain at all: the permutation test (its verdict decides whether
    /// an optimum is given) and the ANOVA.
    #[serde(flatten)]
    pub tests: EffectTests,
    /// The fitted optimum when an effect is detected; `None` ("none detectable") otherwise, the
    /// fitted figures staying in `optimum`.
    pub headline_optimum: Option<f64>,
    /// The pre-registered contrast, P(high gains) - P(low gains), when the ladder names one.
    pub contrast: Option<ContrastFigure>,
    /// The same figures without the repetitions that lost a run.
    pub complete_case: CompleteCase,
    /// P with and without the wall-avoidance filter.
    pub wall_filter: WallFilter,
}

/// A shift of one study's fitted optimum from another's.
#[derive(Clone, Debug, Serialize)]
pub struct Shift {
    pub label: String,
    pub against: String,
    pub shift: f64,
    pub ci: Interval,
    pub paired: bool,
    /// Repetitions resampled together when paired.
    pub paired_repetitions: Option<usize>,
    /// The interval the same repetitions give resampled independently (paired shifts only).
    pub independent_ci: Interval,
    pub verdict: String,
}

/// A rung of the embodiment ladder.
#[derive(Clone, Debug, Serialize)]
pub struct LadderRow {
    pub rung: String,
    pub change: String,
    pub optimum: f64,
    /// The optimum when the rung's study has a detectable effect of the gain.
    pub headline_optimum: Option<f64>,
    pub ci: Interval,
    /// The pre-registered contrast and its difference from the compared rung's: the rung's
    /// primary figure.
    pub contrast: Option<RungContrast>,
    /// The rung it is compared with.
    pub against: Option<String>,
    pub shift: Option<f64>,
    pub shift_ci: Interval,
    pub paired: bool,
    /// For paired shifts, the interval of the same repetitions resampled independently.
    pub shift_independent_ci: Interval,
    pub verdict: String,
}

/// A finding of the paper's robots, checked.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    pub name: String,
    /// "reproduced", "not reproduced" or "not established".
    pub verdict: &'static str,
    pub ci: Interval,
    /// The point estimate the interval is of.
    pub estimate: f64,
}

/// The stream of a study's fitted-optimum resamples, shared by every shift paired with it.
pub const FITTED: &str = "fitted optimum";

/// Summarises `sweep`, with the pre-registered contrast at the grid indices `contrast` (low,
/// high) when given; every resampling on a stream of the study's own.
pub fn summarise(sweep: &Sweep1d, contrast: Option<(&[usize], &[usize])>) -> StudySummary {
    let stream = sweep.stream(FITTED);
    let p = sweep.polarization();
    let (grid, p_mean, p_sd) =
        sweep
            .grid_optimum("polarization", true)
            .unwrap_or((f64::NAN, f64::NAN, f64::NAN));
    let fitted_draws = sweep.resampled_fitted_optima(stream);
    let (means, _) = means_and_counts(p);
    let difference_draws =
        resampled_statistic(p, sweep.stream("largest difference"), largest_difference);
    let flat_ci = interval(&difference_draws);
    let stand_off = sweep
        .values
        .iter()
        .position(|&v| v == grid)
        .map_or(f64::NAN, |i| sweep.mean_sd(Metric::StandOff.name()).0[i]);
    let by_repetition = sweep.optima_by_repetition();
    let effects = study_effects(sweep, contrast);
    let fitted = sweep.fitted_optimum().unwrap_or(f64::NAN);
    StudySummary {
        headline_optimum: effects.tests.detected().then_some(fitted),
        tests: effects.tests,
        contrast: effects.contrast,
        complete_case: effects.complete_case,
        wall_filter: effects.wall_filter,
        label: sweep.label.clone(),
        repetitions: sweep.repetitions(),
        runs_without_p: sweep
            .seeds
            .iter()
            .zip(p)
            .flat_map(|(seeds, p)| seeds.iter().zip(p))
            .filter(|(seed, p)| seed.is_finite() && !p.is_finite())
            .count(),
        seeds: if sweep.seeds_paired() {
            "paired"
        } else {
            "hashed"
        },
        model: if sweep.twin { "twin" } else { "idealised" },
        optimum: Optimum {
            grid,
            fitted,
            ci: interval(&fitted_draws),
            grid_ci: interval(&sweep.resampled_grid_optima(sweep.stream("grid optimum"))),
        },
        flat: Flatness {
            largest_difference: largest_difference(&means),
            ci: flat_ci,
            within: flat_ci
                .filter(|&(_, hi)| hi < FLAT_WITHIN)
                .map(|_| FLAT_WITHIN),
        },
        p_at_optimum: (p_mean, p_sd),
        other_optima: BEST[1..]
            .iter()
            .map(|&metric| {
                let largest = metric.better() == Some(Better::Larger);
                (
                    metric.symbol().to_string(),
                    sweep
                        .grid_optimum(metric.name(), largest)
                        .map_or(f64::NAN, |o| o.0),
                )
            })
            .collect(),
        stand_off_at_optimum: stand_off,
        optima_by_repetition_sd: sd(&by_repetition),
        results: sweep.dir.display().to_string(),
    }
}

/// The shift of `a`'s fitted optimum from `b`'s, paired where they share repetitions.
pub fn shift(
    (a, a_summary): (&Sweep1d, &StudySummary),
    (b, b_summary): (&Sweep1d, &StudySummary),
) -> Shift {
    let (a_stream, b_stream) = (a.stream(FITTED), b.stream(FITTED));
    let ShiftDraws {
        draws,
        paired,
        independent,
    } = if a.twin == b.twin {
        shift_draws((a, a_stream), (b, b_stream))
    } else {
        // Another model: equal seed numbers drive other random streams there.
        ShiftDraws {
            draws: differences(
                &a.resampled_fitted_optima(a_stream),
                &b.resampled_fitted_optima(b_stream),
            ),
            paired: None,
            independent: None,
        }
    };
    let ci = interval(&draws);
    Shift {
        label: a.label.clone(),
        against: b.label.clone(),
        shift: a_summary.optimum.fitted - b_summary.optimum.fitted,
        ci,
        paired: paired.is_some(),
        paired_repetitions: paired,
        independent_ci: independent.as_deref().and_then(interval),
        verdict: Verdict::of_interval(ci)
            .comparison("its optimum", "that of the study it is compared with"),
    }
}

/// "P at `parameter` = `end` is below P at the optimum" on `sweep`, cross-fitted so that the
/// optimum's selection does not favour it: the repetitions are split by parity, each half's
/// optimum (the grid value nearest its fitted optimum) is found, and P's mean there minus P's
/// mean at `end` is taken on the other half; the check's estimate is the mean of the two. Each
/// half is resampled by repetition for the interval. Where both halves put the optimum at `end`,
/// the claim is not reproduced.
pub fn end_below_optimum(sweep: &Sweep1d, parameter: &str, end: f64, stream: u64) -> Check {
    let name = format!(
        "{}: P at {parameter} = {end} is below P at the optimum",
        sweep.label
    );
    let Some(end_index) = sweep.values.iter().position(|&v| v == end) else {
        return Check {
            name: format!("{name} ({parameter} = {end} is not on the grid)"),
            verdict: "not established",
            ci: None,
            estimate: f64::NAN,
        };
    };
    let p = sweep.polarization();
    let half =
        |parity: usize| -> Vec<Vec<f64>> { p.iter().skip(parity).step_by(2).cloned().collect() };
    let (even, odd) = (half(0), half(1));
    let optimum_of =
        |reps: &[Vec<f64>]| fitted_optimum(&sweep.values, reps).map(|x| sweep.nearest_value(x));
    let (Some(at_even), Some(at_odd)) = (optimum_of(&even), optimum_of(&odd)) else {
        return Check {
            name: format!("{name} (too few repetitions to split)"),
            verdict: "not established",
            ci: None,
            estimate: f64::NAN,
        };
    };
    let difference = |even_means: &[f64], odd_means: &[f64]| {
        ((odd_means[at_even] - odd_means[end_index]) + (even_means[at_odd] - even_means[end_index]))
            / 2.0
    };
    let estimate = difference(&means_and_counts(&even).0, &means_and_counts(&odd).0);
    let mut even_resampler = Resampler::new(&even, stream);
    let mut odd_resampler = Resampler::new(&odd, stream ^ (1 << 40));
    let draws: Vec<f64> = (0..RESAMPLES)
        .map(|_| {
            difference(
                &even_resampler.resampled_means(),
                &odd_resampler.resampled_means(),
            )
        })
        .collect();
    let ci = interval(&draws);
    Check {
        name: format!(
            "{name} (optimum {parameter} = {} and {} in the two halves of the repetitions)",
            num(sweep.values[at_even]),
            num(sweep.values[at_odd])
        ),
        verdict: if at_even == end_index && at_odd == end_index {
            "not reproduced"
        } else {
            Verdict::of_interval(ci).claim()
        },
        ci,
        estimate,
    }
}
