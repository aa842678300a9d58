//! Bilinear remap of an 8-bit image through unwarp maps, as OpenCV's `cv2.remap(src, map1, map2,
//! INTER_LINEAR)` does onboard: coordinates rounded to 1/32 px, 15-bit integer weights, source
//! pixels outside the image read as black (`BORDER_CONSTANT`).

use image::RgbImage;
use rayon::prelude::*;
use wide::{i16x8, i32x4, u8x16};

use crate::UnwarpMaps;

const FRACTION_BITS: u32 = 5;
const FRACTIONS: i32 = 1 << FRACTION_BITS;
const WEIGHT_BITS: u32 = 15;
/// The full weight 2^15 as stored: (2^15 - 1) v + 2^14 >> 15 = v for every byte v.
const FULL_WEIGHT_IN_LANES: u16 = (1 << WEIGHT_BITS) - 1;

/// Integer bilinear weights for every 1/32 px fraction pair; exact, as (a/32)(b/32) 2^15 = 32 a b.
struct WeightTable([[i32; 4]; (FRACTIONS * FRACTIONS) as usize]);

impl WeightTable {
    fn new() -> Self {
        let scale = (1 << WEIGHT_BITS) / (FRACTIONS * FRACTIONS);
        let mut table = [[0i32; 4]; (FRACTIONS * FRACTIONS) as usize];
        for fy in 0..FRACTIONS {
            for fx in 0..FRACTIONS {
                let (gx, gy) = (FRACTIONS - fx, FRACTIONS - fy);
                table[(fy * FRACTIONS + fx) as usize] = [
                    gx * gy * scale,
                    fx * gy * scale,
                    gx * fy * scale,
                    fx * fy * scale,
                ];
            }
        }
        Self(table)
    }
}

/// The unwarped frame of `raw` through `maps` (plans the remap for this one frame; keep a
/// [`RemapPlan`] to unwarp many frames of one size).
pub fn remap(raw: &RgbImage, maps: &UnwarpMaps) -> RgbImage {
    RemapPlan::new(maps, raw.width() as usize, raw.height() as usize).apply(raw)
}

/// One output pixel's four source taps: the byte offset of the top-left tap (the others follow
/// one pixel right and one row down, all inside the source) and the 15-bit weights of the
/// top-left, top-right, bottom-left and bottom-right taps (at most 2^15 - 1, see
/// [`FULL_WEIGHT_IN_LANES`]). Taps past the source's edge have weight
/// zero (black, as OpenCV's constant border), shifted inside so that no offset leaves the image.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Taps {
    top_left: u32,
    weights: [u16; 4],
}

/// The remap of one source size through one pair of maps, worked out once: every output pixel's
/// taps and weights, and its nearest source pixel for label images.
#[derive(Clone, Debug, PartialEq)]
pub struct RemapPlan {
    width: usize,
    height: usize,
    source_width: usize,
    source_height: usize,
    taps: Vec<Taps>,
    /// Per output row, the columns `first..end` outside which every tap weighs nothing.
    blended_columns: Vec<(usize, usize)>,
    /// Index of the nearest source pixel, `u32::MAX` outside the source.
    nearest: Vec<u32>,
}

/// The first of two neighbouring source columns (or rows) `first` and `first + 1`, with weights
/// `near` and `far`, moved inside `0..size` (at least 2): a pixel past the edge drops its weight.
fn inside_pair(first: i32, size: i32, near: u16, far: u16) -> (i32, [u16; 2]) {
    if first < 0 {
        (0, [far, 0])
    } else if first + 1 >= size {
        (size - 2, [0, near])
    } else {
        (first, [near, far])
    }
}

