//! The real robot's backend: the Thymio through the Aseba network ([`AsebaLink`]: `prox.horizontal`
//! in, `motor.left.target` and `motor.right.target` out) and the Pi camera ([`PiCamera`]). Time is
//! the wall clock since start; control instants come at a fixed rate, prox readings at 10 Hz, and
//! camera frames whenever one has arrived. The top LEDs show the mode (green vision, red
//! avoidance) through the robots' own script path ([`ModeLeds`]).

use std::time::{Duration, Instant};

use vswarm_controller::{Mode, PROX_COUNT, Prox};

use crate::aseba::AsebaLink;
use crate::error::HardwareError;
use crate::hardware::{Actuation, CameraFrame, Hardware, Sensed};
use crate::mode_leds::ModeLeds;
use crate::pi_camera::PiCamera;
use crate::ticker::Ticker;

/// Interval between prox readings, s (the Thymio updates them at 10 Hz).
const PROX_INTERVAL_S: f64 = 0.1;

/// The top LEDs' colour (Aseba's 0-32 per channel) while following vision and while avoiding.
const LEDS_VISION: [i16; 3] = [0, 32, 0];
const LEDS_AVOIDING: [i16; 3] = [32, 0, 0];

/// The Thymio with its camera, on the wall clock.
pub struct ThymioHardware {
    aseba: AsebaLink,
    camera: Option<PiCamera>,
    start: Instant,
    ticker: Ticker,
    prox: Prox,
    next_prox: f64,
    leds: ModeLeds,
}

impl ThymioHardware {
    /// The robot, stepped `control_hz` times a second; with `leds`, the top LEDs show the mode.
    pub fn new(aseba: AsebaLink, camera: Option<PiCamera>, control_hz: f64, leds: bool) -> Self {
        let leds = if leds {
            ModeLeds::load(&aseba)
        } else {
            ModeLeds::off()
        };
        let now = Instant::now();
        Self {
            aseba,
            camera,
            start: now,
            ticker: Ticker::new(Duration::from_secs_f64(1.0 / control_hz)),
            prox: [0; PROX_COUNT],
            next_prox: 0.0,
            leds,
        }
    }
}

impl Hardware for ThymioHardware {
    fn sense(&mut self) -> Result<Option<Sensed>, HardwareError> {
        let wait = self.ticker.wait(self.start.elapsed());
        if !wait.is_zero() {
            std::thread::sleep(wait);
        }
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
        self.leds.show(&self.aseba, leds);
        Ok(())
    }
}

impl Drop for ThymioHardware {
    fn drop(&mut self) {
        if let Err(e) = self.aseba.set_motors(0, 0) {
            eprintln!("the motors could not be stopped ({e}): the Thymio keeps its last targets");
        }
    }
}
