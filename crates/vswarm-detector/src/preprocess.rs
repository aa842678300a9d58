//! The onboard frame preparation: the unwarped RGB frame resized to the model's input size with
//! OpenCV's bilinear rule (half-pixel centres, edge clamping) and laid out in BGR order, as the
//! robots feed the camera's BGR frames to the model unconverted.

use image::RgbImage;

/// Source pixel pairs and the blend weight of the second, per output column or row.
fn taps(dst: u32, src: u32) -> Vec<(usize, usize, f32)> {
    let scale = src as f32 / dst as f32;
    (0..dst)
        .map(|d| {
            let f = (d as f32 + 0.5) * scale - 0.5;
            let i = f.floor();
            let a = f - i;
            let i = i as i64;
            if i < 0 {
                (0, 0, 0.0)
            } else if i >= src as i64 - 1 {
                (src as usize - 1, src as usize - 1, 0.0)
            } else {
                (i as usize, i as usize + 1, a)
            }
        })
        .collect()
}

/// Resizes `image` to `width` x `height` by OpenCV's `INTER_LINEAR` rule, writing each output
/// pixel's channels in the order `order` gives (indices into RGB).
fn resize_into(image: &RgbImage, width: u32, height: u32, order: [usize; 3]) -> Vec<u8> {
    let (xs, ys) = (taps(width, image.width()), taps(height, image.height()));
    let src = image.as_raw();
    let row = image.width() as usize * 3;
    let mut out = Vec::with_capacity(width as usize * height as usize * 3);
    for &(y0, y1, ay) in &ys {
        let (top_row, bottom_row) = (&src[y0 * row..][..row], &src[y1 * row..][..row]);
        for &(x0, x1, ax) in &xs {
            for c in order {
                let p = |line: &[u8], x: usize| line[3 * x + c] as f32;
                let top = p(top_row, x0) * (1.0 - ax) + p(top_row, x1) * ax;
                let bottom = p(bottom_row, x0) * (1.0 - ax) + p(bottom_row, x1) * ax;
                out.push(round_pixel(top * (1.0 - ay) + bottom * ay));
            }
        }
    }
    out
}

/// `v.round()` as a byte for a blend `v` in [0, 255], without the `roundf` call `f32::round` is
/// on x86-64's baseline: the whole part plus one when the (exactly computed) fraction is >= 0.5.
#[inline]
fn round_pixel(v: f32) -> u8 {
    let whole = v as u32;
    (whole + u32::from(v - whole as f32 >= 0.5)).min(255) as u8
}

/// `image` resized to `width` x `height` by OpenCV's `INTER_LINEAR` rule.
pub fn resize_bilinear(image: &RgbImage, width: u32, height: u32) -> RgbImage {
    let data = resize_into(image, width, height, [0, 1, 2]);
    RgbImage::from_raw(width, height, data).expect("the buffer holds width x height pixels")
}

/// The model's input bytes for an unwarped RGB frame: resized to `size` x `size`, BGR order.
pub fn model_input(unwarped: &RgbImage, size: u32) -> Vec<u8> {
    resize_into(unwarped, size, size, [2, 1, 0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stretching_200_rows_to_320_interpolates_between_rows() {
        let image = RgbImage::from_fn(4, 200, |_, y| image::Rgb([y as u8, 0, 255 - y as u8]));
        let out = resize_bilinear(&image, 4, 320);
        // Row 0 maps to source -0.1875 (clamped to row 0); row 1 to 0.4375; row 319 to 199.1875.
        assert_eq!(out.get_pixel(0, 0).0[0], 0);
        assert_eq!(out.get_pixel(0, 1).0[0], 0); // 0.4375 rounds to 0
        assert_eq!(out.get_pixel(0, 2).0[0], 1); // 1.0625
        assert_eq!(out.get_pixel(3, 319).0[0], 199);
        assert_eq!(out.width(), 4);
    }

    /// The per-pixel form of the rule, as first written: the fast one must match it bit for bit.
    fn resize_reference(image: &RgbImage, width: u32, height: u32) -> RgbImage {
        let (xs, ys) = (taps(width, image.width()), taps(height, image.height()));
        RgbImage::from_fn(width, height, |x, y| {
            let (x0, x1, ax) = xs[x as usize];
            let (y0, y1, ay) = ys[y as usize];
            let p = |xx: usize, yy: usize| image.get_pixel(xx as u32, yy as u32).0;
            let (p00, p10, p01, p11) = (p(x0, y0), p(x1, y0), p(x0, y1), p(x1, y1));
            let mut out = [0u8; 3];
            for c in 0..3 {
                let top = p00[c] as f32 * (1.0 - ax) + p10[c] as f32 * ax;
                let bottom = p01[c] as f32 * (1.0 - ax) + p11[c] as f32 * ax;
                out[c] = (top * (1.0 - ay) + bottom * ay).round().clamp(0.0, 255.0) as u8;
            }
            image::Rgb(out)
        })
    }

    #[test]
    fn pixel_rounding_is_f32_round() {
        let mut v = 0.0f32;
        while v <= 255.0 {
            assert_eq!(round_pixel(v), v.round() as u8, "{v}");
            v = f32::from_bits(v.to_bits() + 997);
        }
        for v in [0.5, 1.5, 254.5, 0.49999997, 2.4999998, 255.0] {
            assert_eq!(round_pixel(v), v.round() as u8, "{v}");
        }
    }

    #[test]
    fn the_row_wise_resize_matches_the_per_pixel_rule() {
        let image = RgbImage::from_fn(320, 200, |x, y| {
            image::Rgb([
                (x * 7 + y) as u8,
                (x * y % 251) as u8,
                (255 - x % 256) as u8,
            ])
        });
        for (w, h) in [(320, 320), (300, 301), (640, 100)] {
            assert_eq!(
                resize_bilinear(&image, w, h),
                resize_reference(&image, w, h)
            );
        }
    }

    #[test]
    fn model_input_is_bgr() {
        let image = RgbImage::from_pixel(320, 200, image::Rgb([10, 20, 30]));
        let input = model_input(&image, 320);
        assert_eq!(input.len(), 320 * 320 * 3);
        assert_eq!(&input[..3], &[30, 20, 10]);
    }
}
