//! The paper's torus findings in the idealised model: full FOV, N = 10, T = 20000 steps, metrics
//! averaged over the second half and over five seeds.
//!
//! The flocking point (alpha0 = 0.5, beta0 = 0.01) is named in docs/findings.md.

use vswarm_abm::{AbmConfig, Boundary, run_summary};
use vswarm_metrics::{ClusterConfig, SwarmSummary};

const STEPS: u64 = 20_000;
const SEEDS: [u64; 5] = [0, 1, 2, 3, 4];
const FLOCKING: (f64, f64) = (0.5, 0.01);

/// Mean over seeds of each metric's second-half mean.
struct SeedMean {
    polarization: f64,
    largest_cluster: f64,
    overlap_percent: f64,
    mean_distance: f64,
}

fn seed_mean(alpha0: f64, beta0: f64, boundary: Boundary, fov: f64) -> SeedMean {
    let summaries: Vec<SwarmSummary> = SEEDS
        .iter()
        .map(|&seed| {
            let config = AbmConfig {
                boundary,
                fov,
                seed,
                ..AbmConfig::default()
            }
            .with_gains(alpha0, beta0);
            run_summary(&config, STEPS, STEPS / 2, ClusterConfig::simulation()).expect("valid")
        })
        .collect();
    let mean =
        |f: fn(&SwarmSummary) -> f64| summaries.iter().map(f).sum::<f64>() / summaries.len() as f64;
    SeedMean {
        polarization: mean(|s| s.polarization.mean),
        largest_cluster: mean(|s| s.largest_cluster.mean),
        overlap_percent: mean(|s| s.overlap_percent.mean),
        mean_distance: mean(|s| s.mean_distance.mean),
    }
}

#[test]
fn full_fov_torus_flocks_at_the_named_point() {
    let m = seed_mean(FLOCKING.0, FLOCKING.1, Boundary::Torus, 1.0);
    assert!(m.polarization > 0.9, "P = {}", m.polarization);
    assert!(m.largest_cluster >= 9.0, "cluster = {}", m.largest_cluster);
    assert!(m.overlap_percent < 1.0, "overlap = {} %", m.overlap_percent);
}

#[test]
fn no_turning_gain_is_not_polarised() {
    let m = seed_mean(FLOCKING.0, 0.0, Boundary::Torus, 1.0);
    assert!(m.polarization < 0.5, "P = {}", m.polarization);
}

#[test]
fn reflective_walls_lower_polarization() {
    let torus = seed_mean(FLOCKING.0, FLOCKING.1, Boundary::Torus, 1.0);
    let walls = seed_mean(FLOCKING.0, FLOCKING.1, Boundary::Walls, 1.0);
    assert!(
        walls.polarization < torus.polarization,
        "walls P = {} vs torus P = {}",
        walls.polarization,
        torus.polarization
    );
}

#[test]
fn quarter_fov_is_less_cohesive() {
    let full = seed_mean(FLOCKING.0, FLOCKING.1, Boundary::Torus, 1.0);
    let quarter = seed_mean(FLOCKING.0, FLOCKING.1, Boundary::Torus, 0.25);
    assert!(
        quarter.mean_distance > full.mean_distance
            && quarter.largest_cluster < full.largest_cluster,
        "FOV 0.25: distance {} cluster {}; FOV 1: distance {} cluster {}",
        quarter.mean_distance,
        quarter.largest_cluster,
        full.mean_distance,
        full.largest_cluster
    );
}
