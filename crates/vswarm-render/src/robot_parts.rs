//! The swarm robot as 3D shapes with their surface colours: the Thymio's white body with its dark
//! front sensor strip and its wheels, the scaffold carrying Pi, battery and camera.

use parry3d_f64::math::Vector;
use vswarm_spec::RobotModel;

use crate::solid::{Column, Solid};

/// One rigid part of a robot in body coordinates (x forward, y left, z up, metres), placed
/// without turning.
#[derive(Clone)]
pub struct Part {
    pub shape: Solid,
    pub offset: Vector,
    pub kind: PartKind,
    /// The vertical cylinder holding the part, body frame.
    pub column: Column,
}

/// What a part is, for its colouring.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PartKind {
    Body,
    Scaffold,
    Camera,
}

/// Surface colours of the robot's parts, linear RGB in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotColours {
    pub body: [f64; 3],
    pub sensor_strip: [f64; 3],
    pub wheel: [f64; 3],
    pub scaffold: [f64; 3],
    pub pi_board: [f64; 3],
    pub battery: [f64; 3],
    pub camera: [f64; 3],
}

/// The white Thymio with its dark strip and tyres; the add-ons' colours, which no published
/// number fixes, are the ones the real detector recognises best (README, realism): a white
/// scaffold, a black battery and camera.
impl Default for RobotColours {
    fn default() -> Self {
        Self {
            body: [0.85, 0.85, 0.83],
            sensor_strip: [0.1, 0.1, 0.1],
            wheel: [0.11, 0.11, 0.11],
            scaffold: [0.95, 0.95, 0.95],
            pi_board: [0.33, 0.37, 0.12],
            battery: [0.01, 0.01, 0.01],
            camera: [0.01, 0.01, 0.01],
        }
    }
}

/// Half-length (along the heading) and half-width of the scaffold on the Thymio, m: an upright
/// plate 11 cm long and 3 cm wide, the build the real detector recognises best (README, realism).
pub const SCAFFOLD_HALF_M: [f64; 2] = [0.056, 0.015];

/// The robot's parts: the footprint prism up to the Thymio's height, the scaffold box of
/// half-extents `scaffold_half_m` (length, width) up to the full height, and the camera block at
/// the mount.
pub fn robot_parts(model: &RobotModel, scaffold_half_m: [f64; 2]) -> Vec<Part> {
    let thymio_top = model.body.thymio_height_m;
    let scaffold_half = Vector::new(
        scaffold_half_m[0],
        scaffold_half_m[1],
        0.5 * (model.body.height_m - thymio_top - 0.02),
    );
    let scaffold_centre = Vector::new(-0.005, 0.0, thymio_top + scaffold_half.z);
    let m = &model.camera.mount;
    let camera_half = Vector::new(0.012, 0.015, 0.012);
    let camera_centre = Vector::new(m.x_m - camera_half.x, m.y_m, m.height_m);
    vec![
        Part::new(
            Solid::prism(&model.body.footprint, 0.0, thymio_top),
            Vector::ZERO,
            PartKind::Body,
        ),
        Part::new(
            Solid::cuboid(scaffold_half),
            scaffold_centre,
            PartKind::Scaffold,
        ),
        Part::new(Solid::cuboid(camera_half), camera_centre, PartKind::Camera),
    ]
}

impl Part {
    fn new(shape: Solid, offset: Vector, kind: PartKind) -> Self {
        Self {
            column: shape.column().shifted(offset),
            shape,
            offset,
            kind,
        }
    }
}

/// The colour of a part at a hit point in body coordinates, with its outward normal.
pub fn part_colour(
    kind: PartKind,
    p: Vector,
    n: Vector,
    model: &RobotModel,
    c: &RobotColours,
) -> [f64; 3] {
    match kind {
        PartKind::Body => {
            let front_face = n.x > 0.5;
            let side_face = n.y.abs() > 0.7;
            if front_face && (0.02..0.04).contains(&p.z) {
                return c.sensor_strip;
            }
            let wheel_radius = model.wheels.radius_m;
            if side_face && p.x.hypot(p.z - wheel_radius) < wheel_radius {
                return c.wheel;
            }
            c.body
        }
        PartKind::Scaffold => {
            let top = model.body.height_m;
            if n.x.abs() > 0.7 && p.z > top - 0.07 && p.z < top - 0.05 {
                c.pi_board
            } else if n.y.abs() > 0.7 && p.z < model.body.thymio_height_m + 0.05 {
                c.battery
            } else {
                c.scaffold
            }
        }
        PartKind::Camera => c.camera,
    }
}
