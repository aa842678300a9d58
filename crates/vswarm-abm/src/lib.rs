//! The idealised agent-based model of the paper: disc agents with a one-dimensional retina moving by
//! the Bastien & Romanczuk vision model, on a torus or between reflective walls.
//!
//! No bodies, no physics, no sensors but the retina: this is the "simulation" side of sim-to-real
//! studies. The vision maths (integrals and edge sums) is the onboard controller's own, from
//! [`vswarm_controller::vision`]; this crate adds the retina, the boundaries and the Euler update.
//! Lengths are in pixels and time in steps, as in the paper. The robots' timing and kinematics can
//! be switched on one at a time ([`Embodiment`]) for the sim-to-real embodiment ladder.

mod agent;
mod boundary;
mod config;
mod embodiment;
mod error;
mod field;
mod model;
mod retina;
mod rounding;
mod run;
mod sight;

pub use agent::Agent;
pub use boundary::Boundary;
pub use config::{AbmConfig, UpdateOrder};
pub use embodiment::{Embodiment, Motion, ROBOT_STEP_S, RobotKinematics, RobotTiming};
pub use error::ConfigError;
pub use field::BitField;
pub use model::Abm;
pub use retina::{Blob, Retina};
pub use run::{metric_space, run_recorded, run_sampled, run_summary};
pub use sight::Sight;
