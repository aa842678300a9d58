//! The IR proximity sensors' response to what their rays hit.

use serde::{Deserialize, Serialize};
use vswarm_spec::{IrResponse, IrSpec};

/// What an IR ray hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum IrTarget {
    Wall,
    Robot(usize),
}

/// One ray's hit: distance from the sensor, what it hit and that surface's IR reflectivity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IrHit {
    pub distance_m: f64,
    pub target: IrTarget,
    pub reflectivity: f64,
}

/// One sensor's reading: the noise-free value and the hits of its three rays (left, centre,
/// right of the sensor's direction).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct IrReading {
    pub value: f64,
    pub rays: [Option<IrHit>; 3],
}

impl IrReading {
    /// What the strongest-responding ray hit, if any ray hit.
    pub fn nearest_target(&self) -> Option<IrTarget> {
        self.rays
            .iter()
            .flatten()
            .min_by(|a, b| a.distance_m.total_cmp(&b.distance_m))
            .map(|h| h.target)
    }
}

/// The response model of one sensor (Enki's three-ray scheme over a configurable curve).
#[derive(Clone, Debug, PartialEq)]
pub struct IrModel {
    spec: IrSpec,
    cos_spread: f64,
}

impl IrModel {
    pub fn new(spec: &IrSpec) -> Self {
        Self {
            cos_spread: spec.ray_spread_deg.to_radians().cos(),
            spec: spec.clone(),
        }
    }

    /// The sensor description this model was built from.
    pub fn spec(&self) -> &IrSpec {
        &self.spec
    }

    /// The response curve F(x) to white paper at `distance_m`, 0 beyond the range.
    pub fn curve(&self, distance_m: f64) -> f64 {
        if distance_m > self.spec.range_m {
            return 0.0;
        }
        let x = distance_m * 100.0;
        match &self.spec.response {
            IrResponse::Enki { m, x0_cm, c_cm2 } => {
                if x <= *x0_cm {
                    *m
                } else {
                    m * (c_cm2 - x0_cm * x0_cm) / (x * x - 2.0 * x0_cm * x + c_cm2)
                }
            }
            IrResponse::Table {
                distances_cm,
                values,
            } => {
                if x <= distances_cm[0] {
                    return values[0];
                }
                for k in 1..distances_cm.len() {
                    if x <= distances_cm[k] {
                        let t = (x - distances_cm[k - 1]) / (distances_cm[k] - distances_cm[k - 1]);
                        return values[k - 1] + t * (values[k] - values[k - 1]);
                    }
                }
                0.0
            }
        }
    }

    /// The noise-free value from the three rays' hits (left, centre, right), clamped to the range.
    ///
    /// Side rays add their response; the centre ray adds `F(x) - 2 F(x / cos spread)`, so that a
    /// flat surface facing the sensor at distance x reads exactly F(x).
    pub fn value(&self, rays: &[Option<IrHit>; 3]) -> f64 {
        let response = |hit: &Option<IrHit>, scale: f64| {
            hit.map_or(0.0, |h| h.reflectivity * self.curve(h.distance_m * scale))
        };
        let centre = response(&rays[1], 1.0) - 2.0 * response(&rays[1], 1.0 / self.cos_spread);
        (response(&rays[0], 1.0) + centre + response(&rays[2], 1.0)).clamp(0.0, self.spec.max_value)
    }

    /// A measured value: `value` plus Gaussian noise (`standard_normal` a N(0, 1) sample), clamped
    /// and rounded to the sensor's integer units.
    pub fn measured(&self, value: f64, standard_normal: f64) -> i32 {
        let sigma =
            (self.spec.noise_sigma.powi(2) + (self.spec.noise_relative * value).powi(2)).sqrt();
        (value + sigma * standard_normal)
            .clamp(0.0, self.spec.max_value)
            .round() as i32
    }

    /// The directions of the three rays relative to the sensor's heading, rad.
    pub fn ray_angles(&self) -> [f64; 3] {
        let s = self.spec.ray_spread_deg.to_radians();
        [s, 0.0, -s]
    }
}
