//! Building the rendering side of a run from the command line: each robot's fitted cameras and
//! unwarp maps, the scene, and the detector.

use std::path::{Path, PathBuf};

use clap::Args;
use image::RgbImage;
use indicatif::ProgressBar;
use vswarm_camera::{FrameCamera, UnwarpMaps};
use vswarm_controller::{Detection, DetectionConfig};
use vswarm_detector::{Detector, DetectorArgs, DetectorOptions, DetectorPool};
use vswarm_render::{Look, RobotCamera, Scene, SceneOptions};
use vswarm_sim::{FrameDetector, RenderRig};
use vswarm_spec::models::{MODELS_ENV, models_dir};
use vswarm_spec::{
    Arena, RobotCalibration, RobotModel, load_arena, load_calibration, load_robot_model,
};

use super::progress::progress_bar;
use super::project_files::resolve;
use crate::error::CliError;
use crate::values::parse_workers;

/// The arena and robot model a command renders its scenes in.
#[derive(Debug, Args)]
pub struct MeasureFiles {
    /// Arena description (TOML).
    #[arg(long, value_name = "FILE", default_value = "arenas/vswarm_9x6.toml")]
    pub arena: PathBuf,

    /// Robot model (TOML).
    #[arg(long, value_name = "FILE", default_value = "robot_models/thymio2.toml")]
    pub robot_model: PathBuf,
}

/// Where rendered vision finds its cameras and detector.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Detector model (TFLite) [default: the robot model's `detector.model_path`, or the same file
    /// name in $VSWARM_MODELS].
    #[arg(long, value_name = "PATH")]
    pub model: Option<PathBuf>,

    /// Directory of the robots' onboard unwarp maps (calibration/robotN_unwarp_maps.npz); robots
    /// without maps unwarp through maps generated from their fitted cameras [default:
    /// ../shared/models beside the project, or $VSWARM_MODELS].
    #[arg(long, value_name = "DIR")]
    pub models: Option<PathBuf>,

    /// Directory of the robots' fitted cameras (robotN.toml); robot i uses the (i mod n)-th.
    #[arg(long, value_name = "DIR", default_value = "robot_models/calibration")]
    pub calibrations: PathBuf,

    #[command(flatten)]
    pub detector: DetectorArgs,

    /// Detector interpreters that detect a camera tick's frames together [default: one per
    /// core]; results do not depend on it.
    #[arg(long, value_name = "N", value_parser = parse_workers, allow_hyphen_values = true)]
    pub detector_workers: Option<u16>,
}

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

/// The render options as flags for another invocation of this binary (a Slurm array task), with
/// their paths absolute so that they mean the same from any working directory.
pub fn render_flags(args: &RenderArgs) -> Result<Vec<String>, CliError> {
    let absolute = |p: &Path| {
        std::path::absolute(resolve(p))
            .map_err(|e| CliError::bad_input(format!("{}: {e}", p.display())))
    };
    let mut flags = DetectorArgs::to_flags(&detector_options(args)?);
    if let Some(model) = &args.model {
        flags.push(format!("--model={}", absolute(model)?.display()));
    }
    if let Some(models) = &args.models {
        flags.push(format!("--models={}", absolute(models)?.display()));
    }
    flags.push(format!(
        "--calibrations={}",
        absolute(&args.calibrations)?.display()
    ));
    if let Some(workers) = args.detector_workers {
        flags.push(format!("--detector-workers={workers}"));
    }
    Ok(flags)
}

/// The files rendered runs read besides the arena and robot model: the detector model (with
/// `detector`), each robot's fitted camera and its onboard unwarp maps, by role and path.
pub fn render_inputs(
    args: &RenderArgs,
    model: &RobotModel,
    detector: bool,
) -> Result<Vec<(String, PathBuf)>, CliError> {
    let mut files = Vec::new();
    if detector {
        files.push((
            "detector model".to_string(),
            detector_model_path(args, model),
        ));
    }
    for camera in robot_camera_files(args)? {
        let robot = camera.calibration.robot;
        files.push((format!("robot {robot}'s fitted camera"), camera.file));
        if let Some(maps) = camera.maps {
            files.push((format!("robot {robot}'s unwarp maps"), maps));
        }
    }
    Ok(files)
}

/// The detector settings of the command line, checked.
pub fn detector_options(args: &RenderArgs) -> Result<DetectorOptions, CliError> {
    args.detector.options().map_err(CliError::bad_input)
}

/// One interpreter of the detector the command line selects.
pub fn load_detector(args: &RenderArgs, model: &RobotModel) -> Result<Detector, CliError> {
    Detector::load(&detector_model_path(args, model), &detector_options(args)?)
        .map_err(|e| CliError::bad_input(e.to_string()))
}