impl RemapPlan {
    /// Plans the remap of `source_width x source_height` images through `maps`.
    pub fn new(maps: &UnwarpMaps, source_width: usize, source_height: usize) -> Self {
        assert!(
            source_width >= 2 && source_height >= 2,
            "the source has two columns and rows to blend"
        );
        let table = WeightTable::new();
        let (w, h) = (source_width as i32, source_height as i32);
        let mut taps = Vec::with_capacity(maps.width * maps.height);
        let mut nearest = Vec::with_capacity(maps.width * maps.height);
        for (sx, sy) in maps.source_x.iter().zip(&maps.source_y) {
            let (rx, ry) = (sx.round(), sy.round());
            nearest.push(
                if rx >= 0.0 && ry >= 0.0 && (rx as i32) < w && (ry as i32) < h {
                    ry as u32 * source_width as u32 + rx as u32
                } else {
                    u32::MAX
                },
            );
            let mut t = Taps::default();
            let (fx, fy) = (
                (sx * FRACTIONS as f32).round_ties_even(),
                (sy * FRACTIONS as f32).round_ties_even(),
            );
            if fx.abs() < 1e8 && fy.abs() < 1e8 {
                let (fx, fy) = (fx as i32, fy as i32);
                let (x0, y0) = (fx >> FRACTION_BITS, fy >> FRACTION_BITS);
                if x0 >= -1 && y0 >= -1 && x0 < w && y0 < h {
                    let [w00, w10, w01, w11] = table.0
                        [(((fy & (FRACTIONS - 1)) * FRACTIONS) + (fx & (FRACTIONS - 1))) as usize]
                        .map(|v| v as u16);
                    // Split into columns, then rows: each weight is a column share times a row share.
                    let (x, [left_top, right_top]) = inside_pair(x0, w, w00, w10);
                    let (_, [left_bottom, right_bottom]) = inside_pair(x0, w, w01, w11);
                    let (y, [top_left, bottom_left]) = inside_pair(y0, h, left_top, left_bottom);
                    let (_, [top_right, bottom_right]) =
                        inside_pair(y0, h, right_top, right_bottom);
                    t.top_left = 3 * (y * w + x) as u32;
                    // A full weight, 2^15, stands alone (the others are zero), and 2^15 - 1
                    // rounds every byte to itself: so weights fit signed 16-bit lanes.
                    t.weights = [top_left, top_right, bottom_left, bottom_right]
                        .map(|w| w.min(FULL_WEIGHT_IN_LANES));
                }
            }
            taps.push(t);
        }
        let blended_columns = taps
            .chunks_exact(maps.width)
            .map(|row| {
                let blends = |t: &Taps| t.weights != [0; 4];
                let first = row.iter().position(blends).unwrap_or(0);
                let end = row.iter().rposition(blends).map_or(0, |last| last + 1);
                (first, end.max(first))
            })
            .collect();
        Self {
            width: maps.width,
            height: maps.height,
            source_width,
            source_height,
            taps,
            blended_columns,
            nearest,
        }
    }

    /// The unwarped frame of `raw`, which must have the planned source size.
    pub fn apply(&self, raw: &RgbImage) -> RgbImage {
        assert_eq!(
            (raw.width() as usize, raw.height() as usize),
            (self.source_width, self.source_height),
            "the image has the size the remap was planned for"
        );
        let src = raw.as_raw();
        let row = 3 * self.source_width;
        let mut out = vec![0u8; self.width * self.height * 3];
        // Rows in parallel: each is written from the source alone.
        out.par_chunks_exact_mut(3 * self.width)
            .zip(self.taps.par_chunks_exact(self.width))
            .zip(&self.blended_columns)
            .for_each(|((out_row, taps), &(first, end))| {
                remap_row(
                    src,
                    row,
                    &mut out_row[3 * first..3 * end],
                    &taps[first..end],
                );
            });
        RgbImage::from_raw(self.width as u32, self.height as u32, out)
            .expect("buffer fits the maps")
    }

    /// A label image (row-major, the planned source size) sampled at every output pixel's
    /// nearest source pixel, `outside` where that lies outside the source.
    pub fn apply_nearest<T: Copy>(&self, labels: &[T], outside: T) -> Vec<T> {
        assert_eq!(labels.len(), self.source_width * self.source_height);
        self.nearest
            .iter()
            .map(|&i| {
                if i == u32::MAX {
                    outside
                } else {
                    labels[i as usize]
                }
            })
            .collect()
    }
}

/// One output row's pixels `out` (RGB) blended from `src` (rows `row` bytes long) with their taps.
fn remap_row(src: &[u8], row: usize, out: &mut [u8], taps: &[Taps]) {
    for (pixel, t) in out.chunks_exact_mut(3).zip(taps) {
        let at = t.top_left as usize;
        let sums = match (src.get(at..at + 11), src.get(at + row..at + row + 11)) {
            (Some(top), Some(bottom)) => blend_wide(top, bottom, t.weights),
            _ => blend(&src[at..at + 6], &src[at + row..at + row + 6], t.weights),
        };
        // The weights sum to 2^15 or less, so every blend fits a byte.
        let level = |sum: i32| ((sum + (1 << (WEIGHT_BITS - 1))) >> WEIGHT_BITS) as u8;
        pixel.copy_from_slice(&sums.map(level));
    }
}

/// The three channel sums of a pixel's taps: `top` and `bottom` hold the left and right source
/// pixels (RGB) of its two rows, `weights` as in [`Taps`].
fn blend(top: &[u8], bottom: &[u8], weights: [u16; 4]) -> [i32; 3] {
    let [w00, w10, w01, w11] = weights.map(i32::from);
    [0, 1, 2].map(|c| {
        w00 * i32::from(top[c])
            + w10 * i32::from(top[3 + c])
            + w01 * i32::from(bottom[c])
            + w11 * i32::from(bottom[3 + c])
    })
}

