//! The real robot's backend: the Thymio through the Aseba network's D-Bus interface (as the
//! robots do it with asebamedulla: `prox.horizontal` in, `motor.left.target` and
//! `motor.right.target` out) and the Pi camera through `rpicam-vid` writing raw I420 frames. Time
//! is the wall clock since start; control instants come at a fixed rate, prox readings at 10 Hz,
//! and camera frames whenever one has arrived. The top LEDs show the mode (green vision, red
//! avoidance).

use std::io::BufReader;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, TryRecvError, channel};
use std::time::{Duration, Instant};

use image::RgbImage;
use vswarm_controller::{Mode, PROX_COUNT, Prox};
use zbus::blocking::{Connection, Proxy};

use crate::camera_stream::read_i420_frame;
use crate::error::HardwareError;
use crate::hardware::{Actuation, CameraFrame, Hardware, Sensed};

/// The Aseba network's D-Bus names.
const ASEBA_SERVICE: &str = "ch.epfl.mobots.Aseba";
const ASEBA_PATH: &str = "/";
const ASEBA_INTERFACE: &str = "ch.epfl.mobots.AsebaNetwork";

/// Interval between prox readings, s (the Thymio updates them at 10 Hz).
const PROX_INTERVAL_S: f64 = 0.1;

/// The top LEDs' colour (Aseba's 0-32 per channel) while following vision and while avoiding.
const LEDS_VISION: [i16; 3] = [0, 32, 0];
const LEDS_AVOIDING: [i16; 3] = [32, 0, 0];

/// One Thymio node on the Aseba network.
pub struct AsebaLink {
    proxy: Proxy<'static>,
    node: String,
}

impl AsebaLink {
    /// Connects to the bus at `address` (the session bus when `None`) and to node `node`.
    pub fn connect(address: Option<&str>, node: &str) -> Result<Self, HardwareError> {
        let bus = |e: zbus::Error| HardwareError(format!("D-Bus: {e}"));
        let connection = match address {
            Some(a) => zbus::blocking::connection::Builder::address(a)
                .map_err(bus)?
                .build()
                .map_err(bus)?,
            None => Connection::session().map_err(bus)?,
        };
        let proxy =
            Proxy::new(&connection, ASEBA_SERVICE, ASEBA_PATH, ASEBA_INTERFACE).map_err(bus)?;
        Ok(Self {
            proxy,
            node: node.into(),
        })
    }

    /// An Aseba variable's values.
    pub fn get(&self, variable: &str) -> Result<Vec<i16>, HardwareError> {
        self.proxy
            .call("GetVariable", &(self.node.as_str(), variable))
            .map_err(|e| HardwareError(format!("reading {variable} of {}: {e}", self.node)))
    }

    /// Sets an Aseba variable.
    pub fn set(&self, variable: &str, values: &[i16]) -> Result<(), HardwareError> {
        self.proxy
            .call::<_, _, ()>("SetVariable", &(self.node.as_str(), variable, values))
            .map_err(|e| HardwareError(format!("setting {variable} of {}: {e}", self.node)))
    }

    /// The seven horizontal prox values.
    pub fn prox(&self) -> Result<Prox, HardwareError> {
        let values = self.get("prox.horizontal")?;
        if values.len() < PROX_COUNT {
            return Err(HardwareError(format!(
                "prox.horizontal of {} has {} values: expected {PROX_COUNT}",
                self.node,
                values.len()
            )));
        }
        let mut prox = [0; PROX_COUNT];
        for (p, v) in prox.iter_mut().zip(values) {
            *p = v as i32;
        }
        Ok(prox)
    }

    /// Sets both motor targets (Thymio units, kept within what the variable holds).
    pub fn set_motors(&self, left: i32, right: i32) -> Result<(), HardwareError> {
        let unit = |v: i32| v.clamp(i16::MIN as i32, i16::MAX as i32) as i16;
        self.set("motor.left.target", &[unit(left)])?;
        self.set("motor.right.target", &[unit(right)])
    }
}

/// The camera process and the frames it delivers.
pub struct PiCamera {
    child: Child,
    frames: Receiver<Result<RgbImage, String>>,
}

