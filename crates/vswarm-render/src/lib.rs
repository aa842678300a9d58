//! The scene renderer: what a robot's camera records. It ray-casts the raw fisheye frame of the
//! arena (floor, the 8 cm inner and 40 cm outer walls, the room beyond with curtains and people's
//! feet) and of the robots (white Thymio body with its dark sensor strip and wheels, the scaffold
//! with Pi, battery and camera), with lighting, exposure and sensor noise; unwarps it with the
//! robot's maps as onboard; and returns the unwarped frame's instance buffer and every robot's
//! exact visible box, the ground truth for `render+gt` and for datasets.
//!
//! Not the camera geometry (`vswarm-camera`) and not detection (`vswarm-detector`).

mod look;
mod robot_parts;
mod scene;
mod shell;
mod solid;
mod truth;
mod view;

pub use look::{Look, motion_blur};
pub use robot_parts::RobotColours;
pub use scene::{FrameObjects, Instance, Scene, SceneOptions};
pub use truth::{TruthBox, boxes_from_instances, iou};
pub use view::{LabelledView, RobotCamera, View, render_labelled_view, render_view};

/// A robot's pose on the floor: x, y (m) and heading (rad, counter-clockwise from +x).
pub type FloorPose = [f64; 3];
