//! One robot's view: the raw fisheye frame ray-cast through its lens, unwarped with its maps, the
//! unwarped frame's instance buffer and ground-truth boxes.

use image::RgbImage;
use parry3d_f64::math::Vector;
use parry3d_f64::query::Ray;
use std::sync::OnceLock;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use vswarm_camera::{FrameCamera, RemapPlan, UnwarpMaps};
use vswarm_spec::CameraMount;

use crate::look::LastResponse;
use crate::truth::{TruthBox, boxes_from_instances};
use crate::{FloorPose, FrameObjects, Instance, Look, Scene};

/// A robot's camera: raw lens, unwarped frame, its unwarp maps and where it sits on the robot.
#[derive(Clone, Debug)]
pub struct RobotCamera {
    pub raw: FrameCamera,
    pub unwarped: FrameCamera,
    pub maps: UnwarpMaps,
    pub mount: CameraMount,
    /// The maps' remap of raw frames, worked out once.
    plan: RemapPlan,
    /// Square tiles of the raw frame with the cones that hold their pixels' directions, in the
    /// level frame (the robot's heading along +x, z up): a pose only turns them about z. Grouped
    /// into blocks whose cones hold their tiles' cones.
    blocks: Vec<Block>,
    /// The cone that holds every block's: objects outside it are in no pixel.
    lens: Cone,
}

/// A pixel's index in the frame and its viewing direction in the level frame.
type TilePixel = (u32, [f32; 3]);

/// Side of a raw-frame tile, px.
const TILE_PX: usize = 8;

/// Side of a block of tiles, in tiles.
const BLOCK_TILES: usize = 4;

/// A cone of viewing directions: within `half` of `axis` (level frame), with that angle's cosine
/// and sine.
#[derive(Clone, Copy, Debug)]
struct Cone {
    axis: [f64; 3],
    half: f64,
    cos_half: f64,
    sin_half: f64,
}

impl Cone {
    /// The cone around `axis` of half angle `half` plus a little slack for rounding.
    fn new(axis: [f64; 3], half: f64) -> Self {
        let half = (half + 1e-6).min(std::f64::consts::PI);
        Self {
            axis,
            half,
            cos_half: half.cos(),
            sin_half: half.sin(),
        }
    }

