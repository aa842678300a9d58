//! One study's 1-D sweep as the report reads it from its `results.csv`: per repetition and grid
//! value, each metric and the run's seed; the optima and their resamples.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use vswarm_metrics::Metric;

use crate::hash::stable_hash;
use crate::stats::bootstrap::{
    RESAMPLES, best, fitted_optimum, resampled_fitted_optima, resampled_optima,
};
use crate::stats::{self, mean_and_sd};
use crate::tables::{Table, read_csv};

/// A 1-D sweep's outcome.
#[derive(Clone, Debug)]
pub struct Sweep1d {
    pub label: String,
    pub dir: PathBuf,
    /// The grid, ascending.
    pub values: Vec<f64>,
    /// Whether its runs are the twin's (they carry fault measures) rather than the idealised
    /// model's.
    pub twin: bool,
    /// Per metric stem: per repetition, the metric by value index (NaN where there is no run).
    pub metrics: BTreeMap<&'static str, Vec<Vec<f64>>>,
    /// Per repetition: the run's seed by value index (NaN where there is no run). Read as
    /// numbers: equal seeds give equal numbers, which is all the pairing test needs.
    pub seeds: Vec<Vec<f64>>,
    /// The fitted optima of resamples already drawn, by (leading repetitions, stream): a study
    /// is compared with several others, and the same draws serve each comparison.
    pub fitted_draws: RefCell<BTreeMap<(usize, u64), Vec<f64>>>,
    /// A stable hash of its `results.csv`: the identity every resampling stream of it derives
    /// from (see [`Sweep1d::stream`]).
    pub identity: String,
    /// The twin's P before the wall-avoidance filter, per repetition and value index, with the
    /// share of the window's time points the filter kept; `None` where `results.csv` has no such
    /// columns (written before they were, or by the idealised model, which has no filter).
    pub unfiltered: Option<UnfilteredP>,
}

/// P before the wall-avoidance filter.
#[derive(Clone, Debug)]
pub struct UnfilteredP {
    /// Per repetition: P by value index (NaN where there is no run).
    pub polarization: Vec<Vec<f64>>,
    /// The time points kept by the filter over all runs, as a share of those before it.
    pub kept: f64,
}

/// The metrics an optimum is located by, in the report's order (P first, then the others'
/// columns); each is best where [`Metric::better`] says.
pub const BEST: [Metric; 4] = [
    Metric::Polarization,
    Metric::LargestCluster,
    Metric::MeanDistance,
    Metric::Overlap,
];

