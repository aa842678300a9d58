use std::collections::BTreeMap;
use std::path::PathBuf;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::summary::{end_below_optimum, summarise};
use super::sweep::{Sweep1d, shared_repetitions, shift_draws};
use crate::stats::bootstrap::interval;
use vswarm_metrics::Metric;

/// A sweep over `values` whose repetition r has polarization `curve(r, i)` at value index i and
/// seed `seed(r, i)`.
fn sweep(
    values: &[f64],
    reps: usize,
    curve: impl Fn(usize, usize) -> f64,
    seed: impl Fn(usize, usize) -> f64,
) -> Sweep1d {
    let grid = |f: &dyn Fn(usize, usize) -> f64| -> Vec<Vec<f64>> {
        (0..reps)
            .map(|r| (0..values.len()).map(|i| f(r, i)).collect())
            .collect()
    };
    let mut metrics = BTreeMap::new();
    for metric in Metric::ALL {
        metrics.insert(metric.name(), grid(&|_, _| 1.0));
    }
    metrics.insert("polarization", grid(&curve));
    let identity = format!("{:?}", metrics["polarization"]);
    Sweep1d {
        label: "test".into(),
        dir: PathBuf::from("test"),
        values: values.to_vec(),
        twin: true,
        metrics,
        seeds: grid(&seed),
        fitted_draws: Default::default(),
        identity,
        unfiltered: None,
    }
}

fn width(draws: &[f64]) -> f64 {
    let (lo, hi) = interval(draws).unwrap();
    hi - lo
}

/// Uniform noise in [-0.5, 0.5) from a counter, reproducible without a generator.
fn noise(k: usize) -> f64 {
    use rand::Rng;
    ChaCha8Rng::seed_from_u64(k as u64).random::<f64>() - 0.5
}

const GRID: [f64; 10] = [0.0, 0.1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.75, 2.5, 4.0];

#[test]
fn sweeps_that_share_seeds_are_resampled_together_and_pairing_narrows_the_shift() {
    // Each repetition's peak sits where its seed's luck puts it (the shared start); the variant
    // is the same curves with the peak moved along the grid.
    let luck = |r: usize| 0.8 * noise(r);
    let peak = |r: usize, i: usize, at: f64| 0.6 - 0.1 * (i as f64 - at - 4.0 * luck(r)).powi(2);
    let base = sweep(&GRID, 20, |r, i| peak(r, i, 3.0), |r, _| r as f64);
    let moved = sweep(&GRID, 20, |r, i| peak(r, i, 5.0), |r, _| r as f64);
    assert_eq!(shared_repetitions(&base, &moved), Some(20));
    let shifted = shift_draws((&moved, 2), (&base, 1));
    assert_eq!(shifted.paired, Some(20));
    let independent = shifted
        .independent
        .expect("a paired shift's independent draws");
    let (lo, hi) = interval(&shifted.draws).unwrap();
    assert!(lo > 0.0, "[{lo}, {hi}]");
    assert!(
        width(&shifted.draws) < 0.75 * width(&independent),
        "paired {:?}, independent {:?}",
        interval(&shifted.draws),
        interval(&independent)
    );
    // Other seeds: resampled independently, and said so.
    let unpaired = sweep(&GRID, 20, |r, i| peak(r, i, 5.0), |r, _| 100.0 + r as f64);
    assert_eq!(shared_repetitions(&base, &unpaired), None);
    let alone = shift_draws((&unpaired, 2), (&base, 1));
    assert!(alone.paired.is_none() && alone.independent.is_none());
}

#[test]
fn pairing_covers_the_repetitions_two_studies_share_and_one_model_only() {
    let long = sweep(&GRID, 30, |_, i| i as f64, |r, _| r as f64);
    let short = sweep(&GRID, 10, |_, i| i as f64, |r, _| r as f64);
    assert_eq!(shared_repetitions(&long, &short), Some(10));
    let mut other_model = short.clone();
    other_model.twin = false;
    assert_eq!(shared_repetitions(&long, &other_model), None);
    let gap = sweep(
        &GRID,
        10,
        |_, i| i as f64,
        |r, i| if r == 3 && i == 4 { f64::NAN } else { r as f64 },
    );
    assert_eq!(shared_repetitions(&gap, &long), None);
    assert_eq!(
        shared_repetitions(&sweep(&GRID[..5], 10, |_, _| 0.0, |r, _| r as f64), &long),
        None
    );
}

