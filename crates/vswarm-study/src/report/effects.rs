//! The report tests before it locates: whether each study's P depends on the gain at all (the
//! blocked permutation test and ANOVA), the pre-registered contrast of high against low gains
//! (each study's own, and each ladder rung's difference from the rung it is compared with), the
//! same again on the repetitions that lost no run, and P before the wall-avoidance filter.

use serde::Serialize;

use crate::report::ladder::ContrastSets;
use crate::report::summary::Interval;
use crate::report::sweep::{Sweep1d, shared_repetitions};
use crate::stats::contrast::{self, Estimate};
use crate::stats::effect::{EffectTest, PERMUTATIONS, blocked_anova, permutation_test};
use crate::stats::{self, Verdict};

/// The grid indices of the contrast's low and high gains on one study.
pub type GainSets<'a> = (&'a [usize], &'a [usize]);

/// A study with the grid indices of its contrast's gains.
pub type Contrasted<'a> = (&'a Sweep1d, GainSets<'a>);

/// The two tests of "P does not depend on the gain" on one set of repetitions.
#[derive(Clone, Debug, Serialize)]
pub struct EffectTests {
    /// The permutation test, the one the headline follows.
    pub effect_test: Option<EffectTest>,
    pub anova: Option<EffectTest>,
}

impl EffectTests {
    /// Both tests of `repetitions`, the permutation test's shuffles on `stream`.
    pub fn of(repetitions: &[Vec<f64>], stream: u64) -> Self {
        Self {
            effect_test: permutation_test(repetitions, PERMUTATIONS, stream),
            anova: blocked_anova(repetitions),
        }
    }

    /// The permutation test's verdict.
    pub fn verdict(&self) -> Verdict {
        Verdict::of_test(self.effect_test.as_ref().map(|t| t.p))
    }

    /// Whether an effect of the gain is detected.
    pub fn detected(&self) -> bool {
        self.verdict().established()
    }
}

/// A contrast or a difference of contrasts, with its interval.
#[derive(Clone, Debug, Serialize)]
pub struct ContrastFigure {
    pub estimate: f64,
    pub ci: Interval,
    /// Repetitions it rests on (pairs, when paired; each side's, when not).
    pub repetitions: (usize, usize),
    pub verdict: Verdict,
}

impl From<Estimate> for ContrastFigure {
    fn from(e: Estimate) -> Self {
        Self {
            estimate: e.estimate,
            ci: e.ci,
            repetitions: e.repetitions,
            verdict: Verdict::of_interval(e.ci),
        }
    }
}

/// The figures of a study on the repetitions that lost no run.
#[derive(Clone, Debug, Serialize)]
pub struct CompleteCase {
    pub repetitions: usize,
    #[serde(flatten)]
    pub tests: EffectTests,
    /// The fitted optimum of these repetitions' means.
    pub fitted_optimum: f64,
    pub contrast: Option<ContrastFigure>,
}

/// P with and without the wall-avoidance filter.
#[derive(Clone, Debug, Serialize)]
pub struct WallFilter {
    /// P's mean over repetitions by gain, with the filter (as every other figure).
    pub p: Vec<f64>,
    /// The same before the filter; `None` where the study did not record it.
    pub p_unfiltered: Option<Vec<f64>>,
    /// Time points kept by the filter, as a share of the window's; 1 without a filter.
    pub time_points_kept: Option<f64>,
    /// The permutation test and ANOVA on P before the filter.
    pub unfiltered: Option<EffectTests>,
}

/// The grid indices of the contrast's sets on `sweep`; the error names the set, the gain and the
/// grid.
pub fn contrast_indices(
    sweep: &Sweep1d,
    sets: &ContrastSets,
    parameter: &str,
    ladder: &str,
) -> Result<(Vec<usize>, Vec<usize>), String> {
    let of = |key: &str, gains: &[f64]| {
        sweep.indices_of(gains).map_err(|gain| {
            format!(
                "{ladder}: contrast.{key} = {gain} is not on the {parameter} grid of study \
                 \"{}\" ({}); its grid: {:?}",
                sweep.label,
                sweep.dir.join("results.csv").display(),
                sweep.values
            )
        })
    };
    Ok((of("low", &sets.low)?, of("high", &sets.high)?))
}

/// The rows of `sweep`'s P at `repetitions`.
fn rows(reps: &[Vec<f64>], repetitions: &[usize]) -> Vec<Vec<f64>> {
    repetitions.iter().map(|&r| reps[r].clone()).collect()
}

/// A study's contrast over the chosen repetitions, resampled on the study's own stream.
fn own_contrast(
    sweep: &Sweep1d,
    (low, high): GainSets<'_>,
    repetitions: &[usize],
    purpose: &str,
) -> ContrastFigure {
    let per = contrast::per_repetition(&rows(sweep.polarization(), repetitions), low, high);
    contrast::mean(&per, sweep.stream(purpose)).into()
}

/// A study's effect tests, its complete-case figures and its wall-filter figures.
pub struct StudyEffects {
    pub tests: EffectTests,
    pub contrast: Option<ContrastFigure>,
    pub complete_case: CompleteCase,
    pub wall_filter: WallFilter,
}

