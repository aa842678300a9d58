//! Does a metric depend on the swept gain at all? Two tests of "every grid value has the same
//! mean", both blocked by repetition (with paired seeds, repetition r shares its start placement,
//! calibration and noise across the grid, so its level is a nuisance to take out), both on the
//! finite cells only (a run without a value drops out; its repetition's other cells stay):
//!
//! - a permutation test: within each repetition its values are shuffled among its cells, which is
//!   exact under "no effect" whatever the distribution; the statistic is the between-gain sum of
//!   squares of the repetition-centred values, `sum_j n_j m_j^2`;
//! - the two-way additive ANOVA (repetition + gain) F of the gain, fitted by least squares on the
//!   cells present (backfitting, so that missing cells are allowed), with its F-distribution p.
//!
//! Repetitions with fewer than two values carry no within-repetition information and are left
//! out of both.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, FisherSnedecor};

use crate::stats::Verdict;

/// Permutations of a report's permutation test: its p is a multiple of 1 / 10,000.
pub const PERMUTATIONS: usize = 9999;

/// The permutation test's name as the report and the JSON give it.
pub const PERMUTATION_METHOD: &str = "permutation within repetitions";
/// The ANOVA's name as the report and the JSON give it.
pub const ANOVA_METHOD: &str = "two-way ANOVA (repetition + gain), F of the gain";

/// A test of "the metric does not depend on the gain".
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EffectTest {
    pub method: &'static str,
    /// The permutation test's between-gain sum of squares, or the ANOVA's F.
    pub statistic: f64,
    pub p: f64,
    /// The F's degrees of freedom (gain, residual); the permutation test has none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub df: Option<(f64, f64)>,
    /// Repetitions and values tested.
    pub repetitions: usize,
    pub values: usize,
    pub verdict: Verdict,
}

/// The finite cells of each repetition with at least two: (grid index, value) pairs.
fn blocks(repetitions: &[Vec<f64>]) -> Vec<Vec<(usize, f64)>> {
    repetitions
        .iter()
        .map(|row| {
            row.iter()
                .enumerate()
                .filter(|(_, v)| v.is_finite())
                .map(|(j, &v)| (j, v))
                .collect::<Vec<_>>()
        })
        .filter(|cells| cells.len() >= 2)
        .collect()
}

fn columns(blocks: &[Vec<(usize, f64)>]) -> usize {
    blocks
        .iter()
        .flatten()
        .map(|&(j, _)| j + 1)
        .max()
        .unwrap_or(0)
}

/// `sum_j S_j^2 / n_j` of the per-column sums `S_j` of centred values and counts `n_j`.
fn between_gains(sums: &[f64], counts: &[f64]) -> f64 {
    sums.iter()
        .zip(counts)
        .filter(|&(_, &n)| n > 0.0)
        .map(|(s, n)| s * s / n)
        .sum()
}

/// The permutation test of `repetitions[r][j]` (repetition r at grid index j, NaN where absent)
/// with `permutations` shuffles seeded by `seed`; `None` with fewer than two repetitions or two
/// grid values to compare.
pub fn permutation_test(
    repetitions: &[Vec<f64>],
    permutations: usize,
    seed: u64,
) -> Option<EffectTest> {
    let blocks = blocks(repetitions);
    let k = columns(&blocks);
    let used: usize = blocks.iter().map(Vec::len).sum();
    if blocks.len() < 2 || k < 2 {
        return None;
    }
    // Centred values and their cells, block by block.
    let centred: Vec<(Vec<usize>, Vec<f64>)> = blocks
        .iter()
        .map(|cells| {
            let mean = cells.iter().map(|c| c.1).sum::<f64>() / cells.len() as f64;
            (
                cells.iter().map(|c| c.0).collect(),
                cells.iter().map(|c| c.1 - mean).collect(),
            )
        })
        .collect();
    let mut counts = vec![0.0; k];
    let mut sums = vec![0.0; k];
    for (cols, values) in &centred {
        for (&j, &v) in cols.iter().zip(values) {
            counts[j] += 1.0;
            sums[j] += v;
        }
    }
    let observed = between_gains(&sums, &counts);
    // Ties within rounding (the identity shuffle, equal values) count as at least as extreme.
    let bar = observed - 1e-12 * observed.abs();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut shuffled: Vec<Vec<f64>> = centred.iter().map(|(_, v)| v.clone()).collect();
    let mut extreme = 0usize;
    for _ in 0..permutations {
        sums.iter_mut().for_each(|s| *s = 0.0);
        for ((cols, _), values) in centred.iter().zip(&mut shuffled) {
            for i in (1..values.len()).rev() {
                values.swap(i, rng.random_range(0..=i));
            }
            for (&j, &v) in cols.iter().zip(values.iter()) {
                sums[j] += v;
            }
        }
        if between_gains(&sums, &counts) >= bar {
            extreme += 1;
        }
    }
    let p = (1 + extreme) as f64 / (1 + permutations) as f64;
    Some(EffectTest {
        method: PERMUTATION_METHOD,
        statistic: observed,
        p,
        df: None,
        repetitions: blocks.len(),
        values: used,
        verdict: Verdict::of_test(Some(p)),
    })
}

