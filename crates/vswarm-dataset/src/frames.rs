//! One dataset frame: its randomised scene and appearance (drawn from the frame's own random
//! stream, so any frame can be made alone), rendered, and labelled from the renderer's truth.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use vswarm_render::{
    FloorPose, Instance, LabelledView, Look, RobotCamera, Scene, SceneOptions, TruthBox,
    render_labelled_view,
};
use vswarm_spec::{Arena, RobotModel};

use crate::spec::{DatasetSpec, Range, Variant};

vswarm_spec::named_enum! {
    /// The dataset split a scene belongs to.
    pub enum Split {
        /// The training split.
        Train = "train",
        /// The validation split.
        Val = "val",
        /// The test split.
        Test = "test",
    }
}

/// The detector's classes, in its label order.
pub const CLASSES: [&str; 2] = ["thymio", "feet"];

/// One labelled object of an image.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectLabel {
    /// Index into [`CLASSES`].
    pub class: u32,
    /// Which robot (index in the scene) or person it is.
    pub instance: u16,
    /// Tight box around the visible pixels: x, y (top left), width, height, px.
    pub bbox: [f64; 4],
    /// Visible pixels in this image.
    pub pixels: usize,
    /// Touches the image's border, so it may continue outside.
    pub truncated: bool,
    /// Visible share of what the object would cover with nothing in front of it.
    pub visible_fraction: f64,
    /// Too small to learn from (narrower or shorter than the spec's `min_box_px`).
    pub ignore: bool,
    /// Distance from the camera, m (robots only).
    pub distance_m: Option<f64>,
}

/// The labels of one image.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImageLabels {
    /// Path under `images/`.
    pub file: String,
    pub variant: Variant,
    pub width: u32,
    pub height: u32,
    pub objects: Vec<ObjectLabel>,
}

/// The labels of one scene: its images (one per variant) and what made it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameRecord {
    pub scene: u64,
    pub split: Split,
    /// 1-based number of the robot whose camera looks.
    pub camera_robot: u32,
    /// The appearance drawn for the scene, for studies of what the detector is sensitive to.
    pub appearance: DrawnAppearance,
    pub images: Vec<ImageLabels>,
}

/// The values drawn from a spec's appearance ranges for one scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DrawnAppearance {
    pub exposure: f64,
    pub ambient: f64,
    pub noise_sigma: f64,
    pub motion_blur_px: f64,
    pub blur_sigma_px: f64,
    pub light_direction: [f64; 3],
    pub floor_colour: [f64; 3],
    pub floor_tile_m: f64,
    pub floor_joint_shade: f64,
    pub wall_grain: f64,
    pub people: usize,
}

/// Everything drawn for one frame.
#[derive(Clone, Debug)]
pub struct FramePlan {
    pub scene: u64,
    pub split: Split,
    /// Index into the camera list.
    pub camera: usize,
    pub robots: Vec<FloorPose>,
    pub arena: Arena,
    pub options: SceneOptions,
    pub look: Look,
    pub noise_seed: u64,
}

fn draw(rng: &mut ChaCha8Rng, r: Range) -> f64 {
    if r[1] > r[0] {
        rng.random_range(r[0]..=r[1])
    } else {
        r[0]
    }
}

/// Closest allowed centre distance between two robots, and between a robot and the floor's
/// border, m.
const MIN_SPACING_M: f64 = 0.17;
const WALL_CLEARANCE_M: f64 = 0.09;

