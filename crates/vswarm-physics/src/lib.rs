//! The physical side of the twin: a top-down rapier2d world with the arena's walls as static
//! colliders and each robot as a dynamic body driven through its wheels' contact with the floor.
//!
//! Differential drive is not kinematic here: each wheel's regulated speed (a first-order lag of the
//! motor target) pushes on the floor through friction bounded by the wheel's normal load, and the
//! floor pushes back against sideways slip. Robots therefore accelerate in finite time, skid when they
//! push against a wall or another robot, and rapier keeps them from passing through anything.
//! The IR proximity sensors are ray casts against walls and other robots.
//!
//! What this crate is not: the robot's brain (that is `vswarm-controller`), the camera, or the run
//! loop with its clock (`vswarm-sim`).

mod drive;
mod first_hit;
mod ir;
mod neighbours;
mod pose;
mod world;

pub use drive::{MAX_SKIDS, MotorState, WheelState};
pub use ir::{IrHit, IrModel, IrReading, IrTarget};
pub use neighbours::NeighbourGrid;
pub use pose::Pose2;
pub use world::{PARALLEL_FROM, RobotId, TOUCH_DISTANCE_M, Touching, World};
