//! Camera frames as bytes: the Pi camera's raw YUV 4:2:0 (I420) output, as
//! `rpicam-vid --codec yuv420 -o -` writes it, turned into RGB frames, and RGB frames (the twin's
//! renders) turned into it, so that a rendered frame can stand in for the camera.

use std::io::{self, Read};

use image::RgbImage;

/// Bytes of one I420 frame of `width x height` (even sizes): full-size luma, quarter-size chroma.
pub fn i420_frame_bytes(width: u32, height: u32) -> usize {
    let (w, h) = (width as usize, height as usize);
    w * h + 2 * (w / 2) * (h / 2)
}

/// The RGB image of one I420 frame (BT.601, limited range, as the camera's encoder writes it).
pub fn i420_to_rgb(frame: &[u8], width: u32, height: u32) -> RgbImage {
    let (w, h) = (width as usize, height as usize);
    let (y_plane, chroma) = frame.split_at(w * h);
    let (u_plane, v_plane) = chroma.split_at((w / 2) * (h / 2));
    let mut out = RgbImage::new(width, height);
    for (i, pixel) in out.pixels_mut().enumerate() {
        let (x, row) = (i % w, i / w);
        let c = (row / 2) * (w / 2) + x / 2;
        let y = (y_plane[i] as f64 - 16.0) * 1.164;
        let (u, v) = (u_plane[c] as f64 - 128.0, v_plane[c] as f64 - 128.0);
        let channel = |x: f64| x.round().clamp(0.0, 255.0) as u8;
        pixel.0 = [
            channel(y + 1.596 * v),
            channel(y - 0.392 * u - 0.813 * v),
            channel(y + 2.017 * u),
        ];
    }
    out
}

/// The I420 bytes of an RGB frame (even sizes; BT.601, limited range, chroma averaged over each
/// 2 x 2 block), the inverse of [`i420_to_rgb`] up to rounding and chroma subsampling.
pub fn rgb_to_i420(image: &RgbImage) -> Vec<u8> {
    let (w, h) = (image.width() as usize, image.height() as usize);
    let mut out = Vec::with_capacity(i420_frame_bytes(image.width(), image.height()));
    let rgb = |x: usize, y: usize| image.get_pixel(x as u32, y as u32).0.map(f64::from);
    let byte = |v: f64| v.round().clamp(0.0, 255.0) as u8;
    for y in 0..h {
        for x in 0..w {
            let [r, g, b] = rgb(x, y);
            out.push(byte(16.0 + 0.257 * r + 0.504 * g + 0.098 * b));
        }
    }
    let mut v_plane = Vec::with_capacity((w / 2) * (h / 2));
    for cy in 0..h / 2 {
        for cx in 0..w / 2 {
            let mut sum = [0.0; 3];
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let p = rgb(2 * cx + dx, 2 * cy + dy);
                for c in 0..3 {
                    sum[c] += p[c] / 4.0;
                }
            }
            let [r, g, b] = sum;
            out.push(byte(128.0 - 0.148 * r - 0.291 * g + 0.439 * b));
            v_plane.push(byte(128.0 + 0.439 * r - 0.368 * g - 0.071 * b));
        }
    }
    out.extend(v_plane);
    out
}

/// Reads the next frame; `None` at a clean end of the stream.
pub fn read_i420_frame(
    stream: &mut impl Read,
    width: u32,
    height: u32,
) -> io::Result<Option<RgbImage>> {
    let mut frame = vec![0u8; i420_frame_bytes(width, height)];
    let mut filled = 0;
    while filled < frame.len() {
        match stream.read(&mut frame[filled..]) {
            Ok(0) if filled == 0 => return Ok(None),
            Ok(0) => {
                return Err(io::Error::new(
                    io::ErrorKind::UnexpectedEof,
                    format!(
                        "the camera stream ended inside a frame ({filled} of {} bytes)",
                        frame.len()
                    ),
                ));
            }
            Ok(n) => filled += n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(Some(i420_to_rgb(&frame, width, height)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An I420 frame of one colour given as (Y, U, V).
    fn flat(width: u32, height: u32, yuv: [u8; 3]) -> Vec<u8> {
        let (w, h) = (width as usize, height as usize);
        let mut f = vec![yuv[0]; w * h];
        f.extend(std::iter::repeat_n(yuv[1], (w / 2) * (h / 2)));
        f.extend(std::iter::repeat_n(yuv[2], (w / 2) * (h / 2)));
        f
    }

    #[test]
    fn known_colours_convert() {
        for (yuv, rgb) in [
            ([16, 128, 128], [0, 0, 0]),
            ([235, 128, 128], [255, 255, 255]),
            // BT.601 red, green and blue.
            ([81, 90, 240], [255, 0, 0]),
            ([145, 54, 34], [0, 255, 1]),
            ([41, 240, 110], [0, 0, 255]),
        ] {
            let image = i420_to_rgb(&flat(4, 2, yuv), 4, 2);
            for (got, want) in image.get_pixel(3, 1).0.iter().zip(rgb) {
                assert!(
                    (*got as i32 - want).abs() <= 2,
                    "{yuv:?}: {:?} vs {rgb:?}",
                    image.get_pixel(3, 1)
                );
            }
        }
    }

    #[test]
    fn a_frame_survives_the_round_trip_through_i420() {
        let mut image = RgbImage::new(8, 4);
        for (x, y, p) in image.enumerate_pixels_mut() {
            // Colours constant over each 2 x 2 block, so that chroma subsampling loses nothing.
            p.0 = [(x / 2 * 60) as u8, (y / 2 * 200) as u8, 90];
        }
        let bytes = rgb_to_i420(&image);
        assert_eq!(bytes.len(), i420_frame_bytes(8, 4));
        let back = i420_to_rgb(&bytes, 8, 4);
        for (a, b) in image.pixels().zip(back.pixels()) {
            for c in 0..3 {
                assert!((a.0[c] as i32 - b.0[c] as i32).abs() <= 3, "{a:?} -> {b:?}");
            }
        }
    }

    #[test]
    fn a_stream_yields_whole_frames_and_ends_cleanly_or_says_where() {
        let mut bytes = flat(320, 200, [16, 128, 128]);
        bytes.extend(flat(320, 200, [235, 128, 128]));
        let mut stream = bytes.as_slice();
        let a = read_i420_frame(&mut stream, 320, 200).unwrap().unwrap();
        let b = read_i420_frame(&mut stream, 320, 200).unwrap().unwrap();
        assert_eq!(
            (a.get_pixel(5, 5).0, b.get_pixel(5, 5).0),
            ([0; 3], [255; 3])
        );
        assert!(read_i420_frame(&mut stream, 320, 200).unwrap().is_none());
        let cut = flat(320, 200, [16, 128, 128]);
        let e = read_i420_frame(&mut &cut[..1000], 320, 200).unwrap_err();
        assert!(e.to_string().contains("1000 of 96000 bytes"), "{e}");
    }
}
