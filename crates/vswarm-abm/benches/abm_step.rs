//! One step of the idealised model for N = 10, 100 and 1000 at full FOV (320 px); every agent's
//! view through [`Sight`] (bit field, tabled widths) against the reference's scan (`hypot`,
//! `atan`, a flag per sample, [`VisualTerms::of`]) in the same run; and the retina integrals with
//! precomputed weights against a direct trapezoid over freshly computed cos/sin.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use vswarm_abm::{Abm, AbmConfig, BitField};
use vswarm_controller::vision::{EdgeRule, VisualTerms};

/// A run of `agents` after `steps`, at the density of the default ten in a 100 px disc scaled
/// for larger swarms (1000 agents: a 1000 px disc in a 9000 px torus).
fn warmed_up(agents: usize, steps: usize) -> Abm {
    let scale = (agents as f64 / 10.0).sqrt();
    let config = AbmConfig {
        agents,
        init_radius: 100.0 * scale,
        arena_size: 900.0 * scale,
        ..AbmConfig::default()
    };
    let mut abm = Abm::new(config).expect("valid config");
    for _ in 0..steps {
        abm.step();
    }
    abm
}

fn abm_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("abm_step_fov1_320px");
    for (agents, warm_up) in [(10, 2000), (100, 2000), (1000, 100)] {
        let mut abm = warmed_up(agents, warm_up);
        if agents >= 1000 {
            group.sample_size(20);
        }
        group.bench_with_input(BenchmarkId::from_parameter(agents), &agents, |b, _| {
            b.iter(|| abm.step())
        });
    }
    group.finish();
}

/// The reference's view of agent `i`: every other agent's `hypot` distance, then its blob drawn
/// into a flag per sample, then the scan over all samples.
fn reference_terms(abm: &Abm, i: usize, field: &mut [bool]) -> VisualTerms {
    let config = abm.config();
    let retina = abm.retina();
    let range = retina.vision_range(config.radius);
    let me = abm.agents()[i];
    field.fill(false);
    for (j, other) in abm.agents().iter().enumerate() {
        if j == i {
            continue;
        }
        let [dx, dy] =
            config
                .boundary
                .displacement(config.arena_size, me.position(), other.position());
        let distance = dx.hypot(dy);
        if distance > range {
            continue;
        }
        retina.draw_blob(field, dy.atan2(dx) - me.heading, distance, config.radius);
    }
    VisualTerms::of(retina.axis(), field, EdgeRule::Forward)
}

fn everyones_view(c: &mut Criterion) {
    let mut group = c.benchmark_group("everyones_view_320px");
    for (agents, warm_up) in [(10, 2000), (100, 2000), (1000, 100)] {
        let abm = warmed_up(agents, warm_up);
        let config = abm.config().clone();
        let sight = vswarm_abm::Sight::new(abm.retina().clone(), config.radius);
        let mut bits = BitField::new(abm.retina().len());
        let mut flags = vec![false; abm.retina().len()];
        for i in 0..agents {
            sight.look(
                i,
                abm.agents(),
                config.boundary,
                config.arena_size,
                &mut bits,
            );
            assert_eq!(
                bits.terms(abm.retina().axis()),
                reference_terms(&abm, i, &mut flags)
            );
        }
        if agents >= 1000 {
            group.sample_size(10);
        }
        group.bench_function(BenchmarkId::new("sight_bits", agents), |b| {
            b.iter(|| {
                for i in 0..agents {
                    sight.look(
                        i,
                        abm.agents(),
                        config.boundary,
                        config.arena_size,
                        &mut bits,
                    );
                    black_box(bits.terms(abm.retina().axis()));
                }
            })
        });
        group.bench_function(BenchmarkId::new("reference_scan", agents), |b| {
            b.iter(|| {
                for i in 0..agents {
                    black_box(reference_terms(&abm, i, &mut flags));
                }
            })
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
    let mut abm = warmed_up(10, 2000);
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

criterion_group!(benches, abm_step, everyones_view, retina_terms);
criterion_main!(benches);
