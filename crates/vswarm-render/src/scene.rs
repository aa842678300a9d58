//! The static world around the robots: floor, walls, the room beyond the outer wall with its
//! curtains and the people standing there, and the robots placed into it for one frame.

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::Ray;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vswarm_spec::{Arena, RobotModel};

use crate::FloorPose;
use crate::robot_parts::{Part, RobotColours, SCAFFOLD_HALF_M, part_colour, robot_parts};
use crate::shell::{Shell, ShellSurface};
use crate::solid::{Column, Solid};

/// What a pixel shows, for the instance buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Instance {
    /// Floor, walls, room: nothing a detector should report.
    Background,
    /// Robot with this index in the frame's robot list.
    Robot(usize),
    /// A person's feet and legs beyond the walls (the detector's second class).
    Feet(usize),
}

impl Instance {
    /// The instance as one 16-bit code: 0 background, 1 + i robots, 0x8000 + k feet.
    pub fn code(self) -> u16 {
        match self {
            Instance::Background => 0,
            Instance::Robot(i) => 1 + i as u16,
            Instance::Feet(k) => 0x8000 + k as u16,
        }
    }

    pub fn from_code(code: u16) -> Self {
        match code {
            0 => Instance::Background,
            c if c >= 0x8000 => Instance::Feet((c - 0x8000) as usize),
            c => Instance::Robot((c - 1) as usize),
        }
    }
}

/// The room's and the distractors' layout.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneOptions {
    /// Distance from the floor's border to the room's walls (curtains), m.
    pub room_margin_m: f64,
    pub room_height_m: f64,
    /// People standing between the outer wall and the curtains.
    pub people: usize,
    /// Seed of the people's places and the curtains' folds.
    pub seed: u64,
    pub robot_colours: RobotColours,
    /// Half-length and half-width of the robots' scaffold, m.
    pub scaffold_half_m: [f64; 2],
    /// The floor's tiles: side, m, and the shade of the joints between them (1: invisible).
    pub floor_tile_m: f64,
    pub floor_joint_shade: f64,
    /// Depth of the walls' vertical grain (panel seams and folds), 0 for plain walls.
    pub wall_grain: f64,
}

impl Default for SceneOptions {
    fn default() -> Self {
        Self {
            room_margin_m: 2.5,
            room_height_m: 3.0,
            people: 6,
            seed: 0,
            robot_colours: RobotColours::default(),
            scaffold_half_m: SCAFFOLD_HALF_M,
            floor_tile_m: 0.5,
            floor_joint_shade: 0.85,
            wall_grain: 0.0,
        }
    }
}

/// A surface colour rule of a static object.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Surface {
    Plain([f64; 3]),
    /// The floor: the arena's colour inside its border, a darker one outside, with a fine tile
    /// pattern.
    Floor {
        inside: [f64; 3],
        width: f64,
        depth: f64,
        /// Tiles per metre, and the half-width of a tile's joint-free middle in tiles.
        tiles_per_m: f64,
        joint_free_half: f64,
        joint_shade: f64,
    },
    /// Curtains with vertical folds of this period, m.
    Curtain([f64; 3], f64),
}

#[derive(Clone)]
struct StaticObject {
    shape: Solid,
    pose: Pose,
    surface: Surface,
    instance: Instance,
    /// Bounding sphere, for rejecting rays cheaply.
    centre: Vector,
    radius: f64,
    /// What of it an eye inside the outer wall and below its top can see.
    over_wall: OverWall,
}

/// The part of an object beyond the outer wall that shows over its top.
#[derive(Clone, Copy, Debug, PartialEq)]
enum OverWall {
    /// Not wholly beyond the outer wall (or not upright): all of it may show.
    All,
    /// Wholly below the wall's top: none.
    Nothing,
    /// Centre and radius of a sphere holding the part above the top.
    Above(Vector, f64),
}

