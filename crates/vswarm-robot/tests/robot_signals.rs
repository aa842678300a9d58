//! SIGTERM (systemd, `kill`, the end of a job), like Ctrl-C and SIGHUP, ends the robot's program
//! through its stop path, which sets the motors to 0, instead of killing it with the wheels
//! turning. The Thymio is a fake
//! asebamedulla on a private D-Bus daemon, as in thymio_backend.rs; this file holds one test
//! because the signal goes to the whole test process.
#![cfg(feature = "thymio")]

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use clap::Parser;
use vswarm_robot::{RobotArgs, run_robot};

struct FakeAseba(Arc<Mutex<Vec<(String, i16)>>>);

#[zbus::interface(name = "ch.epfl.mobots.AsebaNetwork")]
impl FakeAseba {
    fn get_variable(&self, _node: &str, variable: &str) -> zbus::fdo::Result<Vec<i16>> {
        match variable {
            "prox.horizontal" => Ok(vec![0; 7]),
            _ => Err(zbus::fdo::Error::InvalidArgs(variable.into())),
        }
    }

    fn set_variable(&self, _node: &str, variable: &str, data: Vec<i16>) -> zbus::fdo::Result<()> {
        if variable.starts_with("motor.") {
            self.0.lock().unwrap().push((variable.into(), data[0]));
        }
        Ok(())
    }
}

struct Bus(Child);

impl Drop for Bus {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn sigterm_stops_the_robot_with_its_motors_at_zero() {
    let daemon = Command::new("dbus-daemon")
        .args(["--session", "--nofork", "--print-address=1"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn();
    let Ok(mut daemon) = daemon else {
        assert!(
            std::env::var("CI").is_err(),
            "CI must have dbus-daemon (apt-get install dbus-daemon)"
        );
        eprintln!("skipped: dbus-daemon is not installed");
        return;
    };
    let mut address = String::new();
    BufReader::new(daemon.stdout.take().unwrap())
        .read_line(&mut address)
        .unwrap();
    let _bus = Bus(daemon);
    let address = address.trim().to_string();
    let motors = Arc::new(Mutex::new(Vec::new()));
    let _service = zbus::blocking::connection::Builder::address(address.as_str())
        .unwrap()
        .name("ch.epfl.mobots.Aseba")
        .unwrap()
        .serve_at("/", FakeAseba(motors.clone()))
        .unwrap()
        .build()
        .unwrap();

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
    while motors.lock().unwrap().len() < 20 {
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
    let after = motors.lock().unwrap().len();
    std::thread::sleep(Duration::from_millis(100));
    assert_eq!(
        motors.lock().unwrap().len(),
        after,
        "nothing sent after the stop"
    );
    let set = motors.lock().unwrap().clone();
    assert_eq!(
        &set[set.len() - 2..],
        &[
            ("motor.left.target".to_string(), 0),
            ("motor.right.target".to_string(), 0)
        ],
        "the last targets sent"
    );
}