#[test]
fn the_checks_and_the_flatness_answer_synthetic_curves_rightly() {
    let seeds = |r: usize, _| r as f64;
    // A peak in the middle: both ends below it, established; not flat.
    let peaked = sweep(
        &GRID,
        20,
        |r, i| 0.6 - 0.02 * (i as f64 - 5.0).powi(2) + 0.05 * noise(100 * r + i),
        seeds,
    );
    let summary = summarise(&peaked, None);
    for end in [0.0, 4.0] {
        let check = end_below_optimum(&peaked, "beta0", end, 1);
        assert_eq!(check.verdict, "reproduced", "{check:?}");
    }
    assert!(summary.flat.within.is_none(), "{:?}", summary.flat);
    assert!(summary.flat.largest_difference > 0.4);
    // Rising to the last value: the claim about that end is not reproduced.
    let rising = sweep(
        &GRID,
        20,
        |r, i| 0.3 + 0.04 * i as f64 + 0.02 * noise(7 * r + i),
        seeds,
    );
    assert_eq!(
        end_below_optimum(&rising, "beta0", 4.0, 2).verdict,
        "not reproduced"
    );
    assert_eq!(
        end_below_optimum(&rising, "beta0", 0.0, 2).verdict,
        "reproduced"
    );
    // Flat with small noise: flat within 0.05, and no end established below another.
    let flat = sweep(&GRID, 20, |r, i| 0.5 + 0.04 * noise(31 * r + i), seeds);
    let summary = summarise(&flat, None);
    assert_eq!(summary.flat.within, Some(0.05), "{:?}", summary.flat);
    for end in [0.0, 4.0] {
        let check = end_below_optimum(&flat, "beta0", end, 3);
        assert_ne!(check.verdict, "reproduced", "{check:?}");
    }
    assert_eq!(summary.seeds, "paired");
}

#[test]
fn the_end_checks_are_wrong_in_at_most_a_tenth_of_100_synthetic_studies() {
    use rand::Rng;
    use rand_distr::StandardNormal;
    // Flat truth: "reproduced" would be a false finding. Peaked truth, 0.12 above the ends with
    // the twin's spread of about 0.1 per run: it should be found (at 0.08 it is found in 74 of
    // 100: the cross-fitting's price, half the repetitions for each estimate).
    let (mut false_findings, mut found) = (0, 0);
    for trial in 0..100u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(trial);
        let mut draw = |height: f64| {
            let table: Vec<Vec<f64>> = (0..30)
                .map(|_| {
                    let offset: f64 = 0.04 * rng.sample::<f64, _>(StandardNormal);
                    (0..GRID.len())
                        .map(|i| {
                            let bump = (-(i as f64 - 5.0).powi(2) / 4.0).exp();
                            0.45 + height * bump
                                + offset
                                + 0.1 * rng.sample::<f64, _>(StandardNormal)
                        })
                        .collect()
                })
                .collect();
            sweep(&GRID, 30, |r, i| table[r][i], |r, _| r as f64)
        };
        let flat = draw(0.0);
        if end_below_optimum(&flat, "beta0", 0.0, trial).verdict == "reproduced" {
            false_findings += 1;
        }
        let peaked = draw(0.12);
        if end_below_optimum(&peaked, "beta0", 0.0, trial).verdict == "reproduced" {
            found += 1;
        }
    }
    eprintln!("false findings {false_findings}, found {found}");
    assert!(
        false_findings <= 10,
        "{false_findings} false findings in 100 flat studies"
    );
    assert!(found >= 90, "found in {found} of 100 peaked studies");
}

