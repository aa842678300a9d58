//! One robot's camera frame: ray-cast raw fisheye frame plus unwarp (the whole view), against the
//! unwarp alone, for ten robots in the default arena.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use vswarm_camera::{FrameCamera, RemapPlan, UnwarpMaps, remap};
use vswarm_render::{Look, RobotCamera, Scene, SceneOptions, render_view};
use vswarm_spec::{load_arena, load_calibration, load_robot_model};

fn frame(c: &mut Criterion) {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let arena = load_arena(&root.join("arenas/vswarm_9x6.toml")).unwrap();
    let model = load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap();
    let k = load_calibration(&root.join("robot_models/calibration/robot1.toml")).unwrap();
    let raw = FrameCamera::new(k.fisheye, 320, 200);
    let unwarped = FrameCamera::new(k.unwarped, 320, 200);
    let maps = UnwarpMaps::from_models(&raw, &unwarped);
    let camera = RobotCamera::new(raw, unwarped, maps.clone(), model.camera.mount);
    let scene = Scene::new(&arena, &model, &SceneOptions::default());
    let robots: Vec<[f64; 3]> = (0..10)
        .map(|i| {
            [
                2.0 + 0.45 * (i % 5) as f64,
                2.5 + 0.5 * (i / 5) as f64,
                0.1 * i as f64,
            ]
        })
        .collect();
    let look = Look::default();
    let view = render_view(&scene, &robots, 0, &camera, &look, 0);
    c.bench_function("raw frame + unwarp, 10 robots", |b| {
        b.iter(|| render_view(&scene, &robots, 0, &camera, &look, 1))
    });
    c.bench_function("raw frame + unwarp, the viewer alone", |b| {
        b.iter(|| render_view(&scene, &robots[..1], 0, &camera, &look, 1))
    });
    // A thousand robots in the 60 x 40 m arena, 1.5 m apart in a block around the viewer.
    let large = load_arena(&root.join("arenas/vswarm_60x40.toml")).unwrap();
    let large_scene = Scene::new(&large, &model, &SceneOptions::default());
    let crowd: Vec<[f64; 3]> = (0..1000)
        .map(|i| {
            [
                10.0 + 1.5 * (i % 25) as f64,
                5.0 + 0.75 * (i / 25) as f64,
                0.37 * i as f64,
            ]
        })
        .collect();
    c.bench_function("raw frame + unwarp, 1000 robots in 60 x 40 m", |b| {
        b.iter(|| render_view(&large_scene, &crowd, 512, &camera, &look, 1))
    });
    let plan = RemapPlan::new(&maps, 320, 200);
    c.bench_function("unwarp only, planned once (baseline)", |b| {
        b.iter(|| plan.apply(&view.raw))
    });
    c.bench_function("unwarp with its planning", |b| {
        b.iter(|| remap(&view.raw, &maps))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = frame
}
criterion_main!(benches);
