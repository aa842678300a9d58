//! Building the rendering side of a run from the command line: each robot's fitted cameras and
//! unwarp maps, the scene, and the detector.

use std::path::{Path, PathBuf};

use vswarm_camera::{FrameCamera, UnwarpMaps};
use vswarm_controller::DetectionConfig;
use vswarm_detector::DetectorPool;
use vswarm_render::{Look, RobotCamera, Scene, SceneOptions};
use vswarm_sim::RenderRig;
use vswarm_spec::models::{MODELS_ENV, models_dir};
use vswarm_spec::{Arena, RobotModel, load_calibration};

use super::project_files::resolve;
use crate::cli::RenderArgs;
use crate::error::CliError;

fn project_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The detector model file: `--model`, else the robot model's path (or its file name in
/// `$VSWARM_MODELS`).
pub fn detector_model_path(args: &RenderArgs, model: &RobotModel) -> PathBuf {
    if let Some(path) = &args.model {
        return path.clone();
    }
    let configured = Path::new(&model.detector.model_path);
    match (std::env::var_os(MODELS_ENV), configured.file_name()) {
        (Some(dir), Some(name)) => PathBuf::from(dir).join(name),
        _ => project_root().join(configured),
    }
}

/// The robots' camera files in the order [`robot_cameras`] uses them: each calibration file
/// and the robot's onboard maps when the model directory has them.
pub fn robot_camera_files(args: &RenderArgs) -> Result<Vec<(PathBuf, Option<PathBuf>)>, CliError> {
    let dir = resolve(&args.calibrations);
    let maps_dir = args
        .models
        .clone()
        .unwrap_or_else(|| models_dir(project_root()))
        .join("calibration");
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(entries) => entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect(),
        Err(_) => Vec::new(),
    };
    files.sort();
    let mut numbered = files
        .into_iter()
        .map(|f| {
            let k = load_calibration(&f).map_err(|e| CliError::bad_input(e.to_string()))?;
            let npz = maps_dir.join(format!("robot{}_unwarp_maps.npz", k.robot));
            Ok((k.robot, f, npz.exists().then_some(npz)))
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    numbered.sort_by_key(|(robot, _, _)| *robot);
    Ok(numbered.into_iter().map(|(_, f, m)| (f, m)).collect())
}

/// The robots' cameras: one per calibration file, with the robot's real unwarp maps when the
/// model directory has them; the robot model's generic camera when there are no calibrations.
pub fn robot_cameras(args: &RenderArgs, model: &RobotModel) -> Result<Vec<RobotCamera>, CliError> {
    let c = &model.camera;
    let dir = resolve(&args.calibrations);
    let maps_dir = args
        .models
        .clone()
        .unwrap_or_else(|| models_dir(project_root()))
        .join("calibration");
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(entries) => entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect(),
        Err(_) => Vec::new(),
    };
    files.sort();
    let mut calibrations = files
        .iter()
        .map(|f| load_calibration(f).map_err(|e| CliError::bad_input(e.to_string())))
        .collect::<Result<Vec<_>, _>>()?;
    calibrations.sort_by_key(|k| k.robot);
    if calibrations.is_empty() {
        let raw = FrameCamera::new(c.fisheye, c.width_px, c.height_px);
        let unwarped = FrameCamera::new(c.unwarped, c.width_px, c.height_px);
        let maps = UnwarpMaps::from_models(&raw, &unwarped);
        return Ok(vec![RobotCamera::new(raw, unwarped, maps, c.mount)]);
    }
    calibrations
        .iter()
        .map(|k| {
            let raw = FrameCamera::new(k.fisheye, c.width_px, c.height_px);
            let unwarped = FrameCamera::new(k.unwarped, c.width_px, c.height_px);
            let npz = maps_dir.join(format!("robot{}_unwarp_maps.npz", k.robot));
            let maps = if npz.exists() {
                UnwarpMaps::load_npz(&npz).map_err(|e| CliError::bad_input(e.to_string()))?
            } else {
                UnwarpMaps::from_models(&raw, &unwarped)
            };
            if (maps.width, maps.height) != (c.width_px as usize, c.height_px as usize) {
                return Err(CliError::bad_input(format!(
                    "{}: maps are {} x {}, the camera {} x {}",
                    npz.display(),
                    maps.width,
                    maps.height,
                    c.width_px,
                    c.height_px
                )));
            }
            Ok(RobotCamera::new(raw, unwarped, maps, c.mount))
        })
        .collect()
}

/// The scene of an arena with the room's layout drawn from `seed`.
pub fn seeded_scene(arena: &Arena, model: &RobotModel, seed: u64) -> Scene {
    let options = SceneOptions {
        seed,
        ..SceneOptions::default()
    };
    Scene::new(arena, model, &options)
}

/// The onboard post-processing of the robot model's detector settings.
pub fn onboard_detection(model: &RobotModel) -> DetectionConfig {
    DetectionConfig {
        max_detections: model.detector.max_detections,
        score_threshold: model.detector.score_threshold,
        frame_width: model.camera.width_px as f64,
        frame_height: model.camera.height_px as f64,
        ..DetectionConfig::default()
    }
}

/// The rig of a rendered run; `with_detector` loads one interpreter per core.
pub fn render_rig(
    args: &RenderArgs,
    arena: &Arena,
    model: &RobotModel,
    seed: u64,
    with_detector: bool,
) -> Result<RenderRig, CliError> {
    let detector = if with_detector {
        let path = detector_model_path(args, model);
        let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
        Some(DetectorPool::load(&path, workers).map_err(|e| CliError::bad_input(e.to_string()))?)
    } else {
        None
    };
    Ok(RenderRig {
        scene: seeded_scene(arena, model, seed),
        cameras: robot_cameras(args, model)?,
        look: Look::default(),
        detector,
    })
}
