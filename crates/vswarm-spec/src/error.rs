//! Errors that name the file and key at fault.

use std::fmt;

use crate::range::Range;
use std::path::PathBuf;

/// A description file that cannot be used.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecError {
    /// The file, if the description came from one.
    pub file: Option<PathBuf>,
    /// The dotted key at fault, if known (e.g. `inner_wall.height_m`).
    pub key: Option<String>,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl SpecError {
    /// A value of `key` outside what is allowed.
    pub fn invalid(key: &str, message: impl Into<String>) -> Self {
        Self {
            file: None,
            key: Some(key.to_string()),
            message: message.into(),
        }
    }

    /// The same error, attributed to `file`.
    pub fn in_file(mut self, file: impl Into<PathBuf>) -> Self {
        self.file = Some(file.into());
        self
    }
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{}: ", file.display())?;
        }
        if let Some(key) = &self.key {
            write!(f, "key `{key}`: ")?;
        }
        write!(f, "{}", self.message.replace('\n', " "))
    }
}

impl std::error::Error for SpecError {}

/// Checks that `value` of `key` is finite and within `[min, max]`.
pub(crate) fn check_range(key: &str, value: f64, min: f64, max: f64) -> Result<(), SpecError> {
    check(key, value, Range::closed(min, max))
}

/// Checks that `value` of `key` is finite and strictly positive (and at most `max`).
pub(crate) fn check_positive(key: &str, value: f64, max: f64) -> Result<(), SpecError> {
    check(key, value, Range::POSITIVE.at_most(max))
}

/// Checks `value` of `key` by the shared rule for numbers.
pub(crate) fn check(key: &str, value: f64, range: Range) -> Result<(), SpecError> {
    range
        .check(value)
        .map(|_| ())
        .map_err(|message| SpecError::invalid(key, message))
}
