//! How the scene is lit and exposed, and how noisy the sensor is.

use rayon::prelude::*;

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
    /// Length of a horizontal box blur over the raw frame (a turning robot's motion blur), px;
    /// below 1.5 none.
    pub motion_blur_px: f64,
    /// Standard deviation of the Gaussian blur of the raw frame by the lens and the camera's
    /// image processing (its denoising), px; below 0.3 none.
    pub blur_sigma_px: f64,
}

/// The default look is calibrated against the real detector (see the README's realism section):
/// strong overhead light with little fill, exposed for the bright floor, so that the robots'
/// upright faces stand dark against it.
impl Default for Look {
    fn default() -> Self {
        Self {
            light_direction: [0.3, 0.2, 1.66],
            ambient: 0.04,
            exposure: 1.5,
            noise_sigma: 2.0,
            motion_blur_px: 0.0,
            blur_sigma_px: 1.0,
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
        SensorResponse {
            exposure: self.exposure,
            table: power_table(),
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

/// `image` blurred along its rows by a centred box of `length` px (rounded to an odd count;
/// pixels past the ends repeat the edge).
pub fn motion_blur(image: &mut image::RgbImage, length: f64) {
    let half = ((length.round() as i64).max(1) - 1) / 2;
    if half < 1 {
        return;
    }
    let (w, half) = (image.width() as usize, half as usize);
    let taps = (2 * half + 1) as u32;
    // A row padded with its edge pixels, summed over a window sliding along it.
    let mut padded = vec![[0u8; 3]; w + 2 * half];
    for row in image.as_mut().chunks_exact_mut(3 * w) {
        for (x, px) in padded.iter_mut().enumerate() {
            let at = 3 * x.saturating_sub(half).min(w - 1);
            *px = [row[at], row[at + 1], row[at + 2]];
        }
        let mut sum = [0u32; 3];
        for p in &padded[..2 * half] {
            for c in 0..3 {
                sum[c] += u32::from(p[c]);
            }
        }
        for x in 0..w {
            let (enter, leave) = (padded[x + 2 * half], padded[x]);
            for c in 0..3 {
                sum[c] += u32::from(enter[c]);
                row[3 * x + c] = ((sum[c] + taps / 2) / taps) as u8;
                sum[c] -= u32::from(leave[c]);
            }
        }
    }
}

/// `image` blurred by a Gaussian of `sigma` px, columns then rows, with 8-bit weights summing
/// to 256 over 3 sigma either side (pixels past the edges repeat the edge).
pub fn gaussian_blur(image: &mut image::RgbImage, sigma: f64) {
    if sigma < 0.3 {
        return;
    }
    let kernel = byte_kernel(sigma);
    let (w, h) = (image.width() as usize, image.height() as usize);
    let reach = kernel.len() / 2;
    // Along columns, whole rows at a time (in parallel), rows past the edges repeating the edge's.
    let mut across = vec![0u8; 3 * w * h];
    {
        let source: &[u8] = image.as_raw();
        let row_of = |y: isize| {
            let y = y.clamp(0, h as isize - 1) as usize;
            &source[3 * w * y..3 * w * (y + 1)]
        };
        across
            .par_chunks_exact_mut(3 * w)
            .enumerate()
            .for_each_init(
                || vec![0u16; 3 * w],
                |sum, (y, out)| {
                    let y = y as isize;
                    convolve(&kernel, |j| row_of(y + j), sum, out);
                },
            );
    }
    // Along rows, the row padded with its edge pixels.
    image
        .as_mut()
        .par_chunks_exact_mut(3 * w)
        .zip(across.par_chunks_exact(3 * w))
        .for_each_init(
            || (vec![0u16; 3 * w], vec![0u8; 3 * (w + 2 * reach)]),
            |(sum, padded), (row, from)| {
                let (left, rest) = padded.split_at_mut(3 * reach);
                let (middle, right) = rest.split_at_mut(3 * w);
                middle.copy_from_slice(from);
                for (edge, px) in [(left, &from[..3]), (right, &from[3 * w - 3..])] {
                    for chunk in edge.chunks_exact_mut(3) {
                        chunk.copy_from_slice(px);
                    }
                }
                let at = |j: isize| {
                    let offset = 3 * (reach as isize + j) as usize;
                    &padded[offset..offset + 3 * w]
                };
                convolve(&kernel, at, sum, row);
            },
        );
}

/// `out` = the symmetric byte `kernel` applied to the lines `line(j)` at offsets `j` from the
/// centre, summed in `sum`: the centre tap, then each weight on the pair of taps at its offset.
#[inline]
fn convolve<'a>(kernel: &[u16], line: impl Fn(isize) -> &'a [u8], sum: &mut [u16], out: &mut [u8]) {
    let reach = kernel.len() / 2;
    for (s, &p) in sum.iter_mut().zip(line(0)) {
        *s = 128 + kernel[reach] * u16::from(p);
    }
    for (j, &k) in (1..).zip(&kernel[reach + 1..]) {
        for ((s, &a), &b) in sum.iter_mut().zip(line(-j)).zip(line(j)) {
            *s += k * (u16::from(a) + u16::from(b));
        }
    }
    for (o, &s) in out.iter_mut().zip(&*sum) {
        *o = (s >> 8) as u8;
    }
}

/// Gaussian weights of `sigma` over 3 sigma either side, rounded to integers summing to 256.
fn byte_kernel(sigma: f64) -> Vec<u16> {
    let reach = (3.0 * sigma).ceil() as i64;
    let exact: Vec<f64> = (-reach..=reach)
        .map(|j| (-0.5 * (j as f64 / sigma).powi(2)).exp())
        .collect();
    let total: f64 = exact.iter().sum();
    let mut kernel: Vec<u16> = exact
        .iter()
        .map(|e| (256.0 * e / total).round() as u16)
        .collect();
    let rounded: i64 = kernel.iter().map(|&k| i64::from(k)).sum();
    let centre = kernel.len() / 2;
    kernel[centre] = (i64::from(kernel[centre]) + 256 - rounded) as u16;
    kernel
}

/// The sensor's response of one [`Look`], tabulated.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorResponse {
    exposure: f64,
    /// x^GAMMA at x = (ROOT_RANGE k / STEPS)^2.
    table: &'static [f64],
}

/// The display gamma's power law, tabulated once: indexed by the square root of its argument,
/// where the curve is nearly straight, so that linear interpolation is exact to a hundredth of a
/// grey level.
fn power_table() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        (0..=SensorResponse::STEPS)
            .map(|k| {
                let root = SensorResponse::ROOT_RANGE * k as f64 / SensorResponse::STEPS as f64;
                (root * root).powf(SensorResponse::GAMMA)
            })
            .collect()
    })
}

