//! Parameters of the vision model, in the onboard controller's own names and units.

use std::fmt;

use serde::{Deserialize, Serialize};

/// The vision model's parameters, named as the onboard controller's JSON file and environment
/// variables name them.
///
/// Speeds are in Thymio motor units, rates per second. The default is the paper's convention with
/// its robot experiments' working point (alpha0 = 0.9, beta0 = 1.25): see [`VisionParams::paper`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VisionParams {
    /// Relaxation rate of the speed towards `V0`.
    #[serde(rename = "GAM")]
    pub gam: f64,
    /// Preferred speed.
    #[serde(rename = "V0")]
    pub v0: f64,
    /// Gain of the speed response (the paper's alpha0 times `V0`).
    #[serde(rename = "ALP0")]
    pub alp0: f64,
    /// Weight of the edge term in the speed response (the paper's alpha1).
    #[serde(rename = "ALP1")]
    pub alp1: f64,
    /// Gain of the turning response (the paper's beta0).
    #[serde(rename = "BET0")]
    pub bet0: f64,
    /// Weight of the edge term in the turning response (the paper's beta1).
    #[serde(rename = "BET1")]
    pub bet1: f64,
    /// Scale from model speed to motor units.
    #[serde(rename = "KAP")]
    pub kap: f64,
}

/// The onboard key names, in the order the onboard JSON file lists them.
pub const PARAM_KEYS: [&str; 7] = ["GAM", "V0", "ALP0", "ALP1", "BET0", "BET1", "KAP"];

impl VisionParams {
    /// The paper's convention: alpha1 = beta1 = 0.09, gamma = 0.1, v0 = 90 motor units,
    /// `ALP0 = alpha0 * V0`, `BET0 = beta0`, `KAP = 1`.
    pub fn paper(alpha0: f64, beta0: f64) -> Self {
        Self::paper_with_speed(alpha0, beta0, 90.0)
    }

    /// The paper's convention with another preferred speed (the idealised model uses 1 px/step).
    pub fn paper_with_speed(alpha0: f64, beta0: f64, v0: f64) -> Self {
        Self {
            gam: 0.1,
            v0,
            alp0: alpha0 * v0,
            alp1: 0.09,
            bet0: beta0,
            bet1: 0.09,
            kap: 1.0,
        }
    }

    /// The paper's alpha0 of these parameters (`ALP0 / V0`).
    pub fn alpha0(&self) -> f64 {
        self.alp0 / self.v0
    }

    /// Sets the paper's alpha0, keeping `V0`.
    pub fn set_alpha0(&mut self, alpha0: f64) {
        self.alp0 = alpha0 * self.v0;
    }

    /// Reads a JSON object with any of the onboard keys; missing keys keep the values of `self`.
    pub fn merged_with_json(&self, json: &str) -> Result<Self, ParamError> {
        let overrides: PartialParams =
            serde_json::from_str(json).map_err(|e| ParamError::Json(e.to_string()))?;
        let mut merged = *self;
        for (key, value) in overrides.entries() {
            if let Some(value) = value {
                merged.set(key, value)?;
            }
        }
        Ok(merged)
    }

    /// Overrides parameters from environment variables of the onboard names, looked up through
    /// `lookup` (the robot binary passes `std::env::var`; tests pass a map).
    pub fn merged_with_env(
        &self,
        lookup: impl Fn(&str) -> Option<String>,
    ) -> Result<Self, ParamError> {
        let mut merged = *self;
        for key in PARAM_KEYS {
            if let Some(text) = lookup(key) {
                let value = text
                    .trim()
                    .parse::<f64>()
                    .map_err(|_| ParamError::NotANumber {
                        key: key.to_string(),
                        text: text.clone(),
                    })?;
                merged.set(key, value)?;
            }
        }
        Ok(merged)
    }

    /// Sets one parameter by its onboard key.
    pub fn set(&mut self, key: &str, value: f64) -> Result<(), ParamError> {
        if !value.is_finite() {
            return Err(ParamError::NotFinite {
                key: key.to_string(),
                value,
            });
        }
        let slot = match key {
            "GAM" => &mut self.gam,
            "V0" => &mut self.v0,
            "ALP0" => &mut self.alp0,
            "ALP1" => &mut self.alp1,
            "BET0" => &mut self.bet0,
            "BET1" => &mut self.bet1,
            "KAP" => &mut self.kap,
            _ => return Err(ParamError::UnknownKey(key.to_string())),
        };
        *slot = value;
        Ok(())
    }

