//! The report's statistical methods on synthetic studies with a known truth: the effect tests
//! reject a flat curve at their nominal 5 %, detect a bump of 0.1 at 30 repetitions, and the
//! contrast's difference-in-differences interval covers the true difference at its nominal 95 %.
//!
//! The synthetic studies look like the twin's beta0 sweep (`studies/beta0_report/twin`): ten
//! gains, each repetition's level shifted by its luck (sd 0.07 between repetitions) and each run
//! by its own (sd 0.13 within a repetition, the twin's residual after taking out repetition and
//! gain), a tenth of the runs lost (the twin lost 38 of 300).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use vswarm_study::stats::contrast::{difference, per_repetition};
use vswarm_study::stats::effect::{blocked_anova, permutation_test};

const GAINS: usize = 10;
const BETWEEN: f64 = 0.07;
const WITHIN: f64 = 0.13;
const LOST: f64 = 0.1;
/// Shuffles per permutation test here (the report uses 9999; the rejection rate is the same).
const SHUFFLES: usize = 999;

/// A study of `reps` repetitions whose mean P at gain index j is `0.5 + curve(j)`.
fn study(rng: &mut ChaCha8Rng, reps: usize, curve: impl Fn(usize) -> f64) -> Vec<Vec<f64>> {
    let between = Normal::new(0.0, BETWEEN).unwrap();
    let within = Normal::new(0.0, WITHIN).unwrap();
    (0..reps)
        .map(|_| {
            let luck = between.sample(rng);
            (0..GAINS)
                .map(|j| {
                    let p = 0.5 + curve(j) + luck + within.sample(rng);
                    if rng.random::<f64>() < LOST {
                        f64::NAN
                    } else {
                        p
                    }
                })
                .collect()
        })
        .collect()
}

/// A bump of height `h` peaking mid-grid: low at 0, highest at mid-range gains, lower at the top
/// (the shape of the robots' Fig. 5A).
fn bump(h: f64) -> impl Fn(usize) -> f64 {
    move |j| h * (-0.5 * ((j as f64 - 5.0) / 1.5).powi(2)).exp()
}

#[test]
fn the_effect_tests_reject_flat_studies_at_their_level() {
    let mut rng = ChaCha8Rng::seed_from_u64(38);
    let trials = 400;
    let (mut permutation, mut anova) = (0, 0);
    for t in 0..trials {
        let flat = study(&mut rng, 30, |_| 0.0);
        let p = permutation_test(&flat, SHUFFLES, t as u64).unwrap().p;
        permutation += usize::from(p <= 0.05);
        anova += usize::from(blocked_anova(&flat).unwrap().p <= 0.05);
    }
    let rate = |n: usize| n as f64 / trials as f64;
    eprintln!("flat studies rejected: permutation {permutation}, ANOVA {anova} of {trials}");
    assert!(
        (0.03..=0.07).contains(&rate(permutation)),
        "the permutation test rejected {permutation} of {trials} flat studies"
    );
    assert!(
        (0.03..=0.07).contains(&rate(anova)),
        "the ANOVA rejected {anova} of {trials} flat studies"
    );
}

#[test]
fn the_permutation_test_detects_a_bump_of_a_tenth_at_30_repetitions() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let trials = 200;
    let detected = (0..trials)
        .filter(|&t| {
            let bumped = study(&mut rng, 30, bump(0.1));
            permutation_test(&bumped, SHUFFLES, t as u64).unwrap().p <= 0.05
        })
        .count();
    eprintln!("bump of 0.1 detected in {detected} of {trials}");
    assert!(
        detected as f64 > 0.8 * trials as f64,
        "a bump of 0.1 was detected in {detected} of {trials} studies"
    );
    // And half the bump is not always detected: the test has finite power, as it should.
    let small = (0..trials)
        .filter(|&t| {
            let bumped = study(&mut rng, 30, bump(0.03));
            permutation_test(&bumped, SHUFFLES, t as u64).unwrap().p <= 0.05
        })
        .count();
    eprintln!("bump of 0.03 detected in {small} of {trials}");
    assert!(small < detected, "{small} >= {detected}");
}

/// Two studies' contrasts (high gains 7-9 minus low gains 1-2) whose true difference is known:
/// the variant adds `shift` at the high gains. Paired: the same repetitions' luck in both (shared
/// seeds); independent: other luck, and another number of repetitions.
#[test]
fn the_difference_in_differences_interval_covers_the_truth_at_its_level() {
    let (low, high) = ([1usize, 2], [7usize, 8, 9]);
    let shift = 0.1;
    let trials = 1000;
    let mut rng = ChaCha8Rng::seed_from_u64(131);
    let within = Normal::new(0.0, WITHIN).unwrap();
    let between = Normal::new(0.0, BETWEEN).unwrap();
    let mut covered = [0usize; 2];
    for t in 0..trials {
        let base = study(&mut rng, 30, bump(0.1));
        // The paired variant: the base's runs with the shift added and fresh within-run noise.
        let paired_variant: Vec<Vec<f64>> = base
            .iter()
            .map(|row| {
                row.iter()
                    .enumerate()
                    .map(|(j, p)| {
                        let add = if high.contains(&j) { shift } else { 0.0 };
                        p + add + 0.5 * within.sample(&mut rng)
                    })
                    .collect()
            })
            .collect();
        let other: Vec<Vec<f64>> = (0..20)
            .map(|_| {
                let luck = between.sample(&mut rng);
                (0..GAINS)
                    .map(|j| {
                        let add = if high.contains(&j) { shift } else { 0.0 };
                        0.5 + bump(0.1)(j) + add + luck + within.sample(&mut rng)
                    })
                    .collect()
            })
            .collect();
        let c = |s: &[Vec<f64>]| per_repetition(s, &low, &high);
        for (k, (variant, paired)) in [(&paired_variant, true), (&other, false)]
            .into_iter()
            .enumerate()
        {
            let d = difference(&c(variant), &c(&base), paired, t as u64);
            let (lo, hi) = d.ci.unwrap();
            covered[k] += usize::from(lo <= shift && shift <= hi);
        }
    }
    eprintln!(
        "intervals covering the truth: paired {}, independent {} of {trials}",
        covered[0], covered[1]
    );
    for (k, name) in ["paired", "independent"].iter().enumerate() {
        let share = covered[k] as f64 / trials as f64;
        assert!(
            (0.93..=0.97).contains(&share),
            "the {name} interval covered the truth in {} of {trials} trials",
            covered[k]
        );
    }
}
