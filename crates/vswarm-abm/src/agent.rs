//! One disc agent of the idealised model.

use serde::{Deserialize, Serialize};

/// One disc agent: position (px), heading (rad, counter-clockwise from +x, in [0, 2 pi)) and speed
/// (px/step, may be negative).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Agent {
    pub x: f64,
    pub y: f64,
    pub heading: f64,
    pub speed: f64,
}

impl Agent {
    /// The position as an array.
    pub fn position(&self) -> [f64; 2] {
        [self.x, self.y]
    }
}