/// The pool of detectors the command line selects: `--detector-workers`, else one per core.
pub fn load_detector_pool(args: &RenderArgs, model: &RobotModel) -> Result<DetectorPool, CliError> {
    let workers = args.detector_workers.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        usize::from,
    );
    DetectorPool::load(
        &detector_model_path(args, model),
        &detector_options(args)?,
        workers,
    )
    .map_err(|e| CliError::bad_input(e.to_string()))
}

/// The real detector as the simulation's [`FrameDetector`]: the command layer links the
/// detector runtimes, the simulation only this interface.
struct PoolDetector(DetectorPool);

impl FrameDetector for PoolDetector {
    fn detect_all(&self, frames: &[&RgbImage]) -> Result<Vec<Vec<Detection>>, String> {
        self.0.detect_all(frames).map_err(|e| e.to_string())
    }
}

/// One robot's camera files: its fitted calibration and, when the model directory has them, its
/// onboard unwarp maps.
pub struct CameraFiles {
    pub calibration: RobotCalibration,
    pub file: PathBuf,
    pub maps: Option<PathBuf>,
}

/// The robots' camera files, ordered by robot number: the order [`robot_cameras`] uses them in.
pub fn robot_camera_files(args: &RenderArgs) -> Result<Vec<CameraFiles>, CliError> {
    if let Some(models) = &args.models
        && !models.is_dir()
    {
        return Err(CliError::bad_input(format!(
            "--models {}: no such directory (it holds calibration/robotN_unwarp_maps.npz and the \
             detector model)",
            models.display()
        )));
    }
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
    let mut cameras = files
        .into_iter()
        .map(|file| {
            let calibration = load_calibration(&file)?;
            let npz = maps_dir.join(format!("robot{}_unwarp_maps.npz", calibration.robot));
            Ok(CameraFiles {
                calibration,
                file,
                maps: npz.exists().then_some(npz),
            })
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    cameras.sort_by_key(|c| c.calibration.robot);
    Ok(cameras)
}

/// The robots' cameras: one per calibration file, with the robot's real unwarp maps when the
/// model directory has them; the robot model's generic camera when there are no calibrations.
pub fn robot_cameras(args: &RenderArgs, model: &RobotModel) -> Result<Vec<RobotCamera>, CliError> {
    let c = &model.camera;
    let files = robot_camera_files(args)?;
    if files.is_empty() {
        let raw = FrameCamera::new(c.fisheye, c.width_px, c.height_px);
        let unwarped = FrameCamera::new(c.unwarped, c.width_px, c.height_px);
        let maps = UnwarpMaps::from_models(&raw, &unwarped);
        return Ok(vec![RobotCamera::new(raw, unwarped, maps, c.mount)]);
    }
    files
        .iter()
        .map(|f| {
            let k = &f.calibration;
            let raw = FrameCamera::new(k.fisheye, c.width_px, c.height_px);
            let unwarped = FrameCamera::new(k.unwarped, c.width_px, c.height_px);
            let maps = match &f.maps {
                Some(npz) => UnwarpMaps::load_npz(npz)?,
                None => UnwarpMaps::from_models(&raw, &unwarped),
            };
            if (maps.width, maps.height) != (c.width_px as usize, c.height_px as usize) {
                let source = f.maps.as_ref().unwrap_or(&f.file);
                return Err(CliError::bad_input(format!(
                    "{}: maps are {} x {}, the camera {} x {}",
                    source.display(),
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

/// The rig of a rendered run; `with_detector` loads the detector pool.
pub fn render_rig(
    args: &RenderArgs,
    arena: &Arena,
    model: &RobotModel,
    seed: u64,
    with_detector: bool,
) -> Result<RenderRig, CliError> {
    let detector: Option<Box<dyn FrameDetector>> = if with_detector {
        Some(Box::new(PoolDetector(load_detector_pool(args, model)?)))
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

/// What the rendered-scene measures (`vision-eval`, `detector-agreement`) start from: the arena,
/// the robot model, the robots' cameras and the scene seeded by `seed`.
pub struct MeasureSetup {
    pub arena: Arena,
    pub model: RobotModel,
    pub cameras: Vec<RobotCamera>,
    pub scene: Scene,
}

/// Loads a measure's setup from the command line's files.
pub fn measure_setup(
    files: &MeasureFiles,
    render: &RenderArgs,
    seed: u64,
) -> Result<MeasureSetup, CliError> {
    let arena = load_arena(&resolve(&files.arena))?;
    let model = load_robot_model(&resolve(&files.robot_model))?;
    let cameras = robot_cameras(render, &model)?;
    let scene = seeded_scene(&arena, &model, seed);
    Ok(MeasureSetup {
        arena,
        model,
        cameras,
        scene,
    })
}

/// A progress bar over `len` items called `unit`.
pub fn measure_progress(len: u64, unit: &str) -> ProgressBar {
    progress_bar(len, &format!("{{pos}}/{{len}} {unit}, eta {{eta}}"))
}
