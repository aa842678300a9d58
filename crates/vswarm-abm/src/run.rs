//! A whole run of the model with the paper's metrics recorded at every step.

use vswarm_metrics::{ClusterConfig, MetricSeries, Space, StandOffRule, SwarmSummary};

use crate::boundary::Boundary;
use crate::config::{AbmConfig, ConfigError};
use crate::model::Abm;

/// The metric space of a run: the torus or the walled square.
pub fn metric_space(config: &AbmConfig) -> Space {
    let (width, height) = (config.arena_size, config.arena_size);
    match config.boundary {
        Boundary::Torus => Space::Torus { width, height },
        Boundary::Walls => Space::Bounded { width, height },
    }
}

/// Runs `steps` steps, recording the metrics after each, and calls `observe` with the model at
/// the start (step 0) and after each step. Returns the series.
pub fn run_recorded(
    config: &AbmConfig,
    steps: u64,
    cluster: ClusterConfig,
    mut observe: impl FnMut(u64, &Abm),
) -> Result<MetricSeries, ConfigError> {
    let mut abm = Abm::new(config.clone())?;
    let stand_off = StandOffRule::agents(config.radius, config.params.v0);
    let mut series = MetricSeries::new(metric_space(config), config.radius, cluster, stand_off);
    let mut positions = Vec::with_capacity(config.agents);
    let mut headings = Vec::with_capacity(config.agents);
    observe(0, &abm);
    for step in 1..=steps {
        abm.step();
        positions.clear();
        headings.clear();
        for a in abm.agents() {
            positions.push(a.position());
            headings.push(a.heading);
        }
        series.record(&positions, &headings);
        observe(step, &abm);
    }
    Ok(series)
}

/// Runs `steps` steps and summarises the metrics over the steps after `transient`.
pub fn run_summary(
    config: &AbmConfig,
    steps: u64,
    transient: u64,
    cluster: ClusterConfig,
) -> Result<SwarmSummary, ConfigError> {
    let series = run_recorded(config, steps, cluster, |_, _| {})?;
    Ok(series.summary_after(transient as usize))
}
