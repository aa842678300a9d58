//! Search over the appearance the facts leave open (floor and wall shades, lighting, exposure,
//! the scaffold's size, the add-ons' colours; the Thymio stays white) for the one the real
//! detector recognises best. The detector was trained on real frames only, so what it recognises
//! is evidence of what the real robots and arena look like.
//!
//! The objective is a soft recall of untruncated robots within 2 m: the mean over them of the
//! best robot-class score among the model's raw detections with IoU >= 0.5 (0 if none), which
//! moves before any robot crosses the onboard threshold. Half the candidates are drawn at random,
//! the rest perturb three numbers of the best so far (all of them with `local`).
//!
//! `cargo run --release -p vswarm-eval --example appearance_search -- [CANDIDATES] [SCENES] [local]`
//! prints every candidate's figures and the best one. Needs the shared models. Search scenes are
//! seeded from 1000 on, apart from `vision-eval`'s default seed 0.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use vswarm_detector::DetectorPool;
use vswarm_eval::{iou, random_scene};
use vswarm_render::{Instance, Look, RobotCamera, RobotColours, Scene, SceneOptions, render_view};
use vswarm_spec::{Arena, RobotModel, load_arena, load_robot_model};

mod rig;

/// The searched numbers with their ranges, by name.
const RANGES: [(&str, f64, f64); 15] = [
    ("floor", 0.3, 1.0),
    ("inner_wall", 0.1, 0.9),
    ("outer_wall", 0.03, 0.8),
    ("exposure", 0.6, 2.0),
    ("ambient", 0.0, 0.8),
    ("light_elevation_deg", 40.0, 88.0),
    ("scaffold_half_length", 0.015, 0.056),
    ("scaffold_half_width", 0.015, 0.056),
    ("body", 0.75, 0.95),
    ("scaffold", 0.01, 0.95),
    ("battery", 0.01, 0.95),
    ("camera", 0.01, 0.5),
    ("sensor_strip", 0.01, 0.6),
    ("wheel", 0.01, 0.6),
    ("blur_sigma", 0.0, 2.0),
];

type Candidate = [f64; RANGES.len()];

fn current(arena: &Arena) -> Candidate {
    let (look, colours, scene) = (
        Look::default(),
        RobotColours::default(),
        SceneOptions::default(),
    );
    let l = look.light_direction;
    [
        arena.floor.colour[0],
        arena.inner_wall.as_ref().map_or(0.45, |w| w.colour[0]),
        arena.outer_wall.as_ref().map_or(0.2, |w| w.colour[0]),
        look.exposure,
        look.ambient,
        l[2].atan2(l[0].hypot(l[1])).to_degrees(),
        scene.scaffold_half_m[0],
        scene.scaffold_half_m[1],
        colours.body[0],
        colours.scaffold[0],
        colours.battery[0],
        colours.camera[0],
        colours.sensor_strip[0],
        colours.wheel[0],
        look.blur_sigma_px,
    ]
}

/// The scene and look of a candidate.
fn build(c: &Candidate, base: &Arena, model: &RobotModel) -> (Arena, Scene, Look) {
    let mut arena = base.clone();
    arena.floor.colour = [c[0]; 3];
    if let Some(w) = arena.inner_wall.as_mut() {
        w.colour = [c[1]; 3];
    }
    if let Some(w) = arena.outer_wall.as_mut() {
        w.colour = [c[2]; 3];
    }
    let elevation = c[5].to_radians();
    let look = Look {
        exposure: c[3],
        ambient: c[4],
        blur_sigma_px: c[14],
        light_direction: [
            0.83 * elevation.cos(),
            0.55 * elevation.cos(),
            elevation.sin(),
        ],
        ..Look::default()
    };
    let colours = RobotColours {
        body: [c[8]; 3],
        scaffold: [c[9]; 3],
        battery: [c[10]; 3],
        camera: [c[11]; 3],
        sensor_strip: [c[12]; 3],
        wheel: [c[13]; 3],
        ..RobotColours::default()
    };
    let options = SceneOptions {
        robot_colours: colours,
        scaffold_half_m: [c[6], c[7]],
        ..SceneOptions::default()
    };
    let scene = Scene::new(&arena, model, &options);
    (arena, scene, look)
}

/// Soft recall, recall at the onboard threshold, precision of robot detections.
struct Scores {
    soft: f64,
    recall: f64,
    precision: f64,
}

const THRESHOLD: f64 = 0.32;

