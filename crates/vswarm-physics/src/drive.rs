//! Motor regulation and the wheels' and skids' friction with the floor.

use rapier2d_f64::prelude::{RigidBody, Vector};
use serde::{Deserialize, Serialize};
use vswarm_spec::RobotModel;

/// Standard gravity, m/s^2.
const GRAVITY: f64 = 9.81;

/// Passes over the wheel and skid contacts per substep. Each pass computes every contact's
/// correction from the same velocities and applies a fraction of it (a relaxed Jacobi iteration), so
/// that neither wheel is favoured and a symmetric robot drives straight. Warm-started from the
/// previous substep's impulses, two passes give the converged answer (more change nothing in the
/// calibration figures).
const FRICTION_PASSES: usize = 2;

/// Skids the friction solve handles (the robot model allows no more).
pub const MAX_SKIDS: usize = 4;

/// Fraction of each contact's correction applied per pass.
const RELAXATION: f64 = 0.5;

/// One robot's motors: targets, per-robot calibration gain and the regulated wheel speeds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotorState {
    /// Motor targets (left, right) in Thymio units, as last commanded.
    pub targets: [i32; 2],
    /// This robot's speed gain (1 = the model's calibration).
    pub gain: f64,
    /// Regulated wheel surface speeds (left, right), m/s.
    pub regulated: [f64; 2],
}

impl MotorState {
    pub fn new(gain: f64) -> Self {
        Self {
            targets: [0, 0],
            gain,
            regulated: [0.0, 0.0],
        }
    }

    /// The surface speed a target asks for, m/s, after saturation.
    pub fn commanded_speed(&self, model: &RobotModel, target: i32) -> f64 {
        let m = &model.motors;
        let units = (target as f64).clamp(-m.saturation_units, m.saturation_units);
        let per_unit = if units >= 0.0 {
            m.forward_mm_s_per_unit
        } else {
            m.backward_mm_s_per_unit
        };
        units * per_unit * self.gain / 1000.0
    }

    /// Advances the first-order speed regulation by one substep, whose [`regulation_blend`] is
    /// `blend`.
    pub(crate) fn regulate(&mut self, model: &RobotModel, blend: f64) {
        for side in 0..2 {
            let goal = self.commanded_speed(model, self.targets[side]);
            self.regulated[side] += (goal - self.regulated[side]) * blend;
        }
    }
}

/// The fraction of the way to its goal a regulated speed moves in `dt` (the lag's step response).
pub(crate) fn regulation_blend(model: &RobotModel, dt: f64) -> f64 {
    let tau = model.motors.time_constant_s;
    if tau > 0.0 {
        1.0 - (-dt / tau).exp()
    } else {
        1.0
    }
}

/// What the wheels do, for recording: regulated surface speed and speed over ground.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WheelState {
    /// Regulated surface speeds (left, right), m/s.
    pub regulated: [f64; 2],
    /// Speeds of the wheel contacts over the floor along the wheel direction, m/s.
    pub ground: [f64; 2],
}

impl WheelState {
    /// Longitudinal slip (surface minus ground speed) of each wheel, m/s.
    pub fn slip(&self) -> [f64; 2] {
        [
            self.regulated[0] - self.ground[0],
            self.regulated[1] - self.ground[1],
        ]
    }
}

/// Wheel contact points (left, right) in body coordinates.
pub(crate) fn wheel_points(model: &RobotModel) -> [[f64; 2]; 2] {
    let half = model.wheels.track_m / 2.0;
    [[0.0, half], [0.0, -half]]
}

fn world_point(body: &RigidBody, local: [f64; 2]) -> Vector {
    body.position()
        .transform_point(Vector::new(local[0], local[1]))
}

fn cross(a: Vector, b: Vector) -> f64 {
    a.x * b.y - a.y * b.x
}

/// A wheel contact's lever arm from the centre of mass and its effective masses along the wheel
/// and sideways.
struct Contact {
    lever: Vector,
    effective_mass: [f64; 2],
}

/// The body's velocity state during the friction solve, in the arena frame.
struct Motion {
    linear: Vector,
    angular: f64,
    inv_mass: f64,
    inv_inertia: f64,
}

impl Motion {
    fn at(&self, lever: Vector) -> Vector {
        self.linear + Vector::new(-lever.y, lever.x) * self.angular
    }

    fn push(&mut self, lever: Vector, impulse: Vector) {
        self.linear += impulse * self.inv_mass;
        self.angular += cross(lever, impulse) * self.inv_inertia;
    }

    fn inverse_mass_along(&self, lever: Vector, dir: Vector) -> f64 {
        self.inv_mass + cross(lever, dir).powi(2) * self.inv_inertia
    }
}

/// The friction impulses of the previous substep in body coordinates (forward, left), the solve's
/// starting point: in steady motion they are the answer, so a few passes suffice.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrictionWarmStart {
    wheels: [[f64; 2]; 2],
    skids: [[f64; 2]; MAX_SKIDS],
}

/// What the floor friction of one substep takes from the robot model alone: the same for every
/// robot and substep.
pub(crate) struct FloorGrip {
    /// The largest impulses a wheel's and a skid's contact take in a substep (`mu N dt`).
    wheel_limit: f64,
    skid_limit: f64,
    inv_mass: f64,
    inv_inertia: f64,
}

