//! Settings of one idealised-model run, with their validation.

use serde::{Deserialize, Serialize};
use vswarm_controller::VisionParams;
use vswarm_spec::{Bound, Range};

use crate::boundary::Boundary;
use crate::embodiment::Embodiment;
use crate::error::ConfigError;

vswarm_spec::named_enum! {
    /// The order in which agents are updated within a step.
    pub enum UpdateOrder {
        /// Every agent decides from the same snapshot, then all move (the default: independent
        /// of ids).
        Simultaneous = "simultaneous",
        /// Agents decide and move one after another in id order, each seeing the already-moved
        /// earlier agents (the reference implementation's order).
        Sequential = "sequential",
    }
    default Simultaneous
}

/// Everything that defines a run of the idealised model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AbmConfig {
    /// Number of agents.
    pub agents: usize,
    /// Agent radius, px (the paper's R = 5.5; the reference truncates it to 5).
    pub radius: f64,
    /// Side of the square arena, px.
    pub arena_size: f64,
    /// Field of view as a fraction of the full circle, in (0, 1].
    pub fov: f64,
    /// Retina pixels inside the field of view; the full circle has `int(visible_px / fov)`.
    pub visible_px: usize,
    pub boundary: Boundary,
    pub update_order: UpdateOrder,
    /// Vision-model parameters; speeds in px/step, `ALP0 = alpha0 * V0` with `V0 = 1`. The default
    /// gains (alpha0 = 0.5, beta0 = 0.01) are a flocking point of the paper's grid (see README).
    pub params: VisionParams,
    /// Agents start uniformly in a disc of this radius around the arena centre, px.
    pub init_radius: f64,
    /// Seed of the initial positions and headings.
    pub seed: u64,
    /// How much of the robots' embodiment the agents have (none by default: the paper's model).
    #[serde(skip_serializing_if = "Embodiment::is_idealised_default")]
    pub embodiment: Embodiment,
}

impl Default for AbmConfig {
    fn default() -> Self {
        Self {
            agents: 10,
            radius: 5.5,
            arena_size: 900.0,
            fov: 1.0,
            visible_px: 320,
            boundary: Boundary::Torus,
            update_order: UpdateOrder::Simultaneous,
            params: VisionParams::paper_with_speed(0.5, 0.01, 1.0),
            init_radius: 100.0,
            seed: 0,
            embodiment: Embodiment::default(),
        }
    }
}

impl AbmConfig {
    /// Sets alpha0 and beta0 in the paper's convention.
    pub fn with_gains(mut self, alpha0: f64, beta0: f64) -> Self {
        self.params.set_alpha0(alpha0);
        self.params.bet0 = beta0;
        self
    }

    /// Checks every setting; the error names the setting, its value and what is allowed.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let fail = |key: &'static str, value: String, allowed: &str| {
            Err(ConfigError {
                key,
                value,
                allowed: allowed.into(),
            })
        };
        if self.agents == 0 {
            return fail("agents", self.agents.to_string(), "a whole number >= 1");
        }
        ConfigError::check("fov", self.fov, Range::FRACTION)?;
        if self.visible_px < 2 {
            return fail(
                "visible_px",
                self.visible_px.to_string(),
                "a whole number >= 2",
            );
        }
        ConfigError::check("radius", self.radius, Range::POSITIVE)?;
        ConfigError::check(
            "arena_size",
            self.arena_size,
            Range::new(Bound::Open(2.0 * self.radius), Bound::Unbounded),
        )?;
        ConfigError::check(
            "init_radius",
            self.init_radius,
            Range::NON_NEGATIVE.below(self.arena_size / 2.0 - self.radius),
        )?;
        self.embodiment.validate()?;
        self.params.validate().map_err(|e| ConfigError {
            key: "params",
            value: e.to_string(),
            allowed: "finite numbers".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_out_of_range_values_are_named() {
        assert_eq!(AbmConfig::default().validate(), Ok(()));
        for (config, key) in [
            (
                AbmConfig {
                    fov: 0.0,
                    ..AbmConfig::default()
                },
                "fov",
            ),
            (
                AbmConfig {
                    fov: 1.5,
                    ..AbmConfig::default()
                },
                "fov",
            ),
            (
                AbmConfig {
                    agents: 0,
                    ..AbmConfig::default()
                },
                "agents",
            ),
            (
                AbmConfig {
                    init_radius: 500.0,
                    ..AbmConfig::default()
                },
                "init_radius",
            ),
        ] {
            assert_eq!(config.validate().unwrap_err().key, key);
        }
    }
}
