//! One robot's view: the raw fisheye frame ray-cast through its lens, unwarped with its maps, the
//! unwarped frame's instance buffer and ground-truth boxes.

use image::RgbImage;
use parry3d_f64::math::Vector;
use parry3d_f64::query::Ray;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use vswarm_camera::{FrameCamera, RemapPlan, UnwarpMaps};
use vswarm_spec::CameraMount;

use crate::truth::{TruthBox, boxes_from_instances};
use crate::{FloorPose, Instance, Look, Scene};

/// A robot's camera: raw lens, unwarped frame, its unwarp maps and where it sits on the robot.
#[derive(Clone, Debug)]
pub struct RobotCamera {
    pub raw: FrameCamera,
    pub unwarped: FrameCamera,
    pub maps: UnwarpMaps,
    pub mount: CameraMount,
    /// Each raw pixel's viewing direction in the camera frame, row-major; `None` outside the lens.
    directions: Vec<Option<[f64; 3]>>,
    /// The maps' remap of raw frames, worked out once.
    plan: RemapPlan,
}

impl RobotCamera {
    pub fn new(
        raw: FrameCamera,
        unwarped: FrameCamera,
        maps: UnwarpMaps,
        mount: CameraMount,
    ) -> Self {
        let directions = (0..raw.height)
            .flat_map(|v| (0..raw.width).map(move |u| (u, v)))
            .map(|(u, v)| raw.unproject([u as f64, v as f64]).map(|d| [d.x, d.y, d.z]))
            .collect();
        let plan = RemapPlan::new(&maps, raw.width as usize, raw.height as usize);
        Self {
            raw,
            unwarped,
            maps,
            mount,
            directions,
            plan,
        }
    }

    /// The camera's origin and axes (right, down, forward) in the world for a robot pose.
    fn frame(&self, pose: FloorPose) -> (Vector, [Vector; 3]) {
        let m = &self.mount;
        let (s, c) = pose[2].sin_cos();
        let origin = Vector::new(
            pose[0] + c * m.x_m - s * m.y_m,
            pose[1] + s * m.x_m + c * m.y_m,
            m.height_m,
        );
        let (sp, cp) = m.pitch_deg.to_radians().sin_cos();
        let forward = Vector::new(c * cp, s * cp, sp);
        let right = Vector::new(s, -c, 0.0);
        let down = forward.cross(right);
        (origin, [right, down, forward])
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
    let (origin, [right, down, forward]) = camera.frame(robots[viewer]);
    let (w, h) = (camera.raw.width as usize, camera.raw.height as usize);
    let mut raw = RgbImage::new(w as u32, h as u32);
    let mut raw_instances = vec![0u16; w * h];
    let noise = Normal::new(0.0, look.noise_sigma.max(0.0)).expect("finite sigma");
    let mut rng = ChaCha8Rng::seed_from_u64(noise_seed);
    for (i, direction) in camera.directions.iter().enumerate() {
        let mut value = [0.0f64; 3];
        if let Some(d) = direction {
            let dir = (right * d[0] + down * d[1] + forward * d[2]).normalize();
            let ray = Ray::new(origin, dir);
            if let Some(hit) = scene.cast(&ray, robots, Some(viewer)) {
                let shade = look.shading(hit.normal);
                value = hit.colour.map(|c| look.sensor_value(c * shade));
                raw_instances[i] = hit.instance.code();
            }
        }
        let pixel = value.map(|v| (v + noise.sample(&mut rng)).round().clamp(0.0, 255.0) as u8);
        raw.put_pixel((i % w) as u32, (i / w) as u32, image::Rgb(pixel));
    }
    let unwarped = camera.plan.apply(&raw);
    let instances = camera
        .plan
        .apply_nearest(&raw_instances, Instance::Background.code());
    let boxes = boxes_from_instances(&instances, camera.maps.width, camera.maps.height);
    View {
        raw,
        unwarped,
        instances,
        boxes,
    }
}
