//! `vswarm-twin calibrate`: fit each robot's camera models to its onboard unwarp maps and store the
//! numbers in `robot_models/calibration/`.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use vswarm_camera::{UnwarpMaps, fit_calibration};
use vswarm_output::AtomicFile;
use vswarm_spec::RobotCalibration;
use vswarm_spec::models::models_dir;

use crate::commands::project_files::resolve;
use crate::error::CliError;

/// The options of `calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// Model directory holding calibration/robotN_unwarp_maps.npz [default: ../shared/models
    /// beside the project, or $VSWARM_MODELS].
    #[arg(long, value_name = "DIR")]
    pub models: Option<PathBuf>,

    /// Directory receiving robotN.toml.
    #[arg(long, value_name = "DIR", default_value = "robot_models/calibration")]
    pub out: PathBuf,

    /// Print the fits as one JSON array instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &CalibrateArgs) -> Result<(), CliError> {
    let models = args
        .models
        .clone()
        .unwrap_or_else(|| models_dir(Path::new(env!("CARGO_MANIFEST_DIR"))));
    let maps_dir = models.join("calibration");
    let mut robots: Vec<(u32, std::path::PathBuf)> = std::fs::read_dir(&maps_dir)
        .map_err(|e| CliError::bad_input(format!("{}: cannot list maps: {e}", maps_dir.display())))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter_map(|path| {
            let name = path.file_name()?.to_str()?;
            let id = name
                .strip_prefix("robot")?
                .strip_suffix("_unwarp_maps.npz")?;
            Some((id.parse().ok()?, path))
        })
        .collect();
    robots.sort();
    if robots.is_empty() {
        return Err(CliError::bad_input(format!(
            "{}: no robotN_unwarp_maps.npz files",
            maps_dir.display()
        )));
    }
    let out = resolve(&args.out);
    if !out.is_dir() {
        return Err(CliError::bad_input(format!(
            "--out {}: not a directory",
            out.display()
        )));
    }
    let mut fits = Vec::new();
    for (robot, path) in &robots {
        let maps = UnwarpMaps::load_npz(path)?;
        let fit = fit_calibration(&maps);
        fits.push(RobotCalibration {
            robot: *robot,
            maps: format!(
                "calibration/{}",
                path.file_name().unwrap().to_string_lossy()
            ),
            rms_px: round(fit.rms_px, 4),
            max_px: round(fit.max_px, 4),
            fisheye: fit.fisheye,
            unwarped: fit.unwarped,
        });
    }
    for calibration in &fits {
        let text = format!(
            "# Robot {}'s cameras, fitted by `vswarm-twin calibrate` to its onboard unwarp maps:\n\
             # a Kannala-Brandt raw lens and a cylindrical unwarped frame.\n{}",
            calibration.robot,
            toml::to_string(calibration).map_err(|e| CliError::failed(e.to_string()))?
        );
        let path = out.join(format!("robot{}.toml", calibration.robot));
        let mut file = AtomicFile::create(&path).map_err(CliError::failed)?;
        file.write_all(text.as_bytes())
            .map_err(|e| CliError::failed(format!("{}: {e}", path.display())))?;
        file.finish().map_err(CliError::failed)?;
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&fits).map_err(|e| CliError::failed(e.to_string()))?
        );
    } else {
        println!("robot  rms px  max px  lens fx    fy      cx      cy     k1      frame cx  cy");
        for c in &fits {
            let (fx, fy, cx, cy) = c.fisheye.intrinsics();
            let k1 = match c.fisheye {
                vswarm_spec::Projection::KannalaBrandt { k, .. } => k[0],
                _ => f64::NAN,
            };
            let (_, _, ucx, ucy) = c.unwarped.intrinsics();
            println!(
                "{:>5}  {:>6.3}  {:>6.3}  {fx:>7.2} {fy:>7.2} {cx:>7.2} {cy:>7.2} {k1:>7.4}  {ucx:>7.2} {ucy:>7.2}",
                c.robot, c.rms_px, c.max_px
            );
        }
        println!("wrote {} calibrations to {}", fits.len(), out.display());
    }
    Ok(())
}

fn round(x: f64, digits: i32) -> f64 {
    let scale = 10f64.powi(digits);
    (x * scale).round() / scale
}
