//! A planar pose.

use serde::{Deserialize, Serialize};

/// Position (m) and heading (rad, counter-clockwise from +x) in the arena's frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose2 {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

impl Pose2 {
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }

    /// A point given in this pose's body frame, in the arena's frame.
    pub fn transform_point(&self, local: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.theta.sin_cos();
        [
            self.x + c * local[0] - s * local[1],
            self.y + s * local[0] + c * local[1],
        ]
    }

    /// A direction at `angle` in the body frame, in the arena's frame.
    pub fn direction(&self, angle: f64) -> [f64; 2] {
        let a = self.theta + angle;
        [a.cos(), a.sin()]
    }
}
