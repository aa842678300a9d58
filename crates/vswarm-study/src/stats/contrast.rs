//! Pre-registered contrasts: a metric at a set of high gains minus at a set of low gains, per
//! repetition, and the difference of two studies' contrasts (the difference-in-differences), with
//! studentized bootstrap intervals: paired over the repetitions two studies share (their seeds
//! are equal, so the repetition's luck cancels), otherwise each study resampled on its own.
//!
//! The interval is the bootstrap-t one: each resample's mean is studentized by its own standard
//! error, and the quantiles of those t values are turned back with the data's standard error. At
//! 30 repetitions it covers the truth in 95 % of trials where the plain percentile interval of
//! the mean covers it in about 93 % (tested in `tests/statistics_coverage.rs`).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::stats::bootstrap::{RESAMPLES, interval};
use crate::stats::mean_and_sd;

/// The fewest values (or pairs) an interval is given for: below it a resample repeats the data
/// too often for its quantiles to mean anything (with two values the bootstrap-t interval is a
/// point).
pub const FEWEST: usize = 5;

/// Per repetition: the mean of its finite values at the `high` grid indices minus the mean at the
/// `low` ones; NaN where either set has no finite value in that repetition.
pub fn per_repetition(repetitions: &[Vec<f64>], low: &[usize], high: &[usize]) -> Vec<f64> {
    let set_mean =
        |row: &[f64], set: &[usize]| mean_and_sd(set.iter().filter_map(|&j| row.get(j).copied())).0;
    repetitions
        .iter()
        .map(|row| set_mean(row, high) - set_mean(row, low))
        .collect()
}

/// An estimate with its interval and the repetitions it rests on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    pub estimate: f64,
    pub ci: Option<(f64, f64)>,
    /// Repetitions (or pairs of repetitions) used; for independent differences, the two counts.
    pub repetitions: (usize, usize),
}

/// The mean of the finite `values` with its bootstrap-t interval, resampled on `seed`.
pub fn mean(values: &[f64], seed: u64) -> Estimate {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (estimate, sd) = mean_and_sd(finite.iter().copied());
    let n = finite.len();
    let se = sd / (n as f64).sqrt();
    let t: Vec<f64> = (0..if n >= FEWEST { RESAMPLES } else { 0 })
        .map(|_| {
            let (m, s) = mean_and_sd((0..n).map(|_| finite[rng.random_range(0..n)]));
            (m - estimate) / (s / (n as f64).sqrt())
        })
        .collect();
    Estimate {
        estimate,
        ci: studentized(estimate, se, &t),
        repetitions: (n, n),
    }
}

/// `a` minus `b`: paired (`a[r] - b[r]` over the repetitions where both are finite) or
/// independent (the two means' difference, each resampled on its own stream).
pub fn difference(a: &[f64], b: &[f64], paired: bool, seed: u64) -> Estimate {
    if paired {
        let pairs: Vec<f64> = a
            .iter()
            .zip(b)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|(x, y)| x - y)
            .collect();
        let mut d = mean(&pairs, seed);
        d.repetitions = (pairs.len(), pairs.len());
        return d;
    }
    let finite = |v: &[f64]| -> Vec<f64> { v.iter().copied().filter(|x| x.is_finite()).collect() };
    let (a, b) = (finite(a), finite(b));
    let (na, nb) = (a.len(), b.len());
    let (ma, sa) = mean_and_sd(a.iter().copied());
    let (mb, sb) = mean_and_sd(b.iter().copied());
    let estimate = ma - mb;
    let se = (sa * sa / na as f64 + sb * sb / nb as f64).sqrt();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let draws = if na >= FEWEST && nb >= FEWEST {
        RESAMPLES
    } else {
        0
    };
    let t: Vec<f64> = (0..draws)
        .map(|_| {
            let (ra, va) = mean_and_sd((0..na).map(|_| a[rng.random_range(0..na)]));
            let (rb, vb) = mean_and_sd((0..nb).map(|_| b[rng.random_range(0..nb)]));
            let s = (va * va / na as f64 + vb * vb / nb as f64).sqrt();
            ((ra - rb) - estimate) / s
        })
        .collect();
    Estimate {
        estimate,
        ci: studentized(estimate, se, &t),
        repetitions: (na, nb),
    }
}

/// The bootstrap-t interval from the studentized draws `t` (non-finite ones, resamples with no
/// spread, left out); a point interval when the data have no spread at all.
fn studentized(estimate: f64, se: f64, t: &[f64]) -> Option<(f64, f64)> {
    if !estimate.is_finite() || t.is_empty() {
        return None;
    }
    if se == 0.0 {
        return Some((estimate, estimate));
    }
    let (lo, hi) = interval(t)?;
    Some((estimate - hi * se, estimate - lo * se))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_repetitions_contrast_is_its_high_mean_minus_its_low_mean() {
        let nan = f64::NAN;
        let reps = vec![
            vec![0.1, 0.3, 0.6, 0.8],
            vec![0.2, nan, 0.4, nan],
            vec![nan, nan, 0.4, 0.5],
        ];
        let c = per_repetition(&reps, &[0, 1], &[2, 3]);
        assert!((c[0] - 0.5).abs() < 1e-12);
        assert!((c[1] - 0.2).abs() < 1e-12);
        assert!(c[2].is_nan());
    }

    #[test]
    fn pairing_cancels_the_shared_luck_and_data_without_spread_give_a_point() {
        // Each repetition's luck is shared by both studies; the difference is exactly 0.1.
        let luck: Vec<f64> = (0..20).map(|r| ((r * 37) % 11) as f64 / 10.0).collect();
        let a: Vec<f64> = luck.iter().map(|l| l + 0.1).collect();
        let paired = difference(&a, &luck, true, 4);
        assert!((paired.estimate - 0.1).abs() < 1e-12);
        let (lo, hi) = paired.ci.unwrap();
        assert!((lo - 0.1).abs() < 1e-12 && (hi - 0.1).abs() < 1e-12);
        let independent = difference(&a, &luck, false, 4);
        let (lo, hi) = independent.ci.unwrap();
        assert!(lo < 0.0 && hi > 0.2, "[{lo}, {hi}]");
        assert_eq!(independent.repetitions, (20, 20));
        assert!(mean(&[0.5], 1).ci.is_none());
        assert!(mean(&[0.5, 0.6, 0.7, 0.8], 1).ci.is_none());
        assert!(mean(&[0.5, 0.6, 0.7, 0.8, 0.9], 1).ci.is_some());
    }
}
