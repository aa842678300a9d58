//! Where the real detector puts its box on a robot in full view within 2 m, relative to the
//! renderer's exact visible box: the mean offsets of its top and bottom edges in robot heights and
//! of its left and right edges in robot widths, for boxes that find the robot (IoU >= 0.5) and
//! for those that miss it but lie on it (IoU 0.1-0.5, a false positive and a miss at once); and
//! how those robots and the ones found spread over finer distance bins.
//!
//! `cargo run --release -p vswarm-eval --example box_offsets -- [SCENES] [ROBOT_MODEL]` renders
//! `vision-eval`'s random scenes (seed 0) through robot 1's camera. Needs the shared models.

use std::path::PathBuf;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vswarm_eval::{FULL_VIEW_FRACTION, IOU_THRESHOLD, NEAR_M, ON_ROBOT_IOU, iou, random_scene};
use vswarm_render::{Instance, Look, Scene, SceneOptions, render_labelled_view};
use vswarm_spec::{load_arena, load_robot_model};

mod rig;

const THRESHOLD: f64 = 0.32;
/// Upper edges of the distance bins within [`NEAR_M`], m.
const BINS_M: [f64; 6] = [0.3, 0.45, 0.6, 0.8, 1.0, 2.0];

/// Sums of one class of boxes' edge offsets and IoU.
#[derive(Default)]
struct Offsets {
    top: f64,
    bottom: f64,
    left: f64,
    right: f64,
    iou: f64,
    distance: f64,
    count: usize,
}

impl Offsets {
    fn add(&mut self, detected: [f64; 4], truth: [f64; 4], distance: f64) {
        let (w, h) = (truth[2] - truth[0], truth[3] - truth[1]);
        self.top += (detected[1] - truth[1]) / h;
        self.bottom += (detected[3] - truth[3]) / h;
        self.left += (detected[0] - truth[0]) / w;
        self.right += (detected[2] - truth[2]) / w;
        self.iou += iou(detected, truth);
        self.distance += distance;
        self.count += 1;
    }

    fn print(&self, label: &str) {
        let n = self.count.max(1) as f64;
        println!(
            "{label:<22} {:>5}  top {:+.3}  bottom {:+.3}  left {:+.3}  right {:+.3}  IoU {:.3}  at {:.2} m",
            self.count,
            self.top / n,
            self.bottom / n,
            self.left / n,
            self.right / n,
            self.iou / n,
            self.distance / n
        );
    }
}

fn main() {
    let root = rig::project_root();
    let mut args = std::env::args().skip(1);
    let scenes: usize = args
        .next()
        .map_or(300, |a| a.parse().expect("SCENES: a count"));
    let robot_model = args
        .next()
        .map_or(root.join("robot_models/thymio2.toml"), PathBuf::from);
    let arena = load_arena(&root.join("arenas/vswarm_9x6.toml")).unwrap();
    let model = load_robot_model(&robot_model).unwrap();
    let (_, camera) = rig::robot_camera(&model, 1);
    let pool = rig::shared_detector(1);
    let scene = Scene::new(&arena, &model, &SceneOptions::default());
    let look = Look::default();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let (mut found, mut on_it, mut missed) = (Offsets::default(), Offsets::default(), 0);
    // Per bin: (robots, found).
    let mut bins = [(0usize, 0usize); BINS_M.len()];
    for _ in 0..scenes {
        let others = rng.random_range(1..=9);
        let layout = random_scene(&arena, others, &mut rng);
        let labelled =
            render_labelled_view(&scene, &layout.robots, 0, &camera, &look, rng.random());
        let raw = pool.detect_all(&[&labelled.view.unwarped]).unwrap();
        let detected: Vec<[f64; 4]> = raw[0]
            .iter()
            .filter(|d| d.class == 0 && d.score > THRESHOLD)
            .map(|d| {
                [
                    d.xmin * 320.0,
                    d.ymin * 200.0,
                    d.xmax * 320.0,
                    d.ymax * 200.0,
                ]
            })
            .collect();
        let me = layout.robots[0];
        for b in &labelled.view.boxes {
            let Instance::Robot(r) = b.instance else {
                continue;
            };
            let shown = labelled
                .coverage
                .iter()
                .find(|c| c.0 == b.instance.code())
                .is_some_and(|c| c.1 as f64 >= FULL_VIEW_FRACTION * c.2 as f64);
            let distance = (layout.robots[r][0] - me[0]).hypot(layout.robots[r][1] - me[1]);
            if b.truncated || !shown || distance >= NEAR_M {
                continue;
            }
            let truth = [b.xmin, b.ymin, b.xmax, b.ymax];
            let best = detected
                .iter()
                .copied()
                .max_by(|a, b| iou(*a, truth).total_cmp(&iou(*b, truth)));
            let bin = &mut bins[BINS_M.iter().position(|&to| distance < to).unwrap_or(0)];
            bin.0 += 1;
            match best.map(|d| (d, iou(d, truth))) {
                Some((d, v)) if v >= IOU_THRESHOLD => {
                    bin.1 += 1;
                    found.add(d, truth, distance);
                }
                Some((d, v)) if v >= ON_ROBOT_IOU => on_it.add(d, truth, distance),
                _ => missed += 1,
            }
        }
    }
    println!("robots in full view within {NEAR_M} m, {scenes} scenes, edge offsets in box sizes:");
    found.print("found (IoU >= 0.5)");
    on_it.print("on it (IoU 0.1-0.5)");
    println!("{:<22} {missed:>5}", "no box on it");
    let all: usize = bins.iter().map(|b| b.0).sum();
    println!("distance    share of the robots   found");
    let mut from = 0.0;
    for (&to, &(n, f)) in BINS_M.iter().zip(&bins) {
        println!(
            "{from:.2}-{to:.2} m   {:>6.3} ({n:>4})      {:.3}",
            n as f64 / all.max(1) as f64,
            f as f64 / n.max(1) as f64
        );
        from = to;
    }
}
