//! The real detector on a rendered robot 0.6 m straight ahead.

use std::path::Path;

use vswarm_camera::{FrameCamera, UnwarpMaps};
use vswarm_controller::DetectionConfig;
use vswarm_detector::Detector;
use vswarm_eval::iou;
use vswarm_render::{Instance, Look, RobotCamera, Scene, SceneOptions, render_view};
use vswarm_spec::models::models_for_test;
use vswarm_spec::{load_arena, load_calibration, load_robot_model};

const MODEL: &str = "thymio_ssd_fpnlite320_unwarped_uint8.tflite";

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn a_robot_0_6_m_ahead_is_detected() {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let Some(models) = models_for_test(root, MODEL, "close robot detection") else {
        return;
    };
    let arena = load_arena(&root.join("arenas/vswarm_9x6.toml")).unwrap();
    let model = load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap();
    let mut detector = Detector::load(&models.join(MODEL), &Default::default()).unwrap();
    let scene = Scene::new(&arena, &model, &SceneOptions::default());
    let mut best = Vec::new();
    for robot in 1..=10 {
        let k = load_calibration(&root.join(format!("robot_models/calibration/robot{robot}.toml")))
            .unwrap();
        let raw = FrameCamera::new(k.fisheye, 320, 200);
        let unwarped = FrameCamera::new(k.unwarped, 320, 200);
        let maps =
            UnwarpMaps::load_npz(&models.join(format!("calibration/robot{robot}_unwarp_maps.npz")))
                .unwrap();
        let camera = RobotCamera::new(raw, unwarped, maps, model.camera.mount);
        for heading in [0.0, 1.0, 2.0, 3.0] {
            let robots = [[3.0, 3.0, 0.0], [3.63, 3.0, heading]];
            let view = render_view(&scene, &robots, 0, &camera, &Look::default(), 3);
            let truth = view
                .boxes
                .iter()
                .find(|b| b.instance == Instance::Robot(1))
                .map(|b| [b.xmin, b.ymin, b.xmax, b.ymax])
                .unwrap();
            let boxes =
                DetectionConfig::default().postprocess(&detector.detect(&view.unwarped).unwrap());
            let overlap = boxes
                .iter()
                .filter(|b| b.class == 0)
                .map(|b| iou([b.xmin, b.ymin, b.xmax, b.ymax], truth))
                .fold(0.0, f64::max);
            best.push(overlap);
        }
    }
    let found = best.iter().filter(|&&o| o > 0.5).count();
    println!("IoU of the best robot detection per view: {best:?}");
    assert!(
        found * 2 > best.len(),
        "{found} of {} views detect the robot: {best:?}",
        best.len()
    );
}
