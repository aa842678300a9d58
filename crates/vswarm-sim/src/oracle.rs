//! The oracle vision source: the boxes a perfect detector would report in the unwarped frame,
//! computed from geometry, and an optional imitation of the real detector's errors.

use std::sync::Arc;

use rand::Rng;
use rand_distr::{Distribution, Normal, Poisson};
use vswarm_camera::{FrameCamera, Vec3};
use vswarm_controller::Detection;
use vswarm_metrics::hypot;
use vswarm_physics::{NeighbourGrid, Pose2};
use vswarm_spec::{
    CameraMount, DetectorErrorSpec, DetectorReachSpec, FittedPerception, Projection, RobotModel,
};

use crate::fitted::draw_fitted;
use crate::truth_box::OracleBox;

/// A viewer's camera pose with its trigonometry worked out once for all the robots it looks at.
#[derive(Clone, Copy, Debug)]
struct Eye {
    origin: [f64; 2],
    sin: f64,
    cos: f64,
    pitch_sin: f64,
    pitch_cos: f64,
}

/// A target robot's pose with its heading's sine and cosine.
#[derive(Clone, Copy, Debug)]
struct Body {
    pose: Pose2,
    sin: f64,
    cos: f64,
}

impl Body {
    fn new(pose: &Pose2) -> Self {
        let (sin, cos) = pose.theta.sin_cos();
        Self {
            pose: *pose,
            sin,
            cos,
        }
    }

    /// [`Pose2::transform_point`] with the trigonometry already done.
    fn transform_point(&self, local: [f64; 2]) -> [f64; 2] {
        let (s, c, p) = (self.sin, self.cos, &self.pose);
        [
            p.x + c * local[0] - s * local[1],
            p.y + s * local[0] + c * local[1],
        ]
    }
}

/// The robots of one instant, prepared by [`Oracle::scene`] for [`Oracle::perceived_truth`].
pub struct Scene<'a> {
    robots: &'a [(usize, Pose2)],
    bodies: Vec<Body>,
    grid: NeighbourGrid,
    /// Query radius: the perception range with a margin.
    radius: f64,
}

/// Projects robots into a robot's camera.
///
/// Robots are prisms of their footprint and full height, imaged through the unwarped frame's
/// projection (`camera.unwarped`). Occlusion is by image columns: a nearer robot hides the columns
/// it covers of every farther one (robots are taller than the camera is high, so a nearer robot
/// always covers a farther one's full height). A robot partly hidden yields one box per visible
/// stretch of columns. All robots stand inside the walls, so walls never hide them.
#[derive(Clone, Debug)]
pub struct Oracle {
    camera: FrameCamera,
    mount: CameraMount,
    footprint: Vec<[f64; 2]>,
    radius: f64,
    height: f64,
    reach: DetectorReachSpec,
    errors: DetectorErrorSpec,
    /// The fitted perception that replaces `reach` and `errors`, if any.
    fitted: Option<Arc<FittedPerception>>,
    /// Horizontal angles of the frame's left and right edges, rad.
    half_angles: (f64, f64),
    /// Sine and cosine of the right and left edges' angles, when neither is over a quarter turn.
    edges: Option<[f64; 4]>,
}

impl Oracle {
    pub fn new(model: &RobotModel) -> Self {
        let c = &model.camera;
        let camera = FrameCamera::new(c.unwarped, c.width_px, c.height_px);
        let half_angles = camera.horizontal_half_angles();
        let (left, right) = half_angles;
        let quarter = std::f64::consts::FRAC_PI_2;
        let edges = (left <= quarter && right <= quarter).then(|| {
            let (right_sin, right_cos) = right.sin_cos();
            let (left_sin, left_cos) = left.sin_cos();
            [right_sin, right_cos, left_sin, left_cos]
        });
        Self {
            half_angles,
            edges,
            camera,
            mount: c.mount,
            footprint: model.body.footprint.clone(),
            radius: model.bounding_radius(),
            height: model.body.height_m,
            reach: model.detector.reach.clone(),
            errors: model.detector.errors.clone(),
            fitted: None,
        }
    }

    /// The same oracle drawing its detections from a fitted perception model.
    pub fn with_fitted(mut self, fitted: Arc<FittedPerception>) -> Self {
        self.fitted = Some(fitted);
        self
    }

    /// The frame the boxes are in.
    pub fn camera(&self) -> &FrameCamera {
        &self.camera
    }

    /// The camera pose of a robot at `viewer`.
    fn eye(&self, viewer: &Pose2) -> Eye {
        let m = &self.mount;
        let (sin, cos) = viewer.theta.sin_cos();
        let (pitch_sin, pitch_cos) = m.pitch_deg.to_radians().sin_cos();
        Eye {
            origin: viewer.transform_point([m.x_m, m.y_m]),
            sin,
            cos,
            pitch_sin,
            pitch_cos,
        }
    }

