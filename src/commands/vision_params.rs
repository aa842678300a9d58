//! The vision-model parameters of a command: defaults, then a parameter file, then flags.

use std::io::{self, Write};
use std::path::Path;

use serde::Serialize;
use vswarm_controller::VisionParams;

use crate::error::CliError;

/// `base`, overridden by the onboard-keyed JSON file `file` if given, then by `alpha0`, `beta0`.
pub fn vision_params(
    base: VisionParams,
    file: Option<&Path>,
    alpha0: Option<f64>,
    beta0: Option<f64>,
) -> Result<VisionParams, CliError> {
    let mut params = base;
    if let Some(path) = file {
        let text = std::fs::read_to_string(path).map_err(|e| {
            CliError::bad_input(format!(
                "parameter file {}: cannot read: {e}",
                path.display()
            ))
        })?;
        params = params
            .merged_with_json(&text)
            .map_err(|e| CliError::bad_input(format!("parameter file {}: {e}", path.display())))?;
    }
    if let Some(a) = alpha0 {
        params.set_alpha0(a);
    }
    if let Some(b) = beta0 {
        params.bet0 = b;
    }
    Ok(params)
}

/// Prints `report` to stdout as one line of JSON with `json`, else as `table` writes it.
pub fn print_report<T: Serialize>(
    json: bool,
    report: &T,
    table: impl FnOnce(&mut std::io::StdoutLock, &T) -> io::Result<()>,
) -> Result<(), crate::error::CliError> {
    let mut out = std::io::stdout().lock();
    let result = if json {
        write_json(&mut out, report)
    } else {
        table(&mut out, report)
    };
    result.map_err(|e| crate::error::CliError::failed(format!("writing the report: {e}")))
}

/// Writes `report` as one line of JSON.
pub fn write_json(out: &mut impl Write, report: &impl Serialize) -> io::Result<()> {
    serde_json::to_writer(&mut *out, report).map_err(io::Error::other)?;
    writeln!(out)
}
