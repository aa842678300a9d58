//! Enough repetitions, adaptively: the fitted optimum's interval of a 1-D sweep from the runs done
//! so far, and how many repetitions the next batch asks for.

use crate::stats::bootstrap::{RESAMPLES, fitted_optimum, interval, resampled_fitted_optima};
use crate::store::RunRow;
use crate::study::{Study, value_text};

/// The fitted P optimum of the runs so far, with its 95 % bootstrap interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptimumSoFar {
    pub repetitions: u32,
    pub fitted: f64,
    pub ci: Option<(f64, f64)>,
}

impl OptimumSoFar {
    /// The interval's width (infinite without one).
    pub fn width(&self) -> f64 {
        self.ci.map_or(f64::INFINITY, |(lo, hi)| hi - lo)
    }
}

/// Checks that `study` can be grown to a target interval: one swept parameter with numeric
/// values. The error names the key.
pub fn check_adaptable(study: &Study) -> Result<(), String> {
    match study.swept.as_slice() {
        [(name, values)] => {
            if values.iter().all(|v| number(v).is_some()) {
                Ok(())
            } else {
                Err(format!(
                    "{}: --target-ci needs numeric values of `{name}`",
                    study.path.display()
                ))
            }
        }
        swept => Err(format!(
            "{}: --target-ci fits P against one swept parameter; [sweep] has {}",
            study.path.display(),
            swept.len()
        )),
    }
}

/// The fitted optimum of `rows`, runs of the 1-D `study` (see [`check_adaptable`]); resampling
/// stream `seed`.
pub fn optimum_so_far(study: &Study, rows: &[RunRow], seed: u64) -> OptimumSoFar {
    let (name, values) = &study.swept[0];
    let grid: Vec<f64> = values
        .iter()
        .map(|v| number(v).unwrap_or(f64::NAN))
        .collect();
    let texts: Vec<String> = values.iter().map(value_text).collect();
    let reps = rows.iter().map(|r| r.repetition + 1).max().unwrap_or(0);
    let mut table = vec![vec![f64::NAN; grid.len()]; reps as usize];
    for row in rows {
        let at = row
            .values
            .get(name)
            .and_then(|v| texts.iter().position(|t| t == v));
        if let (Some(k), Some(summary)) = (at, &row.summary) {
            table[row.repetition as usize][k] = summary.polarization.mean;
        }
    }
    OptimumSoFar {
        repetitions: reps,
        fitted: fitted_optimum(&grid, &table).unwrap_or(f64::NAN),
        ci: interval(&resampled_fitted_optima(&grid, &table, seed, RESAMPLES)),
    }
}

fn number(value: &toml::Value) -> Option<f64> {
    value
        .as_float()
        .or_else(|| value.as_integer().map(|i| i as f64))
}

/// The repetitions of the next batch: `batch` more, at most `max`; `None` when `so_far` is
/// narrow enough or `max` is reached.
pub fn next_repetitions(so_far: &OptimumSoFar, target: f64, batch: u32, max: u32) -> Option<u32> {
    (so_far.width() >= target && so_far.repetitions < max)
        .then(|| (so_far.repetitions + batch.max(1)).min(max))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batches_grow_until_the_interval_is_narrow_or_the_cap_is_reached() {
        let wide = OptimumSoFar {
            repetitions: 10,
            fitted: 1.0,
            ci: Some((0.2, 3.0)),
        };
        assert_eq!(next_repetitions(&wide, 1.0, 10, 50), Some(20));
        assert_eq!(next_repetitions(&wide, 1.0, 10, 15), Some(15));
        assert_eq!(next_repetitions(&wide, 5.0, 10, 50), None);
        let capped = OptimumSoFar {
            repetitions: 50,
            ..wide
        };
        assert_eq!(next_repetitions(&capped, 1.0, 10, 50), None);
        let none = OptimumSoFar { ci: None, ..wide };
        assert_eq!(none.width(), f64::INFINITY);
    }
}