/// Everything [`StudyEffects`] holds for `sweep`, the contrast at `indices` when given.
pub fn study_effects(sweep: &Sweep1d, indices: Option<GainSets<'_>>) -> StudyEffects {
    let p = sweep.polarization();
    let all: Vec<usize> = (0..sweep.repetitions()).collect();
    let complete = sweep.complete_repetitions();
    let complete_rows = rows(p, &complete);
    let unfiltered = sweep.unfiltered.as_ref();
    StudyEffects {
        tests: EffectTests::of(p, sweep.stream("effect test")),
        contrast: indices.map(|ix| own_contrast(sweep, ix, &all, "contrast")),
        complete_case: CompleteCase {
            repetitions: complete.len(),
            tests: EffectTests::of(
                &complete_rows,
                sweep.stream("effect test, complete repetitions"),
            ),
            fitted_optimum: crate::stats::bootstrap::fitted_optimum(&sweep.values, &complete_rows)
                .unwrap_or(f64::NAN),
            contrast: indices
                .map(|ix| own_contrast(sweep, ix, &complete, "contrast, complete repetitions")),
        },
        wall_filter: WallFilter {
            p: sweep.mean_sd("polarization").0,
            p_unfiltered: unfiltered.map(|u| {
                (0..sweep.values.len())
                    .map(|i| stats::mean(&u.polarization.iter().map(|r| r[i]).collect::<Vec<_>>()))
                    .collect()
            }),
            time_points_kept: if sweep.twin {
                unfiltered.map(|u| u.kept)
            } else {
                Some(1.0)
            },
            unfiltered: unfiltered
                .map(|u| EffectTests::of(&u.polarization, sweep.stream("effect test, unfiltered"))),
        },
    }
}

/// A ladder rung's contrast: its own, and its difference from the rung it is compared with.
#[derive(Clone, Debug, Serialize)]
pub struct RungContrast {
    pub low: Vec<f64>,
    pub high: Vec<f64>,
    /// This rung's own P(high) - P(low).
    pub own: ContrastFigure,
    /// The difference-in-differences: this rung's contrast minus the compared rung's (the first
    /// rung's own contrast, which has none to compare with).
    pub estimate: f64,
    pub ci: Interval,
    /// Whether the difference is paired over the repetitions the two rungs share.
    pub paired: bool,
    pub repetitions: (usize, usize),
    pub verdict: Verdict,
    /// The same difference over the repetitions that lost no run in either rung.
    pub complete_case: ContrastFigure,
}

/// The difference of `a`'s contrast from `b`'s over the repetitions `keep` allows: paired over
/// the repetitions the two share (same grid, model and seeds), else each resampled on its own.
fn difference(
    (a, a_ix): Contrasted<'_>,
    (b, b_ix): Contrasted<'_>,
    keep: impl Fn(&Sweep1d, usize) -> bool,
    purpose: &str,
) -> (ContrastFigure, bool) {
    let per = |s: &Sweep1d, (low, high): GainSets<'_>, n: usize| {
        let mut c = contrast::per_repetition(&s.polarization()[..n], low, high);
        for (r, v) in c.iter_mut().enumerate() {
            if !keep(s, r) {
                *v = f64::NAN;
            }
        }
        c
    };
    let seed = stats::stream(&format!("{} {}", a.identity, b.identity), purpose);
    match shared_repetitions(a, b) {
        Some(n) => {
            let (ca, cb) = (per(a, a_ix, n), per(b, b_ix, n));
            (contrast::difference(&ca, &cb, true, seed).into(), true)
        }
        None => {
            let (ca, cb) = (per(a, a_ix, a.repetitions()), per(b, b_ix, b.repetitions()));
            (contrast::difference(&ca, &cb, false, seed).into(), false)
        }
    }
}

/// The contrast of rung `a` against rung `b` (none for the first rung).
pub fn rung_contrast(
    sets: &ContrastSets,
    (a, a_ix): Contrasted<'_>,
    against: Option<Contrasted<'_>>,
) -> RungContrast {
    let all: Vec<usize> = (0..a.repetitions()).collect();
    let own = own_contrast(a, a_ix, &all, "contrast");
    let complete = |s: &Sweep1d, r: usize| s.polarization()[r].iter().all(|p| p.is_finite());
    let (main, complete_case, paired) = match against {
        Some(b) => {
            let (main, paired) = difference((a, a_ix), b, |_, _| true, "contrast difference");
            let (cc, _) = difference(
                (a, a_ix),
                b,
                complete,
                "contrast difference, complete repetitions",
            );
            (main, cc, paired)
        }
        None => (
            own.clone(),
            own_contrast(
                a,
                a_ix,
                &a.complete_repetitions(),
                "contrast, complete repetitions",
            ),
            false,
        ),
    };
    RungContrast {
        low: sets.low.clone(),
        high: sets.high.clone(),
        own,
        estimate: main.estimate,
        ci: main.ci,
        paired,
        repetitions: main.repetitions,
        verdict: main.verdict,
        complete_case,
    }
}