impl FloorGrip {
    /// The grip of `model`'s robots in substeps of `dt`.
    pub(crate) fn of(model: &RobotModel, dt: f64) -> Self {
        let w = &model.wheels;
        let weight = model.body.mass_kg * GRAVITY;
        Self {
            wheel_limit: w.friction * weight * w.load_fraction / 2.0 * dt,
            skid_limit: if w.skids.is_empty() {
                0.0
            } else {
                w.skid_friction * weight * (1.0 - w.load_fraction) / w.skids.len() as f64 * dt
            },
            inv_mass: 1.0 / model.body.mass_kg,
            inv_inertia: 1.0 / model.body.inertia_kg_m2,
        }
    }
}

/// Applies one substep of floor friction: each wheel drives its contact towards the regulated speed
/// along the wheel and towards zero sideways, each skid resists sliding, all within the friction
/// circle `mu N dt` of the contact.
///
/// The solve works on a copy of the body's velocity with the model's mass and inertia (rapier
/// computes the body's own only during its first step) and writes the result back once.
/// `grip` is the substep's [`FloorGrip`].
pub(crate) fn apply_floor_friction(
    body: &mut RigidBody,
    model: &RobotModel,
    grip: &FloorGrip,
    motors: &MotorState,
    warm: &mut FrictionWarmStart,
) {
    let w = &model.wheels;
    let (wheel_limit, skid_limit) = (grip.wheel_limit, grip.skid_limit);
    let forward = heading_vector(body);
    let lateral = Vector::new(-forward.y, forward.x);
    let com = world_point(body, model.body.centre_of_mass);
    let mut motion = Motion {
        linear: body.linvel(),
        angular: body.angvel(),
        inv_mass: grip.inv_mass,
        inv_inertia: grip.inv_inertia,
    };
    let contact = |p: [f64; 2]| {
        let lever = world_point(body, p) - com;
        Contact {
            effective_mass: [
                1.0 / motion.inverse_mass_along(lever, forward),
                1.0 / motion.inverse_mass_along(lever, lateral),
            ],
            lever,
        }
    };
    // Two calls rather than `array::map`, which left each wheel to an out-of-line call (2 % of
    // a ten-robot run).
    let [left, right] = wheel_points(model);
    let wheels = [contact(left), contact(right)];
    // Skids resist sliding in whatever direction; their effective mass is taken for the direction
    // of the largest inverse mass (across the lever arm), which under-corrects rather than
    // overshoots.
    let mut skids = [(Vector::ZERO, 0.0); MAX_SKIDS];
    let skid_count = w.skids.len().min(MAX_SKIDS);
    for (slot, p) in skids.iter_mut().zip(&w.skids) {
        let lever = world_point(body, *p) - com;
        let inverse = motion.inv_mass + lever.length_squared() * motion.inv_inertia;
        *slot = (lever, 1.0 / inverse);
    }
    let skids = &skids[..skid_count];

    let to_world = |local: [f64; 2]| forward * local[0] + lateral * local[1];
    let to_local = |v: Vector| [v.dot(forward), v.dot(lateral)];
    let mut wheel_impulse = [Vector::ZERO; 2];
    let mut skid_impulse = [Vector::ZERO; MAX_SKIDS];
    for side in 0..2 {
        wheel_impulse[side] = to_world(warm.wheels[side]).clamp_length_max(wheel_limit);
        motion.push(wheels[side].lever, wheel_impulse[side]);
    }
    for (k, &(lever, _)) in skids.iter().enumerate() {
        skid_impulse[k] = to_world(warm.skids[k]).clamp_length_max(skid_limit);
        motion.push(lever, skid_impulse[k]);
    }
    let mut wheel_next = wheel_impulse;
    let mut skid_next = skid_impulse;
    for _ in 0..FRICTION_PASSES {
        for side in 0..2 {
            let c = &wheels[side];
            let v = motion.at(c.lever);
            let long_slip = v.dot(forward) - motors.regulated[side];
            let lat_slip = v.dot(lateral);
            let correction = -forward * (long_slip * c.effective_mass[0])
                - lateral * (lat_slip * c.effective_mass[1]);
            wheel_next[side] =
                (wheel_impulse[side] + correction * RELAXATION).clamp_length_max(wheel_limit);
        }
        for (k, &(lever, effective_mass)) in skids.iter().enumerate() {
            let correction = -motion.at(lever) * effective_mass;
            skid_next[k] = (skid_impulse[k] + correction * RELAXATION).clamp_length_max(skid_limit);
        }
        for side in 0..2 {
            motion.push(wheels[side].lever, wheel_next[side] - wheel_impulse[side]);
            wheel_impulse[side] = wheel_next[side];
        }
        for (k, &(lever, _)) in skids.iter().enumerate() {
            motion.push(lever, skid_next[k] - skid_impulse[k]);
            skid_impulse[k] = skid_next[k];
        }
    }
    warm.wheels = wheel_impulse.map(to_local);
    for (k, impulse) in skid_impulse.iter().enumerate().take(skids.len()) {
        warm.skids[k] = to_local(*impulse);
    }
    body.set_linvel(motion.linear, true);
    body.set_angvel(motion.angular, true);
}

/// The unit vector along the body's heading.
fn heading_vector(body: &RigidBody) -> Vector {
    let r = body.rotation();
    Vector::new(r.re, r.im)
}

/// The wheels' ground speeds along their direction, m/s.
pub(crate) fn ground_speeds(body: &RigidBody, model: &RobotModel) -> [f64; 2] {
    let forward = heading_vector(body);
    wheel_points(model).map(|p| body.velocity_at_point(world_point(body, p)).dot(forward))
}
