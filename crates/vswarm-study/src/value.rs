//! A study's parameter values: one setting as the study file writes it, and its text in tables,
//! seeds and messages.

use toml::Value;

/// One parameter setting, as written in the study file.
pub type Assignment = (String, Value);

/// Text of a value as it appears in tables, seeds and messages: numbers in their shortest form
/// (an integer-valued float as an integer), text without quotes.
pub fn value_text(value: &Value) -> String {
    match value {
        Value::Float(x) if x.fract() == 0.0 && x.abs() < 1e15 => format!("{}", *x as i64),
        Value::Float(x) => format!("{x}"),
        Value::Integer(i) => i.to_string(),
        Value::String(s) => s.clone(),
        Value::Boolean(b) => b.to_string(),
        other => other.to_string(),
    }
}