    /// The narrowest cone around the unit vectors' mean direction that holds the cones `parts`
    /// (every direction for none).
    fn around(parts: &[Cone]) -> Self {
        if parts.is_empty() {
            return Cone::new([0.0, 0.0, 1.0], std::f64::consts::PI);
        }
        let sum = parts.iter().fold([0.0; 3], |a, c| {
            [a[0] + c.axis[0], a[1] + c.axis[1], a[2] + c.axis[2]]
        });
        let n = (sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]).sqrt();
        let axis = if n > 1e-9 {
            [sum[0] / n, sum[1] / n, sum[2] / n]
        } else {
            parts[0].axis
        };
        let half = parts
            .iter()
            .map(|c| dot(axis, c.axis).clamp(-1.0, 1.0).acos() + c.half)
            .fold(0.0, f64::max);
        Cone::new(axis, half)
    }

    /// Whether an object seen as `s` may meet a ray of this cone, the cone's axis being `axis`
    /// in the world.
    fn may_meet(&self, s: &SeenSphere, axis: Vector) -> bool {
        // Within the cone widened by the sphere's angular radius: cos(angle) >= cos(half + b).
        let cos_sum = self.cos_half * s.cos_b - self.sin_half * s.sin_b;
        let widened_past_half_turn = self.sin_half * s.cos_b + self.cos_half * s.sin_b < 0.0;
        s.around_eye || widened_past_half_turn || s.towards.dot(axis) >= cos_sum
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A tile of the raw frame: its pixels' directions lie within its cone, so objects outside that
/// cone need no ray test there.
#[derive(Clone, Debug)]
struct Tile {
    cone: Cone,
    /// The tile's pixels inside the lens: index in the frame and unit viewing direction (single
    /// precision, a ten-thousandth of a pixel, so that a frame's directions stay in cache).
    pixels: Vec<TilePixel>,
}

/// Tiles next to each other, so that a frame's objects are culled once for all of them.
#[derive(Clone, Debug)]
struct Block {
    cone: Cone,
    tiles: Vec<Tile>,
}

/// The tiles of the frame with lens directions `directions`, grouped into blocks.
fn blocks_of(directions: &[Option<[f64; 3]>], width: usize, height: usize) -> Vec<Block> {
    let block_px = TILE_PX * BLOCK_TILES;
    let mut blocks = Vec::new();
    for block_top in (0..height).step_by(block_px) {
        for block_left in (0..width).step_by(block_px) {
            let mut tiles = Vec::new();
            for top in (block_top..(block_top + block_px).min(height)).step_by(TILE_PX) {
                for left in (block_left..(block_left + block_px).min(width)).step_by(TILE_PX) {
                    tiles.extend(tile_at(directions, width, height, top, left));
                }
            }
            if !tiles.is_empty() {
                let cones: Vec<Cone> = tiles.iter().map(|t: &Tile| t.cone).collect();
                blocks.push(Block {
                    cone: Cone::around(&cones),
                    tiles,
                });
            }
        }
    }
    blocks
}

/// The tile whose top left pixel is (`left`, `top`), unless none of its pixels is in the lens.
fn tile_at(
    directions: &[Option<[f64; 3]>],
    width: usize,
    height: usize,
    top: usize,
    left: usize,
) -> Option<Tile> {
    let (rows, columns) = (
        top..(top + TILE_PX).min(height),
        left..(left + TILE_PX).min(width),
    );
    let pixels: Vec<TilePixel> = rows
        .flat_map(|v| columns.clone().map(move |u| v * width + u))
        .filter_map(|i| directions[i].map(|d| (i, d)))
        .map(|(i, d)| {
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            (i as u32, d.map(|x| (x / n) as f32))
        })
        .collect();
    let dirs: Vec<[f64; 3]> = pixels.iter().map(|(_, d)| d.map(f64::from)).collect();
    if dirs.is_empty() {
        return None;
    }
    let sum = dirs
        .iter()
        .fold([0.0; 3], |a, d| [a[0] + d[0], a[1] + d[1], a[2] + d[2]]);
    let n = (sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]).sqrt();
    let axis = if n > 1e-9 {
        [sum[0] / n, sum[1] / n, sum[2] / n]
    } else {
        dirs[0]
    };
    let cos_half = dirs
        .iter()
        .map(|d| dot(*d, axis))
        .fold(1.0f64, f64::min)
        .clamp(-1.0, 1.0);
    Some(Tile {
        cone: Cone::new(axis, cos_half.acos()),
        pixels,
    })
}

/// An object's bounding sphere as seen from the camera: its direction and angular radius.
#[derive(Clone, Copy)]
struct SeenSphere {
    index: usize,
    /// Unit vector towards the centre (world frame); unused when `around_eye`.
    towards: Vector,
    sin_b: f64,
    cos_b: f64,
    /// The eye lies inside the sphere: every ray may meet the object.
    around_eye: bool,
}

/// The bounding spheres of `frame`'s objects as seen from `origin`.
fn seen_spheres(frame: &FrameObjects, origin: Vector) -> Vec<SeenSphere> {
    frame
        .spheres()
        .map(|(index, centre, radius)| {
            let to = centre - origin;
            let distance = to.length();
            let around_eye = distance <= radius;
            let sin_b = if around_eye { 1.0 } else { radius / distance };
            SeenSphere {
                index,
                towards: if around_eye { to } else { to / distance },
                sin_b,
                cos_b: (1.0 - sin_b * sin_b).sqrt(),
                around_eye,
            }
        })
        .collect()
}

/// The bounding spheres of `frame`'s objects seen from `origin` that may meet a ray of the lens
/// turned by `heading`, in `frame`'s order.
fn seen_through_lens(
    camera: &RobotCamera,
    frame: &FrameObjects,
    origin: Vector,
    heading: Heading,
) -> Vec<SeenSphere> {
    let axis = heading.turn(camera.lens.axis);
    let mut seen = seen_spheres(frame, origin);
    seen.retain(|s| camera.lens.may_meet(s, axis));
    seen
}