    /// A world point in the camera frame of `eye` (x right, y down, z forward), m.
    fn camera_point(&self, eye: &Eye, point: [f64; 3]) -> Vec3 {
        let (dx, dy, dz) = (
            point[0] - eye.origin[0],
            point[1] - eye.origin[1],
            point[2] - self.mount.height_m,
        );
        let (s, c) = (eye.sin, eye.cos);
        let forward = c * dx + s * dy;
        let left = -s * dx + c * dy;
        let (sp, cp) = (eye.pitch_sin, eye.pitch_cos);
        let depth = forward * cp + dz * sp;
        let up = -forward * sp + dz * cp;
        Vec3::new(-left, -up, depth)
    }

    /// The centre of `target` at the camera's height, in the camera frame of `eye`.
    fn centre_of(&self, eye: &Eye, target: &Body) -> Vec3 {
        self.camera_point(eye, [target.pose.x, target.pose.y, self.mount.height_m])
    }

    /// Whether the target whose centre is at camera point `p` ([`centre_of`](Self::centre_of))
    /// lies certainly outside the camera's horizontal view, judged from its bounding circle.
    /// Exact for a level camera whose columns are azimuths (pinhole, cylindrical); other cameras
    /// cull nothing.
    fn certainly_out_of_view(&self, p: Vec3) -> bool {
        let columns_are_azimuths = matches!(
            self.camera.projection,
            Projection::Pinhole { .. } | Projection::Cylindrical { .. }
        );
        if self.mount.pitch_deg != 0.0 || !columns_are_azimuths {
            return false;
        }
        match self.view_by_edges(p) {
            Some(in_view) => !in_view,
            None => self.out_of_view_by_angles(p),
        }
    }

    /// [`certainly_out_of_view`](Self::certainly_out_of_view) for a bounding circle centred at
    /// camera point `p`, told by its azimuth and angular size.
    fn out_of_view_by_angles(&self, p: Vec3) -> bool {
        let range = hypot(p.x, p.z);
        if range <= self.radius {
            return false;
        }
        let azimuth = p.x.atan2(p.z);
        let half_width = (self.radius / range).asin();
        let (left, right) = self.half_angles;
        azimuth + half_width < -left || azimuth - half_width > right
    }

    /// Whether a bounding circle centred at camera point `p` is wholly inside the horizontal view
    /// (`Some(true)`) or wholly outside it (`Some(false)`), told by its distances to the view's
    /// edge planes, without trigonometry; `None` near an edge or for views wider than a half
    /// turn. The margin keeps every verdict the one the angles give.
    fn view_by_edges(&self, p: Vec3) -> Option<bool> {
        let [right_sin, right_cos, left_sin, left_cos] = self.edges?;
        let to_right = p.z * right_sin - p.x * right_cos;
        let to_left = p.z * left_sin + p.x * left_cos;
        let margin = self.radius * (1.0 + 1e-6) + 1e-9;
        if to_right > margin && to_left > margin {
            Some(true)
        } else if to_right < -margin || to_left < -margin {
            Some(false)
        } else {
            None
        }
    }

    /// The unoccluded, image-clipped box of `target` seen from `viewer`, if any of it is in view.
    #[cfg(test)]
    fn raw_box(&self, eye: &Eye, target: &Body) -> Option<[f64; 4]> {
        let centre = self.centre_of(eye, target);
        if self.certainly_out_of_view(centre) {
            return None;
        }
        match self.level_cylinder() {
            Some(intrinsics) => {
                let azimuth = centre.x.atan2(centre.z);
                self.cylindrical_box(eye, target, centre, azimuth, intrinsics)
            }
            None => self.projected_box(eye, target, centre),
        }
    }

