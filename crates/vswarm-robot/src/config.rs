//! The robot binary's configuration (command line and the onboard environment variables) and its
//! main loop.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, ValueEnum};
use vswarm_camera::{FrameCamera, RemapPlan, UnwarpMaps};
use vswarm_controller::{ControllerConfig, VisionParams};
use vswarm_detector::{Detector, DetectorArgs};
use vswarm_spec::load_calibration;

use crate::hardware::{Actuation, Hardware};
use crate::onboard::Onboard;
use crate::sim_link::{Fault, SimLink};

/// Which hardware the program drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    /// The twin's lockstep link (`--connect`).
    Sim,
    /// The real Thymio (Aseba over D-Bus) and the Pi camera; needs the `thymio` feature.
    Thymio,
}

fn parse_fault(text: &str) -> Result<Fault, String> {
    let (kind, time) = text
        .split_once('@')
        .ok_or_else(|| format!("'{text}': expected crash@T, hang@T, garbage@T or reconnect@T"))?;
    let t: f64 = time
        .parse()
        .map_err(|_| format!("'{time}' in '{text}': expected a time in seconds"))?;
    match kind {
        "crash" => Ok(Fault::CrashAt(t)),
        "hang" => Ok(Fault::HangAt(t)),
        "garbage" => Ok(Fault::GarbageAt(t)),
        "reconnect" => Ok(Fault::ReconnectAt(t)),
        _ => Err(format!(
            "'{kind}' in '{text}': expected crash, hang, garbage or reconnect"
        )),
    }
}

/// The onboard program of one swarm robot.
#[derive(Debug, Parser)]
#[command(name = "vswarm-robot", version)]
pub struct RobotArgs {
    /// This robot's id in the swarm.
    #[arg(long, value_parser = parse_robot_id, allow_hyphen_values = true)]
    pub robot_id: u32,

    /// The hardware to drive.
    #[arg(long, value_enum, default_value = "sim")]
    pub backend: Backend,

    /// The twin's address for the sim backend: unix:PATH or tcp:HOST:PORT.
    #[arg(long)]
    pub connect: Option<String>,

    /// The controller's whole configuration as JSON (what the twin writes for its robots).
    #[arg(long, conflicts_with = "params")]
    pub controller_config: Option<PathBuf>,

    /// Vision-model parameters as JSON with the onboard keys (GAM, V0, ALP0, ALP1, BET0, BET1,
    /// KAP); the environment variables of the same names override them.
    #[arg(long)]
    pub params: Option<PathBuf>,

    /// A candidate fix of the back-stop deadlock: onboard (none, the default), pass-forward or
    /// step-forward (see the controller's `AvoidanceFix`).
    #[arg(long, value_name = "FIX", default_value = "onboard", conflicts_with = "controller_config",
          value_parser = vswarm_controller::avoidance::AvoidanceFix::from_name)]
    pub avoidance_fix: vswarm_controller::avoidance::AvoidanceFix,

    /// This robot's fitted cameras (robot_models/calibration/robotN.toml): the unwarp maps are
    /// generated from them unless --maps is given.
    #[arg(long)]
    pub calibration: Option<PathBuf>,

    /// This robot's onboard unwarp maps (.npz with map1, map2).
    #[arg(long)]
    pub maps: Option<PathBuf>,

    /// The detector model (TFLite), needed when the camera delivers raw frames.
    #[arg(long)]
    pub model: Option<PathBuf>,

    #[command(flatten)]
    pub detector: DetectorArgs,

    /// Misbehave on purpose (tests of the twin): crash@T, hang@T, garbage@T or reconnect@T.
    #[arg(long, hide = true, value_parser = parse_fault)]
    pub fault: Option<Fault>,

    /// The thymio backend's D-Bus address (default: the session bus asebamedulla serves on).
    #[arg(long)]
    pub dbus_address: Option<String>,

    /// The thymio backend's Aseba node.
    #[arg(long, default_value = "thymio-II")]
    pub thymio_node: String,

    /// The thymio backend's camera: a command writing raw 320 x 200 I420 frames to its output.
    #[arg(
        long,
        default_value = "rpicam-vid -t 0 -n --codec yuv420 --width 320 --height 200 --framerate 5 -o -"
    )]
    pub camera_command: String,

    /// The thymio backend without a camera (IR avoidance only).
    #[arg(long)]
    pub no_camera: bool,

    /// The thymio backend without the mode LEDs (no script is loaded into the Thymio).
    #[arg(long)]
    pub no_leds: bool,

    /// Control instants per second of the thymio backend.
    #[arg(long, default_value = "50", value_parser = parse_hz, allow_hyphen_values = true)]
    pub control_hz: f64,
}

fn parse_robot_id(text: &str) -> Result<u32, String> {
    vswarm_spec::parse_whole_number_between(text, 0, u64::from(u32::MAX)).map(|n| n as u32)
}

fn parse_hz(text: &str) -> Result<f64, String> {
    vswarm_spec::Range::POSITIVE.parse(text)
}

fn read_to_string(path: &Path, what: &str) -> Result<String, String> {
    std::fs::read_to_string(path)
        .map_err(|e| format!("{what} {}: cannot read: {e}", path.display()))
}