impl Block {
    /// The objects among `seen` that may meet this block's rays, the block's axis being `axis` in
    /// the world, in `seen`'s order.
    fn seen_here(&self, seen: &[SeenSphere], axis: Vector, out: &mut Vec<SeenSphere>) {
        out.clear();
        out.extend(seen.iter().filter(|s| self.cone.may_meet(s, axis)));
    }
}

impl Tile {
    /// Indices of the objects among `seen` that may meet this tile's rays, the tile's axis being
    /// `axis` in the world, in `seen`'s order.
    fn candidates(&self, seen: &[SeenSphere], axis: Vector, out: &mut Vec<usize>) {
        out.clear();
        out.extend(
            seen.iter()
                .filter(|s| self.cone.may_meet(s, axis))
                .map(|s| s.index),
        );
    }
}

/// `pixels` from the noise-free sensor `values` plus Gaussian noise of `sigma` grey levels, read
/// from the noise table at an offset drawn from `noise_seed`, each rounded to its 8-bit level.
fn add_noise(values: &[f32], pixels: &mut [u8], sigma: f64, noise_seed: u64) {
    let noise = noise_table();
    let sigma = sigma.max(0.0) as f32;
    let mut at =
        ChaCha8Rng::seed_from_u64(noise_seed).random::<u32>() as usize & (NOISE_SAMPLES - 1);
    let mut done = 0;
    // In runs that do not wrap around the table, so that the loop vectorises.
    while done < values.len() {
        let run = (values.len() - done).min(NOISE_SAMPLES - at);
        let (p, v, n) = (
            &mut pixels[done..done + run],
            &values[done..done + run],
            &noise[at..at + run],
        );
        for ((p, v), n) in p.iter_mut().zip(v).zip(n) {
            // Adding 2^23 rounds a value in 0..=255 to the nearest integer, which is then the low
            // byte of the float's bits: a rounding that vectorises.
            *p = ((v + n * sigma).clamp(0.0, 255.0) + ROUNDING_BIAS).to_bits() as u8;
        }
        done += run;
        at = 0;
    }
}

/// Standard normal samples for the sensor noise: drawn once, read from a per-frame offset.
fn noise_table() -> &'static [f32] {
    static TABLE: OnceLock<Vec<f32>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut rng = ChaCha8Rng::seed_from_u64(0x006e_015e);
        (0..NOISE_SAMPLES)
            .map(|_| StandardNormal.sample(&mut rng))
            .collect()
    })
}

/// 2^23: the float whose unit in the last place is 1.
const ROUNDING_BIAS: f32 = 8_388_608.0;

/// Noise samples in the table (a power of two).
const NOISE_SAMPLES: usize = 1 << 18;

impl RobotCamera {
    pub fn new(
        raw: FrameCamera,
        unwarped: FrameCamera,
        maps: UnwarpMaps,
        mount: CameraMount,
    ) -> Self {
        let [right, down, forward] = level_axes(&mount);
        let directions: Vec<Option<[f64; 3]>> = (0..raw.height)
            .flat_map(|v| (0..raw.width).map(move |u| (u, v)))
            .map(|(u, v)| {
                raw.unproject([u as f64, v as f64]).map(|d| {
                    let w = right * d.x + down * d.y + forward * d.z;
                    [w.x, w.y, w.z]
                })
            })
            .collect();
        let plan = RemapPlan::new(&maps, raw.width as usize, raw.height as usize);
        let blocks = blocks_of(&directions, raw.width as usize, raw.height as usize);
        let block_cones: Vec<Cone> = blocks.iter().map(|b| b.cone).collect();
        let lens = Cone::around(&block_cones);
        Self {
            raw,
            unwarped,
            maps,
            mount,
            plan,
            blocks,
            lens,
        }
    }

    /// The camera's origin in the world for a robot pose, and the turn from the level frame to
    /// the world.
    fn frame(&self, pose: FloorPose) -> (Vector, Heading) {
        let m = &self.mount;
        let (s, c) = pose[2].sin_cos();
        let origin = Vector::new(
            pose[0] + c * m.x_m - s * m.y_m,
            pose[1] + s * m.x_m + c * m.y_m,
            m.height_m,
        );
        (origin, Heading { sin: s, cos: c })
    }
}

