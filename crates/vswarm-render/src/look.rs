//! How the scene is lit and exposed, and how noisy the sensor is.

/// Lighting, exposure and sensor noise of a rendering.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    /// Direction towards the main light (ceiling lamps), world frame, normalised on use.
    pub light_direction: [f64; 3],
    /// Share of light reaching every surface regardless of its orientation.
    pub ambient: f64,
    /// Multiplier on the scene's radiance before the sensor's response.
    pub exposure: f64,
    /// Standard deviation of the per-pixel Gaussian sensor noise, grey levels.
    pub noise_sigma: f64,
}

impl Default for Look {
    fn default() -> Self {
        Self {
            light_direction: [0.3, 0.2, 1.0],
            ambient: 0.45,
            exposure: 1.0,
            noise_sigma: 2.0,
        }
    }
}

impl Look {
    /// The 8-bit sensor value of linear radiance `x` (exposure, then a display gamma).
    pub fn sensor_value(&self, x: f64) -> f64 {
        255.0 * (self.exposure * x).clamp(0.0, 1.0).powf(1.0 / 2.2)
    }

    /// [`sensor_value`](Self::sensor_value) as a table, for rendering many pixels.
    pub fn sensor_response(&self) -> SensorResponse {
        // Indexed by the square root of the exposed radiance, where the gamma curve is nearly
        // straight, so that linear interpolation is exact to a hundredth of a grey level.
        let table = (0..=SensorResponse::STEPS)
            .map(|k| {
                let root = k as f64 / SensorResponse::STEPS as f64;
                255.0 * (root * root).powf(1.0 / 2.2)
            })
            .collect();
        SensorResponse {
            exposure: self.exposure,
            table,
        }
    }

    /// Radiance factor of a surface with unit normal `n`.
    pub fn shading(&self, n: [f64; 3]) -> f64 {
        Self::shading_towards(self.light_unit(), self.ambient, n)
    }

    /// The unit vector towards the light.
    pub fn light_unit(&self) -> [f64; 3] {
        let l = self.light_direction;
        let norm = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt().max(1e-12);
        l.map(|x| x / norm)
    }

    /// [`shading`](Self::shading) with the light's unit vector worked out.
    pub fn shading_towards(light: [f64; 3], ambient: f64, n: [f64; 3]) -> f64 {
        let cos = n[0] * light[0] + n[1] * light[1] + n[2] * light[2];
        ambient + (1.0 - ambient) * cos.abs()
    }
}

/// The sensor's response of one [`Look`], tabulated.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorResponse {
    exposure: f64,
    table: Vec<f64>,
}

impl SensorResponse {
    const STEPS: usize = 1024;

    /// The 8-bit sensor value of linear radiance `x`, as [`Look::sensor_value`].
    pub fn value(&self, x: f64) -> f64 {
        let root = (self.exposure * x).clamp(0.0, 1.0).sqrt() * Self::STEPS as f64;
        let k = (root as usize).min(Self::STEPS - 1);
        let f = root - k as f64;
        self.table[k] + (self.table[k + 1] - self.table[k]) * f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_matches_the_gamma_curve() {
        let look = Look {
            exposure: 1.3,
            ..Look::default()
        };
        let response = look.sensor_response();
        for k in 0..=2000 {
            let x = k as f64 / 1500.0;
            let (exact, tabled) = (look.sensor_value(x), response.value(x));
            assert!((exact - tabled).abs() < 0.02, "{x}: {exact} vs {tabled}");
        }
    }
}