/// The blocked ANOVA of `repetitions` (as [`permutation_test`] takes them); `None` without a
/// residual degree of freedom or any residual variance.
pub fn blocked_anova(repetitions: &[Vec<f64>]) -> Option<EffectTest> {
    let blocks = blocks(repetitions);
    let k = columns(&blocks);
    let n: usize = blocks.iter().map(Vec::len).sum();
    let present: Vec<bool> = (0..k)
        .map(|j| blocks.iter().flatten().any(|&(c, _)| c == j))
        .collect();
    let k_used = present.iter().filter(|&&p| p).count();
    let r = blocks.len();
    if r < 2 || k_used < 2 || n < r + k_used {
        return None;
    }
    // The repetitions-only model: each block's own mean.
    let block_means: Vec<f64> = blocks
        .iter()
        .map(|cells| cells.iter().map(|c| c.1).sum::<f64>() / cells.len() as f64)
        .collect();
    let rss_blocks: f64 = blocks
        .iter()
        .zip(&block_means)
        .flat_map(|(cells, m)| cells.iter().map(move |c| (c.1 - m).powi(2)))
        .sum();
    // The additive model by backfitting: block effects, then gain effects, until the fit holds.
    let mut gain = vec![0.0; k];
    let mut level = block_means.clone();
    let residual_ss = |level: &[f64], gain: &[f64]| -> f64 {
        blocks
            .iter()
            .zip(level)
            .flat_map(|(cells, a)| cells.iter().map(move |&(j, y)| (y - a - gain[j]).powi(2)))
            .sum()
    };
    let mut rss = residual_ss(&level, &gain);
    for _ in 0..10_000 {
        let mut sums = vec![0.0; k];
        let mut counts = vec![0.0; k];
        for (cells, a) in blocks.iter().zip(&level) {
            for &(j, y) in cells {
                sums[j] += y - a;
                counts[j] += 1.0;
            }
        }
        for j in 0..k {
            gain[j] = if counts[j] > 0.0 {
                sums[j] / counts[j]
            } else {
                0.0
            };
        }
        for (cells, a) in blocks.iter().zip(level.iter_mut()) {
            *a = cells.iter().map(|&(j, y)| y - gain[j]).sum::<f64>() / cells.len() as f64;
        }
        let next = residual_ss(&level, &gain);
        let settled = (rss - next).abs() <= 1e-15 * rss_blocks.max(f64::MIN_POSITIVE);
        rss = next;
        if settled {
            break;
        }
    }
    let df1 = (k_used - 1) as f64;
    let df2 = (n - r - k_used + 1) as f64;
    if rss <= 0.0 {
        return None;
    }
    let f = ((rss_blocks - rss).max(0.0) / df1) / (rss / df2);
    let p = FisherSnedecor::new(df1, df2).ok()?.sf(f);
    Some(EffectTest {
        method: ANOVA_METHOD,
        statistic: f,
        p,
        df: Some((df1, df2)),
        repetitions: r,
        values: n,
        verdict: Verdict::of_test(Some(p)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Balanced data: the backfitted F equals the textbook two-way ANOVA's.
    #[test]
    fn the_anova_of_a_full_table_is_the_textbooks() {
        let y = [
            vec![1.0, 2.0, 4.0],
            vec![2.0, 2.5, 5.0],
            vec![0.5, 2.0, 3.0],
            vec![1.5, 3.5, 4.5],
        ];
        let (r, k) = (4.0, 3.0);
        let grand = y.iter().flatten().sum::<f64>() / (r * k);
        let row: Vec<f64> = y.iter().map(|v| v.iter().sum::<f64>() / k).collect();
        let col: Vec<f64> = (0..3)
            .map(|j| y.iter().map(|v| v[j]).sum::<f64>() / r)
            .collect();
        let ss_gain = r * col.iter().map(|c| (c - grand).powi(2)).sum::<f64>();
        let ss_res: f64 = (0..4)
            .flat_map(|i| (0..3).map(move |j| (i, j)))
            .map(|(i, j)| (y[i][j] - row[i] - col[j] + grand).powi(2))
            .sum();
        let f = (ss_gain / 2.0) / (ss_res / 6.0);
        let test = blocked_anova(&y).unwrap();
        assert!(
            (test.statistic - f).abs() < 1e-9 * f,
            "{} {f}",
            test.statistic
        );
        assert_eq!(test.df, Some((2.0, 6.0)));
        // F(2, 6)'s upper tail: (1 + 2 F / 6)^-3.
        let exact = (1.0 + f / 3.0).powi(-3);
        assert!((test.p - exact).abs() < 1e-9, "{} {exact}", test.p);
    }

    /// Solves the normal equations of `x` (rows of regressors) for `y`; the residual sum of squares.
    fn least_squares_rss(x: &[Vec<f64>], y: &[f64]) -> f64 {
        let p = x[0].len();
        let mut a = vec![vec![0.0; p + 1]; p];
        for (row, &t) in x.iter().zip(y) {
            for i in 0..p {
                for j in 0..p {
                    a[i][j] += row[i] * row[j];
                }
                a[i][p] += row[i] * t;
            }
        }
        for c in 0..p {
            let pivot = (c..p)
                .max_by(|&m, &n| a[m][c].abs().total_cmp(&a[n][c].abs()))
                .unwrap();
            a.swap(c, pivot);
            let pivot_row = a[c].clone();
            for (r, row) in a.iter_mut().enumerate() {
                if r != c {
                    let f = row[c] / pivot_row[c];
                    for (x, &y) in row.iter_mut().zip(&pivot_row).skip(c) {
                        *x -= f * y;
                    }
                }
            }
        }
        let beta: Vec<f64> = (0..p).map(|i| a[i][p] / a[i][i]).collect();
        x.iter()
            .zip(y)
            .map(|(row, t)| (t - row.iter().zip(&beta).map(|(u, b)| u * b).sum::<f64>()).powi(2))
            .sum()
    }

    /// A missing cell: the F is the least-squares one, checked against the additive model and the
    /// repetitions-only model solved by their normal equations.
    #[test]
    fn a_missing_cell_leaves_the_least_squares_fit() {
        let nan = f64::NAN;
        let y = [
            vec![1.0, 2.0, 4.0, 3.0],
            vec![2.0, nan, 5.0, 4.5],
            vec![0.5, 2.0, 3.5, nan],
            vec![1.5, 2.5, 3.0, 3.5],
        ];
        let test = blocked_anova(&y).unwrap();
        let cells: Vec<(usize, usize, f64)> = (0..4)
            .flat_map(|r| (0..4).map(move |j| (r, j)))
            .filter(|&(r, j)| y[r][j].is_finite())
            .map(|(r, j)| (r, j, y[r][j]))
            .collect();
        let values: Vec<f64> = cells.iter().map(|c| c.2).collect();
        let full: Vec<Vec<f64>> = cells
            .iter()
            .map(|&(r, j, _)| {
                let mut row: Vec<f64> = (0..4).map(|b| f64::from(u8::from(b == r))).collect();
                row.extend((1..4).map(|g| f64::from(u8::from(g == j))));
                row
            })
            .collect();
        let blocks_only: Vec<Vec<f64>> = full.iter().map(|row| row[..4].to_vec()).collect();
        let (rss_full, rss_blocks) = (
            least_squares_rss(&full, &values),
            least_squares_rss(&blocks_only, &values),
        );
        // 14 values, 4 repetitions, 4 gains: df (3, 14 - 4 - 4 + 1 = 7).
        assert_eq!(test.df, Some((3.0, 7.0)));
        let f = ((rss_blocks - rss_full) / 3.0) / (rss_full / 7.0);
        assert!(
            (test.statistic - f).abs() < 1e-9 * f,
            "{} {f}",
            test.statistic
        );
    }

    #[test]
    fn a_clear_effect_is_found_and_a_table_too_small_is_not_tested() {
        let y: Vec<Vec<f64>> = (0..8)
            .map(|r| {
                (0..5)
                    .map(|j| {
                        0.1 * r as f64
                            + if j == 2 { 1.0 } else { 0.0 }
                            + 0.01 * ((r * 7 + j * 3) % 5) as f64
                    })
                    .collect()
            })
            .collect();
        let perm = permutation_test(&y, 999, 1).unwrap();
        assert!(perm.p <= 0.002, "{perm:?}");
        assert_eq!(perm.verdict, Verdict::Above);
        let anova = blocked_anova(&y).unwrap();
        assert!(anova.p < 1e-6, "{anova:?}");
        assert!(permutation_test(&y[..1], 999, 1).is_none());
        assert!(permutation_test(&[vec![1.0, f64::NAN], vec![2.0, f64::NAN]], 9, 1).is_none());
        assert!(blocked_anova(&[vec![1.0, 2.0], vec![2.0, 3.0]]).is_none());
    }

    #[test]
    fn the_same_seed_gives_the_same_p_and_the_identity_counts() {
        let y = vec![vec![1.0, 1.0], vec![1.0, 1.0]];
        // All values equal: every shuffle is as extreme as the data.
        assert_eq!(permutation_test(&y, 99, 3).unwrap().p, 1.0);
        let z: Vec<Vec<f64>> = (0..6)
            .map(|r| vec![r as f64 * 0.3 % 1.0, 0.5, 0.2 * r as f64 % 0.7])
            .collect();
        assert_eq!(permutation_test(&z, 199, 5), permutation_test(&z, 199, 5));
    }
}
