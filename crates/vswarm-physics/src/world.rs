//! The rapier world: walls, robot bodies, substeps and sensing.

use rapier2d_f64::prelude::*;
use rayon::prelude::*;
use vswarm_spec::{Arena, RobotModel};

use crate::drive::{self, FrictionWarmStart, MotorState, WheelState};
use crate::first_hit::{Undecided, first_hit_among};
use crate::ir::{IrHit, IrModel, IrReading, IrTarget};
use crate::neighbours::NeighbourGrid;
use crate::pose::Pose2;

/// Index of a robot in the world, stable for the robot's lifetime.
pub type RobotId = usize;

/// Rapier solver iterations per substep.
const SOLVER_ITERATIONS: usize = 2;

/// Swarms from this size on have their sensors worked in parallel: below it, handing the work
/// to the thread pool costs more than it saves.
pub const PARALLEL_FROM: usize = 64;

/// `user_data` of wall colliders; robot colliders carry their id + 1.
const WALL_USER_DATA: u128 = 0;

/// Shapes at most this far apart count as touching, m (contacts hold bodies within about a
/// tenth of a millimetre of each other).
pub const TOUCH_DISTANCE_M: f64 = 0.001;

/// What a robot's body touches.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Touching {
    /// A wall.
    pub wall: bool,
    /// Other robots, by id in increasing order.
    pub robots: Vec<RobotId>,
}

struct RobotBody {
    body: RigidBodyHandle,
    collider: ColliderHandle,
    motors: MotorState,
    friction: FrictionWarmStart,
}

/// Finds what a ray hits first within a range: the scene query and the candidates a ray can hit.
type RayCaster = fn(&QueryPipeline, &[ColliderHandle], &Ray, f64) -> Option<(ColliderHandle, f64)>;

/// The first hit among the candidates, through the whole arena's tree where the candidates
/// alone cannot tell: always the tree's answer.
fn first_hit(
    query: &QueryPipeline,
    candidates: &[ColliderHandle],
    ray: &Ray,
    range: f64,
) -> Option<(ColliderHandle, f64)> {
    first_hit_among(query, candidates, ray, range)
        .unwrap_or_else(|Undecided| query.cast_ray(ray, range, true))
}

/// How far from a robot's origin (whose footprint reaches `bounding_radius`) the rays of `ir`
/// certainly end, wherever its sensors sit, with a margin far beyond rounding.
fn ir_ray_reach(ir: &IrModel, bounding_radius: f64) -> f64 {
    let origin_to_sensor = ir
        .spec()
        .sensors
        .iter()
        .map(|s| s.x_m.hypot(s.y_m))
        .fold(bounding_radius, f64::max);
    (ir.spec().range_m + origin_to_sensor) * (1.0 + 1e-9) + 1e-9
}

/// The physical world of one run.
pub struct World {
    physics: PhysicsWorld,
    model: RobotModel,
    ir: IrModel,
    wall_reflectivity: Vec<(ColliderHandle, f64)>,
    /// Floor size and the gaps of the walls' inner faces outside its border.
    floor: [f64; 2],
    wall_gaps: Vec<f64>,
    bounding_radius: f64,
    /// How far from a robot's origin its IR rays certainly end ([`ir_ray_reach`]).
    ir_ray_reach: f64,
    robots: Vec<Option<RobotBody>>,
    dt: f64,
    /// The motor lag's step response over one substep ([`drive::regulation_blend`]).
    regulation_blend: f64,
    /// The floor's grip in one substep, the same for every robot.
    grip: drive::FloorGrip,
    /// Whether IR rays stop at other robots (false only in ablations).
    ir_sees_robots: bool,
}