impl SensorResponse {
    const STEPS: usize = 2048;
    const ROOT_RANGE: f64 = 2.0;
    const GAMMA: f64 = 1.0 / 2.2;

    /// x^(1/2.2) for x >= 0.
    fn power(&self, x: f64) -> f64 {
        let root = x.max(0.0).sqrt() * (Self::STEPS as f64 / Self::ROOT_RANGE);
        if root >= Self::STEPS as f64 {
            return x.powf(Self::GAMMA);
        }
        let k = root as usize;
        let f = root - k as f64;
        self.table[k] + (self.table[k + 1] - self.table[k]) * f
    }

    /// The sensor values of a surface of `colour` lit by `shade`, remembering the last colour's
    /// and the last shade's power laws: as the response is a power law clipped at full scale,
    /// value(c s) = 255 min(1, c^g (e s)^g), so a change of shade alone costs one evaluation.
    pub fn values(&self, last: &mut LastResponse, colour: [f64; 3], shade: f64) -> [f32; 3] {
        if colour != last.colour {
            last.colour = colour;
            last.colour_power = colour.map(|c| self.power(c));
            last.shade = f64::NAN;
        }
        if shade != last.shade {
            last.shade = shade;
            let lit = self.power(self.exposure * shade);
            last.values = last
                .colour_power
                .map(|p| (255.0 * (p * lit).min(1.0)) as f32);
        }
        last.values
    }
}

