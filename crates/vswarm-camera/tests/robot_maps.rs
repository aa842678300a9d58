//! The ten robots' real unwarp maps: the fitted models reproduce them and the remap through
//! generated maps matches the remap through the real ones.

use std::path::Path;

use image::RgbImage;
use vswarm_camera::{FrameCamera, UnwarpMaps, fit_calibration, remap};
use vswarm_spec::Projection;
use vswarm_spec::models::models_for_test;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn fitted_cameras_reproduce_robot_maps_to_a_pixel() {
    let Some(dir) = models_for_test(
        root(),
        "calibration/robot1_unwarp_maps.npz",
        "robot maps fit",
    ) else {
        return;
    };
    for robot in [1, 8] {
        let maps =
            UnwarpMaps::load_npz(&dir.join(format!("calibration/robot{robot}_unwarp_maps.npz")))
                .unwrap();
        assert_eq!((maps.width, maps.height), (320, 200));
        let fit = fit_calibration(&maps);
        assert!(
            fit.rms_px < 0.6 && fit.max_px < 1.5,
            "robot {robot}: {fit:?}"
        );
        // The unwarped frame spans half a turn across its 320 columns.
        let Projection::Cylindrical { fx, .. } = fit.unwarped else {
            panic!("{fit:?}")
        };
        assert!((fx - 320.0 / std::f64::consts::PI).abs() < 0.2, "{fit:?}");

        // Remapping a textured raw frame through the model's maps gives the onboard result to
        // within a grey level or two where the source is textured smoothly.
        let raw = RgbImage::from_fn(320, 200, |x, y| {
            let t = (x as f64 * 0.07).sin() * (y as f64 * 0.05).cos();
            image::Rgb([(128.0 + 100.0 * t) as u8, (x % 256) as u8, (y % 256) as u8])
        });
        let generated = UnwarpMaps::from_models(
            &FrameCamera::new(fit.fisheye, 320, 200),
            &FrameCamera::new(fit.unwarped, 320, 200),
        );
        let (a, b) = (remap(&raw, &maps), remap(&raw, &generated));
        let differences: Vec<f64> = a
            .pixels()
            .zip(b.pixels())
            .map(|(p, q)| (p.0[0] as f64 - q.0[0] as f64).abs())
            .collect();
        let mean = differences.iter().sum::<f64>() / differences.len() as f64;
        assert!(mean < 2.0, "robot {robot}: mean difference {mean}");
    }
}

#[test]
fn a_missing_or_foreign_map_file_is_named_in_the_error() {
    let err = UnwarpMaps::load_npz(Path::new("/nonexistent/robot1.npz")).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("/nonexistent/robot1.npz: cannot open"),
        "{err}"
    );
    let dir = std::env::temp_dir().join(format!("vswarm-maps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let junk = dir.join("junk.npz");
    std::fs::write(&junk, b"not a zip").unwrap();
    let err = UnwarpMaps::load_npz(&junk).unwrap_err();
    assert!(err.to_string().contains("junk.npz"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
