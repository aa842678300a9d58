//! What the examples share: the project's files, a real robot's camera and the shared detector.

use std::path::{Path, PathBuf};

use vswarm_camera::{FrameCamera, UnwarpMaps};
use vswarm_detector::DetectorPool;
use vswarm_render::RobotCamera;
use vswarm_spec::models::models_dir;
use vswarm_spec::{RobotCalibration, RobotModel, load_calibration};

/// The shared detector model's file name.
const DETECTOR: &str = "thymio_ssd_fpnlite320_unwarped_uint8.tflite";

/// The project's root directory.
pub fn project_root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// Real robot `robot`'s fitted calibration and its camera on `model`, unwarping with the robot's
/// onboard maps from the model directory.
pub fn robot_camera(model: &RobotModel, robot: usize) -> (RobotCalibration, RobotCamera) {
    let root = project_root();
    let file = root.join(format!("robot_models/calibration/robot{robot}.toml"));
    let k = load_calibration(&file).unwrap();
    let maps: PathBuf = models_dir(root).join(format!("calibration/robot{robot}_unwarp_maps.npz"));
    let camera = RobotCamera::new(
        FrameCamera::new(k.fisheye, 320, 200),
        FrameCamera::new(k.unwarped, 320, 200),
        UnwarpMaps::load_npz(&maps).unwrap(),
        model.camera.mount,
    );
    (k, camera)
}

/// The shared detector with `workers` interpreters.
pub fn shared_detector(workers: usize) -> DetectorPool {
    DetectorPool::load(
        &models_dir(project_root()).join(DETECTOR),
        &vswarm_detector::DetectorOptions::default(),
        workers,
    )
    .unwrap()
}
