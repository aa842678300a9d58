//! `vswarm-twin calibrate`: refits the robots' cameras from the shared maps and reproduces the
//! shipped calibration files (to 1e-6 px: another CPU's libm may round the last bits differently).

mod common;

use std::path::Path;

use common::{assert_refused, json, vswarm};
use vswarm_spec::load_calibration;
use vswarm_spec::models::models_for_test;

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn calibrate_reproduces_the_shipped_calibrations() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let Some(models) = models_for_test(root, "calibration/robot1_unwarp_maps.npz", "calibrate")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fits");
    std::fs::create_dir(&out).unwrap();
    let o = vswarm(
        &[
            "calibrate",
            "--models",
            models.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--json",
        ],
        dir.path(),
    );
    let fits = json(&o);
    let fits = fits.as_array().expect("one fit per robot");
    assert_eq!(fits.len(), 10);
    assert!(
        fits.iter().all(|f| f["rms_px"].as_f64().unwrap() < 0.6),
        "{fits:?}"
    );
    for robot in 1..=10 {
        let name = format!("robot{robot}.toml");
        let fresh = load_calibration(&out.join(&name)).unwrap();
        let shipped = load_calibration(&root.join("robot_models/calibration").join(&name)).unwrap();
        assert_eq!(fresh.robot, shipped.robot);
        let (a, b) = (fresh.fisheye.intrinsics(), shipped.fisheye.intrinsics());
        let (c, d) = (fresh.unwarped.intrinsics(), shipped.unwarped.intrinsics());
        for (x, y) in [
            (a.0, b.0),
            (a.1, b.1),
            (a.2, b.2),
            (a.3, b.3),
            (c.0, d.0),
            (c.2, d.2),
        ] {
            assert!((x - y).abs() < 1e-6, "{name}: {fresh:?} vs {shipped:?}");
        }
        assert!((fresh.rms_px - shipped.rms_px).abs() < 1e-3, "{name}");
    }
}

#[test]
fn calibrate_refuses_a_missing_map_directory_or_output() {
    let dir = tempfile::tempdir().unwrap();
    let calibrate = ["calibrate", "--out", "."];
    let missing = ["--models", "/nonexistent"];
    assert_refused(
        &calibrate,
        &missing,
        "/nonexistent/calibration",
        dir.path(),
        "toml",
    );
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(empty.join("calibration")).unwrap();
    let no_maps = ["--models", empty.to_str().unwrap()];
    assert_refused(
        &calibrate,
        &no_maps,
        "no robotN_unwarp_maps.npz",
        dir.path(),
        "toml",
    );
}