/// The camera's axes (right, down, forward) for a robot heading along +x.
fn level_axes(mount: &CameraMount) -> [Vector; 3] {
    let (sp, cp) = mount.pitch_deg.to_radians().sin_cos();
    let forward = Vector::new(cp, 0.0, sp);
    let right = Vector::new(0.0, -1.0, 0.0);
    [right, forward.cross(right), forward]
}

/// A robot's heading as the turn about z from the level frame to the world.
#[derive(Clone, Copy, Debug)]
struct Heading {
    sin: f64,
    cos: f64,
}

impl Heading {
    fn turn(self, d: [f64; 3]) -> Vector {
        Vector::new(
            self.cos * d[0] - self.sin * d[1],
            self.sin * d[0] + self.cos * d[1],
            d[2],
        )
    }

    /// [`turn`](Self::turn) of a tile pixel's direction.
    fn turn_pixel(self, d: [f32; 3]) -> Vector {
        self.turn(d.map(f64::from))
    }
}

/// What a robot's camera recorded, and the truth about it.
pub struct View {
    pub raw: RgbImage,
    pub unwarped: RgbImage,
    /// Instance codes of the unwarped frame, row-major.
    pub instances: Vec<u16>,
    /// Visible boxes in the unwarped frame of every robot and distractor.
    pub boxes: Vec<TruthBox>,
}

/// Renders the view of robot `viewer` among `robots` (the viewer's own body is not drawn).
/// `noise_seed` seeds the sensor noise, so that the same inputs give the same frame.
pub fn render_view(
    scene: &Scene,
    robots: &[FloorPose],
    viewer: usize,
    camera: &RobotCamera,
    look: &Look,
    noise_seed: u64,
) -> View {
    let (raw, raw_instances) = render_raw(scene, robots, viewer, camera, look, noise_seed);
    finish_view(camera, look, raw, &raw_instances)
}

/// The view of a rendered raw frame: motion blur, unwarped frame, its instance buffer and boxes.
fn finish_view(
    camera: &RobotCamera,
    look: &Look,
    mut raw: RgbImage,
    raw_instances: &[u16],
) -> View {
    crate::look::gaussian_blur(&mut raw, look.blur_sigma_px);
    crate::look::motion_blur(&mut raw, look.motion_blur_px);
    let unwarped = camera.plan.apply(&raw);
    let instances = camera
        .plan
        .apply_nearest(raw_instances, Instance::Background.code());
    let boxes = boxes_from_instances(&instances, camera.maps.width, camera.maps.height);
    View {
        raw,
        unwarped,
        instances,
        boxes,
    }
}

/// A view with, per object, the raw-frame pixels it covers as seen and as it would be with
/// nothing in front of it, for labels' visible fractions.
pub struct LabelledView {
    pub view: View,
    /// Instance codes of the raw frame, row-major, and its visible boxes.
    pub raw_instances: Vec<u16>,
    pub raw_boxes: Vec<TruthBox>,
    /// (instance code, visible raw pixels, unoccluded raw pixels), by code.
    pub coverage: Vec<(u16, usize, usize)>,
}

/// [`render_view`] plus each object's coverage of the raw frame with and without occlusion by
/// other objects, the walls and the room.
pub fn render_labelled_view(
    scene: &Scene,
    robots: &[FloorPose],
    viewer: usize,
    camera: &RobotCamera,
    look: &Look,
    noise_seed: u64,
) -> LabelledView {
    let (raw, raw_instances) = render_raw(scene, robots, viewer, camera, look, noise_seed);
    let mut coverage: std::collections::BTreeMap<u16, (usize, usize)> = Default::default();
    for &code in raw_instances.iter().filter(|&&c| c != 0) {
        coverage.entry(code).or_default().0 += 1;
    }
    let (origin, heading) = camera.frame(robots[viewer]);
    let frame = scene.place(robots, Some(viewer));
    let seen = seen_through_lens(camera, &frame, origin, heading);
    let (mut block_seen, mut candidates, mut along) = (Vec::new(), Vec::new(), Vec::new());
    for block in &camera.blocks {
        block.seen_here(&seen, heading.turn(block.cone.axis), &mut block_seen);
        if block_seen.is_empty() {
            continue;
        }
        for tile in &block.tiles {
            tile.candidates(&block_seen, heading.turn(tile.cone.axis), &mut candidates);
            if candidates.is_empty() {
                continue;
            }
            for &(_, d) in &tile.pixels {
                let ray = Ray::new(origin, heading.turn_pixel(d));
                scene.instances_along(&ray, &frame, &candidates, &mut along);
                for &code in &along {
                    coverage.entry(code).or_default().1 += 1;
                }
            }
        }
    }
    let raw_boxes = boxes_from_instances(
        &raw_instances,
        camera.raw.width as usize,
        camera.raw.height as usize,
    );
    let view = finish_view(camera, look, raw, &raw_instances);
    LabelledView {
        view,
        raw_instances,
        raw_boxes,
        coverage: coverage
            .into_iter()
            .map(|(code, (seen, whole))| (code, seen, whole))
            .collect(),
    }
}