    /// The unoccluded, image-clipped box of `target`, centred at camera point `centre`, if any of
    /// it is in view: each corner of its prism projected through any camera.
    fn projected_box(&self, eye: &Eye, target: &Body, centre: Vec3) -> Option<[f64; 4]> {
        // Columns of a cylindrical frame repeat every turn: keep every corner on the turn of the
        // robot's centre so that a robot behind the camera does not span the whole frame.
        let centre_u = self.camera.project(centre).map(|p| p[0]);
        let (mut u0, mut v0, mut u1, mut v1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        let mut imaged = false;
        for corner in &self.footprint {
            let p = target.transform_point(*corner);
            for z in [0.0, self.height] {
                let point = self.camera_point(eye, [p[0], p[1], z]);
                let (mut u, v) = match self.camera.project(point) {
                    Some([u, v]) => {
                        imaged = true;
                        (u, v)
                    }
                    // Not imaged (behind a pinhole): far off to the side it lies on.
                    None => (
                        f64::INFINITY.copysign(point.x),
                        f64::INFINITY.copysign(point.y),
                    ),
                };
                if let (Some(period), Some(centre)) = (self.camera.column_period(), centre_u) {
                    u -= period * ((u - centre) / period).round();
                }
                u0 = u0.min(u);
                u1 = u1.max(u);
                v0 = v0.min(v);
                v1 = v1.max(v);
            }
        }
        if !imaged {
            return None;
        }
        let (w, h) = (self.camera.width as f64, self.camera.height as f64);
        let b = [u0.max(0.0), v0.max(0.0), u1.min(w), v1.min(h)];
        (b[2] > b[0] && b[3] > b[1]).then_some(b)
    }

    /// The intrinsics `[fx, fy, cx, cy]` of a level camera whose unwarped frame is cylindrical
    /// (columns are azimuths, rows height over range), the case with closed-form boxes.
    fn level_cylinder(&self) -> Option<[f64; 4]> {
        match (self.camera.projection, self.mount.pitch_deg) {
            (Projection::Cylindrical { fx, fy, cx, cy }, 0.0) => Some([fx, fy, cx, cy]),
            _ => None,
        }
    }

    /// Columns that certainly hold every column of the box of the target centred at camera point
    /// `centre`, at `azimuth`, from its bounding circle
    /// (clipped to the frame, widened by a margin far beyond rounding); `None` where no such
    /// bound is cheap: cameras that are not level cylinders, or an eye within the circle.
    fn column_bound(&self, centre: Vec3, azimuth: f64) -> Option<(f64, f64)> {
        let [fx, _, cx, _] = self.level_cylinder()?;
        let range_squared = centre.x * centre.x + centre.z * centre.z;
        let radius_squared = self.radius * self.radius;
        // Only where the circle's sine r / range stays below 0.999; also refuses a NaN (an eye at
        // the target's centre).
        if range_squared.is_nan() || range_squared * 0.998 <= radius_squared {
            return None;
        }
        // tan(asin(s)) = r / sqrt(range^2 - r^2) exceeds asin(s): the circle's half-width,
        // rounded up (the difference of squares loses at most a few hundred ulps here).
        let half_width =
            self.radius / (range_squared - radius_squared).sqrt() * (1.0 + 1e-9) + 1e-12;
        let margin = 1e-6;
        let from = (cx + fx * (azimuth - half_width) - margin).max(0.0);
        let to = (cx + fx * (azimuth + half_width) + margin).min(self.camera.width as f64);
        Some((from, to))
    }

    /// Whether the target centred at camera point `centre`, at `azimuth`, certainly images
    /// within one span of `covered` (sorted, disjoint): then it has no visible stretch and covers
    /// nothing new, so its box need not be worked out.
    fn certainly_hidden(&self, centre: Vec3, azimuth: f64, covered: &[(f64, f64)]) -> bool {
        let Some((from, to)) = self.column_bound(centre, azimuth) else {
            return false;
        };
        let k = covered.partition_point(|c| c.1 < to);
        covered.get(k).is_some_and(|c| c.0 <= from)
    }

    /// [`projected_box`](Self::projected_box) for a level cylindrical camera, given the centre's
    /// azimuth: a corner's column depends on its azimuth only and its rows on its range only, so
    /// each footprint corner is projected once for both heights.
    fn cylindrical_box(
        &self,
        eye: &Eye,
        target: &Body,
        centre: Vec3,
        centre_azimuth: f64,
        [fx, fy, cx, cy]: [f64; 4],
    ) -> Option<[f64; 4]> {
        // Corners are compared by the tangent of their azimuth relative to the centre's, which is
        // monotone while every corner lies less than a quarter turn from the centre (always so when
        // the camera is outside the robot's bounding circle); two arctangents then suffice.
        let (mut t0, mut t1) = (f64::MAX, f64::MIN);
        let (mut near_sq, mut far_sq) = (f64::MAX, 0.0f64);
        for corner in &self.footprint {
            let p = target.transform_point(*corner);
            let q = self.camera_point(eye, [p[0], p[1], self.mount.height_m]);
            let along = centre.x * q.x + centre.z * q.z;
            if along <= 0.0 {
                return self.cylindrical_box_by_corner_azimuths(
                    eye,
                    target,
                    centre_azimuth,
                    [fx, fy, cx, cy],
                );
            }
            let tangent = (centre.z * q.x - centre.x * q.z) / along;
            t0 = t0.min(tangent);
            t1 = t1.max(tangent);
            let range_sq = q.x * q.x + q.z * q.z;
            near_sq = near_sq.min(range_sq);
            far_sq = far_sq.max(range_sq);
        }
        let (a0, a1) = (t0.atan(), t1.atan());
        let (near, far) = (near_sq.sqrt(), far_sq.sqrt());
        self.cylindrical_box_from_extents(centre_azimuth, [a0, a1], [near, far], [fx, fy, cx, cy])
    }

    /// [`cylindrical_box`](Self::cylindrical_box) with one arctangent per corner: for a camera
    /// inside or next to the target's footprint.
    fn cylindrical_box_by_corner_azimuths(
        &self,
        eye: &Eye,
        target: &Body,
        centre_azimuth: f64,
        intrinsics: [f64; 4],
    ) -> Option<[f64; 4]> {
        let (mut a0, mut a1, mut near, mut far) = (f64::MAX, f64::MIN, f64::MAX, 0.0f64);
        for corner in &self.footprint {
            let p = target.transform_point(*corner);
            let q = self.camera_point(eye, [p[0], p[1], self.mount.height_m]);
            let range = hypot(q.x, q.z);
            let mut azimuth = q.x.atan2(q.z) - centre_azimuth;
            azimuth -= std::f64::consts::TAU * (azimuth / std::f64::consts::TAU).round();
            a0 = a0.min(azimuth);
            a1 = a1.max(azimuth);
            near = near.min(range);
            far = far.max(range);
        }
        self.cylindrical_box_from_extents(centre_azimuth, [a0, a1], [near, far], intrinsics)
    }

    /// The clipped box of a target whose corners span `[a0, a1]` in azimuth around
    /// `centre_azimuth` and `[near, far]` in horizontal range.
    fn cylindrical_box_from_extents(
        &self,
        centre_azimuth: f64,
        [a0, a1]: [f64; 2],
        [near, far]: [f64; 2],
        [fx, fy, cx, cy]: [f64; 4],
    ) -> Option<[f64; 4]> {
        if near <= 0.0 {
            return None;
        }
        // Rows are linear in height over range: the extremes lie at the nearest or farthest corner.
        let row = |z: f64, range: f64| cy - fy * (z - self.mount.height_m) / range;
        let rows = [
            row(self.height, near),
            row(self.height, far),
            row(0.0, near),
            row(0.0, far),
        ];
        let (w, h) = (self.camera.width as f64, self.camera.height as f64);
        let b = [
            (cx + fx * (centre_azimuth + a0)).max(0.0),
            rows.iter().cloned().fold(f64::MAX, f64::min).max(0.0),
            (cx + fx * (centre_azimuth + a1)).min(w),
            rows.iter().cloned().fold(f64::MIN, f64::max).min(h),
        ];
        (b[2] > b[0] && b[3] > b[1]).then_some(b)
    }

    /// Ground-truth boxes of every other robot seen by `viewer`, nearest first.
    pub fn truth(&self, viewer: usize, robots: &[(usize, Pose2)]) -> Vec<OracleBox> {
        let Some(k) = robots.iter().position(|(id, _)| *id == viewer) else {
            return Vec::new();
        };
        let bodies: Vec<Body> = robots.iter().map(|(_, pose)| Body::new(pose)).collect();
        self.truth_among(k, robots, &bodies, 0..robots.len())
    }

    /// How far from a viewer (axle to axle, m) a robot can be and still change what this oracle
    /// reports: the detector's reach; with a fitted perception, which has no reach, the range
    /// beyond which a robot images narrower than the one pixel a box needs (unbounded for frames
    /// whose columns are not azimuths).
    pub fn perception_range(&self) -> f64 {
        match self.fitted {
            None => self.reach.max_range_m,
            Some(_) => self.visibility_range(),
        }
    }

    /// The range (axle to axle, m) beyond which no robot yields a truth box: where it images
    /// narrower than one pixel; unbounded for frames whose columns are not azimuths.
    fn visibility_range(&self) -> f64 {
        match self.camera.projection {
            Projection::Cylindrical { fx, .. } if self.mount.pitch_deg == 0.0 && fx > 0.5 => {
                // A box spans at most fx times its bounding circle's angular width.
                self.radius / (0.5 / fx).sin() + self.mount.x_m.hypot(self.mount.y_m)
            }
            _ => f64::INFINITY,
        }
    }

    /// The robots of one instant, prepared for looking at them from each of them in turn.
    pub fn scene<'a>(&self, robots: &'a [(usize, Pose2)]) -> Scene<'a> {
        let points: Vec<[f64; 2]> = robots.iter().map(|(_, p)| [p.x, p.y]).collect();
        let range = self.perception_range();
        // Cells of the query's size; a margin keeps robots exactly at the range in.
        let radius = range * (1.0 + 1e-9) + 1e-9;
        let cell = if radius.is_finite() { radius } else { 1e6 };
        Scene {
            robots,
            bodies: robots.iter().map(|(_, pose)| Body::new(pose)).collect(),
            grid: NeighbourGrid::new(&points, cell.max(1e-3)),
            radius,
        }
    }

    /// What [`truth`](Self::truth) gives for the `k`-th robot of `scene`, left out the robots
    /// beyond [`perception_range`](Self::perception_range), which cannot change the detections.
    pub fn perceived_truth(&self, scene: &Scene, k: usize) -> Vec<OracleBox> {
        let Some(&(_, eye)) = scene.robots.get(k) else {
            return Vec::new();
        };
        // In the grid's order: the boxes are sorted by distance and id afterwards.
        let near = if scene.radius.is_finite() {
            let mut near = Vec::new();
            scene
                .grid
                .for_each_within([eye.x, eye.y], scene.radius, |j, _| near.push(j));
            near
        } else {
            (0..scene.robots.len()).collect()
        };
        self.truth_among(k, scene.robots, &scene.bodies, near)
    }

    /// Ground-truth boxes of the `candidates` (indices into `robots`) seen by the `k`-th robot,
    /// nearest first.
    fn truth_among(
        &self,
        k: usize,
        robots: &[(usize, Pose2)],
        bodies: &[Body],
        candidates: impl IntoIterator<Item = usize>,
    ) -> Vec<OracleBox> {
        let (viewer, at) = robots[k];
        let eye = self.eye(&at);
        // Nearest first, so that each robot is judged against the columns nearer ones cover; a
        // robot imaging within one covered span is skipped before its box is worked out. The
        // order is by distance, then id, packed in one integer key: distances are positive, so
        // their bits order as they do, and ids and slots stay below 2^32.
        let mut in_view: Vec<(usize, Vec3)> = Vec::new();
        let mut order: Vec<u128> = Vec::new();
        for j in candidates {
            let (id, pose) = robots[j];
            if id == viewer {
                continue;
            }
            let centre = self.centre_of(&eye, &bodies[j]);
            if self.certainly_out_of_view(centre) {
                continue;
            }
            let distance = hypot(pose.x - at.x, pose.y - at.y);
            let key = ((distance.to_bits() as u128) << 64)
                | ((id as u32 as u128) << 32)
                | in_view.len() as u32 as u128;
            in_view.push((j, centre));
            order.push(key);
        }
        order.sort_unstable();

        let (w, h) = (self.camera.width as f64, self.camera.height as f64);
        let mut covered: Vec<(f64, f64)> = Vec::new();
        let mut stretches: Vec<(f64, f64)> = Vec::new();
        let mut out = Vec::new();
        let cylinder = self.level_cylinder();
        for key in order {
            let distance = f64::from_bits((key >> 64) as u64);
            let (j, centre) = in_view[key as u32 as usize];
            let id = robots[j].0;
            if covered.len() == 1 && covered[0].0 <= 0.0 && covered[0].1 >= w {
                // The whole frame is covered: every farther robot is hidden.
                break;
            }
            let b = match cylinder {
                Some(intrinsics) => {
                    let azimuth = centre.x.atan2(centre.z);
                    if self.certainly_hidden(centre, azimuth, &covered) {
                        continue;
                    }
                    self.cylindrical_box(&eye, &bodies[j], centre, azimuth, intrinsics)
                }
                None => self.projected_box(&eye, &bodies[j], centre),
            };
            let Some(b) = b else {
                continue;
            };
            visible_stretches_into((b[0], b[2]), &covered, &mut stretches);
            push_stretch_boxes(&mut out, id, distance, b, &stretches, (w, h));
            cover(&mut covered, (b[0], b[2]));
        }
        out
    }

    /// The boxes the real detector reports of `truth` before its errors: robots within its range,
    /// each box at least the detector's minimum size (widened about its centre, kept in the frame).
    pub fn reached(&self, truth: &[OracleBox]) -> Vec<OracleBox> {
        let (w, h) = (self.camera.width as f64, self.camera.height as f64);
        let min = self.reach.min_box_px;
        let widen = |lo: f64, hi: f64, limit: f64| {
            let grow = (min - (hi - lo)).max(0.0) / 2.0;
            let (a, b) = (lo - grow, hi + grow);
            // Shifted back inside at the frame's border rather than cut.
            let shift = (-a).max(0.0) - (b - limit).max(0.0);
            ((a + shift).max(0.0), (b + shift).min(limit))
        };
        truth
            .iter()
            .filter(|b| b.distance_m <= self.reach.max_range_m)
            .map(|b| {
                let (xmin, xmax) = widen(b.xmin, b.xmax, w);
                let (ymin, ymax) = widen(b.ymin, b.ymax, h);
                OracleBox {
                    xmin,
                    xmax,
                    ymin,
                    ymax,
                    ..*b
                }
            })
            .collect()
    }

    /// The detector's output for ground truth `truth`: every box within reach as a class-0
    /// detection, or, with the error model on, with misses, jitter and false positives drawn from
    /// `rng`; with a fitted perception, what it draws.
    pub fn detections(&self, truth: &[OracleBox], rng: &mut impl Rng) -> Vec<Detection> {
        if let Some(fitted) = &self.fitted {
            return draw_fitted(fitted, truth, &self.camera, rng);
        }
        let truth = &self.reached(truth);
        let (w, h) = (self.camera.width as f64, self.camera.height as f64);
        let e = &self.errors;
        let detection = |b: [f64; 4]| Detection {
            xmin: b[0] / w,
            ymin: b[1] / h,
            xmax: b[2] / w,
            ymax: b[3] / h,
            score: e.score,
            class: 0,
        };
        if !e.enabled {
            return truth
                .iter()
                .map(|b| detection([b.xmin, b.ymin, b.xmax, b.ymax]))
                .collect();
        }
        let jitter = Normal::new(0.0, e.jitter_px.max(1e-12)).expect("finite jitter");
        let mut out = Vec::new();
        for b in truth {
            let width = b.xmax - b.xmin;
            let size_miss = if width >= e.reference_width_px {
                e.miss_probability
            } else if width <= e.min_width_px {
                1.0
            } else {
                let t = (e.reference_width_px - width) / (e.reference_width_px - e.min_width_px);
                e.miss_probability + (1.0 - e.miss_probability) * t
            };
            let at_edge = b.xmin <= 2.0 || b.xmax >= w - 2.0;
            let miss = 1.0
                - (1.0 - size_miss)
                    * (1.0
                        - if at_edge {
                            e.edge_miss_probability
                        } else {
                            0.0
                        });
            if rng.random::<f64>() < miss {
                continue;
            }
            let mut j = || jitter.sample(rng);
            let (x0, x1) = (b.xmin + j(), b.xmax + j());
            let (y0, y1) = (b.ymin + j(), b.ymax + j());
            out.push(detection([
                x0.min(x1).clamp(0.0, w),
                y0.min(y1).clamp(0.0, h),
                x0.max(x1).clamp(0.0, w),
                y0.max(y1).clamp(0.0, h),
            ]));
        }
        if e.false_positives_per_frame > 0.0 {
            let count = Poisson::new(e.false_positives_per_frame)
                .map(|p| p.sample(rng) as usize)
                .unwrap_or(0);
            for _ in 0..count {
                // Objects beyond the walls appear near the horizon.
                let width = 5.0 + 25.0 * rng.random::<f64>();
                let x0 = rng.random::<f64>() * (w - width);
                let y0 = self.camera.projection.intrinsics().3 - 10.0 * rng.random::<f64>();
                out.push(detection([x0, y0, x0 + width, (y0 + width).min(h)]));
            }
        }
        out
    }
}

