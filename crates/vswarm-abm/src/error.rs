//! Why a configuration of the idealised model is refused.

use std::fmt;

/// A setting outside its allowed range.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    pub key: &'static str,
    pub value: String,
    pub allowed: &'static str,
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
