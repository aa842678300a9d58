//! Software in the loop, the twin's side: one process of the onboard binary per simulated robot,
//! each connected over a Unix socket and stepped in lockstep with the world ([`RobotFleet`] is the
//! simulation's [`RemoteBrains`](vswarm_sim::RemoteBrains)).
//!
//! A robot that crashes, stops answering within the timeout or sends what is no message is named
//! in the error its step returns (the simulation then stops its motors); its process is killed.
//! Dropping the fleet shuts every robot down and reaps every process, so no child outlives it.

mod error;
mod fleet;

pub use error::FleetError;
pub use fleet::{FleetOptions, RobotFleet};