/// What [`SensorResponse::values`] worked out last.
#[derive(Clone, Copy, Debug)]
pub struct LastResponse {
    colour: [f64; 3],
    colour_power: [f64; 3],
    shade: f64,
    values: [f32; 3],
}

impl Default for LastResponse {
    fn default() -> Self {
        Self {
            colour: [f64::NAN; 3],
            colour_power: [0.0; 3],
            shade: f64::NAN,
            values: [0.0; 3],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn motion_blur_averages_along_rows_only() {
        let mut image = image::RgbImage::new(7, 2);
        image.put_pixel(3, 0, image::Rgb([90, 30, 0]));
        motion_blur(&mut image, 3.0);
        let row: Vec<u8> = (0..7).map(|x| image.get_pixel(x, 0).0[0]).collect();
        assert_eq!(row, vec![0, 0, 30, 30, 30, 0, 0]);
        assert_eq!(image.get_pixel(3, 0).0[1], 10);
        assert!((0..7).all(|x| image.get_pixel(x, 1).0 == [0, 0, 0]));
    }

    #[test]
    fn the_gaussian_blur_spreads_a_point_evenly_and_keeps_flat_areas() {
        let mut image = image::RgbImage::from_pixel(15, 11, image::Rgb([40, 200, 255]));
        gaussian_blur(&mut image, 1.2);
        assert!(image.pixels().all(|p| p.0 == [40, 200, 255]));
        let mut point = image::RgbImage::new(15, 11);
        point.put_pixel(7, 5, image::Rgb([255, 0, 0]));
        gaussian_blur(&mut point, 1.0);
        let centre = point.get_pixel(7, 5).0[0];
        assert!((35..=45).contains(&centre), "{centre}");
        for (dx, dy) in [(1, 0), (0, 1), (2, 2)] {
            let a = point.get_pixel(7 + dx, 5 + dy).0[0];
            let b = point.get_pixel(7 - dx, 5 - dy).0[0];
            assert_eq!(a, b, "({dx}, {dy})");
            assert!(a < centre);
        }
        let total: u32 = point.pixels().map(|p| u32::from(p.0[0])).sum();
        assert!((240..=270).contains(&total), "{total}");
        assert!(point.pixels().all(|p| p.0[1] == 0 && p.0[2] == 0));
    }

    #[test]
    fn the_table_matches_the_gamma_curve() {
        let look = Look {
            exposure: 1.3,
            ..Look::default()
        };
        let response = look.sensor_response();
        let mut last = LastResponse::default();
        for k in 0..=2000 {
            let x = k as f64 / 1500.0;
            let exact = look.sensor_value(x);
            let tabled = f64::from(response.values(&mut last, [1.0; 3], x)[0]);
            assert!((exact - tabled).abs() < 0.02, "{x}: {exact} vs {tabled}");
        }
    }

    #[test]
    fn colour_and_shade_factor_out_of_the_response() {
        let look = Look {
            exposure: 1.7,
            ..Look::default()
        };
        let response = look.sensor_response();
        let mut last = LastResponse::default();
        for k in 0..3000 {
            let colour = [0.9, 0.35 + (k / 100) as f64 * 0.02, 0.05];
            let shade = 0.04 + (k % 100) as f64 * 0.0097;
            let values = response.values(&mut last, colour, shade);
            for c in 0..3 {
                let exact = look.sensor_value(colour[c] * shade);
                assert!(
                    (exact - f64::from(values[c])).abs() < 0.02,
                    "{colour:?} x {shade}: {exact} vs {}",
                    values[c]
                );
            }
        }
    }
}