/// The plan of scene `scene`: its split, camera, robots, colours, people and look, from the
/// scene's own random stream of the spec's seed. `cameras` lists the usable camera indices.
pub fn plan_frame(spec: &DatasetSpec, arena: &Arena, cameras: &[usize], scene: u64) -> FramePlan {
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    rng.set_stream(scene);
    let u: f64 = rng.random();
    let split = if u < spec.split[0] {
        Split::Train
    } else if u < spec.split[0] + spec.split[1] {
        Split::Val
    } else {
        Split::Test
    };
    let camera = cameras[rng.random_range(0..cameras.len())];
    let (w, d) = (arena.floor.width_m, arena.floor.depth_m);
    let s = &spec.scene;
    let viewer = [
        rng.random_range(WALL_CLEARANCE_M..w - WALL_CLEARANCE_M),
        rng.random_range(WALL_CLEARANCE_M..d - WALL_CLEARANCE_M),
        rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
    ];
    let mut robots = vec![viewer];
    let others = rng.random_range(s.robots[0]..=s.robots[1]);
    let (ln_lo, ln_hi) = (s.distance_m[0].ln(), s.distance_m[1].ln());
    for _ in 0..others {
        for _attempt in 0..50 {
            let distance = (ln_lo + rng.random::<f64>() * (ln_hi - ln_lo)).exp();
            let bearing = viewer[2]
                + if s.bearing_deg > 0.0 {
                    rng.random_range(-s.bearing_deg..=s.bearing_deg)
                        .to_radians()
                } else {
                    0.0
                };
            let (x, y) = (
                viewer[0] + distance * bearing.cos(),
                viewer[1] + distance * bearing.sin(),
            );
            let inside = x > WALL_CLEARANCE_M
                && y > WALL_CLEARANCE_M
                && x < w - WALL_CLEARANCE_M
                && y < d - WALL_CLEARANCE_M;
            let clear = robots
                .iter()
                .all(|r| (r[0] - x).hypot(r[1] - y) >= MIN_SPACING_M);
            if inside && clear {
                robots.push([
                    x,
                    y,
                    rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
                ]);
                break;
            }
        }
    }
    let a = &spec.appearance;
    let mut arena = arena.clone();
    let shade = |c: &mut [f64; 3], range: Range, rng: &mut ChaCha8Rng| {
        let f = draw(rng, range);
        for x in c.iter_mut() {
            let jitter = 1.0 + rng.random_range(-1.0..=1.0) * a.colour_jitter;
            *x = (*x * f * jitter).clamp(0.0, 1.0);
        }
    };
    shade(&mut arena.floor.colour, a.floor_shade, &mut rng);
    for wall in [arena.inner_wall.as_mut(), arena.outer_wall.as_mut()]
        .into_iter()
        .flatten()
    {
        shade(&mut wall.colour, a.wall_shade, &mut rng);
    }
    let options = SceneOptions {
        people: rng.random_range(s.people[0]..=s.people[1]) as usize,
        seed: rng.random(),
        floor_tile_m: draw(&mut rng, a.floor_tile_m),
        floor_joint_shade: draw(&mut rng, a.floor_joint_shade),
        wall_grain: draw(&mut rng, a.wall_grain),
        ..SceneOptions::default()
    };
    let elevation = draw(&mut rng, a.light_elevation_deg).to_radians();
    let azimuth = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let look = Look {
        light_direction: [
            elevation.cos() * azimuth.cos(),
            elevation.cos() * azimuth.sin(),
            elevation.sin(),
        ],
        ambient: draw(&mut rng, a.ambient),
        exposure: draw(&mut rng, a.exposure),
        noise_sigma: draw(&mut rng, a.noise_sigma),
        motion_blur_px: draw(&mut rng, a.motion_blur_px),
        ..Look::default()
    };
    // Drawn after the noise seed, which came next before there was a blur, so that the other
    // draws of a spec without it are the same as they were.
    let noise_seed = rng.random();
    let look = Look {
        blur_sigma_px: draw(&mut rng, a.blur_sigma_px),
        ..look
    };
    FramePlan {
        scene,
        split,
        camera,
        robots,
        arena,
        options,
        look,
        noise_seed,
    }
}

/// A rendered frame: its images by variant and their labels.
pub struct RenderedFrame {
    pub record: FrameRecord,
    pub images: Vec<image::RgbImage>,
}

/// Renders `plan` through `camera` and labels its images.
pub fn render_frame(
    spec: &DatasetSpec,
    plan: &FramePlan,
    model: &RobotModel,
    camera: &RobotCamera,
    camera_robot: u32,
) -> RenderedFrame {
    let scene = Scene::new(&plan.arena, model, &plan.options);
    let labelled =
        render_labelled_view(&scene, &plan.robots, 0, camera, &plan.look, plan.noise_seed);
    let mut images = Vec::new();
    let mut labels = Vec::new();
    for &variant in &spec.variants {
        let (image, boxes) = match variant {
            Variant::Unwarped => (labelled.view.unwarped.clone(), &labelled.view.boxes),
            Variant::Raw => (labelled.view.raw.clone(), &labelled.raw_boxes),
        };
        labels.push(ImageLabels {
            file: format!(
                "{}/{:06}_{}.png",
                plan.split.name(),
                plan.scene,
                variant.name()
            ),
            variant,
            width: image.width(),
            height: image.height(),
            objects: boxes
                .iter()
                .map(|b| object_label(spec, plan, &labelled, b))
                .collect(),
        });
        images.push(image);
    }
    let (look, options) = (&plan.look, &plan.options);
    RenderedFrame {
        record: FrameRecord {
            scene: plan.scene,
            split: plan.split,
            camera_robot,
            appearance: DrawnAppearance {
                exposure: look.exposure,
                ambient: look.ambient,
                noise_sigma: look.noise_sigma,
                motion_blur_px: look.motion_blur_px,
                blur_sigma_px: look.blur_sigma_px,
                light_direction: look.light_direction,
                floor_colour: plan.arena.floor.colour,
                floor_tile_m: options.floor_tile_m,
                floor_joint_shade: options.floor_joint_shade,
                wall_grain: options.wall_grain,
                people: options.people,
            },
            images: labels,
        },
        images,
    }
}

fn object_label(
    spec: &DatasetSpec,
    plan: &FramePlan,
    labelled: &LabelledView,
    b: &TruthBox,
) -> ObjectLabel {
    let code = b.instance.code();
    let visible_fraction = labelled
        .coverage
        .iter()
        .find(|(c, _, _)| *c == code)
        .map_or(1.0, |&(_, seen, whole)| {
            if whole == 0 {
                1.0
            } else {
                (seen as f64 / whole as f64).min(1.0)
            }
        });
    let (class, instance, distance_m) = match b.instance {
        Instance::Robot(r) => {
            let (c, o) = (plan.robots[0], plan.robots[r]);
            (0, r as u16, Some((o[0] - c[0]).hypot(o[1] - c[1])))
        }
        Instance::Feet(k) => (1, k as u16, None),
        Instance::Background => (u32::MAX, 0, None),
    };
    let (w, h) = (b.xmax - b.xmin, b.ymax - b.ymin);
    ObjectLabel {
        class,
        instance,
        bbox: [b.xmin, b.ymin, w, h],
        pixels: b.pixels,
        truncated: b.truncated,
        visible_fraction,
        ignore: w < spec.min_box_px || h < spec.min_box_px,
        distance_m,
    }
}