/// The shift's verdict on fixtures with known answers: a peak moved up the grid is an established
/// rise of about the distance moved, moved down an established fall, not moved not established;
/// each paired over the 20 shared repetitions.
#[test]
fn the_shift_verdict_is_right_on_known_moves() {
    use super::summary::shift;
    let peak = |r: usize, i: usize, at: f64| {
        0.6 - 0.05 * (i as f64 - at).powi(2) + 0.01 * noise(1000 * r + i)
    };
    let base = sweep(&GRID, 20, |r, i| peak(r, i, 3.0), |r, _| r as f64);
    let up = sweep(&GRID, 20, |r, i| peak(r, i, 6.0), |r, _| r as f64);
    let down = sweep(&GRID, 20, |r, i| peak(r, i, 1.0), |r, _| r as f64);
    let same = sweep(&GRID, 20, |r, i| peak(r, i, 3.0), |r, _| r as f64);
    let base_summary = summarise(&base, None);
    let verdict_of = |variant: &Sweep1d| {
        let s = shift((variant, &summarise(variant, None)), (&base, &base_summary));
        assert_eq!(s.paired_repetitions, Some(20));
        (s.shift, s.ci, s.verdict)
    };
    // The known answer: the shift between the fitted optima of the noiseless curves.
    let clean = |at: f64| -> f64 {
        let reps = vec![
            (0..GRID.len())
                .map(|i| 0.6 - 0.05 * (i as f64 - at).powi(2))
                .collect(),
        ];
        crate::stats::bootstrap::fitted_optimum(&GRID, &reps).unwrap()
    };
    let (rise, ci, verdict) = verdict_of(&up);
    let truth = clean(6.0) - clean(3.0);
    let (lo, hi) = ci.unwrap();
    assert!(
        truth > 0.5 && (rise - truth).abs() < 0.1,
        "rise {rise}, truth {truth}"
    );
    assert!(
        lo > 0.0 && lo <= truth && truth <= hi,
        "{truth} in [{lo}, {hi}]"
    );
    assert!(
        verdict.starts_with("Established: its optimum is larger"),
        "{verdict}"
    );
    let (fall, ci, verdict) = verdict_of(&down);
    let truth = clean(1.0) - clean(3.0);
    let (lo, hi) = ci.unwrap();
    assert!(
        truth < -0.2 && (fall - truth).abs() < 0.1,
        "fall {fall}, truth {truth}"
    );
    assert!(
        hi < 0.0 && lo <= truth && truth <= hi,
        "{truth} in [{lo}, {hi}]"
    );
    assert!(
        verdict.starts_with("Established: its optimum is smaller"),
        "{verdict}"
    );
    let (none, ci, verdict) = verdict_of(&same);
    let (lo, hi) = ci.unwrap();
    assert!(
        lo <= 0.0 && hi >= 0.0 && none.abs() < 0.1,
        "{none} [{lo}, {hi}]"
    );
    assert!(verdict.starts_with("Not established"), "{verdict}");
}

/// The ladder's carrying rung: the largest established rise, "reproduced"; without an established
/// one, the largest rise, "not established"; none without a compared rung.
#[test]
fn the_carrying_rung_is_the_largest_established_rise() {
    use super::carrying_rung;
    use super::summary::LadderRow;
    let row = |rung: &str, shift: Option<f64>, ci: (f64, f64)| LadderRow {
        rung: rung.into(),
        change: format!("{rung} on"),
        optimum: 1.0,
        headline_optimum: Some(1.0),
        ci: Some((0.5, 1.5)),
        contrast: None,
        against: shift.map(|_| "base".into()),
        shift,
        shift_ci: shift.map(|_| ci),
        paired: true,
        shift_independent_ci: None,
        verdict: String::new(),
    };
    let ladder = [
        row("base", None, (0.0, 0.0)),
        row("small but sure", Some(0.3), (0.1, 0.5)),
        row("large but unsure", Some(2.0), (-0.5, 4.0)),
        row("sure", Some(0.6), (0.2, 1.0)),
    ];
    let check = carrying_rung(&ladder).unwrap();
    assert_eq!(check.verdict, "reproduced");
    assert!(check.name.contains("\"sure\""), "{}", check.name);
    assert_eq!(check.estimate, 0.6);
    let unsure = [
        row("base", None, (0.0, 0.0)),
        ladder[2].clone(),
        row("x", Some(0.1), (-0.1, 0.3)),
    ];
    let check = carrying_rung(&unsure).unwrap();
    assert_eq!(check.verdict, "not established");
    assert!(check.name.contains("large but unsure"), "{}", check.name);
    assert!(carrying_rung(&ladder[..1]).is_none());
}

