//! The rapier world: walls, robot bodies, substeps and sensing.

use rapier2d_f64::prelude::*;
use rayon::prelude::*;
use vswarm_spec::{Arena, RobotModel};

use crate::drive::{self, FrictionWarmStart, MotorState, WheelState};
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
    robots: Vec<Option<RobotBody>>,
    dt: f64,
    /// Whether IR rays stop at other robots (false only in ablations).
    ir_sees_robots: bool,
}

impl World {
    /// An empty arena stepped at `substep_hz` (at least 200 Hz is advised).
    pub fn new(arena: &Arena, model: &RobotModel, substep_hz: f64) -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::ZERO;
        physics.integration_parameters.dt = 1.0 / substep_hz;
        // Slow, light robots with gentle contacts at >= 200 Hz: two solver iterations hold the
        // contacts (the wall and head-on tests check penetration) at half the default's cost.
        physics.integration_parameters.num_solver_iterations = SOLVER_ITERATIONS;
        let mut world = Self {
            physics,
            model: model.clone(),
            ir: IrModel::new(&model.ir),
            wall_reflectivity: Vec::new(),
            floor: [arena.floor.width_m, arena.floor.depth_m],
            wall_gaps: arena.walls().map(|w| w.gap_m).collect(),
            bounding_radius: model.bounding_radius(),
            robots: Vec::new(),
            ir_sees_robots: true,
            dt: 1.0 / substep_hz,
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
        let dt = self.dt;
        for robot in self.robots.iter_mut().flatten() {
            robot.motors.regulate(&self.model, dt);
            let Some(body) = self.physics.bodies.get_mut(robot.body) else {
                continue;
            };
            drive::apply_floor_friction(body, &self.model, &robot.motors, &mut robot.friction, dt);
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
        let reach = self.ir.spec().range_m + self.bounding_radius;
        let [w, d] = self.floor;
        self.wall_gaps.iter().any(|g| {
            let to_face = (pose.x + g)
                .min(w + g - pose.x)
                .min(pose.y + g)
                .min(d + g - pose.y);
            to_face <= reach
        })
    }

    /// Whether another robot is close enough to `id` for an IR ray to reach it.
    fn robot_in_ir_range(&self, id: RobotId, pose: &Pose2) -> bool {
        let reach = self.ir_robot_reach();
        self.robots.iter().enumerate().any(|(other, robot)| {
            other != id
                && robot.as_ref().is_some_and(|r| {
                    let t = self.physics.bodies[r.body].translation();
                    (t.x - pose.x).powi(2) + (t.y - pose.y).powi(2) <= reach * reach
                })
        })
    }

    /// Makes the IR sensors blind to other robots (`false`): an ablation in which robots avoid
    /// walls only and meet each other by contact.
    pub fn set_ir_sees_robots(&mut self, sees: bool) {
        self.ir_sees_robots = sees;
    }

    /// Casts the three rays of each of a robot's IR sensors and returns the noise-free readings.
    pub fn ir_readings(&self, id: RobotId) -> Vec<IrReading> {
        let pose = self.pose(id);
        let robot_near = self.robot_in_ir_range(id, &pose);
        self.cast_ir(id, &pose, robot_near)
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
        let reach = self.ir_robot_reach();
        let grid = NeighbourGrid::new(&points, reach);
        let readings = |(id, pose): (usize, &Option<Pose2>)| {
            let Some(pose) = pose else {
                return Vec::new();
            };
            let mut robot_near = false;
            grid.for_each_within(points[id], reach, |other, _| robot_near |= other != id);
            self.cast_ir(id, pose, robot_near)
        };
        if poses.len() < PARALLEL_FROM {
            poses.iter().enumerate().map(readings).collect()
        } else {
            poses.par_iter().enumerate().map(readings).collect()
        }
    }

    /// The readings of robot `id` at `pose`; `robot_near` says whether another robot is within
    /// the rays' reach.
    fn cast_ir(&self, id: RobotId, pose: &Pose2, robot_near: bool) -> Vec<IrReading> {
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
                    query
                        .cast_ray(&ray, range, true)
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
