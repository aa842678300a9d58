//! The thresholds that turn a condition into a fault.

use std::fmt;

use serde::{Deserialize, Serialize};
use vswarm_spec::Range;

/// How long a condition must last, and what counts as moving and as commanding motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FaultConfig {
    /// A condition that holds this long (s, at every status sample) is a fault.
    pub after_s: f64,
    /// Wheel targets of at least this magnitude command motion, Thymio units (20 units drive
    /// about 6.5 mm/s).
    pub command_units: i32,
    /// A robot whose wheels both move over the floor slower than this is still, mm/s.
    pub still_mm_s: f64,
}

impl Default for FaultConfig {
    fn default() -> Self {
        Self {
            after_s: 5.0,
            command_units: 20,
            still_mm_s: 5.0,
        }
    }
}

/// A threshold that cannot be used, with its key and what is allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultConfigError {
    /// The threshold's key in [`FaultConfig`].
    pub key: &'static str,
    /// The value given, as text.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

impl fmt::Display for FaultConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}: {}", self.key, self.value, self.allowed)
    }
}

impl std::error::Error for FaultConfigError {}

impl FaultConfig {
    /// Checks every threshold.
    pub fn validate(&self) -> Result<(), FaultConfigError> {
        check("after_s", self.after_s, "seconds")?;
        if self.command_units <= 0 {
            return Err(FaultConfigError {
                key: "command_units",
                value: self.command_units.to_string(),
                allowed: "expected a positive number of motor units".into(),
            });
        }
        check("still_mm_s", self.still_mm_s, "mm/s")
    }
}

/// `value` of `key` (in `unit`) checked by the shared rule: finite and > 0.
fn check(key: &'static str, value: f64, unit: &str) -> Result<(), FaultConfigError> {
    Range::POSITIVE
        .check(value)
        .map(|_| ())
        .map_err(|_| FaultConfigError {
            key,
            value: value.to_string(),
            allowed: format!("expected {} ({unit})", Range::POSITIVE),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thresholds_must_be_positive() {
        assert_eq!(FaultConfig::default().validate(), Ok(()));
        for after_s in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = FaultConfig {
                after_s,
                ..FaultConfig::default()
            }
            .validate()
            .unwrap_err();
            assert_eq!(e.key, "after_s");
        }
        let e = FaultConfig {
            command_units: 0,
            ..FaultConfig::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "command_units = 0: expected a positive number of motor units"
        );
    }
}