#[test]
fn verdicts_read_the_interval_against_zero() {
    use crate::stats::Verdict;
    let verdict = |ci, a, b| Verdict::of_interval(ci).comparison(a, b);
    let claim = |ci| Verdict::of_interval(ci).claim();
    assert!(verdict(Some((0.1, 0.4)), "A", "B").starts_with("Established: A is larger than B"));
    assert!(verdict(Some((-0.4, -0.1)), "A", "B").starts_with("Established: A is smaller"));
    assert!(verdict(Some((-0.1, 0.4)), "A", "B").starts_with("Not established"));
    assert!(verdict(Some((0.0, 0.4)), "A", "B").starts_with("Not established"));
    assert_eq!(verdict(None, "A", "B"), "No repetitions to resample.");
    assert_eq!(claim(Some((0.1, 0.2))), "reproduced");
    assert_eq!(claim(Some((-0.2, -0.1))), "not reproduced");
    assert_eq!(claim(Some((-0.2, 0.1))), "not established");
    assert_eq!(claim(None), "not established");
}

/// Found missing by cargo-mutants (docs/testing.md): the summary's stand-off is read at the
/// grid optimum, runs with a seed but no P are counted, and a curve whose every repetition
/// differs by exactly the flatness bound is not flat within it.
#[test]
fn the_summary_reads_the_optimum_counts_runs_without_p_and_bounds_flatness_strictly() {
    let values = [0.0, 1.0, 2.0];
    let curves = [[0.2, 0.9, 0.4], [0.2, 0.5, 0.6], [f64::NAN, 0.9, 0.4]];
    let mut s = sweep(&values, 3, |r, i| curves[r][i], |r, i| (10 * r + i) as f64);
    let stand_off = vec![vec![5.0, 7.0, 9.0]; 3];
    s.metrics.insert("stand_off_percent", stand_off);
    let summary = summarise(&s, None);
    // Means 0.2, 0.767, 0.467: the optimum is the middle value, where the stand-off is 7 %.
    assert_eq!(summary.optimum.grid, 1.0);
    assert_eq!(summary.stand_off_at_optimum, 7.0);
    assert_eq!(summary.runs_without_p, 1);

    // 0.05 - 0.0 is exactly FLAT_WITHIN in binary: the bound is not met.
    let edge = sweep(
        &values,
        4,
        |_, i| [0.0, 0.05, 0.0][i],
        |r, i| (10 * r + i) as f64,
    );
    let flat = summarise(&edge, None).flat;
    assert_eq!(flat.ci, Some((0.05, 0.05)));
    assert_eq!(flat.within, None);
    let flatter = sweep(
        &values,
        4,
        |_, i| [0.0, 0.04, 0.0][i],
        |r, i| (10 * r + i) as f64,
    );
    assert_eq!(summarise(&flatter, None).flat.within, Some(0.05));
}

/// Found missing by cargo-mutants (docs/testing.md): a claim needs its interval clear of 0, and
/// the end check's estimate is the mean of the two halves' cross-fitted rises.
#[test]
fn a_claim_needs_its_interval_clear_of_zero_and_the_end_estimate_averages_the_halves() {
    let claim = |ci| crate::stats::Verdict::of_interval(ci).claim();
    assert_eq!(claim(Some((0.0, 1.0))), "not established");
    assert_eq!(claim(Some((-1.0, 0.0))), "not established");
    assert_eq!(claim(Some((1e-9, 1.0))), "reproduced");
    assert_eq!(claim(Some((-1.0, -1e-9))), "not reproduced");
    // Every repetition alike, peaked at 1: both halves find the optimum at 1, and each rise
    // over the end at 0 is 0.9 - 0.8.
    let curve = |v: f64| 0.9 - 0.1 * (v - 1.0) * (v - 1.0);
    let s = sweep(&GRID, 6, |_, i| curve(GRID[i]), |r, i| (10 * r + i) as f64);
    let check = end_below_optimum(&s, "beta0", 0.0, 0);
    assert!(
        (check.estimate - (curve(1.0) - curve(0.0))).abs() < 1e-12,
        "{}",
        check.estimate
    );
    assert_eq!(check.verdict, "reproduced");
}
