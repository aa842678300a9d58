//! The rules every command-line value is parsed by: numbers through the shared rule
//! (`vswarm_spec::Range`), choices through their one name (`vswarm_spec::Named`).

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use vswarm_spec::{Named, Range, parse_whole_number, parse_whole_number_between};

/// A choice named once, in the crate that owns it (`vswarm_spec::Named`): its names and their
/// help are clap's possible values.
pub(crate) fn named<T: Named + Clone + Send + Sync>() -> impl TypedValueParser<Value = T> {
    let values = T::NAMES
        .iter()
        .zip(T::HELP)
        .map(|(name, help)| PossibleValue::new(*name).help(*help));
    PossibleValuesParser::new(values).try_map(|name: String| T::from_name(&name))
}

pub(crate) fn parse_gain(text: &str) -> Result<f64, String> {
    Range::GAIN.parse(text)
}

pub(crate) fn parse_positive(text: &str) -> Result<f64, String> {
    Range::POSITIVE.parse(text)
}

pub(crate) fn parse_fov(text: &str) -> Result<f64, String> {
    Range::FRACTION.parse(text)
}

pub(crate) fn parse_seconds(text: &str) -> Result<f64, String> {
    Range::POSITIVE.parse(text)
}

pub(crate) fn parse_seconds_or_zero(text: &str) -> Result<f64, String> {
    Range::NON_NEGATIVE.parse(text)
}

pub(crate) fn parse_hz(text: &str) -> Result<f64, String> {
    Range::POSITIVE.parse(text)
}

pub(crate) fn parse_metres(text: &str) -> Result<f64, String> {
    Range::POSITIVE.parse(text)
}

pub(crate) fn parse_hz_or_zero(text: &str) -> Result<f64, String> {
    Range::NON_NEGATIVE.parse(text)
}

pub(crate) fn parse_metres_or_zero(text: &str) -> Result<f64, String> {
    Range::NON_NEGATIVE.parse(text)
}

pub(crate) fn parse_workers(text: &str) -> Result<u16, String> {
    parse_whole_number_between(text, 1, 256).map(|n| n as u16)
}

/// A seed, an index or a number of steps: a whole number >= 0.
pub(crate) fn parse_whole(text: &str) -> Result<u64, String> {
    parse_whole_number(text, 0)
}

pub(crate) fn parse_count(text: &str) -> Result<u64, String> {
    parse_whole_number(text, 1)
}