/// Reads `dir/results.csv`, a sweep of `parameter` alone.
pub fn read_sweep(label: &str, dir: &Path, parameter: &str) -> Result<Sweep1d, String> {
    let file = dir.join("results.csv");
    let results = read_csv(&file)?;
    let text = std::fs::read(&file).map_err(|e| format!("{}: {e}", file.display()))?;
    let identity = format!("{:016x}", stable_hash(&[&String::from_utf8_lossy(&text)]));
    let column = |table: &Table, name: &str| -> Result<Vec<f64>, String> {
        table
            .column(name)
            .and_then(|c| c.numbers())
            .ok_or_else(|| format!("{}: no numeric column `{name}`", file.display()))
    };
    let run_values = column(&results, parameter)?;
    let reps = column(&results, "repetition")?;
    let run_seeds = column(&results, "seed")?;
    let mut values = run_values.clone();
    values.sort_by(f64::total_cmp);
    values.dedup();
    let rep_count = reps.iter().fold(0.0f64, |a, &b| a.max(b + 1.0)) as usize;
    let empty = || vec![vec![f64::NAN; values.len()]; rep_count];
    let mut seeds = empty();
    let mut metrics: BTreeMap<&'static str, Vec<Vec<f64>>> = BTreeMap::new();
    let per_metric: Vec<(&'static str, Vec<f64>)> = Metric::ALL
        .iter()
        .map(|m| column(&results, m.name()).map(|c| (m.name(), c)))
        .collect::<Result<_, _>>()?;
    for (stem, _) in &per_metric {
        metrics.insert(stem, empty());
    }
    for i in 0..run_values.len() {
        let k = values
            .iter()
            .position(|&v| v == run_values[i])
            .expect("from the same column");
        let r = reps[i] as usize;
        if seeds[r][k].is_finite() {
            return Err(format!(
                "{}: two runs of repetition {r} at `{parameter}` = {}, so another parameter is \
                 swept too; the report compares 1-D sweeps of `{parameter}`",
                file.display(),
                values[k]
            ));
        }
        seeds[r][k] = run_seeds[i];
        for (stem, column) in &per_metric {
            metrics.get_mut(stem).expect("inserted")[r][k] = column[i];
        }
    }
    let twin = results
        .column("fault_count")
        .and_then(|c| c.numbers())
        .is_some_and(|c| c.iter().any(|v| v.is_finite()));
    let optional = |name: &str| {
        results
            .column(name)
            .and_then(|c| c.numbers())
            .filter(|c| c.iter().any(|v| v.is_finite()))
    };
    let unfiltered = match (
        optional("polarization_unfiltered"),
        optional("samples_unfiltered"),
        optional("samples"),
    ) {
        (Some(p), Some(before), Some(after)) => {
            let mut polarization = empty();
            for i in 0..run_values.len() {
                let k = values
                    .iter()
                    .position(|&v| v == run_values[i])
                    .expect("from the same column");
                polarization[reps[i] as usize][k] = p[i];
            }
            let total = |c: &[f64]| c.iter().filter(|v| v.is_finite()).sum::<f64>();
            Some(UnfilteredP {
                polarization,
                kept: total(&after) / total(&before),
            })
        }
        _ => None,
    };
    Ok(Sweep1d {
        identity,
        unfiltered,
        label: label.to_string(),
        dir: dir.to_path_buf(),
        values,
        twin,
        metrics,
        seeds,
        fitted_draws: RefCell::default(),
    })
}

impl Sweep1d {
    /// Per repetition: polarization by value index.
    pub fn polarization(&self) -> &[Vec<f64>] {
        &self.metrics["polarization"]
    }

    pub fn repetitions(&self) -> usize {
        self.seeds.len()
    }

    /// Whether every repetition has the same seed in every cell (a study with paired seeds).
    pub fn seeds_paired(&self) -> bool {
        self.seeds
            .iter()
            .all(|r| r.iter().all(|s| s.is_finite() && *s == r[0]))
    }

    /// Per value index: the metric's mean and sample standard deviation over repetitions.
    pub fn mean_sd(&self, stem: &str) -> (Vec<f64>, Vec<f64>) {
        let reps = &self.metrics[stem];
        (0..self.values.len())
            .map(|i| mean_and_sd(reps.iter().map(|r| r[i])))
            .unzip()
    }

    /// The seed of this study's resampling for `purpose`: the same whatever else the report
    /// reads and in whatever order.
    pub fn stream(&self, purpose: &str) -> u64 {
        stats::stream(&self.identity, purpose)
    }

    /// The repetitions with a P in every cell: those that lost no run.
    pub fn complete_repetitions(&self) -> Vec<usize> {
        (0..self.repetitions())
            .filter(|&r| self.polarization()[r].iter().all(|p| p.is_finite()))
            .collect()
    }

    /// The grid indices of `gains`, or the first gain missing from the grid.
    pub fn indices_of(&self, gains: &[f64]) -> Result<Vec<usize>, f64> {
        gains
            .iter()
            .map(|&g| self.values.iter().position(|&v| v == g).ok_or(g))
            .collect()
    }

    /// The grid value with the best mean of `stem`, with that mean and sd.
    pub fn grid_optimum(&self, stem: &str, max: bool) -> Option<(f64, f64, f64)> {
        let (means, sds) = self.mean_sd(stem);
        best(&means, max).map(|i| (self.values[i], means[i], sds[i]))
    }

    /// The fitted curve's P optimum.
    pub fn fitted_optimum(&self) -> Option<f64> {
        fitted_optimum(&self.values, self.polarization())
    }

    /// The grid P optimum of each bootstrap resample of the repetitions (stream `seed`).
    pub fn resampled_grid_optima(&self, seed: u64) -> Vec<f64> {
        resampled_optima(&self.values, self.polarization(), seed)
    }

    /// The fitted P optimum of each bootstrap resample of the repetitions (stream `seed`).
    pub fn resampled_fitted_optima(&self, seed: u64) -> Vec<f64> {
        self.resampled_fitted_optima_of_first(self.repetitions(), seed)
    }

    /// The same for the first `n` repetitions alone, each draw computed once.
    pub fn resampled_fitted_optima_of_first(&self, n: usize, seed: u64) -> Vec<f64> {
        self.fitted_draws
            .borrow_mut()
            .entry((n, seed))
            .or_insert_with(|| {
                resampled_fitted_optima(&self.values, &self.polarization()[..n], seed, RESAMPLES)
            })
            .clone()
    }

    /// The P optimum of each repetition alone.
    pub fn optima_by_repetition(&self) -> Vec<f64> {
        self.polarization()
            .iter()
            .filter_map(|p| best(p, true).map(|i| self.values[i]))
            .collect()
    }

    /// The grid value nearest `x`.
    pub fn nearest_value(&self, x: f64) -> usize {
        (0..self.values.len())
            .min_by(|&a, &b| {
                (self.values[a] - x)
                    .abs()
                    .total_cmp(&(self.values[b] - x).abs())
            })
            .expect("a sweep has values")
    }
}

/// The number of leading repetitions two sweeps share: the same grid, the same model, and in
/// each of those repetitions the same seed in every cell. `None` when they share none.
pub fn shared_repetitions(a: &Sweep1d, b: &Sweep1d) -> Option<usize> {
    if a.values != b.values || a.twin != b.twin {
        return None;
    }
    let n = a.repetitions().min(b.repetitions());
    let same = (0..n).all(|r| {
        a.seeds[r]
            .iter()
            .zip(&b.seeds[r])
            .all(|(x, y)| x.is_finite() && x == y)
    });
    (n > 0 && same).then_some(n)
}

/// The resampled shifts of `a`'s fitted P optimum from `b`'s. Sweeps that share repetitions
/// (see [`shared_repetitions`]) have those repetitions resampled together (one stream,
/// `b_stream`: the paired bootstrap); others each on its own stream. Returns the shifts, the
/// repetitions paired (`None`: independent), and for paired sweeps also the shifts of the same
/// repetitions resampled independently (what pairing buys).
pub fn shift_draws((a, a_stream): (&Sweep1d, u64), (b, b_stream): (&Sweep1d, u64)) -> ShiftDraws {
    match shared_repetitions(a, b) {
        Some(n) => {
            let b_draws = b.resampled_fitted_optima_of_first(n, b_stream);
            let a_draws = |stream| a.resampled_fitted_optima_of_first(n, stream);
            ShiftDraws {
                draws: differences(&a_draws(b_stream), &b_draws),
                paired: Some(n),
                independent: Some(differences(&a_draws(a_stream), &b_draws)),
            }
        }
        None => ShiftDraws {
            draws: differences(
                &a.resampled_fitted_optima(a_stream),
                &b.resampled_fitted_optima(b_stream),
            ),
            paired: None,
            independent: None,
        },
    }
}

/// The resampled shifts of one optimum from another; see [`shift_draws`].
pub struct ShiftDraws {
    pub draws: Vec<f64>,
    /// The repetitions resampled together, when paired.
    pub paired: Option<usize>,
    /// For paired shifts, the same repetitions resampled independently.
    pub independent: Option<Vec<f64>>,
}

/// `a[j] - b[j]` of two sweeps' resampled optima.
pub fn differences(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}