fn controller_config(args: &RobotArgs) -> Result<ControllerConfig, String> {
    if let Some(path) = &args.controller_config {
        let text = read_to_string(path, "controller config")?;
        return serde_json::from_str(&text)
            .map_err(|e| format!("controller config {}: {e}", path.display()));
    }
    let mut config = ControllerConfig::default();
    let mut params: VisionParams = config.vision;
    if let Some(path) = &args.params {
        params = params
            .merged_with_json(&read_to_string(path, "parameter file")?)
            .map_err(|e| format!("parameter file {}: {e}", path.display()))?;
    }
    config.vision = params
        .merged_with_env(|key| std::env::var(key).ok())
        .map_err(|e| format!("environment: {e}"))?;
    config
        .detection
        .apply_onboard_env(|key| std::env::var(key).ok())
        .map_err(|e| format!("environment: {e}"))?;
    config.avoidance.fix = args.avoidance_fix;
    Ok(config)
}

fn unwarp_plan(args: &RobotArgs) -> Result<Option<RemapPlan>, String> {
    let maps = match (&args.maps, &args.calibration) {
        (Some(path), _) => UnwarpMaps::load_npz(path).map_err(|e| e.to_string())?,
        (None, Some(path)) => {
            let c = load_calibration(path).map_err(|e| e.to_string())?;
            let raw = FrameCamera::new(c.fisheye, 320, 200);
            let unwarped = FrameCamera::new(c.unwarped, 320, 200);
            UnwarpMaps::from_models(&raw, &unwarped)
        }
        (None, None) => return Ok(None),
    };
    Ok(Some(RemapPlan::new(&maps, 320, 200)))
}

/// Runs the robot until the hardware says stop; the error names what went wrong.
pub fn run_robot(args: &RobotArgs) -> Result<(), String> {
    let config = controller_config(args)?;
    let unwarp = unwarp_plan(args)?;
    let detector = match &args.model {
        Some(path) => {
            Some(Detector::load(path, &args.detector.options()?).map_err(|e| e.to_string())?)
        }
        None => None,
    };
    let onboard = Onboard::new(config, unwarp, detector);
    match args.backend {
        Backend::Thymio => run_thymio(args, onboard),
        Backend::Sim => {
            let address = args
                .connect
                .as_deref()
                .ok_or("--backend sim needs --connect unix:PATH or tcp:HOST:PORT")?;
            let link = SimLink::connect(address, args.robot_id)
                .map_err(|e| e.to_string())?
                .with_fault(args.fault);
            eprintln!(
                "vswarm-robot {}: robot {} connected to the twin",
                env!("CARGO_PKG_VERSION"),
                args.robot_id
            );
            run_loop(link, onboard, args.robot_id)
        }
    }
}

#[cfg(feature = "thymio")]
fn run_thymio(args: &RobotArgs, onboard: Onboard) -> Result<(), String> {
    use crate::aseba::AsebaLink;
    use crate::pi_camera::PiCamera;
    use crate::thymio::ThymioHardware;
    if !(args.control_hz > 0.0 && args.control_hz <= 1000.0) {
        return Err(format!(
            "--control-hz {}: expected 0 < rate <= 1000",
            args.control_hz
        ));
    }
    let aseba = AsebaLink::connect(args.dbus_address.as_deref(), &args.thymio_node)
        .map_err(|e| e.to_string())?;
    let camera = if args.no_camera {
        None
    } else {
        Some(PiCamera::start(&args.camera_command, 320, 200).map_err(|e| e.to_string())?)
    };
    run_loop(
        ThymioHardware::new(aseba, camera, args.control_hz, !args.no_leds),
        onboard,
        args.robot_id,
    )
}

#[cfg(not(feature = "thymio"))]
fn run_thymio(_: &RobotArgs, _: Onboard) -> Result<(), String> {
    Err("--backend thymio: this binary was built without the `thymio` feature (cargo build --release --features vswarm-robot/thymio)".into())
}

/// Raised by Ctrl-C, SIGTERM (systemd, `kill`, the end of a job) or SIGHUP (a closed terminal):
/// the loop ends after its current instant and the hardware is dropped, which on the Thymio sets
/// the motors to 0. Without it a signal would kill the process with the wheels still turning.
fn stop_on_signals() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let raised = stop.clone();
    // Only one handler per process; a second install (tests calling run_robot twice) is ignored.
    let _ = ctrlc::set_handler(move || raised.store(true, Ordering::SeqCst));
    stop
}

/// Senses, steps and actuates until the hardware says stop or a signal arrives.
fn run_loop(
    mut hardware: impl Hardware,
    mut onboard: Onboard,
    robot_id: u32,
) -> Result<(), String> {
    let stop = stop_on_signals();
    loop {
        if stop.load(Ordering::SeqCst) {
            eprintln!("robot {robot_id}: stopped by a signal");
            break;
        }
        let Some(sensed) = hardware.sense().map_err(|e| e.to_string())? else {
            break;
        };
        let (step, detections, log) = onboard.step(sensed)?;
        for line in &log {
            eprintln!("robot {robot_id}: {line}");
        }
        hardware
            .actuate(&Actuation {
                step: &step,
                detections: detections.as_deref(),
                field: onboard.field(),
                log,
            })
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}
