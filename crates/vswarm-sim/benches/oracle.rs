//! The oracle's ground truth and detections for every robot of a thousand in the 60 x 40 m arena
//! (the default start: blocks at 0.4 m spacing, so that nearer robots hide most of the farther
//! ones), on one thread: the cost of one camera frame of the whole swarm.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use vswarm_sim::{Oracle, StartConfig, place_robots};
use vswarm_spec::{load_arena, load_robot_model};

fn oracle(c: &mut Criterion) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let arena = load_arena(&root.join("arenas/vswarm_60x40.toml")).expect("arena");
    let model = load_robot_model(&root.join("robot_models/thymio2.toml")).expect("model");
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let poses = place_robots(&arena, &model, 1000, &StartConfig::default(), &mut rng)
        .expect("a thousand fit");
    let robots: Vec<_> = poses.into_iter().enumerate().collect();
    let oracle = Oracle::new(&model);
    let mut group = c.benchmark_group("oracle_1000_robots");
    group.sample_size(20);
    group.bench_function("truth_and_detections_all_viewers", |b| {
        b.iter(|| {
            let scene = oracle.scene(&robots);
            let mut boxes = 0;
            for k in 0..robots.len() {
                let truth = oracle.perceived_truth(&scene, k);
                boxes += oracle.detections(&truth, &mut rng).len();
            }
            black_box(boxes)
        })
    });
    group.finish();
}

criterion_group!(benches, oracle);
criterion_main!(benches);