impl World {
    /// An empty arena stepped at `substep_hz` (at least 200 Hz is advised).
    pub fn new(arena: &Arena, model: &RobotModel, substep_hz: f64) -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::ZERO;
        let dt = 1.0 / substep_hz;
        physics.integration_parameters.dt = dt;
        // Slow, light robots with gentle contacts at >= 200 Hz: two solver iterations hold the
        // contacts (the wall and head-on tests check penetration) at half the default's cost.
        physics.integration_parameters.num_solver_iterations = SOLVER_ITERATIONS;
        let ir = IrModel::new(&model.ir);
        let bounding_radius = model.bounding_radius();
        let mut world = Self {
            physics,
            model: model.clone(),
            ir_ray_reach: ir_ray_reach(&ir, bounding_radius),
            ir,
            wall_reflectivity: Vec::new(),
            floor: [arena.floor.width_m, arena.floor.depth_m],
            wall_gaps: arena.walls().map(|w| w.gap_m).collect(),
            bounding_radius,
            robots: Vec::new(),
            ir_sees_robots: true,
            dt,
            regulation_blend: drive::regulation_blend(model, dt),
            grip: drive::FloorGrip::of(model, dt),
        };
        world.add_walls(arena);
        world
    }

    fn add_walls(&mut self, arena: &Arena) {
        let (w, d) = (arena.floor.width_m, arena.floor.depth_m);
        for wall in arena.walls() {
            let t = wall.thickness_m;
            let g = wall.gap_m;
            // Four slabs whose inner faces are `gap` outside the floor's border.
            let slabs = [
                ((w / 2.0, -g - t / 2.0), (w / 2.0 + g + t, t / 2.0)),
                ((w / 2.0, d + g + t / 2.0), (w / 2.0 + g + t, t / 2.0)),
                ((-g - t / 2.0, d / 2.0), (t / 2.0, d / 2.0 + g + t)),
                ((w + g + t / 2.0, d / 2.0), (t / 2.0, d / 2.0 + g + t)),
            ];
            for ((cx, cy), (hx, hy)) in slabs {
                let collider = ColliderBuilder::cuboid(hx, hy)
                    .translation(Vector::new(cx, cy))
                    .friction(self.model.contact.friction)
                    .restitution(self.model.contact.restitution)
                    .user_data(WALL_USER_DATA)
                    .build();
                let handle = self.physics.colliders.insert(collider);
                self.wall_reflectivity.push((handle, wall.ir_reflectivity));
            }
        }
    }

    /// Adds a robot at `pose` with speed gain `gain` (1 = the model's calibration).
    pub fn add_robot(&mut self, pose: Pose2, gain: f64) -> RobotId {
        let id = self.robots.len();
        let b = &self.model.body;
        let com = Vector::new(b.centre_of_mass[0], b.centre_of_mass[1]);
        let body = RigidBodyBuilder::dynamic()
            .translation(Vector::new(pose.x, pose.y))
            .rotation(pose.theta)
            .additional_mass_properties(MassProperties::new(com, b.mass_kg, b.inertia_kg_m2))
            .can_sleep(false)
            .build();
        let points: Vec<Vector> = b
            .footprint
            .iter()
            .map(|p| Vector::new(p[0], p[1]))
            .collect();
        let collider = ColliderBuilder::convex_hull(&points)
            .expect("validated footprint is a polygon")
            .density(0.0)
            .friction(self.model.contact.friction)
            .restitution(self.model.contact.restitution)
            .user_data(id as u128 + 1);
        let (handle, collider) = self.physics.insert(body, collider);
        self.robots.push(Some(RobotBody {
            body: handle,
            collider,
            motors: MotorState::new(gain),
            friction: FrictionWarmStart::default(),
        }));
        self.refresh_queries();
        id
    }

    /// Takes a robot out of the arena.
    pub fn remove_robot(&mut self, id: RobotId) {
        if let Some(robot) = self.robots.get_mut(id).and_then(Option::take) {
            self.physics.remove_body_with_colliders(robot.body, true);
            self.refresh_queries();
        }
    }

    /// Brings the scene queries (IR ray casts) up to date after bodies were added or removed.
    fn refresh_queries(&mut self) {
        self.physics.detect_collisions(&(), &());
    }

    /// Whether `id` is in the arena.
    pub fn has_robot(&self, id: RobotId) -> bool {
        self.robots.get(id).is_some_and(Option::is_some)
    }

    /// Ids of the robots in the arena, in order.
    pub fn robot_ids(&self) -> impl Iterator<Item = RobotId> + '_ {
        (0..self.robots.len()).filter(|&i| self.has_robot(i))
    }

    /// Number of ids handed out (present and removed robots).
    pub fn id_count(&self) -> usize {
        self.robots.len()
    }

    fn robot(&self, id: RobotId) -> &RobotBody {
        self.robots[id].as_ref().expect("robot is in the arena")
    }

    /// The robot model every robot follows.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The IR response model.
    pub fn ir_model(&self) -> &IrModel {
        &self.ir
    }

    /// The substep length, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Sets a robot's motor targets (left, right), Thymio units.
    pub fn set_motor_targets(&mut self, id: RobotId, left: i32, right: i32) {
        if let Some(Some(robot)) = self.robots.get_mut(id) {
            robot.motors.targets = [left, right];
        }
    }

    /// A robot's motor state.
    pub fn motors(&self, id: RobotId) -> &MotorState {
        &self.robot(id).motors
    }

    /// Advances the world by one substep.
    pub fn step(&mut self) {
        for robot in self.robots.iter_mut().flatten() {
            robot.motors.regulate(&self.model, self.regulation_blend);
            let Some(body) = self.physics.bodies.get_mut(robot.body) else {
                continue;
            };
            let (motors, warm) = (&robot.motors, &mut robot.friction);
            drive::apply_floor_friction(body, &self.model, &self.grip, motors, warm);
        }
        self.physics.step();
    }

    /// A robot's pose (the wheel axle's middle and heading).
    pub fn pose(&self, id: RobotId) -> Pose2 {
        let body = &self.physics.bodies[self.robot(id).body];
        let t = body.translation();
        Pose2::new(t.x, t.y, body.rotation().angle())
    }

    /// A robot's linear speed along its heading, m/s, and turn rate, rad/s.
    pub fn velocity(&self, id: RobotId) -> (f64, f64) {
        let body = &self.physics.bodies[self.robot(id).body];
        let angle = body.rotation().angle();
        let v = body.linvel();
        (v.x * angle.cos() + v.y * angle.sin(), body.angvel())
    }

    /// A robot's regulated and ground wheel speeds.
    pub fn wheels(&self, id: RobotId) -> WheelState {
        let robot = self.robot(id);
        let body = &self.physics.bodies[robot.body];
        WheelState {
            regulated: robot.motors.regulated,
            ground: drive::ground_speeds(body, &self.model),
        }
    }

    /// What a robot's body touches after the last substep: the shapes of the pairs the physics
    /// tracks for it, at most [`TOUCH_DISTANCE_M`] apart at their current poses (the contact
    /// manifolds' own distances are kept from their last full update, so they go stale while
    /// bodies rest against each other).
    pub fn touching(&self, id: RobotId) -> Touching {
        let own = self.robot(id).collider;
        let me = &self.physics.colliders[own];
        let mut touching = Touching::default();
        for pair in self.physics.contact_pairs_with(own) {
            let other = if pair.collider1 == own {
                pair.collider2
            } else {
                pair.collider1
            };
            let them = &self.physics.colliders[other];
            let apart = rapier2d_f64::parry::query::distance(
                me.position(),
                me.shape(),
                them.position(),
                them.shape(),
            )
            .map_or(f64::INFINITY, |d| d.distance);
            if apart > TOUCH_DISTANCE_M {
                continue;
            }
            match them.user_data {
                WALL_USER_DATA => touching.wall = true,
                data => touching.robots.push(data as usize - 1),
            }
        }
        touching.robots.sort_unstable();
        touching
    }

    /// How far from a robot's origin another robot's origin can be for an IR ray to reach it:
    /// sensors sit within the footprint's radius of the origin, and so does what they hit.
    fn ir_robot_reach(&self) -> f64 {
        self.ir.spec().range_m + 2.0 * self.bounding_radius
    }

    /// Whether a wall face is close enough to a robot at `pose` for an IR ray to reach it.
    fn wall_in_ir_range(&self, pose: &Pose2) -> bool {
        self.wall_within(pose, self.ir.spec().range_m + self.bounding_radius)
    }

    /// Whether a wall face is within `reach` of `pose`.
    fn wall_within(&self, pose: &Pose2, reach: f64) -> bool {
        let [w, d] = self.floor;
        self.wall_gaps.iter().any(|g| {
            let to_face = (pose.x + g)
                .min(w + g - pose.x)
                .min(pose.y + g)
                .min(d + g - pose.y);
            to_face <= reach
        })
    }

    /// The other robots any IR ray of `id` at `pose` can hit (by id), and whether one is within
    /// [`ir_robot_reach`](Self::ir_robot_reach), the test for casting rays at all.
    fn robots_in_ir_range(&self, id: RobotId, pose: &Pose2) -> (Vec<RobotId>, bool) {
        let (reach, candidate_reach) = (self.ir_robot_reach(), self.ir_candidate_reach());
        let mut robot_near = false;
        let mut near = Vec::new();
        for (other, robot) in self.robots.iter().enumerate() {
            let Some(robot) = robot.as_ref().filter(|_| other != id) else {
                continue;
            };
            let t = self.physics.bodies[robot.body].translation();
            let d2 = (t.x - pose.x).powi(2) + (t.y - pose.y).powi(2);
            robot_near |= d2 <= reach * reach;
            if d2 <= candidate_reach * candidate_reach {
                near.push(other);
            }
        }
        (near, robot_near)
    }

    /// How far from a robot's origin another robot's origin can be for any IR ray to hit it.
    fn ir_candidate_reach(&self) -> f64 {
        self.ir_ray_reach + self.bounding_radius * (1.0 + 1e-9)
    }

    /// Makes the IR sensors blind to other robots (`false`): an ablation in which robots avoid
    /// walls only and meet each other by contact.
    pub fn set_ir_sees_robots(&mut self, sees: bool) {
        self.ir_sees_robots = sees;
    }

    /// Casts the three rays of each of a robot's IR sensors and returns the noise-free readings.
    pub fn ir_readings(&self, id: RobotId) -> Vec<IrReading> {
        let pose = self.pose(id);
        let (near, robot_near) = self.robots_in_ir_range(id, &pose);
        self.cast_ir(id, &pose, robot_near, &near)
    }

    /// [`ir_readings`](Self::ir_readings) of every robot, indexed by id (empty for ids no longer
    /// in the arena): neighbours found through a grid, the rays cast in parallel. The same
    /// readings as one call per robot, whatever the thread count.
    pub fn ir_readings_all(&self) -> Vec<Vec<IrReading>> {
        let poses: Vec<Option<Pose2>> = (0..self.robots.len())
            .map(|id| self.has_robot(id).then(|| self.pose(id)))
            .collect();
        let points: Vec<[f64; 2]> = poses
            .iter()
            .map(|p| p.map_or([f64::NAN, f64::NAN], |p| [p.x, p.y]))
            .collect();
        let (reach, candidate_reach) = (self.ir_robot_reach(), self.ir_candidate_reach());
        let grid = NeighbourGrid::new(&points, candidate_reach);
        let readings = |(id, pose): (usize, &Option<Pose2>)| {
            let Some(pose) = pose else {
                return Vec::new();
            };
            let mut robot_near = false;
            let mut near = Vec::new();
            grid.for_each_within(points[id], candidate_reach, |other, d2| {
                if other != id {
                    robot_near |= d2 <= reach * reach;
                    near.push(other);
                }
            });
            near.sort_unstable();
            self.cast_ir(id, pose, robot_near, &near)
        };
        if poses.len() < PARALLEL_FROM {
            poses.iter().enumerate().map(readings).collect()
        } else {
            poses.par_iter().enumerate().map(readings).collect()
        }
    }

    /// The readings of robot `id` at `pose`: `robot_near` says whether another robot is within
    /// [`ir_robot_reach`](Self::ir_robot_reach), `near` are all the robots a ray can hit.
    fn cast_ir(
        &self,
        id: RobotId,
        pose: &Pose2,
        robot_near: bool,
        near: &[RobotId],
    ) -> Vec<IrReading> {
        self.cast_ir_with(id, pose, robot_near, near, first_hit)
    }

    /// [`cast_ir`](Self::cast_ir) with `cast(query, candidates, ray, range)` finding what each
    /// ray hits first.
    fn cast_ir_with(
        &self,
        id: RobotId,
        pose: &Pose2,
        robot_near: bool,
        near: &[RobotId],
        cast: RayCaster,
    ) -> Vec<IrReading> {
        let robot = self.robot(id);
        let sensors = self.ir.spec().sensors.len();
        if !(robot_near || self.wall_in_ir_range(pose)) {
            return vec![IrReading::default(); sensors];
        }
        let walls_only = |_: ColliderHandle, c: &Collider| c.user_data == WALL_USER_DATA;
        let mut filter = QueryFilter::default().exclude_rigid_body(robot.body);
        if !self.ir_sees_robots {
            filter = filter.predicate(&walls_only);
        }
        let query = self.physics.broad_phase.as_query_pipeline(
            self.physics.narrow_phase.query_dispatcher(),
            &self.physics.bodies,
            &self.physics.colliders,
            filter,
        );
        // Everything a ray can hit: the robots within reach and, near a wall, the walls.
        let mut candidates: Vec<ColliderHandle> = near
            .iter()
            .filter_map(|&other| self.robots[other].as_ref().map(|r| r.collider))
            .collect();
        if self.wall_within(pose, self.ir_ray_reach) {
            candidates.extend(self.wall_reflectivity.iter().map(|(handle, _)| *handle));
        }
        let range = self.ir.spec().range_m;
        let angles = self.ir.ray_angles();
        self.ir
            .spec()
            .sensors
            .iter()
            .map(|sensor| {
                let origin = pose.transform_point([sensor.x_m, sensor.y_m]);
                let rays = angles.map(|a| {
                    let dir = pose.direction(sensor.heading_rad + a);
                    let ray = Ray::new(
                        Vector::new(origin[0], origin[1]),
                        Vector::new(dir[0], dir[1]),
                    );
                    cast(&query, &candidates, &ray, range)
                        .map(|(handle, toi)| self.hit(handle, toi))
                });
                IrReading {
                    value: self.ir.value(&rays),
                    rays,
                }
            })
            .collect()
    }

    fn hit(&self, handle: ColliderHandle, distance_m: f64) -> IrHit {
        let data = self.physics.colliders[handle].user_data;
        if data == WALL_USER_DATA {
            let reflectivity = self
                .wall_reflectivity
                .iter()
                .find(|(h, _)| *h == handle)
                .map_or(1.0, |(_, r)| *r);
            IrHit {
                distance_m,
                target: IrTarget::Wall,
                reflectivity,
            }
        } else {
            IrHit {
                distance_m,
                target: IrTarget::Robot(data as usize - 1),
                reflectivity: self.model.body.ir_reflectivity,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    fn load(kind: &str, name: &str) -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../{kind}/{name}.toml"))
    }

    fn tree_only(
        query: &QueryPipeline,
        _: &[ColliderHandle],
        ray: &Ray,
        range: f64,
    ) -> Option<(ColliderHandle, f64)> {
        query.cast_ray(ray, range, true)
    }

    /// A crowd pressed together and against the walls of the 9 x 6 m arena, its bodies moved
    /// since the tree's boxes were last fitted: every ray the candidates decide gets the tree's
    /// collider and distance to the bit, and so does every reading, with and without robots seen.
    #[test]
    fn the_near_colliders_give_every_ray_the_trees_hit() {
        let model = vswarm_spec::load_robot_model(&load("robot_models", "thymio2")).unwrap();
        let arena = vswarm_spec::load_arena(&load("arenas", "vswarm_9x6")).unwrap();
        let mut world = World::new(&arena, &model, 200.0);
        for k in 0..240usize {
            // Rows 0.13 m apart along the bottom and left walls, headings all round.
            let (row, column) = (k / 40, k % 40);
            let x = 0.09 + 0.13 * column as f64 + 0.01 * (row % 2) as f64;
            let pose = Pose2::new(x, 0.09 + 0.13 * row as f64, 0.7 * k as f64);
            let id = world.add_robot(pose, 1.0);
            world.set_motor_targets(id, 150 + (k % 7) as i32 * 20, 150 - (k % 5) as i32 * 40);
        }
        world.remove_robot(33);
        let (mut decided, mut hits) = (0, 0);
        for round in 0..6 {
            for _ in 0..37 {
                world.step();
            }
            world.set_ir_sees_robots(round % 3 != 2);
            let all_colliders: Vec<ColliderHandle> =
                world.physics.colliders.iter().map(|(h, _)| h).collect();
            let range = world.ir.spec().range_m;
            for id in world.robot_ids() {
                let pose = world.pose(id);
                let (near, robot_near) = world.robots_in_ir_range(id, &pose);
                assert_eq!(
                    world.cast_ir(id, &pose, robot_near, &near),
                    world.cast_ir_with(id, &pose, robot_near, &near, tree_only),
                    "robot {id} in round {round}"
                );
                // Rays from the robot's front sensor all round, every collider a candidate.
                let query = world.physics.broad_phase.as_query_pipeline(
                    world.physics.narrow_phase.query_dispatcher(),
                    &world.physics.bodies,
                    &world.physics.colliders,
                    QueryFilter::default().exclude_rigid_body(world.robot(id).body),
                );
                let origin = pose.transform_point([0.0795, 0.0]);
                for step in 0..24 {
                    let dir = pose.direction(step as f64 * std::f64::consts::TAU / 24.0);
                    let ray = Ray::new(
                        Vector::new(origin[0], origin[1]),
                        Vector::new(dir[0], dir[1]),
                    );
                    let tree = query.cast_ray(&ray, range, true);
                    hits += usize::from(tree.is_some());
                    if let Ok(hit) = first_hit_among(&query, &all_colliders, &ray, range) {
                        assert_eq!(hit, tree, "robot {id}, ray {step}");
                        decided += usize::from(hit.is_some());
                    }
                }
            }
        }
        assert!(
            decided * 100 >= hits * 99,
            "{decided} of {hits} hits decided"
        );
    }

    /// A body moved since the tree last fitted its box can be hit before the ray enters that
    /// box: the candidates then leave the ray to the tree rather than answer for it.
    #[test]
    fn a_shape_hit_before_its_trees_box_leaves_the_ray_to_the_tree() {
        let model = vswarm_spec::load_robot_model(&load("robot_models", "thymio2")).unwrap();
        let arena = vswarm_spec::load_arena(&load("arenas", "open_30x30")).unwrap();
        let mut world = World::new(&arena, &model, 200.0);
        let range = world.ir.spec().range_m;
        let front = 0.0795;
        let back = model
            .body
            .footprint
            .iter()
            .map(|p| p[0])
            .fold(0.0, f64::min);
        let ahead = world.add_robot(Pose2::new(10.0, 10.0, 0.0), 1.0);
        let at = |gap: f64| 10.0 + front + gap - back;
        let other = world.add_robot(Pose2::new(at(0.8 * range), 10.0, 0.0), 1.0);
        let collider = world.robot(other).collider;
        world.physics.colliders[collider].set_translation(Vector::new(at(0.3 * range), 10.0));
        let query = world.physics.broad_phase.as_query_pipeline(
            world.physics.narrow_phase.query_dispatcher(),
            &world.physics.bodies,
            &world.physics.colliders,
            QueryFilter::default().exclude_rigid_body(world.robot(ahead).body),
        );
        let ray = Ray::new(Vector::new(10.0 + front, 10.0), Vector::new(1.0, 0.0));
        assert_eq!(
            first_hit_among(&query, &[collider], &ray, range),
            Err(Undecided)
        );
        let tree = query.cast_ray(&ray, range, true);
        assert!(
            tree.is_some_and(|(_, d)| (d - 0.3 * range).abs() < 1e-9),
            "{tree:?}"
        );
        assert_eq!(first_hit(&query, &[collider], &ray, range), tree);
    }
}
