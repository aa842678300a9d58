//! `vswarm-twin sil`: the `run` job with each robot's controller in its own process of the onboard
//! binary.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use clap::Args;
use vswarm_detector::DetectorArgs;
use vswarm_sil::{FleetOptions, RobotFleet};
use vswarm_sim::{RemoteBrains, Simulation};

use super::render_rig::{detector_model_path, detector_options, robot_camera_files};
use super::run::{OnRobotFailure, RunArgs, run_with};
use crate::error::CliError;
use crate::values::parse_seconds;

/// The options of `sil`.
#[derive(Debug, Args)]
pub struct SilArgs {
    /// The onboard binary (`vswarm-robot`).
    #[arg(long, value_name = "PATH")]
    pub robot_bin: PathBuf,

    /// Stop the run (exit code 1) at the first robot that crashes, hangs or sends garbage; by
    /// default its motors stop, the run goes on, and the exit code is 1 at the end.
    #[arg(long)]
    pub fail_fast: bool,

    /// Exit 0 although robots failed: their motors stop and the run goes on, as by default.
    #[arg(long, conflicts_with = "fail_fast")]
    pub allow_robot_failures: bool,

    /// Seconds a robot may take to connect or to answer a tick.
    #[arg(long, default_value = "10", value_parser = parse_seconds, allow_hyphen_values = true)]
    pub robot_timeout: f64,

    /// An extra argument for one robot's process, as ID=ARG (repeatable), e.g. 3=--fault=crash@5.
    #[arg(long, value_name = "ID=ARG", value_parser = parse_robot_arg)]
    pub robot_arg: Vec<(usize, String)>,

    #[command(flatten)]
    pub run: RunArgs,
}

fn parse_robot_arg(text: &str) -> Result<(usize, String), String> {
    let (id, arg) = text
        .split_once('=')
        .ok_or_else(|| format!("'{text}': expected ID=ARG"))?;
    let id = id
        .parse()
        .map_err(|_| format!("'{id}' in '{text}': expected a robot id (0, 1, ...)"))?;
    Ok((id, arg.to_string()))
}

pub fn run(args: &SilArgs) -> Result<(), CliError> {
    if !args.robot_bin.is_file() {
        return Err(CliError::bad_input(format!(
            "--robot-bin {}: no such file (build it with `cargo build --release`: target/release/vswarm-robot)",
            args.robot_bin.display()
        )));
    }
    let socket_dir = tempfile::tempdir()
        .map_err(|e| CliError::failed(format!("a directory for the robots' socket: {e}")))?;
    let attach = |sim: &Simulation, run: &RunArgs| -> Result<Box<dyn RemoteBrains>, CliError> {
        let config_path = socket_dir.path().join("controller.json");
        let config = serde_json::to_string(&sim.onboard_controller_config())
            .map_err(|e| CliError::failed(format!("the controller config: {e}")))?;
        std::fs::write(&config_path, config)
            .map_err(|e| CliError::failed(format!("{}: {e}", config_path.display())))?;
        let mut common_args = vec![
            "--controller-config".to_string(),
            config_path.display().to_string(),
        ];
        let extra = args.robot_arg.clone();
        let frames = run.vision == vswarm_sim::VisionSource::RenderDetector;
        let mut cameras = Vec::new();
        if frames {
            let model = detector_model_path(&run.render, sim.model());
            common_args.push("--model".into());
            common_args.push(model.display().to_string());
            common_args.extend(DetectorArgs::to_flags(&detector_options(&run.render)?));
            cameras = robot_camera_files(&run.render)?;
            if cameras.is_empty() {
                return Err(CliError::bad_input(format!(
                    "--calibrations {}: no robot calibration files",
                    run.render.calibrations.display()
                )));
            }
        }
        // Robot i uses the cameras the renderer gives it: those of calibration (i mod n).
        let robot_args = Arc::new(move |id: usize| {
            let mut a: Vec<String> = extra
                .iter()
                .filter(|(r, _)| *r == id)
                .map(|(_, arg)| arg.clone())
                .collect();
            if !cameras.is_empty() {
                let files = &cameras[id % cameras.len()];
                a.push(format!("--calibration={}", files.file.display()));
                if let Some(maps) = &files.maps {
                    a.push(format!("--maps={}", maps.display()));
                }
            }
            a
        });
        let options = FleetOptions {
            robot_bin: args.robot_bin.clone(),
            common_args,
            robot_args,
            timeout: Duration::from_secs_f64(args.robot_timeout),
            frames,
            socket_dir: socket_dir.path().to_path_buf(),
        };
        let fleet = RobotFleet::start(sim.config().robots, options)
            .map_err(|e| CliError::bad_input(format!("sil: {e}")))?;
        Ok(Box::new(fleet))
    };
    let on_failure = match (args.fail_fast, args.allow_robot_failures) {
        (true, _) => OnRobotFailure::Stop,
        (false, true) => OnRobotFailure::GoOn,
        (false, false) => OnRobotFailure::GoOnThenFail,
    };
    run_with(&args.run, Some(&attach), on_failure)
}
