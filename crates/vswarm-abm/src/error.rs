//! Why a configuration of the idealised model is refused.

use std::fmt;

use vswarm_spec::Range;

/// A setting outside its allowed range.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    pub key: &'static str,
    pub value: String,
    pub allowed: String,
}

impl ConfigError {
    /// `value` of `key` checked by the shared rule for numbers.
    pub fn check(key: &'static str, value: f64, range: Range) -> Result<(), ConfigError> {
        if range.contains(value) {
            Ok(())
        } else {
            Err(ConfigError {
                key,
                value: value.to_string(),
                allowed: range.to_string(),
            })
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is not allowed: expected {}",
            self.key, self.value, self.allowed
        )
    }
}

impl std::error::Error for ConfigError {}
