//! A fake Thymio for the backend's tests: asebamedulla's D-Bus interface served on a private
//! session bus, recording what the robot's program sets. It refuses what asebamedulla refuses, with
//! its messages: a node other than `thymio-II`, a variable the Thymio does not have (the list in
//! `thymio_variables.txt` is the playground Thymio's `GetVariablesList`, checked against it by the
//! root's `tests/aseba_playground.rs`), a script file that does not exist, an undeclared event.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};

/// The native variables of the playground's Thymio, in asebamedulla's order.
pub const THYMIO_VARIABLES: &str = include_str!("thymio_variables.txt");

/// The node's name.
const NODE: &str = "thymio-II";

/// What the fake Thymio holds.
#[derive(Default)]
pub struct Thymio {
    pub prox: Vec<i16>,
    pub motors: Vec<(String, i16)>,
    pub leds: Vec<[i16; 3]>,
    /// Events and variables declared by the loaded script.
    pub events: Vec<String>,
    pub script_variables: Vec<String>,
}

struct FakeAseba(Arc<Mutex<Thymio>>);

fn check_node(node: &str) -> zbus::fdo::Result<()> {
    if node == NODE {
        Ok(())
    } else {
        Err(zbus::fdo::Error::InvalidArgs(format!(
            "node {node} does not exists"
        )))
    }
}

fn check_variable(thymio: &Thymio, variable: &str) -> zbus::fdo::Result<()> {
    let native = THYMIO_VARIABLES.lines().any(|v| v == variable);
    if native || thymio.script_variables.iter().any(|v| v == variable) {
        Ok(())
    } else {
        Err(zbus::fdo::Error::InvalidArgs(format!(
            "variable {variable} does not exists in node {NODE}"
        )))
    }
}

#[zbus::interface(name = "ch.epfl.mobots.AsebaNetwork")]
impl FakeAseba {
    fn get_nodes_list(&self) -> Vec<String> {
        vec![NODE.into()]
    }

    fn get_variables_list(&self, node: &str) -> zbus::fdo::Result<Vec<String>> {
        check_node(node)?;
        let thymio = self.0.lock().unwrap();
        let mut list: Vec<String> = THYMIO_VARIABLES.lines().map(String::from).collect();
        list.extend(thymio.script_variables.iter().cloned());
        Ok(list)
    }

    fn get_variable(&self, node: &str, variable: &str) -> zbus::fdo::Result<Vec<i16>> {
        check_node(node)?;
        let thymio = self.0.lock().unwrap();
        check_variable(&thymio, variable)?;
        Ok(match variable {
            "prox.horizontal" => thymio.prox.clone(),
            _ => vec![0],
        })
    }

    fn set_variable(&self, node: &str, variable: &str, data: Vec<i16>) -> zbus::fdo::Result<()> {
        check_node(node)?;
        let mut thymio = self.0.lock().unwrap();
        check_variable(&thymio, variable)?;
        if let ("motor.left.target" | "motor.right.target", Some(v)) = (variable, data.first()) {
            thymio.motors.push((variable.into(), *v));
        }
        Ok(())
    }

    fn load_scripts(&self, file_name: &str) -> zbus::fdo::Result<()> {
        let Ok(text) = std::fs::read_to_string(file_name) else {
            return Err(zbus::fdo::Error::InvalidArgs(format!(
                "file {file_name} does not exists"
            )));
        };
        let mut thymio = self.0.lock().unwrap();
        thymio.events = text
            .split("<event ")
            .skip(1)
            .filter_map(|e| e.split("name=\"").nth(1)?.split('"').next())
            .map(String::from)
            .collect();
        thymio.script_variables = text
            .split("var ")
            .skip(1)
            .filter_map(|v| v.split(['[', ' ', '\n']).next())
            .map(String::from)
            .collect();
        Ok(())
    }

    fn send_event_name(&self, name: &str, data: Vec<i16>) -> zbus::fdo::Result<()> {
        let mut thymio = self.0.lock().unwrap();
        if !thymio.events.iter().any(|e| e == name) {
            return Err(zbus::fdo::Error::InvalidArgs(format!(
                "no event named {name}"
            )));
        }
        if name == "vswarm_leds" && data.len() == 3 {
            thymio.leds.push([data[0], data[1], data[2]]);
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
