//! The screen: what a study's response to its swept gain depends on, one factor at a time.
//!
//! A study file with a `[screen]` table runs its gain grid (`[sweep]`, one parameter) once at the
//! defaults and once more for each end of each factor's plausible range, every other setting at
//! its default. The response is the pre-registered contrast P(high gains) - P(low gains), per
//! repetition; with paired seeds every cell of a repetition shares its start, so each factor's
//! effect, the response at its high end minus at its low end, is paired by repetition.
//!
//! ```toml
//! [sweep]
//! beta0 = [0.1, 0.25, 1.75, 2.5, 4]
//!
//! [screen]
//! low = [0.1, 0.25]                       # the contrast's gains, on the grid
//! high = [1.75, 2.5, 4]
//!
//! [screen.factors]                        # each: [one end, the other end]
//! "robot.wheels.friction" = [0.4, 1.0]
//! "controller.avoidance.fix" = ["none", "step-forward"]
//! ```
//!
//! Sweeps, stores, shards and Slurm arrays treat the screen's cells as any study's; the screen's
//! table (`screen.md`, `screen.json`, [`crate::screen_report`]) is written beside the study's
//! tables.

use serde::Deserialize;
use toml::Value;

use crate::value::{Assignment, value_text};

/// A study's screen, checked against its grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Screen {
    /// The swept gain the response is a contrast of.
    pub gain: String,
    pub low: Vec<f64>,
    pub high: Vec<f64>,
    /// Each factor with its two ends, in file order.
    pub factors: Vec<(String, [Value; 2])>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScreenTable {
    low: Vec<f64>,
    high: Vec<f64>,
    factors: toml::Table,
}

impl Screen {
    /// Reads the `[screen]` table of a study whose grid is `swept`, with `fixed` its fixed
    /// parameters; the error names the key, the value and what is allowed.
    pub fn parse(
        table: toml::Table,
        swept: &[(String, Vec<Value>)],
        fixed: &[Assignment],
    ) -> Result<Self, String> {
        let screen: ScreenTable = Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| format!("[screen]: {}", e.message().trim()))?;
        let [(gain, grid)] = swept else {
            return Err(format!(
                "[screen] needs exactly one swept parameter (the gain its response contrasts); \
                 [sweep] has {}",
                swept.len()
            ));
        };
        let on_grid = |x: f64| {
            grid.iter()
                .any(|v| v.as_float().or(v.as_integer().map(|i| i as f64)) == Some(x))
        };
        for (key, set) in [("low", &screen.low), ("high", &screen.high)] {
            if set.is_empty() {
                return Err(format!(
                    "screen.{key} = []: list at least one {gain} of the grid"
                ));
            }
            if let Some(bad) = set.iter().find(|&&g| !on_grid(g)) {
                return Err(format!(
                    "screen.{key} = {bad}: not on the {gain} grid [{}]",
                    grid.iter().map(value_text).collect::<Vec<_>>().join(", ")
                ));
            }
        }
        if let Some(both) = screen.low.iter().find(|g| screen.high.contains(g)) {
            return Err(format!(
                "screen: {gain} = {both} is in both low and high; the sets must not overlap"
            ));
        }
        if screen.factors.is_empty() {
            return Err(
                "screen.factors is empty: name at least one factor with its two ends".into(),
            );
        }
        let mut factors = Vec::new();
        for (name, ends) in screen.factors {
            if fixed.iter().any(|(f, _)| *f == name) || *gain == name {
                return Err(format!(
                    "screen.factors.\"{name}\": also in [fixed] or [sweep]; a factor is screened \
                     from its default"
                ));
            }
            let ends = match ends {
                Value::Array(a) if a.len() == 2 && a[0] != a[1] => [a[0].clone(), a[1].clone()],
                other => {
                    return Err(format!(
                        "screen.factors.\"{name}\" = {}: expected its two ends, [low, high], \
                         two different values",
                        value_text(&other)
                    ));
                }
            };
            factors.push((name, ends));
        }
        Ok(Self {
            gain: gain.clone(),
            low: screen.low,
            high: screen.high,
            factors,
        })
    }

    /// Blocks of the grid: the defaults, then each factor's two ends.
    pub fn blocks(&self) -> usize {
        1 + 2 * self.factors.len()
    }

    /// The factor setting of block `block` (none for the defaults' block 0).
    pub fn setting(&self, block: usize) -> Option<Assignment> {
        let k = block.checked_sub(1)?;
        let (name, ends) = &self.factors[k / 2];
        Some((name.clone(), ends[k % 2].clone()))
    }
}
