//! The statistics of the studies' tables and reports, apart from how they are written: one mean
//! and standard deviation, bootstrap intervals, the tests of whether a metric depends on the swept
//! gain at all, contrasts between gain sets and their differences between studies, the verdict an
//! interval or a test gives, and the seeds of every resampling. Each method here is run on
//! synthetic data with a known answer in its tests (`tests/statistics_coverage.rs` checks the
//! rejection rates and coverages).

pub mod bootstrap;
pub mod contrast;
pub mod effect;
pub mod verdict;

pub use verdict::Verdict;

/// The mean of the finite values (NaN when there are none).
pub fn mean(values: &[f64]) -> f64 {
    mean_and_sd(values.iter().copied()).0
}

/// The sample standard deviation (n - 1) of the finite values; NaN below two.
pub fn sd(values: &[f64]) -> f64 {
    mean_and_sd(values.iter().copied()).1
}

/// Mean and sample standard deviation (n - 1) of the finite values: NaN for both without any, NaN
/// standard deviation below two.
pub fn mean_and_sd(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let finite: Vec<f64> = values.filter(|v| v.is_finite()).collect();
    let n = finite.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = finite.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (mean, f64::NAN);
    }
    let var = finite.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (mean, var.sqrt())
}

/// The seed of one resampling: a stable hash of the data resampled (a study's `results.csv`
/// text, or any other identity of it) and the purpose, so that a study's intervals depend on
/// neither the order the studies are given in nor how many there are.
pub fn stream(data: &str, purpose: &str) -> u64 {
    crate::hash::stable_hash(&[data, purpose])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_standard_deviation_is_the_sample_one_over_finite_values() {
        assert!((sd(&[1.0, 2.0, 3.0, 4.0]) - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((sd(&[2.0, 4.0, f64::NAN, f64::INFINITY]) - 2f64.sqrt()).abs() < 1e-15);
        assert!(sd(&[5.0]).is_nan());
        assert!(sd(&[]).is_nan());
        assert_eq!(mean(&[1.0, f64::NAN, 3.0]), 2.0);
        assert!(mean(&[f64::NAN]).is_nan());
    }

    #[test]
    fn streams_differ_by_data_and_by_purpose_and_never_by_call_order() {
        let a = stream("polarization\n0.5\n", "fitted optimum");
        assert_eq!(a, stream("polarization\n0.5\n", "fitted optimum"));
        assert_ne!(a, stream("polarization\n0.6\n", "fitted optimum"));
        assert_ne!(a, stream("polarization\n0.5\n", "effect test"));
    }
}
