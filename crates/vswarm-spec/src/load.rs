//! Reading descriptions from TOML text and files.

use std::path::Path;

use serde::de::DeserializeOwned;

use crate::arena::Arena;
use crate::calibration::RobotCalibration;
use crate::error::SpecError;
use crate::robot::RobotModel;
use crate::scenario::Scenario;

pub(crate) fn parse<T: DeserializeOwned>(text: &str) -> Result<T, SpecError> {
    toml::from_str(text).map_err(|e| SpecError {
        file: None,
        key: None,
        message: toml_error(text, &e),
    })
}

/// A TOML error in `text` on one line: where (line, column and the line's text) and what, for
/// messages that stay one line however the terminal shows them.
pub fn toml_error(text: &str, e: &toml::de::Error) -> String {
    let message = e.message().trim();
    match e.span() {
        Some(span) if span.start <= text.len() => {
            let before = &text[..span.start];
            let line = before.matches('\n').count() + 1;
            let start = before.rfind('\n').map_or(0, |i| i + 1);
            let column = text[start..span.start].chars().count() + 1;
            let end = text[span.start..]
                .find('\n')
                .map_or(text.len(), |i| span.start + i);
            format!(
                "line {line}, column {column} (`{}`): {message}",
                text[start..end].trim()
            )
        }
        _ => message.to_string(),
    }
}

fn read(path: &Path) -> Result<String, SpecError> {
    std::fs::read_to_string(path).map_err(|e| SpecError {
        file: Some(path.to_path_buf()),
        key: None,
        message: format!("cannot read: {e}"),
    })
}

/// Parses and validates a robot model.
pub fn parse_robot_model(text: &str) -> Result<RobotModel, SpecError> {
    let model: RobotModel = parse(text)?;
    model.validate()?;
    Ok(model)
}

/// Parses and validates an arena.
pub fn parse_arena(text: &str) -> Result<Arena, SpecError> {
    let arena: Arena = parse(text)?;
    arena.validate()?;
    Ok(arena)
}

/// Reads, parses and validates a robot model file.
pub fn load_robot_model(path: &Path) -> Result<RobotModel, SpecError> {
    parse_robot_model(&read(path)?).map_err(|e| e.in_file(path))
}

/// Reads, parses and validates an arena file.
pub fn load_arena(path: &Path) -> Result<Arena, SpecError> {
    parse_arena(&read(path)?).map_err(|e| e.in_file(path))
}

/// Parses and validates a robot's camera calibration.
pub fn parse_calibration(text: &str) -> Result<RobotCalibration, SpecError> {
    let calibration: RobotCalibration = parse(text)?;
    calibration.validate()?;
    Ok(calibration)
}

/// Reads, parses and validates a robot's camera calibration file.
pub fn load_calibration(path: &Path) -> Result<RobotCalibration, SpecError> {
    parse_calibration(&read(path)?).map_err(|e| e.in_file(path))
}

/// Parses and validates a scenario.
pub fn parse_scenario(text: &str) -> Result<Scenario, SpecError> {
    let scenario: Scenario = parse(text)?;
    scenario.validate()?;
    Ok(scenario)
}

/// Reads, parses and validates a scenario file.
pub fn load_scenario(path: &Path) -> Result<Scenario, SpecError> {
    parse_scenario(&read(path)?).map_err(|e| e.in_file(path))
}
