//! Bootstrap intervals for a 1-D sweep: its repetitions resampled with replacement, the metric's
//! mean at each value recomputed, and from that the optimum (or the mean itself). Seeded, so a
//! report is the same every time it is written.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::curve::LocalQuadratic;

/// Resamples per interval.
pub const RESAMPLES: usize = 2000;
/// Two-sided level of the intervals.
pub const LEVEL: f64 = 0.95;

/// `repetitions[r][i]` is repetition r's metric at value index i (NaN where it has none).
pub struct Resampler<'a> {
    repetitions: &'a [Vec<f64>],
    rng: ChaCha8Rng,
}

impl<'a> Resampler<'a> {
    pub fn new(repetitions: &'a [Vec<f64>], seed: u64) -> Self {
        Self {
            repetitions,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The mean over one resample of the repetitions, by value index (NaN where no resampled
    /// repetition has a value).
    pub fn resampled_means(&mut self) -> Vec<f64> {
        self.resampled_means_and_counts().0
    }

    /// One resample's means by value index, with the number of values each rests on.
    pub fn resampled_means_and_counts(&mut self) -> (Vec<f64>, Vec<f64>) {
        let n = self.repetitions.len();
        let picks: Vec<usize> = (0..n).map(|_| self.rng.random_range(0..n)).collect();
        means_of(picks.iter().map(|&k| &self.repetitions[k]))
    }
}

/// Per value index, the mean over `repetitions` (NaN where none has a value) and the count.
pub fn means_and_counts(repetitions: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    means_of(repetitions.iter())
}

/// Per value index, the mean of the finite values of `rows` and how many there are.
fn means_of<'a>(rows: impl Iterator<Item = &'a Vec<f64>>) -> (Vec<f64>, Vec<f64>) {
    let (mut sum, mut count): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    for r in rows {
        if sum.is_empty() {
            (sum, count) = (vec![0.0; r.len()], vec![0.0; r.len()]);
        }
        for (i, &v) in r.iter().enumerate() {
            if v.is_finite() {
                sum[i] += v;
                count[i] += 1.0;
            }
        }
    }
    let means = sum
        .iter()
        .zip(&count)
        .map(|(&s, &c)| if c > 0.0 { s / c } else { f64::NAN })
        .collect();
    (means, count)
}

/// The fitted curve's optimum (see [`crate::curve`]) of the repetitions' means.
pub fn fitted_optimum(grid: &[f64], repetitions: &[Vec<f64>]) -> Option<f64> {
    let (means, counts) = means_and_counts(repetitions);
    LocalQuadratic::fit(grid, &means, &counts)?.optimum(true)
}

/// The fitted curve's optimum for each of `resamples` resamples of the repetitions (NaN where a
/// resample has too few values to fit, so that two studies' draws stay aligned).
pub fn resampled_fitted_optima(
    grid: &[f64],
    repetitions: &[Vec<f64>],
    seed: u64,
    resamples: usize,
) -> Vec<f64> {
    if repetitions.is_empty() {
        return Vec::new();
    }
    let mut resampler = Resampler::new(repetitions, seed);
    (0..resamples)
        .map(|_| {
            let (means, counts) = resampler.resampled_means_and_counts();
            LocalQuadratic::fit(grid, &means, &counts)
                .and_then(|fit| fit.optimum(true))
                .unwrap_or(f64::NAN)
        })
        .collect()
}

/// Index of the best finite value (largest if `max`): the rule of the report's optima, and of
/// each resample's.
pub fn best(values: &[f64], max: bool) -> Option<usize> {
    (0..values.len())
        .filter(|&i| values[i].is_finite())
        .max_by(|&a, &b| {
            let ord = values[a].total_cmp(&values[b]);
            if max { ord } else { ord.reverse() }
        })
}

/// The grid value that maximises the mean, for each of `RESAMPLES` resamples.
pub fn resampled_optima(grid: &[f64], repetitions: &[Vec<f64>], seed: u64) -> Vec<f64> {
    if repetitions.is_empty() {
        return Vec::new();
    }
    let mut resampler = Resampler::new(repetitions, seed);
    (0..RESAMPLES)
        .filter_map(|_| best(&resampler.resampled_means(), true).map(|i| grid[i]))
        .collect()
}

/// Per value index, the interval of the mean over `RESAMPLES` resamples.
pub fn mean_intervals(repetitions: &[Vec<f64>], seed: u64) -> Vec<Option<(f64, f64)>> {
    let values = repetitions.first().map_or(0, Vec::len);
    let mut resampler = Resampler::new(repetitions, seed);
    let mut draws = vec![Vec::with_capacity(RESAMPLES); values];
    if !repetitions.is_empty() {
        for _ in 0..RESAMPLES {
            for (i, m) in resampler.resampled_means().into_iter().enumerate() {
                if m.is_finite() {
                    draws[i].push(m);
                }
            }
        }
    }
    draws.into_iter().map(|d| interval(&d)).collect()
}

/// The central `LEVEL` interval of the finite `samples` (percentiles 2.5 and 97.5); `None` if
/// there are none.
pub fn interval(samples: &[f64]) -> Option<(f64, f64)> {
    let mut sorted: Vec<f64> = samples.iter().copied().filter(|x| x.is_finite()).collect();
    if sorted.is_empty() {
        return None;
    }
    sorted.sort_by(f64::total_cmp);
    let at =
        |q: f64| sorted[((q * (sorted.len() - 1) as f64).round() as usize).min(sorted.len() - 1)];
    let tail = (1.0 - LEVEL) / 2.0;
    Some((at(tail), at(1.0 - tail)))
}

/// For each of `RESAMPLES` resamples of the repetitions, `statistic` of the resample's means by
/// value index.
pub fn resampled_statistic(
    repetitions: &[Vec<f64>],
    seed: u64,
    statistic: impl Fn(&[f64]) -> f64,
) -> Vec<f64> {
    if repetitions.is_empty() {
        return Vec::new();
    }
    let mut resampler = Resampler::new(repetitions, seed);
    (0..RESAMPLES)
        .map(|_| statistic(&resampler.resampled_means()))
        .collect()
}

/// The largest difference of the means across the grid: max minus min of the finite ones.
pub fn largest_difference(means: &[f64]) -> f64 {
    let finite = means.iter().copied().filter(|m| m.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), m| {
        (lo.min(m), hi.max(m))
    });
    if lo.is_finite() { hi - lo } else { f64::NAN }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Found missing by cargo-mutants (docs/testing.md): the interval's ends are the 2.5 and 97.5
    /// percentiles at the nearest rank of `q (n - 1)`.
    #[test]
    fn the_interval_takes_the_percentiles_at_their_nearest_rank() {
        let ranks: Vec<f64> = (0..=40).rev().map(f64::from).collect();
        assert_eq!(interval(&ranks), Some((1.0, 39.0)));
        let with_gaps = [f64::NAN, 3.0, f64::INFINITY, 1.0, 2.0];
        assert_eq!(interval(&with_gaps), Some((1.0, 3.0)));
        assert_eq!(interval(&[f64::NAN]), None);
    }

    #[test]
    fn repetitions_that_agree_give_a_point_interval_and_split_ones_a_wide_one() {
        let grid = [0.0, 1.0, 2.0];
        let agree = vec![vec![0.2, 0.9, 0.4]; 10];
        let optima = resampled_optima(&grid, &agree, 1);
        assert_eq!(optima.len(), RESAMPLES);
        assert_eq!(interval(&optima), Some((1.0, 1.0)));
        // Half the repetitions peak at 0, half at 2.
        let split: Vec<Vec<f64>> = (0..10)
            .map(|r| match r % 2 {
                0 => vec![0.9, 0.5, 0.1],
                _ => vec![0.1, 0.5, 0.95],
            })
            .collect();
        let (lo, hi) = interval(&resampled_optima(&grid, &split, 1)).unwrap();
        assert_eq!((lo, hi), (0.0, 2.0));
    }

    #[test]
    fn the_interval_of_the_mean_covers_it_and_shrinks_with_agreement() {
        let noisy: Vec<Vec<f64>> = (0..12)
            .map(|r| vec![0.5 + 0.04 * (r as f64 - 5.5)])
            .collect();
        let (lo, hi) = mean_intervals(&noisy, 3)[0].unwrap();
        assert!(lo < 0.5 && 0.5 < hi && hi - lo < 0.2, "{lo} {hi}");
        let quiet = vec![vec![0.5]; 12];
        assert_eq!(mean_intervals(&quiet, 3)[0], Some((0.5, 0.5)));
    }

    #[test]
    fn the_same_seed_gives_the_same_resamples() {
        let reps: Vec<Vec<f64>> = (0..6).map(|r| vec![r as f64, 6.0 - r as f64]).collect();
        assert_eq!(
            resampled_optima(&[1.0, 2.0], &reps, 9),
            resampled_optima(&[1.0, 2.0], &reps, 9)
        );
        assert_eq!(best(&[f64::NAN, 1.0, 0.5], true), Some(1));
        assert_eq!(best(&[f64::NAN, 1.0, 0.5], false), Some(2));
        assert_eq!(interval(&[]), None);
    }
}
