//! `vswarm-robot`: the onboard program of one swarm robot (see the `vswarm-robot` crate). Errors
//! end it with exit code 2 and one line naming what went wrong.

use vswarm_robot::{RobotArgs, run_robot};

#[path = "../parse_errors.rs"]
mod parse_errors;

fn main() {
    let args: RobotArgs = parse_errors::parse_or_exit();
    if let Err(e) = run_robot(&args) {
        eprintln!("vswarm-robot {}: {e}", args.robot_id);
        std::process::exit(2);
    }
}