fn score(
    arena: &Arena,
    scene: &Scene,
    look: &Look,
    cameras: &[RobotCamera],
    pool: &DetectorPool,
    scenes: usize,
) -> Scores {
    let mut rng = ChaCha8Rng::seed_from_u64(1000);
    let (mut robots, mut soft, mut found, mut detections, mut wrong) = (0, 0.0, 0, 0, 0);
    for _ in 0..scenes.div_ceil(4) {
        let jobs: Vec<_> = (0..4)
            .map(|_| {
                let others = rng.random_range(1..=9);
                let layout = random_scene(arena, others, &mut rng);
                (
                    layout,
                    rng.random_range(0..cameras.len()),
                    rng.random::<u64>(),
                )
            })
            .collect();
        let views: Vec<_> = jobs
            .iter()
            .map(|(l, c, noise)| render_view(scene, &l.robots, 0, &cameras[*c], look, *noise))
            .collect();
        let frames: Vec<_> = views.iter().map(|v| &v.unwarped).collect();
        let raw = pool.detect_all(&frames).expect("the shared model runs");
        for ((view, raw), (layout, _, _)) in views.iter().zip(raw).zip(&jobs) {
            let (w, h) = (view.unwarped.width() as f64, view.unwarped.height() as f64);
            let boxes: Vec<([f64; 4], f64)> = raw
                .iter()
                .filter(|d| d.class == 0)
                .map(|d| ([d.xmin * w, d.ymin * h, d.xmax * w, d.ymax * h], d.score))
                .collect();
            let truth: Vec<_> = view
                .boxes
                .iter()
                .filter(|b| matches!(b.instance, Instance::Robot(_)) && b.pixels >= 4)
                .collect();
            for (b, _) in boxes.iter().filter(|(_, s)| *s > THRESHOLD) {
                detections += 1;
                let hit = truth
                    .iter()
                    .any(|t| iou([t.xmin, t.ymin, t.xmax, t.ymax], *b) >= 0.5);
                wrong += usize::from(!hit);
            }
            let me = layout.robots[0];
            for t in &truth {
                let Instance::Robot(r) = t.instance else {
                    continue;
                };
                let there = layout.robots[r];
                if t.truncated || (there[0] - me[0]).hypot(there[1] - me[1]) >= 2.0 {
                    continue;
                }
                let tb = [t.xmin, t.ymin, t.xmax, t.ymax];
                let best = boxes
                    .iter()
                    .filter(|(b, _)| iou(tb, *b) >= 0.5)
                    .map(|(_, s)| *s)
                    .fold(0.0, f64::max);
                robots += 1;
                soft += best;
                found += usize::from(best > THRESHOLD);
            }
        }
    }
    Scores {
        soft: soft / robots.max(1) as f64,
        recall: found as f64 / robots.max(1) as f64,
        precision: 1.0 - wrong as f64 / detections.max(1) as f64,
    }
}

fn main() {
    let root = rig::project_root();
    let base = load_arena(&root.join("arenas/vswarm_9x6.toml")).unwrap();
    let model = load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap();
    let cameras: Vec<RobotCamera> = (1..=10).map(|r| rig::robot_camera(&model, r).1).collect();
    let pool = rig::shared_detector(2);
    let mut args = std::env::args().skip(1);
    let candidates: usize = args.next().map_or(60, |a| a.parse().unwrap());
    let scenes: usize = args.next().map_or(80, |a| a.parse().unwrap());
    let local_only = args.next().is_some_and(|a| a == "local");
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let step = Normal::new(0.0, 0.25).unwrap();
    let mut best: Option<(f64, Candidate)> = None;
    for k in 0..=candidates {
        let c: Candidate = match &best {
            None => current(&base),
            Some(_) if !local_only && k <= candidates / 2 => {
                RANGES.map(|(_, lo, hi)| rng.random_range(lo..hi))
            }
            Some((_, b)) => {
                let mut c = *b;
                for _ in 0..3 {
                    let i = rng.random_range(0..RANGES.len());
                    let (_, lo, hi) = RANGES[i];
                    c[i] = (c[i] + step.sample(&mut rng) * (hi - lo)).clamp(lo, hi);
                }
                c
            }
        };
        let (arena, scene, look) = build(&c, &base, &model);
        let s = score(&arena, &scene, &look, &cameras, &pool, scenes);
        let named: Vec<String> = RANGES
            .iter()
            .zip(&c)
            .map(|((name, _, _), v)| format!("{name} {v:.3}"))
            .collect();
        println!(
            "{k:>3} soft {:.3} recall<2m {:.3} precision {:.3}: {}",
            s.soft,
            s.recall,
            s.precision,
            named.join(", ")
        );
        if best.as_ref().is_none_or(|(b, _)| s.soft > *b) {
            best = Some((s.soft, c));
        }
    }
    let (s, c) = best.unwrap();
    println!("best soft recall {s:.3}: {c:.3?}");
}
