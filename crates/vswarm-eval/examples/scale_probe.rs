//! Is the real detector's miss of robots 1-2 m away a matter of their look or of their size?
//!
//! Renders a robot straight ahead at 0.6 m (which the detector finds), then shrinks that very
//! robot's pixels (its instance mask, area-averaged) to the size it would have at 0.8-3 m and
//! pastes it onto the same view without it, standing on the floor where it would stand. A robot
//! rendered at that distance is scored beside it. If the shrunk near robot is missed as well, no
//! change of look that keeps the near robot recognised can make the far one found: the detector
//! does not find robots that small.
//!
//! `cargo run --release -p vswarm-eval --example scale_probe -- [CASES]` prints, per distance, the
//! mean best robot-class score (IoU >= 0.5) and the share above the onboard threshold for the
//! shrunk and the rendered robot. Needs the shared models.

use image::{GrayImage, Luma, RgbImage, imageops};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vswarm_detector::DetectorPool;
use vswarm_eval::iou;
use vswarm_render::{Instance, Look, Scene, SceneOptions, View, render_view};
use vswarm_spec::{Projection, load_arena, load_robot_model};

mod rig;

const NEAR_M: f64 = 0.6;
const DISTANCES_M: [f64; 7] = [0.6, 0.8, 1.0, 1.25, 1.5, 2.0, 3.0];
const THRESHOLD: f64 = 0.32;

/// The robot's box in `view` (x0, y0, x1, y1, exclusive ends), if it shows.
fn truth_box(view: &View, robot: usize) -> Option<[u32; 4]> {
    let b = view
        .boxes
        .iter()
        .find(|b| b.instance == Instance::Robot(robot) && !b.truncated)?;
    Some([b.xmin, b.ymin, b.xmax, b.ymax].map(|v| v as u32))
}

/// The best robot-class score among `pool`'s raw detections on `frame` with IoU >= 0.5 to `b`.
fn best_score(pool: &DetectorPool, frame: &RgbImage, b: [f64; 4]) -> f64 {
    let raw = pool.detect_all(&[frame]).expect("the shared model runs");
    let (w, h) = (f64::from(frame.width()), f64::from(frame.height()));
    raw[0]
        .iter()
        .filter(|d| d.class == 0)
        .filter(|d| iou([d.xmin * w, d.ymin * h, d.xmax * w, d.ymax * h], b) >= 0.5)
        .map(|d| d.score)
        .fold(0.0, f64::max)
}

fn main() {
    let root = rig::project_root();
    let arena = load_arena(&root.join("arenas/vswarm_9x6.toml")).unwrap();
    let model = load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap();
    let (k, camera) = rig::robot_camera(&model, 1);
    let pool = rig::shared_detector(1);
    let cases: usize = std::env::args().nth(1).map_or(30, |a| a.parse().unwrap());
    let look = Look::default();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    // Per distance: (shrunk score sum, shrunk found, rendered score sum, rendered found, cases).
    let mut tally = [(0.0, 0, 0.0, 0, 0); DISTANCES_M.len()];
    let mount = model.camera.mount;
    let mut done = 0;
    while done < cases {
        let scene = Scene::new(
            &arena,
            &model,
            &SceneOptions {
                seed: rng.random(),
                ..SceneOptions::default()
            },
        );
        let me = [
            rng.random_range(3.0..6.0),
            rng.random_range(2.0..4.0),
            rng.random_range(-3.1..3.1),
        ];
        let (s, c) = f64::sin_cos(me[2]);
        let ahead = |d: f64| {
            let along = mount.x_m + d;
            [me[0] + c * along, me[1] + s * along, rng_heading(done)]
        };
        let noise = rng.random::<u64>();
        let near = render_view(&scene, &[me, ahead(NEAR_M)], 0, &camera, &look, noise);
        let empty = render_view(&scene, &[me], 0, &camera, &look, noise);
        let Some([x0, y0, x1, y1]) = truth_box(&near, 1) else {
            continue;
        };
        let (w, h) = (x1 - x0, y1 - y0);
        let crop = imageops::crop_imm(&near.unwarped, x0, y0, w, h).to_image();
        let code = Instance::Robot(1).code();
        let width = near.unwarped.width();
        let mask = GrayImage::from_fn(w, h, |x, y| {
            let i = ((y0 + y) * width + x0 + x) as usize;
            Luma([if near.instances[i] == code { 255 } else { 0 }])
        });
        // Where the robot's foot and centre are at 0.6 m, in the cylindrical unwarped frame.
        let Projection::Cylindrical { cy, .. } = k.unwarped else {
            panic!("the unwarped frame is cylindrical");
        };
        let centre_x = 0.5 * f64::from(x0 + x1);
        for (t, &d) in tally.iter_mut().zip(&DISTANCES_M) {
            let scale = NEAR_M / d;
            let (sw, sh) = (
                ((f64::from(w) * scale).round() as u32).max(1),
                ((f64::from(h) * scale).round() as u32).max(1),
            );
            let small = imageops::resize(&crop, sw, sh, imageops::FilterType::Triangle);
            let alpha = imageops::resize(&mask, sw, sh, imageops::FilterType::Triangle);
            let foot = f64::from(y1) - cy;
            let bottom = cy + foot * scale;
            let (left, top) = (
                (centre_x - 0.5 * f64::from(sw)).round() as i64,
                (bottom - f64::from(sh)).round() as i64,
            );
            let mut pasted = empty.unwarped.clone();
            for y in 0..sh {
                for x in 0..sw {
                    let (px, py) = (left + i64::from(x), top + i64::from(y));
                    if px < 0 || py < 0 || px >= i64::from(width) || py >= 200 {
                        continue;
                    }
                    let a = f64::from(alpha.get_pixel(x, y).0[0]) / 255.0;
                    let (under, over) = (
                        pasted.get_pixel(px as u32, py as u32).0,
                        small.get_pixel(x, y).0,
                    );
                    let mixed = [0, 1, 2]
                        .map(|c| (a * f64::from(over[c]) + (1.0 - a) * f64::from(under[c])) as u8);
                    pasted.put_pixel(px as u32, py as u32, image::Rgb(mixed));
                }
            }
            let pasted_box = [
                left as f64,
                top as f64,
                (left + i64::from(sw)) as f64,
                (top + i64::from(sh)) as f64,
            ];
            let shrunk = best_score(&pool, &pasted, pasted_box);
            let far = render_view(&scene, &[me, ahead(d)], 0, &camera, &look, noise);
            let rendered = truth_box(&far, 1)
                .map_or(0.0, |b| best_score(&pool, &far.unwarped, b.map(f64::from)));
            t.0 += shrunk;
            t.1 += usize::from(shrunk > THRESHOLD);
            t.2 += rendered;
            t.3 += usize::from(rendered > THRESHOLD);
            t.4 += 1;
        }
        done += 1;
    }
    println!("distance  shrunk: mean score, found | rendered: mean score, found   ({cases} cases)");
    for (t, d) in tally.iter().zip(DISTANCES_M) {
        let n = t.4.max(1) as f64;
        println!(
            "{d:5.2} m   {:.3}  {:.2}   |   {:.3}  {:.2}",
            t.0 / n,
            t.1 as f64 / n,
            t.2 / n,
            t.3 as f64 / n
        );
    }
}

/// The seen robot's heading in case `k`: round the compass, so that every side shows.
fn rng_heading(k: usize) -> f64 {
    k as f64 * 2.399_963
}