/// The raw frame and its instance buffer, ray-cast tile by tile: each tile tests only the
/// objects whose bounding spheres meet its cone of rays.
fn render_raw(
    scene: &Scene,
    robots: &[FloorPose],
    viewer: usize,
    camera: &RobotCamera,
    look: &Look,
    noise_seed: u64,
) -> (RgbImage, Vec<u16>) {
    let (origin, heading) = camera.frame(robots[viewer]);
    let (w, h) = (camera.raw.width as usize, camera.raw.height as usize);
    let mut pixels = vec![0u8; w * h * 3];
    let mut raw_instances = vec![0u16; w * h];
    let frame = scene.place_seen_from(robots, Some(viewer), origin);
    let seen = seen_through_lens(camera, &frame, origin, heading);
    let response = look.sensor_response();
    let light = look.light_unit();
    let floor_shade = Look::shading_towards(light, look.ambient, [0.0, 0.0, 1.0]);
    // Each block's pixels: index, noise-free sensor values and instance code.
    let shade_block = |block: &Block| -> Vec<(u32, [f32; 3], u16)> {
        let (mut block_seen, mut candidates) = (Vec::new(), Vec::new());
        block.seen_here(&seen, heading.turn(block.cone.axis), &mut block_seen);
        // Flat surfaces repeat their colour and shade from pixel to pixel: respond once.
        let mut last = LastResponse::default();
        let mut shaded = Vec::with_capacity(block.tiles.iter().map(|t| t.pixels.len()).sum());
        for tile in &block.tiles {
            tile.candidates(&block_seen, heading.turn(tile.cone.axis), &mut candidates);
            for &(i, d) in &tile.pixels {
                let ray = Ray::new(origin, heading.turn_pixel(d));
                if let Some((colour, tint)) = scene.open_floor(&ray, &candidates) {
                    let shade = tint * floor_shade;
                    shaded.push((i, response.values(&mut last, colour, shade), 0));
                    continue;
                }
                let (colour, shade, code) = match scene.cast_among(&ray, &frame, &candidates) {
                    Some(hit) => {
                        let shade = Look::shading_towards(light, look.ambient, hit.normal);
                        (hit.colour, hit.tint * shade, hit.instance.code())
                    }
                    None => ([0.0; 3], 0.0, 0),
                };
                shaded.push((i, response.values(&mut last, colour, shade), code));
            }
        }
        shaded
    };
    let shaded: Vec<Vec<(u32, [f32; 3], u16)>> =
        camera.blocks.par_iter().map(shade_block).collect();
    // Noise-free sensor values, channel by channel; black outside the lens.
    let mut values = vec![0f32; w * h * 3];
    for (i, value, code) in shaded.into_iter().flatten() {
        let i = i as usize;
        values[3 * i..3 * i + 3].copy_from_slice(&value);
        raw_instances[i] = code;
    }
    add_noise(&values, &mut pixels, look.noise_sigma, noise_seed);
    let raw = RgbImage::from_raw(w as u32, h as u32, pixels).expect("buffer fits the frame");
    (raw, raw_instances)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SceneOptions;
    use std::path::Path;
    use vswarm_spec::{load_arena, load_calibration, load_robot_model};

    #[test]
    fn culling_by_tiles_loses_no_hit() {
        let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
        let arena = load_arena(&root.join("arenas/vswarm_9x6.toml")).unwrap();
        let model = load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap();
        let k = load_calibration(&root.join("robot_models/calibration/robot3.toml")).unwrap();
        let raw = FrameCamera::new(k.fisheye, 320, 200);
        let unwarped = FrameCamera::new(k.unwarped, 320, 200);
        let maps = UnwarpMaps::from_models(&raw, &unwarped);
        let camera = RobotCamera::new(raw, unwarped, maps, model.camera.mount);
        let scene = Scene::new(&arena, &model, &SceneOptions::default());
        // The viewer near a corner looking along the wall, robots near and far, one touching.
        let robots = [
            [0.3, 0.4, 0.3],
            [0.45, 0.5, 2.0],
            [1.2, 0.9, -1.0],
            [2.5, 1.5, 0.5],
            [0.5, 1.6, 1.2],
            [6.0, 2.0, 0.0],
        ];
        let (_, instances) = render_raw(&scene, &robots, 0, &camera, &Look::default(), 0);
        let (origin, heading) = camera.frame(robots[0]);
        let (mut robot_pixels, mut feet_pixels) = (0, 0);
        for &(i, d) in camera
            .blocks
            .iter()
            .flat_map(|b| &b.tiles)
            .flat_map(|t| &t.pixels)
        {
            let dir = heading.turn_pixel(d);
            let every = scene
                .cast(&Ray::new(origin, dir), &robots, Some(0))
                .map_or(0, |hit| hit.instance.code());
            assert_eq!(instances[i as usize], every, "pixel {i}");
            robot_pixels += usize::from(every != 0 && every < 0x8000);
            feet_pixels += usize::from(every >= 0x8000);
        }
        assert!(robot_pixels > 500, "{robot_pixels} robot pixels");
        // People beyond the outer wall, culled to their part above its top, still show.
        assert!(feet_pixels > 50, "{feet_pixels} feet pixels");
    }

    /// A crowd of 300 robots in the 60 x 40 m arena, culled by blocks and then by tiles, and
    /// shaded block by block on one thread or two.
    #[test]
    fn a_crowd_culled_by_blocks_loses_no_hit_and_renders_the_same_on_any_thread_count() {
        let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
        let arena = load_arena(&root.join("arenas/vswarm_60x40.toml")).unwrap();
        let model = load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap();
        let k = load_calibration(&root.join("robot_models/calibration/robot5.toml")).unwrap();
        let raw = FrameCamera::new(k.fisheye, 320, 200);
        let unwarped = FrameCamera::new(k.unwarped, 320, 200);
        let maps = UnwarpMaps::from_models(&raw, &unwarped);
        let camera = RobotCamera::new(raw, unwarped, maps, model.camera.mount);
        let scene = Scene::new(&arena, &model, &SceneOptions::default());
        let robots: Vec<FloorPose> = (0..300)
            .map(|i| {
                [
                    25.0 + 0.6 * (i % 20) as f64,
                    15.0 + 0.5 * (i / 20) as f64,
                    0.37 * i as f64,
                ]
            })
            .collect();
        let viewer = 150;
        let (_, instances) = render_raw(&scene, &robots, viewer, &camera, &Look::default(), 0);
        let (origin, heading) = camera.frame(robots[viewer]);
        let mut robot_pixels = 0;
        let pixels = camera
            .blocks
            .iter()
            .flat_map(|b| &b.tiles)
            .flat_map(|t| &t.pixels);
        for &(i, d) in pixels.step_by(5) {
            let every = scene
                .cast(
                    &Ray::new(origin, heading.turn_pixel(d)),
                    &robots,
                    Some(viewer),
                )
                .map_or(0, |hit| hit.instance.code());
            assert_eq!(instances[i as usize], every, "pixel {i}");
            robot_pixels += usize::from(every != 0 && every < 0x8000);
        }
        assert!(robot_pixels > 500, "{robot_pixels} robot pixels");
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let view =
                pool.install(|| render_view(&scene, &robots, viewer, &camera, &Look::default(), 3));
            (
                view.raw.into_raw(),
                view.unwarped.into_raw(),
                view.instances,
            )
        };
        assert!(on(1) == on(2), "one thread and two differ");
    }
}