impl PiCamera {
    /// Starts `command` (run by `sh -c`), which must write raw I420 frames of `width x height` to
    /// its standard output.
    pub fn start(command: &str, width: u32, height: u32) -> Result<Self, HardwareError> {
        let mut child = Command::new("sh")
            .args(["-c", command])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| HardwareError(format!("camera command `{command}`: {e}")))?;
        let stdout = child.stdout.take().expect("stdout is piped");
        let (send, frames) = channel();
        std::thread::spawn(move || {
            let mut stream = BufReader::new(stdout);
            loop {
                let frame = match read_i420_frame(&mut stream, width, height) {
                    Ok(Some(f)) => Ok(f),
                    Ok(None) => Err("the camera stream ended".to_string()),
                    Err(e) => Err(e.to_string()),
                };
                let end = frame.is_err();
                if send.send(frame).is_err() || end {
                    return;
                }
            }
        });
        Ok(Self { child, frames })
    }

    /// The newest frame since the last call, if any.
    pub fn latest(&mut self) -> Result<Option<RgbImage>, HardwareError> {
        let mut newest = None;
        loop {
            match self.frames.try_recv() {
                Ok(Ok(frame)) => newest = Some(frame),
                Ok(Err(e)) => return Err(HardwareError(format!("camera: {e}"))),
                Err(TryRecvError::Empty) => return Ok(newest),
                Err(TryRecvError::Disconnected) => {
                    return Err(HardwareError("camera: the frame reader stopped".into()));
                }
            }
        }
    }
}

impl Drop for PiCamera {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The Thymio with its camera, on the wall clock.
pub struct ThymioHardware {
    aseba: AsebaLink,
    camera: Option<PiCamera>,
    start: Instant,
    period: Duration,
    next_instant: Instant,
    prox: Prox,
    next_prox: f64,
    leds: Option<[i16; 3]>,
}

impl ThymioHardware {
    /// The robot, stepped `control_hz` times a second.
    pub fn new(aseba: AsebaLink, camera: Option<PiCamera>, control_hz: f64) -> Self {
        let now = Instant::now();
        Self {
            aseba,
            camera,
            start: now,
            period: Duration::from_secs_f64(1.0 / control_hz),
            next_instant: now,
            prox: [0; PROX_COUNT],
            next_prox: 0.0,
            leds: None,
        }
    }
}

impl Hardware for ThymioHardware {
    fn sense(&mut self) -> Result<Option<Sensed>, HardwareError> {
        let now = Instant::now();
        if self.next_instant > now {
            std::thread::sleep(self.next_instant - now);
        }
        self.next_instant += self.period;
        let time = self.start.elapsed().as_secs_f64();
        if time >= self.next_prox {
            self.prox = self.aseba.prox()?;
            self.next_prox = time + PROX_INTERVAL_S;
        }
        let camera = match self.camera.as_mut() {
            Some(c) => c.latest()?.map(CameraFrame::Raw),
            None => None,
        };
        Ok(Some(Sensed {
            time,
            prox: self.prox,
            camera,
        }))
    }

    fn actuate(&mut self, a: &Actuation) -> Result<(), HardwareError> {
        let t = a.step.targets;
        for line in &a.log {
            eprintln!("{line}");
        }
        if t.left.abs() > 500 || t.right.abs() > 500 {
            eprintln!(
                "warning: motor targets ({}, {}) beyond the Thymio's 500",
                t.left, t.right
            );
        }
        self.aseba.set_motors(t.left, t.right)?;
        // The top LEDs show the mode: green following vision, red avoiding.
        let leds = match a.step.mode {
            Mode::Vision | Mode::Holding(_) => LEDS_VISION,
            Mode::Avoiding(_) => LEDS_AVOIDING,
        };
        if self.leds != Some(leds) {
            self.aseba.set("leds.top", &leds)?;
            self.leds = Some(leds);
        }
        Ok(())
    }
}

impl Drop for ThymioHardware {
    fn drop(&mut self) {
        let _ = self.aseba.set_motors(0, 0);
    }
}