impl StaticObject {
    fn new(shape: Solid, pose: Pose, surface: Surface, instance: Instance, shell: &Shell) -> Self {
        let (centre, radius) = shape.bounding_sphere(&pose);
        let (planar, bottom, top) = shape.upright_extent();
        let axis = pose.translation;
        let upright = (pose.rotation * Vector::Z - Vector::Z).length() < 1e-12;
        let over_wall = match shell.beyond_outer_wall([axis.x, axis.y], planar) {
            Some(wall_top) if upright => {
                let (low, high) = ((axis.z + bottom).max(wall_top), axis.z + top);
                if high <= low {
                    OverWall::Nothing
                } else {
                    let middle = Vector::new(axis.x, axis.y, 0.5 * (low + high));
                    OverWall::Above(middle, planar.hypot(0.5 * (high - low)))
                }
            }
            _ => OverWall::All,
        };
        Self {
            centre,
            radius,
            over_wall,
            shape,
            pose,
            surface,
            instance,
        }
    }
}

/// The static scene of an arena plus a robot model's parts.
pub struct Scene {
    shell: Shell,
    floor: Surface,
    wall_colours: Vec<[f64; 3]>,
    wall_grain: f64,
    /// People beyond the walls.
    distractors: Vec<StaticObject>,
    parts: Vec<Part>,
    /// Height of the centre and radius of the sphere around a robot's column.
    robot_sphere: (f64, f64),
    /// The vertical cylinder around a robot's axis that holds all its parts.
    robot_column: Column,
    colours: RobotColours,
    model: RobotModel,
}

/// The robots and distractors of one frame, placed for ray tests: each has a bounding sphere
/// (robots first, in frame order, then distractors) and each robot part its world pose.
pub struct FrameObjects {
    spheres: Vec<(Vector, f64)>,
    robots: Vec<FloorPose>,
    /// Each robot's heading as (sin, cos).
    headings: Vec<(f64, f64)>,
    skip_robot: Option<usize>,
}

impl FrameObjects {
    /// `ray` in robot `i`'s body frame: origin and direction.
    fn in_body(&self, i: usize, ray: &Ray) -> (Vector, Vector) {
        let ([x, y, _], (s, c)) = (self.robots[i], self.headings[i]);
        let (dx, dy) = (ray.origin.x - x, ray.origin.y - y);
        (
            Vector::new(c * dx + s * dy, -s * dx + c * dy, ray.origin.z),
            Vector::new(
                c * ray.dir.x + s * ray.dir.y,
                -s * ray.dir.x + c * ray.dir.y,
                ray.dir.z,
            ),
        )
    }

    /// Bounding spheres (centre, radius) of every object a ray may hit, by object index; the
    /// skipped robot (the viewer) and objects no ray can see are left out.
    pub fn spheres(&self) -> impl Iterator<Item = (usize, Vector, f64)> + '_ {
        self.spheres
            .iter()
            .enumerate()
            .filter(|(i, (_, r))| Some(*i) != self.skip_robot && *r != HIDDEN)
            .map(|(i, (c, r))| (i, *c, *r))
    }
}

/// The radius marking an object no ray from the frame's eye can see.
const HIDDEN: f64 = -1.0;

/// Curtain colour and fold period, m.
const CURTAIN: ([f64; 3], f64) = ([0.35, 0.3, 0.28], 0.15);
const CEILING: [f64; 3] = [0.8, 0.8, 0.8];
/// Period of the walls' grain, m.
const WALL_GRAIN_M: f64 = 0.12;

/// A ray's first hit: distance, colour, unit normal and instance.
pub struct Hit {
    pub distance: f64,
    /// The surface's colour, and the brightness of its pattern there (folds, joints, grain):
    /// the surface reflects `colour * tint`.
    pub colour: [f64; 3],
    pub tint: f64,
    pub normal: [f64; 3],
    pub instance: Instance,
}