/// [`blend`] in SIMD lanes, for taps with eleven readable bytes in each row: the two rows
/// interleaved byte by byte, so that one multiply-add per column takes a channel's top and bottom
/// tap with their weights.
fn blend_wide(top: &[u8], bottom: &[u8], weights: [u16; 4]) -> [i32; 3] {
    let eight = |row: &[u8], from: usize| -> u8x16 {
        let bytes = u64::from_le_bytes(row[from..from + 8].try_into().expect("eight bytes"));
        bytemuck::cast([bytes, 0u64])
    };
    let column = |from: usize| {
        i16x8::from_u8x16_low(u8x16::unpack_low(eight(top, from), eight(bottom, from)))
    };
    let pair = |upper: u16, lower: u16| -> i16x8 {
        bytemuck::cast(i32x4::splat(i32::from(upper) | (i32::from(lower) << 16)))
    };
    let sums =
        column(0).dot(pair(weights[0], weights[2])) + column(3).dot(pair(weights[1], weights[3]));
    let [c0, c1, c2, _] = sums.to_array();
    [c0, c1, c2]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn maps_of(
        source: impl Fn(usize, usize) -> [f32; 2],
        width: usize,
        height: usize,
    ) -> UnwarpMaps {
        let (mut source_x, mut source_y) = (Vec::new(), Vec::new());
        for v in 0..height {
            for u in 0..width {
                let [x, y] = source(u, v);
                source_x.push(x);
                source_y.push(y);
            }
        }
        UnwarpMaps {
            width,
            height,
            source_x,
            source_y,
        }
    }

    #[test]
    fn identity_maps_copy_the_image_and_half_pixels_average() {
        let raw = RgbImage::from_fn(8, 4, |x, y| image::Rgb([(x * 30) as u8, (y * 60) as u8, 7]));
        let same = remap(&raw, &maps_of(|u, v| [u as f32, v as f32], 8, 4));
        assert_eq!(same, raw);
        let half = remap(&raw, &maps_of(|u, v| [u as f32 + 0.5, v as f32], 7, 4));
        // (0 + 30) / 2 = 15, rounded as OpenCV does.
        assert_eq!(half.get_pixel(0, 0).0, [15, 0, 7]);
        assert_eq!(half.get_pixel(6, 3).0, [195, 180, 7]);
    }

    #[test]
    fn outside_the_source_is_black_and_edges_blend_with_black() {
        let raw = RgbImage::from_pixel(4, 4, image::Rgb([200, 100, 50]));
        let maps = maps_of(|u, _| [u as f32 * 2.0 - 2.5, 1.0], 4, 1);
        let out = remap(&raw, &maps);
        // x = -2.5: all four neighbours outside; x = -0.5: half black; x = 1.5: inside.
        assert_eq!(out.get_pixel(0, 0).0, [0, 0, 0]);
        assert_eq!(out.get_pixel(1, 0).0, [100, 50, 25]);
        assert_eq!(out.get_pixel(2, 0).0, [200, 100, 50]);
    }

    #[test]
    fn the_lanes_blend_as_the_scalar_sum_does() {
        let bytes: Vec<u8> = (0..22u32).map(|k| ((k * 97 + 13) % 256) as u8).collect();
        let (top, bottom) = bytes.split_at(11);
        for weights in [
            [32767, 0, 0, 0],
            [0, 0, 0, 32767],
            [8192, 8192, 8192, 8192],
            [31, 1000, 30000, 1737],
        ] {
            assert_eq!(
                blend_wide(top, bottom, weights),
                blend(top, bottom, weights),
                "{weights:?}"
            );
        }
    }

    #[test]
    fn a_full_weight_copies_every_byte() {
        let raw = RgbImage::from_fn(3, 3, |x, y| {
            image::Rgb([(x * 127) as u8, 255, (y * 100) as u8])
        });
        let same = remap(&raw, &maps_of(|u, v| [u as f32, v as f32], 3, 3));
        assert_eq!(same, raw);
    }

    #[test]
    fn labels_take_the_nearest_source_pixel_and_outside_is_marked() {
        let labels: Vec<u16> = (0..12).collect();
        let maps = maps_of(|u, _| [u as f32 * 1.4 - 0.6, 1.2], 4, 1);
        let plan = RemapPlan::new(&maps, 4, 3);
        // x = -0.6 rounds to -1 (outside), 0.8 to 1, 2.2 to 2, 3.6 to 4 (outside); y 1.2 to row 1.
        assert_eq!(plan.apply_nearest(&labels, 99), vec![99, 5, 6, 99]);
    }
}
