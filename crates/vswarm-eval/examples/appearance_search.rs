//! Random search over the scene's appearance (robot, floor and wall colours, exposure, ambient
//! light) for the one the real detector recognises best: recall of fully visible robots within
//! 2 m and overall precision on a few search scenes. The detector was trained on real frames
//! only, so what it recognises is evidence of what the real robots and arena look like.
//!
//! `cargo run --release -p vswarm-eval --example appearance_search -- [CANDIDATES] [SCENES]`
//! prints every candidate's figures and the best one as TOML-ready numbers. Needs the shared
//! models. Search scenes are seeded from 1000 on, apart from `vision-eval`'s default seed 0.

use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vswarm_camera::{FrameCamera, UnwarpMaps};
use vswarm_controller::DetectionConfig;
use vswarm_detector::DetectorPool;
use vswarm_eval::EvalReport;
use vswarm_render::{Look, RobotCamera, RobotColours, Scene, SceneOptions};
use vswarm_spec::{Arena, load_arena, load_calibration, load_robot_model};

#[derive(Clone, Debug)]
struct Candidate {
    colours: RobotColours,
    floor: [f64; 3],
    inner_wall: [f64; 3],
    outer_wall: [f64; 3],
    exposure: f64,
    ambient: f64,
}

fn grey(rng: &mut impl Rng, lo: f64, hi: f64) -> [f64; 3] {
    [rng.random_range(lo..hi); 3]
}

fn colour(rng: &mut impl Rng) -> [f64; 3] {
    [(); 3].map(|_| rng.random_range(0.02..0.9))
}

fn random_candidate(rng: &mut impl Rng) -> Candidate {
    Candidate {
        colours: RobotColours {
            body: grey(rng, 0.5, 0.95),
            sensor_strip: grey(rng, 0.02, 0.2),
            wheel: grey(rng, 0.02, 0.2),
            scaffold: colour(rng),
            pi_board: colour(rng),
            battery: colour(rng),
            camera: grey(rng, 0.02, 0.3),
        },
        floor: grey(rng, 0.08, 0.7),
        inner_wall: grey(rng, 0.1, 0.8),
        outer_wall: grey(rng, 0.03, 0.8),
        exposure: rng.random_range(0.6..1.6),
        ambient: rng.random_range(0.3..0.8),
    }
}

fn current(arena: &Arena) -> Candidate {
    Candidate {
        colours: RobotColours::default(),
        floor: arena.floor.colour,
        inner_wall: arena.inner_wall.as_ref().unwrap().colour,
        outer_wall: arena.outer_wall.as_ref().unwrap().colour,
        exposure: Look::default().exposure,
        ambient: Look::default().ambient,
    }
}

fn score(r: &EvalReport) -> (f64, f64, f64) {
    let near = [&r.bands[0], &r.bands[1]];
    let (found, count) = near.iter().fold((0.0, 0), |(f, c), b| {
        (f + b.recall.unwrap_or(0.0) * b.count as f64, c + b.count)
    });
    let recall_near = found / count.max(1) as f64;
    let precision = r.precision.unwrap_or(0.0);
    (0.5 * recall_near + 0.5 * precision, recall_near, precision)
}

fn main() {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let base_arena = load_arena(&root.join("arenas/vswarm_9x6.toml")).unwrap();
    let model = load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap();
    let cameras: Vec<RobotCamera> = (1..=10)
        .map(|r| {
            let c = load_calibration(&root.join(format!("robot_models/calibration/robot{r}.toml")))
                .unwrap();
            let raw = FrameCamera::new(c.fisheye, 320, 200);
            let unwarped = FrameCamera::new(c.unwarped, 320, 200);
            let maps = UnwarpMaps::from_models(&raw, &unwarped);
            RobotCamera::new(raw, unwarped, maps, model.camera.mount)
        })
        .collect();
    let pool = DetectorPool::load(
        &root.join("../shared/models/thymio_ssd_fpnlite320_unwarped_uint8.tflite"),
        2,
    )
    .unwrap();
    let mut args = std::env::args().skip(1);
    let candidates: usize = args.next().map_or(40, |a| a.parse().unwrap());
    let scenes: usize = args.next().map_or(30, |a| a.parse().unwrap());
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut best: Option<(f64, Candidate)> = None;
    for k in 0..=candidates {
        let c = if k == 0 {
            current(&base_arena)
        } else {
            random_candidate(&mut rng)
        };
        let mut arena = base_arena.clone();
        arena.floor.colour = c.floor;
        arena.inner_wall.as_mut().unwrap().colour = c.inner_wall;
        arena.outer_wall.as_mut().unwrap().colour = c.outer_wall;
        let scene = Scene::new(
            &arena,
            &model,
            &SceneOptions {
                robot_colours: c.colours,
                ..SceneOptions::default()
            },
        );
        let look = Look {
            exposure: c.exposure,
            ambient: c.ambient,
            ..Look::default()
        };
        let report = vswarm_eval::evaluate(
            &arena,
            &scene,
            &cameras,
            &look,
            &pool,
            &DetectionConfig::default(),
            scenes,
            1000,
            |_| {},
        )
        .unwrap();
        let (s, recall_near, precision) = score(&report);
        println!(
            "{k:>3} score {s:.3} recall<=2m {recall_near:.3} precision {precision:.3} feet/frame {:.2} {c:?}",
            report.feet_detections_per_frame
        );
        if best.as_ref().is_none_or(|(b, _)| s > *b) {
            best = Some((s, c));
        }
    }
    let (s, c) = best.unwrap();
    println!("best score {s:.3}: {c:#?}");
}