impl Scene {
    pub fn new(arena: &Arena, model: &RobotModel, options: &SceneOptions) -> Self {
        let (w, d) = (arena.floor.width_m, arena.floor.depth_m);
        let margin = options.room_margin_m;
        let mut objects = Vec::new();
        let tile_m = options.floor_tile_m.max(0.01);
        let floor = Surface::Floor {
            inside: arena.floor.colour,
            width: w,
            depth: d,
            tiles_per_m: 1.0 / tile_m,
            // Joints 5 mm wide between the tiles.
            joint_free_half: 0.5 - 0.005 / tile_m,
            joint_shade: options.floor_joint_shade,
        };
        // People between the outer wall and the curtains: two legs and two feet each.
        let outer = arena
            .outer_wall
            .as_ref()
            .map_or(0.3, |wall| wall.gap_m + wall.thickness_m + 0.3);
        let shell = Shell::new(arena, margin, options.room_height_m);
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed ^ 0x5eed_feed);
        for k in 0..options.people {
            let band = (margin - outer).max(0.2);
            let along: f64 = rng.random();
            let out = outer + band * rng.random::<f64>();
            let (px, py, facing) = match rng.random_range(0..4) {
                0 => (along * w, -out, std::f64::consts::FRAC_PI_2),
                1 => (along * w, d + out, -std::f64::consts::FRAC_PI_2),
                2 => (-out, along * d, 0.0),
                _ => (w + out, along * d, std::f64::consts::PI),
            };
            let trousers = [
                0.1 + 0.15 * rng.random::<f64>(),
                0.12,
                0.2 + 0.2 * rng.random::<f64>(),
            ];
            let shoes = [0.05 + 0.3 * rng.random::<f64>(); 3];
            let (s, c) = f64::sin_cos(facing + std::f64::consts::FRAC_PI_2);
            for side in [-1.0, 1.0] {
                let (lx, ly) = (px + side * 0.1 * c, py + side * 0.1 * s);
                let leg = Pose::from_translation(Vector::new(lx, ly, 0.08 + 0.45));
                objects.push(StaticObject::new(
                    Solid::cylinder(0.065, 0.45),
                    leg,
                    Surface::Plain(trousers),
                    Instance::Feet(k),
                    &shell,
                ));
                let (fx, fy) = (lx + 0.06 * facing.cos(), ly + 0.06 * facing.sin());
                objects.push(StaticObject::new(
                    Solid::cuboid(Vector::new(0.14, 0.05, 0.04)),
                    Pose::new(Vector::new(fx, fy, 0.04), Vector::new(0.0, 0.0, facing)),
                    Surface::Plain(shoes),
                    Instance::Feet(k),
                    &shell,
                ));
            }
        }
        let parts = robot_parts(model, options.scaffold_half_m);
        let robot_column = parts
            .iter()
            .map(|p| p.column)
            .reduce(Column::union_on_axis)
            .expect("a robot has parts");
        Self {
            shell,
            floor,
            wall_colours: arena.walls().map(|wall| wall.colour).collect(),
            wall_grain: options.wall_grain.clamp(0.0, 1.0),
            distractors: objects,
            robot_sphere: (
                0.5 * (robot_column.bottom + robot_column.top),
                robot_column
                    .radius
                    .hypot(0.5 * (robot_column.top - robot_column.bottom)),
            ),
            robot_column,
            parts,
            colours: options.robot_colours,
            model: model.clone(),
        }
    }

    /// The floor's colour and pattern tint where `ray` meets it, when neither the shell nor any
    /// of `frame`'s objects can come between: no candidate objects, and the ray and its floor
    /// point inside the innermost wall. The first hit is then the floor, with an upward normal.
    #[inline]
    pub fn open_floor(&self, ray: &Ray, candidates: &[usize]) -> Option<([f64; 3], f64)> {
        if !candidates.is_empty() {
            return None;
        }
        let (_, point) = self.shell.open_floor(ray.origin, ray.dir)?;
        Some(surface_colour(self.floor, point))
    }

    /// The robot model whose parts the scene draws.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// `robots` placed for one frame; `skip_robot` (the viewer) is never hit.
    pub fn place(&self, robots: &[FloorPose], skip_robot: Option<usize>) -> FrameObjects {
        let mut spheres: Vec<(Vector, f64)> = robots
            .iter()
            .map(|p| {
                let (z, radius) = self.robot_sphere;
                (Vector::new(p[0], p[1], z), radius)
            })
            .collect();
        spheres.extend(self.distractors.iter().map(|o| (o.centre, o.radius)));
        FrameObjects {
            spheres,
            robots: robots.to_vec(),
            headings: robots.iter().map(|p| p[2].sin_cos()).collect(),
            skip_robot,
        }
    }

    /// [`place`](Self::place) for rendering from `eye`: from inside the outer wall and below
    /// its top, an object beyond that wall is bounded by its part above the top, or left out.
    pub fn place_seen_from(
        &self,
        robots: &[FloorPose],
        skip_robot: Option<usize>,
        eye: Vector,
    ) -> FrameObjects {
        let mut frame = self.place(robots, skip_robot);
        if self.shell.below_outer_wall(eye) {
            let spheres = frame.spheres[robots.len()..].iter_mut();
            for (sphere, object) in spheres.zip(&self.distractors) {
                match object.over_wall {
                    OverWall::All => {}
                    OverWall::Nothing => sphere.1 = HIDDEN,
                    OverWall::Above(centre, radius) => *sphere = (centre, radius),
                }
            }
        }
        frame
    }

    /// The first surface along `ray` (unit direction) among the static scene and `robots`.
    pub fn cast(&self, ray: &Ray, robots: &[FloorPose], skip_robot: Option<usize>) -> Option<Hit> {
        let frame = self.place(robots, skip_robot);
        let all: Vec<usize> = frame.spheres().map(|(i, _, _)| i).collect();
        self.cast_among(ray, &frame, &all)
    }

    /// The first surface along `ray` among the shell and the objects `candidates` (indices into
    /// `frame`'s spheres): the fast path, for callers that cull objects per ray bundle.
    #[inline]
    pub fn cast_among(&self, ray: &Ray, frame: &FrameObjects, candidates: &[usize]) -> Option<Hit> {
        enum Found {
            Shell(ShellSurface),
            /// Robot, part, and the hit's point and normal in the robot's body frame.
            Part(usize, usize, Vector, Vector),
            Distractor(usize),
        }
        let shell = self.shell.cast(ray);
        let mut best: Option<(f64, Vector, Found)> =
            shell.map(|h| (h.distance, h.normal, Found::Shell(h.surface)));
        let robot_count = frame.robots.len();
        let planar_inverse = if candidates.is_empty() {
            0.0
        } else {
            1.0 / (ray.dir.x * ray.dir.x + ray.dir.y * ray.dir.y)
                .sqrt()
                .max(1e-9)
        };
        for &i in candidates {
            let limit = best.as_ref().map_or(f64::MAX, |b| b.0);
            if i < robot_count {
                if Some(i) == frame.skip_robot {
                    continue;
                }
                let pose = frame.robots[i];
                let column = self
                    .robot_column
                    .shifted(Vector::new(pose[0], pose[1], 0.0));
                if !column.admits(ray.origin, ray.dir, planar_inverse, limit) {
                    continue;
                }
                let (o, d) = frame.in_body(i, ray);
                for (p, part) in self.parts.iter().enumerate() {
                    let limit = best.as_ref().map_or(limit, |b| b.0);
                    if !part.column.admits(o, d, planar_inverse, limit) {
                        continue;
                    }
                    if let Some((t, n)) = part.shape.cast_local(o - part.offset, d, limit) {
                        best = Some((t, n, Found::Part(i, p, o + d * t, n)));
                    }
                }
            } else {
                let k = i - robot_count;
                let o = &self.distractors[k];
                let to_centre = o.centre - ray.origin;
                let along = to_centre.dot(ray.dir);
                if along + o.radius < 0.0
                    || to_centre.length_squared() - along * along > o.radius * o.radius
                {
                    continue;
                }
                if let Some((t, n)) = o.shape.cast(&o.pose, ray, limit) {
                    best = Some((t, n, Found::Distractor(k)));
                }
            }
        }
        let (distance, mut normal, found) = best?;
        let point = ray.origin + ray.dir * distance;
        let ((colour, tint), instance) = match found {
            Found::Part(r, p, local, local_n) => {
                let (s, c) = frame.headings[r];
                normal = Vector::new(
                    c * local_n.x - s * local_n.y,
                    s * local_n.x + c * local_n.y,
                    local_n.z,
                );
                let kind = self.parts[p].kind;
                (
                    (
                        part_colour(kind, local, local_n, &self.model, &self.colours),
                        1.0,
                    ),
                    Instance::Robot(r),
                )
            }
            Found::Distractor(k) => {
                let o = &self.distractors[k];
                (surface_colour(o.surface, point), o.instance)
            }
            Found::Shell(surface) => {
                let colour = match surface {
                    ShellSurface::Floor => surface_colour(self.floor, point),
                    ShellSurface::Wall(k) if self.wall_grain > 0.0 => {
                        let grain = self.wall_grain
                            * (0.5 + 0.5 * periodic_cos((point.x + point.y) / WALL_GRAIN_M));
                        (self.wall_colours[k], 1.0 - grain)
                    }
                    ShellSurface::Wall(k) => (self.wall_colours[k], 1.0),
                    ShellSurface::Curtain => {
                        surface_colour(Surface::Curtain(CURTAIN.0, CURTAIN.1), point)
                    }
                    ShellSurface::Ceiling => (CEILING, 1.0),
                };
                (colour, Instance::Background)
            }
        };
        Some(Hit {
            distance,
            colour,
            tint,
            normal: [normal.x, normal.y, normal.z],
            instance,
        })
    }

    /// The instance codes of the objects among `candidates` that `ray` meets, whatever lies in
    /// front of them (other objects, walls, the room), each once, into `out`.
    pub fn instances_along(
        &self,
        ray: &Ray,
        frame: &FrameObjects,
        candidates: &[usize],
        out: &mut Vec<u16>,
    ) {
        out.clear();
        let robot_count = frame.robots.len();
        for &i in candidates {
            let code = if i < robot_count {
                if Some(i) == frame.skip_robot {
                    continue;
                }
                let (o, d) = frame.in_body(i, ray);
                let hit = self.parts.iter().any(|part| {
                    part.shape
                        .cast_local(o - part.offset, d, f64::MAX)
                        .is_some()
                });
                hit.then(|| Instance::Robot(i).code())
            } else {
                let o = &self.distractors[i - robot_count];
                o.shape
                    .cast(&o.pose, ray, f64::MAX)
                    .map(|_| o.instance.code())
            };
            if let Some(code) = code
                && !out.contains(&code)
            {
                out.push(code);
            }
        }
    }
}

