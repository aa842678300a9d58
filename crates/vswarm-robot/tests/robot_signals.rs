//! SIGTERM (systemd, `kill`, the end of a job), like Ctrl-C and SIGHUP, ends the robot's program
//! through its stop path, which sets the motors to 0, instead of killing it with the wheels
//! turning. The Thymio is the fake of `fake_thymio/`; this file holds one test because the
//! signal goes to the whole test process.
#![cfg(feature = "thymio")]

mod fake_thymio;

use std::process::Command;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use clap::Parser;
use fake_thymio::{Thymio, private_bus, serve};
use vswarm_robot::{RobotArgs, run_robot};

#[test]
fn sigterm_stops_the_robot_with_its_motors_at_zero() {
    let Some((_bus, address)) = private_bus() else {
        return;
    };
    let thymio = Arc::new(Mutex::new(Thymio {
        prox: vec![0; 7],
        ..Thymio::default()
    }));
    let _service = serve(&address, thymio.clone());
    let motors = || thymio.lock().unwrap().motors.clone();

    let args = RobotArgs::parse_from([
        "vswarm-robot",
        "--robot-id",
        "0",
        "--backend",
        "thymio",
        "--dbus-address",
        &address,
        "--no-camera",
        "--control-hz",
        "50",
    ]);
    let robot = std::thread::spawn(move || run_robot(&args));
    // Running: the handler is installed before the first instant. (Without a camera no vision
    // command arrives, so the targets are 0 throughout; what is tested is that the signal ends
    // the loop and the hardware's drop sends its stop, where it would otherwise kill this
    // process.)
    let start = Instant::now();
    while motors().len() < 20 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the robot never ran"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let status = Command::new("kill")
        .args(["-TERM", &std::process::id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    assert_eq!(robot.join().unwrap(), Ok(()));
    let after = motors().len();
    std::thread::sleep(Duration::from_millis(100));
    assert_eq!(motors().len(), after, "nothing sent after the stop");
    let set = motors();
    assert_eq!(
        &set[set.len() - 2..],
        &[
            ("motor.left.target".to_string(), 0),
            ("motor.right.target".to_string(), 0)
        ],
        "the last targets sent"
    );
}
