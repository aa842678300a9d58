//! The fitted optimum's bootstrap interval against a known answer: synthetic studies drawn from a
//! known curve plus noise, on the report's twin grid with its number of repetitions.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use vswarm_study::curve::GainScale;
use vswarm_study::stats::bootstrap::{fitted_optimum, interval, resampled_fitted_optima};

const GRID: [f64; 10] = [0.0, 0.1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.75, 2.5, 4.0];
const REPETITIONS: usize = 30;
const TRIALS: u64 = 100;
const RESAMPLES: usize = 1000;

/// A skewed peak at `optimum`: P rises from 0.40 at 0 to 0.58 and falls to about 0.47 at 4.
fn truth(scale: GainScale, optimum: f64, x: f64) -> f64 {
    let d = scale.to_u(x) - scale.to_u(optimum);
    let width = if d < 0.0 { 1.1 } else { 0.8 };
    0.40 + 0.18 * (-(d / width).powi(2) / 2.0).exp()
}

/// One study: each repetition has its own offset (its start and calibration, shared by its
/// cells as paired seeds make them) and each run its own noise, about the twin's spread.
fn draw(rng: &mut ChaCha8Rng, scale: GainScale, optimum: f64) -> Vec<Vec<f64>> {
    (0..REPETITIONS)
        .map(|_| {
            let offset: f64 = 0.04 * rng.sample::<f64, _>(StandardNormal);
            GRID.iter()
                .map(|&x| {
                    truth(scale, optimum, x) + offset + 0.10 * rng.sample::<f64, _>(StandardNormal)
                })
                .collect()
        })
        .collect()
}

#[test]
fn the_fitted_optimums_95_percent_interval_covers_the_true_optimum_in_90_of_100_trials() {
    let scale = GainScale::of(&GRID).unwrap();
    let mut covered = 0;
    let mut widths = Vec::new();
    for trial in 0..TRIALS {
        let mut rng = ChaCha8Rng::seed_from_u64(trial);
        // The true optimum moves between trials, off the grid points.
        let optimum = 0.6 + 0.9 * rng.random::<f64>();
        let study = draw(&mut rng, scale, optimum);
        let estimate = fitted_optimum(&GRID, &study).expect("a fit");
        assert!((0.0..=4.0).contains(&estimate), "{estimate}");
        let draws = resampled_fitted_optima(&GRID, &study, 1000 + trial, RESAMPLES);
        let (lo, hi) = interval(&draws).expect("resamples");
        widths.push(hi - lo);
        if lo <= optimum && optimum <= hi {
            covered += 1;
        }
    }
    widths.sort_by(f64::total_cmp);
    let median_width = widths[widths.len() / 2];
    eprintln!("covered {covered} of {TRIALS}; median interval width {median_width:.3}");
    assert!(covered >= 90, "covered {covered} of {TRIALS}");
    // Not by being useless: the interval must be narrower than the grid's upper half.
    assert!(median_width < 2.0, "median width {median_width}");
}

#[test]
fn on_a_flat_curve_the_fitted_optimum_wanders_over_the_grid() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let study: Vec<Vec<f64>> = (0..REPETITIONS)
        .map(|_| {
            GRID.iter()
                .map(|_| 0.5 + 0.1 * rng.sample::<f64, _>(StandardNormal))
                .collect()
        })
        .collect();
    let (lo, hi) = interval(&resampled_fitted_optima(&GRID, &study, 3, RESAMPLES)).unwrap();
    assert!(hi - lo > 2.0, "[{lo}, {hi}]");
}