/// Pushes onto `out` one truth box of robot `robot` at `distance` per visible stretch of its
/// unoccluded box `b` in a frame of `(width, height)`; each keeps `b`'s rows and says what
/// fraction of `b`'s width it shows.
fn push_stretch_boxes(
    out: &mut Vec<OracleBox>,
    robot: usize,
    distance: f64,
    b: [f64; 4],
    stretches: &[(f64, f64)],
    (w, h): (f64, f64),
) {
    let truncated = b[0] <= 0.0 || b[1] <= 0.0 || b[2] >= w || b[3] >= h;
    for &(from, to) in stretches {
        out.push(OracleBox {
            robot,
            xmin: from,
            ymin: b[1],
            xmax: to,
            ymax: b[3],
            distance_m: distance,
            truncated,
            visible_fraction: (to - from) / (b[2] - b[0]),
        });
    }
}

/// Adds `span` to `covered`, a sorted list of disjoint intervals, merging what overlaps.
fn cover(covered: &mut Vec<(f64, f64)>, span: (f64, f64)) {
    let (mut a, mut b) = span;
    let start = covered.partition_point(|c| c.1 < a);
    let mut end = start;
    while end < covered.len() && covered[end].0 <= b {
        a = a.min(covered[end].0);
        b = b.max(covered[end].1);
        end += 1;
    }
    covered.splice(start..end, [(a, b)]);
}

