//! One step of the idealised model for N = 10 and N = 100 at full FOV (320 px), and the retina
//! integrals with precomputed weights against a direct trapezoid over freshly computed cos/sin
//! (the way array code evaluates them) as the baseline of the same run.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use vswarm_abm::{Abm, AbmConfig};
use vswarm_controller::vision::{EdgeRule, VisualTerms};

fn warmed_up(agents: usize) -> Abm {
    let config = AbmConfig {
        agents,
        init_radius: if agents > 10 { 300.0 } else { 100.0 },
        ..AbmConfig::default()
    };
    let mut abm = Abm::new(config).expect("valid config");
    for _ in 0..2000 {
        abm.step();
    }
    abm
}

fn abm_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("abm_step_fov1_320px");
    for agents in [10, 100] {
        let mut abm = warmed_up(agents);
        group.bench_with_input(BenchmarkId::from_parameter(agents), &agents, |b, _| {
            b.iter(|| abm.step())
        });
    }
    group.finish();
}

fn naive_terms(phi: &[f64], field: &[bool]) -> (f64, f64) {
    let v: Vec<f64> = field.iter().map(|&s| s as u8 as f64).collect();
    let y_cos: Vec<f64> = phi.iter().zip(&v).map(|(p, v)| -v * p.cos()).collect();
    let y_sin: Vec<f64> = phi.iter().zip(&v).map(|(p, v)| -v * p.sin()).collect();
    let trapz = |y: &[f64]| -> f64 {
        (1..phi.len())
            .map(|i| (phi[i] - phi[i - 1]) * (y[i] + y[i - 1]) / 2.0)
            .sum()
    };
    (trapz(&y_cos), trapz(&y_sin))
}

fn retina_terms(c: &mut Criterion) {
    let mut abm = warmed_up(10);
    let field = abm.field_of(0).to_vec();
    let axis = abm.retina().axis().clone();
    let mut group = c.benchmark_group("retina_terms_320px");
    group.bench_function("precomputed_weights", |b| {
        b.iter(|| VisualTerms::of(black_box(&axis), black_box(&field), EdgeRule::Forward))
    });
    group.bench_function("baseline_direct_trapz", |b| {
        b.iter(|| naive_terms(black_box(axis.angles()), black_box(&field)))
    });
    group.finish();
}

criterion_group!(benches, abm_step, retina_terms);
criterion_main!(benches);