/// A surface's colour at `p` and the brightness of its pattern there.
#[inline]
fn surface_colour(surface: Surface, p: Vector) -> ([f64; 3], f64) {
    match surface {
        Surface::Plain(c) => (c, 1.0),
        Surface::Floor {
            inside,
            width,
            depth,
            tiles_per_m,
            joint_free_half,
            joint_shade,
        } => {
            let within = (0.0..=width).contains(&p.x) && (0.0..=depth).contains(&p.y);
            let base = if within { inside } else { [0.3, 0.28, 0.26] };
            let joint = |v: f64| (positive_fract(v * tiles_per_m) - 0.5).abs() > joint_free_half;
            if joint(p.x.abs()) || joint(p.y.abs()) {
                (base, joint_shade)
            } else {
                (base, 1.0)
            }
        }
        Surface::Curtain(c, period) => (c, 0.8 + 0.2 * periodic_cos((p.x + p.y) / period)),
    }
}

/// The fractional part of a non-negative `x` (a truncating cast, not a libm call).
fn positive_fract(x: f64) -> f64 {
    x - (x as i64) as f64
}

/// cos(2 pi x) from a table of one period, for surface patterns (within 2e-4 of the exact value).
fn periodic_cos(x: f64) -> f64 {
    const STEPS: usize = 4096;
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    let table = TABLE.get_or_init(|| {
        (0..=STEPS)
            .map(|k| (std::f64::consts::TAU * k as f64 / STEPS as f64).cos())
            .collect()
    });
    let whole = x as i64 - i64::from(x < 0.0);
    let at = (x - whole as f64) * STEPS as f64;
    let k = (at as usize).min(STEPS - 1);
    table[k] + (table[k + 1] - table[k]) * (at - k as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pattern_cosine_matches_cos() {
        for k in -3000..3000 {
            let x = k as f64 * 0.00173;
            let exact = (std::f64::consts::TAU * x).cos();
            assert!((periodic_cos(x) - exact).abs() < 2e-6, "{x}");
        }
    }

    #[test]
    fn instance_codes_round_trip() {
        for i in [
            Instance::Background,
            Instance::Robot(0),
            Instance::Robot(9),
            Instance::Feet(3),
        ] {
            assert_eq!(Instance::from_code(i.code()), i);
        }
    }
}