/// The parts of `[from, to]` not covered by `covered` (sorted, disjoint), each at least a pixel
/// wide.
#[cfg(test)]
fn visible_stretches(span: (f64, f64), covered: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut parts = Vec::new();
    visible_stretches_into(span, covered, &mut parts);
    parts
}

/// [`visible_stretches`] into `parts` (emptied first), so that one buffer serves a whole frame.
fn visible_stretches_into(span: (f64, f64), covered: &[(f64, f64)], parts: &mut Vec<(f64, f64)>) {
    let (mut a, b) = span;
    parts.clear();
    let first = covered.partition_point(|c| c.1 <= a);
    for &(c0, c1) in &covered[first..] {
        if c0 >= b {
            break;
        }
        if c0 > a {
            parts.push((a, c0));
        }
        a = a.max(c1);
        if a >= b {
            break;
        }
    }
    if a < b {
        parts.push((a, b));
    }
    parts.retain(|(a, b)| b - a >= 1.0);
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn model() -> RobotModel {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        vswarm_spec::load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap()
    }

    fn robot_box(xmin: f64, xmax: f64, distance_m: f64) -> OracleBox {
        OracleBox {
            robot: 1,
            xmin,
            ymin: 90.0,
            xmax,
            ymax: 100.0,
            distance_m,
            truncated: false,
            visible_fraction: 1.0,
        }
    }

    #[test]
    fn the_detector_reach_widens_small_boxes_and_drops_far_robots() {
        let mut model = model();
        model.detector.reach.max_range_m = 4.0;
        model.detector.reach.min_box_px = 6.0;
        let oracle = Oracle::new(&model);
        let reached = oracle.reached(&[
            robot_box(100.0, 103.0, 3.0),
            robot_box(150.0, 170.0, 1.0),
            robot_box(0.0, 2.0, 3.5),
            robot_box(200.0, 203.0, 4.5),
        ]);
        assert_eq!(reached.len(), 3, "the robot at 4.5 m is beyond reach");
        let spans: Vec<_> = reached.iter().map(|b| (b.xmin, b.xmax)).collect();
        assert_eq!(spans, vec![(98.5, 104.5), (150.0, 170.0), (0.0, 6.0)]);
        assert!(reached.iter().all(|b| b.ymax - b.ymin >= 10.0));
    }

    #[test]
    fn the_tangent_path_matches_the_per_corner_azimuths() {
        let oracle = Oracle::new(&model());
        let Projection::Cylindrical { fx, fy, cx, cy } = oracle.camera.projection else {
            panic!("the default model's unwarped frame is cylindrical");
        };
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut compared = 0;
        for _ in 0..2000 {
            let viewer = Pose2::new(0.0, 0.0, rng.random_range(-3.2..3.2));
            let target = Pose2::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.2..3.2),
            );
            let (eye, target) = (oracle.eye(&viewer), Body::new(&target));
            let centre = oracle.centre_of(&eye, &target);
            let azimuth = centre.x.atan2(centre.z);
            let intrinsics = [fx, fy, cx, cy];
            let fast = oracle.cylindrical_box(&eye, &target, centre, azimuth, intrinsics);
            let exact =
                oracle.cylindrical_box_by_corner_azimuths(&eye, &target, azimuth, intrinsics);
            match (fast, exact) {
                (Some(a), Some(b)) => {
                    for k in 0..4 {
                        assert!((a[k] - b[k]).abs() < 1e-9, "{a:?} vs {b:?}");
                    }
                    compared += 1;
                }
                (a, b) => assert_eq!(a.is_some(), b.is_some(), "{a:?} vs {b:?}"),
            }
        }
        assert!(compared > 500, "only {compared} boxes in view");
    }

    #[test]
    fn the_edge_test_agrees_with_the_angles_wherever_it_decides() {
        let mut models = vec![model()];
        let mut narrow = model();
        narrow.camera.unwarped = Projection::Pinhole {
            fx: 150.0,
            fy: 150.0,
            cx: 140.0,
            cy: 100.0,
        };
        models.push(narrow);
        for model in models {
            let oracle = Oracle::new(&model);
            assert!(oracle.edges.is_some());
            let mut rng = ChaCha8Rng::seed_from_u64(11);
            let (mut inside, mut outside) = (0, 0);
            for _ in 0..20_000 {
                let scale = if rng.random::<bool>() { 0.3 } else { 6.0 };
                let p = Vec3::new(
                    rng.random_range(-scale..scale),
                    0.0,
                    rng.random_range(-scale..scale),
                );
                match oracle.view_by_edges(p) {
                    Some(true) => {
                        inside += 1;
                        assert!(!oracle.out_of_view_by_angles(p), "{p:?}");
                    }
                    Some(false) => {
                        outside += 1;
                        assert!(oracle.out_of_view_by_angles(p), "{p:?}");
                    }
                    None => {}
                }
            }
            assert!(
                inside > 1000 && outside > 1000,
                "{inside} in, {outside} out"
            );
        }
    }

    /// A deterministic crowd: `n` robots scattered over a `side` m square, random headings.
    fn crowd(n: usize, side: f64, seed: u64) -> Vec<(usize, Pose2)> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|id| {
                let pose = Pose2::new(
                    rng.random_range(0.0..side),
                    rng.random_range(0.0..side),
                    rng.random_range(-3.2..3.2),
                );
                (id, pose)
            })
            .collect()
    }

    /// [`Oracle::truth`] as it was before robots were skipped behind nearer ones: every box worked
    /// out, then occluded nearest first. Also counts the robots the skip test would have skipped,
    /// checking that each of them indeed showed no stretch.
    fn truth_box_by_box(
        oracle: &Oracle,
        k: usize,
        robots: &[(usize, Pose2)],
    ) -> (Vec<OracleBox>, usize) {
        let (viewer, at) = robots[k];
        let eye = oracle.eye(&at);
        let mut candidates: Vec<(f64, usize, Body, [f64; 4])> = robots
            .iter()
            .filter(|(id, _)| *id != viewer)
            .filter_map(|&(id, pose)| {
                let body = Body::new(&pose);
                let b = oracle.raw_box(&eye, &body)?;
                Some((hypot(pose.x - at.x, pose.y - at.y), id, body, b))
            })
            .collect();
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let (w, h) = (oracle.camera.width as f64, oracle.camera.height as f64);
        let (mut covered, mut out, mut skippable) = (Vec::new(), Vec::new(), 0);
        for (distance, id, body, b) in candidates {
            let centre = oracle.centre_of(&eye, &body);
            let hidden = oracle.certainly_hidden(centre, centre.x.atan2(centre.z), &covered);
            let stretches = visible_stretches((b[0], b[2]), &covered);
            if hidden {
                skippable += 1;
                assert!(
                    stretches.is_empty(),
                    "robot {id} judged hidden shows {stretches:?}"
                );
                let before = covered.clone();
                cover(&mut covered, (b[0], b[2]));
                assert_eq!(
                    before, covered,
                    "robot {id} judged hidden covers new columns"
                );
            }
            push_stretch_boxes(&mut out, id, distance, b, &stretches, (w, h));
            cover(&mut covered, (b[0], b[2]));
        }
        (out, skippable)
    }

    #[test]
    fn skipping_robots_hidden_behind_nearer_ones_changes_no_box() {
        let mut pinhole = model();
        pinhole.camera.unwarped = Projection::Pinhole {
            fx: 150.0,
            fy: 150.0,
            cx: 140.0,
            cy: 100.0,
        };
        for (model, skips) in [(model(), true), (pinhole, false)] {
            let oracle = Oracle::new(&model);
            let mut skipped = 0;
            for (n, side, seed) in [(300, 6.0, 1), (400, 20.0, 2), (60, 3.0, 3)] {
                let robots = crowd(n, side, seed);
                for k in 0..robots.len() {
                    let (want, skippable) = truth_box_by_box(&oracle, k, &robots);
                    assert_eq!(
                        oracle.truth(robots[k].0, &robots),
                        want,
                        "viewer {k} of {n}"
                    );
                    skipped += skippable;
                }
            }
            // The dense crowds hide most robots behind nearer ones; only level cylinders skip.
            assert_eq!(skipped > 10_000, skips, "{skipped} skipped");
        }
    }

    #[test]
    fn the_perceived_truth_reaches_what_the_whole_truth_reaches() {
        let oracle = Oracle::new(&model());
        for (n, side) in [(300, 12.0), (60, 30.0)] {
            let robots = crowd(n, side, n as u64);
            let scene = oracle.scene(&robots);
            let mut reached = 0;
            for k in 0..robots.len() {
                let all = oracle.truth(robots[k].0, &robots);
                let near = oracle.perceived_truth(&scene, k);
                assert_eq!(oracle.reached(&near), oracle.reached(&all), "viewer {k}");
                assert!(near.len() <= all.len());
                reached += oracle.reached(&all).len();
            }
            assert!(reached > n, "only {reached} boxes within reach");
        }
    }

    #[test]
    fn no_truth_box_lies_beyond_the_visibility_range() {
        let oracle = Oracle::new(&model());
        let range = oracle.visibility_range();
        assert!(range.is_finite() && range > 5.0, "{range}");
        let robots = crowd(80, 2.2 * range, 3);
        let mut farthest: f64 = 0.0;
        for &(id, _) in &robots {
            for b in oracle.truth(id, &robots) {
                farthest = farthest.max(b.distance_m);
            }
        }
        assert!(farthest <= range, "a box at {farthest} m, range {range} m");
        assert!(
            farthest > 0.6 * range,
            "the farthest box at {farthest} m of {range} m"
        );
    }

    #[test]
    fn covering_merges_overlapping_spans() {
        let mut c = Vec::new();
        for span in [
            (10.0, 20.0),
            (30.0, 40.0),
            (15.0, 32.0),
            (50.0, 60.0),
            (0.0, 5.0),
        ] {
            cover(&mut c, span);
        }
        assert_eq!(c, vec![(0.0, 5.0), (10.0, 40.0), (50.0, 60.0)]);
    }

    #[test]
    fn stretches_subtract_covered_columns() {
        assert_eq!(visible_stretches((10.0, 50.0), &[]), vec![(10.0, 50.0)]);
        assert_eq!(
            visible_stretches((10.0, 50.0), &[(20.0, 30.0)]),
            vec![(10.0, 20.0), (30.0, 50.0)]
        );
        assert!(visible_stretches((10.0, 50.0), &[(0.0, 60.0)]).is_empty());
        assert_eq!(
            visible_stretches((10.0, 50.0), &[(0.0, 20.0), (49.5, 60.0)]),
            vec![(20.0, 49.5)]
        );
    }
}
