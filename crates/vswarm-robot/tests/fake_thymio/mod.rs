//! A fake Thymio for the backend's tests: asebamedulla's D-Bus interface served on a private
//! session bus, recording what the robot's program sets.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};

/// What the fake Thymio holds.
#[derive(Default)]
pub struct Thymio {
    pub prox: Vec<i16>,
    pub motors: Vec<(String, i16)>,
    pub leds: Vec<[i16; 3]>,
}

struct FakeAseba(Arc<Mutex<Thymio>>);

#[zbus::interface(name = "ch.epfl.mobots.AsebaNetwork")]
impl FakeAseba {
    fn get_variable(&self, node: &str, variable: &str) -> zbus::fdo::Result<Vec<i16>> {
        match (node, variable) {
            ("thymio-II", "prox.horizontal") => Ok(self.0.lock().unwrap().prox.clone()),
            _ => Err(zbus::fdo::Error::InvalidArgs(format!("{node}.{variable}"))),
        }
    }

    fn set_variable(&self, node: &str, variable: &str, data: Vec<i16>) -> zbus::fdo::Result<()> {
        let mut thymio = self.0.lock().unwrap();
        match (node, variable, data.len()) {
            ("thymio-II", "motor.left.target" | "motor.right.target", 1) => {
                thymio.motors.push((variable.into(), data[0]));
            }
            ("thymio-II", "leds.top", 3) => thymio.leds.push([data[0], data[1], data[2]]),
            _ => {
                return Err(zbus::fdo::Error::InvalidArgs(format!(
                    "{node}.{variable} with {} values",
                    data.len()
                )));
            }
        }
        Ok(())
    }
}

/// A private session bus daemon, stopped when dropped (also when a test fails).
pub struct Bus(Child);

impl Drop for Bus {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A private session bus: the daemon and its address.
pub fn private_bus() -> Option<(Bus, String)> {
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
        return None;
    };
    let mut line = String::new();
    BufReader::new(daemon.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    Some((Bus(daemon), line.trim().to_string()))
}

/// Serves `thymio` as node `thymio-II` on the bus at `address`, for as long as the connection
/// is kept.
pub fn serve(address: &str, thymio: Arc<Mutex<Thymio>>) -> zbus::blocking::Connection {
    zbus::blocking::connection::Builder::address(address)
        .unwrap()
        .name("ch.epfl.mobots.Aseba")
        .unwrap()
        .serve_at("/", FakeAseba(thymio))
        .unwrap()
        .build()
        .unwrap()
}
