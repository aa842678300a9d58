//! Motor regulation and the wheels' and skids' friction with the floor.

use rapier2d_f64::prelude::{RigidBody, Vector};
use serde::{Deserialize, Serialize};
use vswarm_spec::RobotModel;

/// Standard gravity, m/s^2.
const GRAVITY: f64 = 9.81;

/// Passes over the wheel and skid contacts per substep. Each pass computes every contact's
/// correction from the same velocities and applies a fraction of it (a relaxed Jacobi iteration), so
/// that neither wheel is favoured and a symmetric robot drives straight.
const FRICTION_PASSES: usize = 8;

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

    /// Advances the first-order speed regulation by `dt`.
    pub fn regulate(&mut self, model: &RobotModel, dt: f64) {
        let tau = model.motors.time_constant_s;
        let blend = if tau > 0.0 {
            1.0 - (-dt / tau).exp()
        } else {
            1.0
        };
        for side in 0..2 {
            let goal = self.commanded_speed(model, self.targets[side]);
            self.regulated[side] += (goal - self.regulated[side]) * blend;
        }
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

/// Inverse effective mass of the body at `point` along unit `dir`, from the model's mass and
/// inertia (rapier computes the body's own only during its first step).
fn inverse_mass_along(body: &RigidBody, model: &RobotModel, point: Vector, dir: Vector) -> f64 {
    let r = point - world_point(body, model.body.centre_of_mass);
    1.0 / model.body.mass_kg + cross(r, dir).powi(2) / model.body.inertia_kg_m2
}

/// Applies one substep of floor friction: each wheel drives its contact towards the regulated speed
/// along the wheel and towards zero sideways, each skid resists sliding, all within the friction
/// circle `mu N dt` of the contact.
pub(crate) fn apply_floor_friction(
    body: &mut RigidBody,
    model: &RobotModel,
    motors: &MotorState,
    dt: f64,
) {
    let w = &model.wheels;
    let weight = model.body.mass_kg * GRAVITY;
    let wheel_limit = w.friction * weight * w.load_fraction / 2.0 * dt;
    let skid_limit = if w.skids.is_empty() {
        0.0
    } else {
        w.skid_friction * weight * (1.0 - w.load_fraction) / w.skids.len() as f64 * dt
    };
    let angle = body.rotation().angle();
    let forward = Vector::new(angle.cos(), angle.sin());
    let lateral = Vector::new(-forward.y, forward.x);
    let wheel_points = wheel_points(model).map(|p| world_point(body, p));
    let skid_points: Vec<Vector> = w.skids.iter().map(|p| world_point(body, *p)).collect();
    let mut wheel_impulse = [Vector::ZERO; 2];
    let mut skid_impulse = vec![Vector::ZERO; w.skids.len()];
    let mut wheel_next = [Vector::ZERO; 2];
    let mut skid_next = vec![Vector::ZERO; w.skids.len()];
    for _ in 0..FRICTION_PASSES {
        for side in 0..2 {
            let point = wheel_points[side];
            let v = body.velocity_at_point(point);
            let long_slip = v.dot(forward) - motors.regulated[side];
            let lat_slip = v.dot(lateral);
            let correction = -forward
                * (long_slip / inverse_mass_along(body, model, point, forward))
                - lateral * (lat_slip / inverse_mass_along(body, model, point, lateral));
            wheel_next[side] =
                (wheel_impulse[side] + correction * RELAXATION).clamp_length_max(wheel_limit);
        }
        for (k, &point) in skid_points.iter().enumerate() {
            let v = body.velocity_at_point(point);
            let speed = v.length();
            let correction = if speed > 1e-12 {
                let dir = v / speed;
                -dir * (speed / inverse_mass_along(body, model, point, dir))
            } else {
                Vector::ZERO
            };
            skid_next[k] = (skid_impulse[k] + correction * RELAXATION).clamp_length_max(skid_limit);
        }
        for side in 0..2 {
            body.apply_impulse_at_point(
                wheel_next[side] - wheel_impulse[side],
                wheel_points[side],
                true,
            );
            wheel_impulse[side] = wheel_next[side];
        }
        for k in 0..skid_points.len() {
            body.apply_impulse_at_point(skid_next[k] - skid_impulse[k], skid_points[k], true);
            skid_impulse[k] = skid_next[k];
        }
    }
}

/// The wheels' ground speeds along their direction, m/s.
pub(crate) fn ground_speeds(body: &RigidBody, model: &RobotModel) -> [f64; 2] {
    let angle = body.rotation().angle();
    let forward = Vector::new(angle.cos(), angle.sin());
    wheel_points(model).map(|p| body.velocity_at_point(world_point(body, p)).dot(forward))
}
