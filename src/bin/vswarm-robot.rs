//! `vswarm-robot`: the onboard program of one swarm robot (see the `vswarm-robot` crate). Errors
//! end it with exit code 2 and one line naming what went wrong.

use clap::Parser;
use vswarm_robot::{RobotArgs, run_robot};

fn main() {
    let args = RobotArgs::parse();
    if let Err(e) = run_robot(&args) {
        eprintln!("vswarm-robot {}: {e}", args.robot_id);
        std::process::exit(2);
    }
}