    /// Checks that every parameter is a finite number.
    pub fn validate(&self) -> Result<(), ParamError> {
        let values = [
            self.gam, self.v0, self.alp0, self.alp1, self.bet0, self.bet1, self.kap,
        ];
        for (key, value) in PARAM_KEYS.iter().zip(values) {
            if !value.is_finite() {
                return Err(ParamError::NotFinite {
                    key: key.to_string(),
                    value,
                });
            }
        }
        Ok(())
    }
}

impl Default for VisionParams {
    fn default() -> Self {
        Self::paper(0.9, 1.25)
    }
}

/// A parameter file's content: every key optional, unknown keys refused.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PartialParams {
    #[serde(rename = "GAM")]
    gam: Option<f64>,
    #[serde(rename = "V0")]
    v0: Option<f64>,
    #[serde(rename = "ALP0")]
    alp0: Option<f64>,
    #[serde(rename = "ALP1")]
    alp1: Option<f64>,
    #[serde(rename = "BET0")]
    bet0: Option<f64>,
    #[serde(rename = "BET1")]
    bet1: Option<f64>,
    #[serde(rename = "KAP")]
    kap: Option<f64>,
}

impl PartialParams {
    fn entries(&self) -> [(&'static str, Option<f64>); 7] {
        [
            ("GAM", self.gam),
            ("V0", self.v0),
            ("ALP0", self.alp0),
            ("ALP1", self.alp1),
            ("BET0", self.bet0),
            ("BET1", self.bet1),
            ("KAP", self.kap),
        ]
    }
}

/// Why a parameter set was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamError {
    /// The JSON text is malformed, has an unknown key or a value that is not a number.
    Json(String),
    /// A key that is not one of [`PARAM_KEYS`].
    UnknownKey(String),
    /// A value that is NaN or infinite.
    NotFinite { key: String, value: f64 },
    /// An environment variable whose text is not a number.
    NotANumber { key: String, text: String },
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let allowed = PARAM_KEYS.join(", ");
        match self {
            ParamError::Json(msg) => write!(
                f,
                "{msg} (expected a JSON object with finite numbers for any of {allowed})"
            ),
            ParamError::UnknownKey(key) => {
                write!(f, "unknown parameter key `{key}` (allowed: {allowed})")
            }
            ParamError::NotFinite { key, value } => {
                write!(f, "parameter {key} = {value} is not a finite number")
            }
            ParamError::NotANumber { key, text } => {
                write!(f, "parameter {key} = `{text}` is not a number")
            }
        }
    }
}

impl std::error::Error for ParamError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_convention_scales_alpha0_by_v0() {
        let p = VisionParams::paper(0.9, 1.25);
        assert_eq!(p.v0, 90.0);
        assert!((p.alp0 - 81.0).abs() < 1e-12);
        assert_eq!(p.bet0, 1.25);
        assert_eq!(p.alp1, 0.09);
        assert_eq!(p.bet1, 0.09);
        assert!((p.alpha0() - 0.9).abs() < 1e-12);
    }

    #[test]
    fn json_overrides_only_the_given_keys() {
        let base = VisionParams::default();
        let p = base
            .merged_with_json(r#"{"GAM": 0.1, "V0": 125, "ALP0": 125, "BET1": 0.001}"#)
            .unwrap();
        assert_eq!(p.v0, 125.0);
        assert_eq!(p.alp0, 125.0);
        assert_eq!(p.bet1, 0.001);
        assert_eq!(p.bet0, base.bet0);
    }

    #[test]
    fn json_rejects_unknown_keys_and_bad_values() {
        let base = VisionParams::default();
        let unknown = base.merged_with_json(r#"{"GAMMA": 0.1}"#).unwrap_err();
        assert!(unknown.to_string().contains("GAMMA"), "{unknown}");
        assert!(base.merged_with_json(r#"{"V0": "fast"}"#).is_err());
        assert!(base.merged_with_json(r#"{"V0": 1e999}"#).is_err());
        assert!(base.merged_with_json("{not json").is_err());
        assert!(base.merged_with_json("[1, 2]").is_err());
    }

    #[test]
    fn env_overrides_and_rejects_non_finite() {
        let base = VisionParams::default();
        let p = base
            .merged_with_env(|k| (k == "BET0").then(|| "4".to_string()))
            .unwrap();
        assert_eq!(p.bet0, 4.0);
        let err = base
            .merged_with_env(|k| (k == "KAP").then(|| "inf".to_string()))
            .unwrap_err();
        assert_eq!(
            err,
            ParamError::NotFinite {
                key: "KAP".into(),
                value: f64::INFINITY
            }
        );
        let err = base
            .merged_with_env(|k| (k == "V0").then(|| "abc".to_string()))
            .unwrap_err();
        assert!(err.to_string().contains("V0"));
    }
}
