//! A whole run of the model with the paper's metrics recorded at every step.

use vswarm_metrics::{ClusterConfig, MetricSeries, Space, StandOffRule, SwarmSummary};

use crate::boundary::Boundary;
use crate::config::AbmConfig;
use crate::error::ConfigError;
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
    observe: impl FnMut(u64, &Abm),
) -> Result<MetricSeries, ConfigError> {
    run_sampled(config, steps, 1, cluster, observe)
}

/// [`run_recorded`] with the metrics recorded only after the steps that are multiples of
/// `every` (at least 1): sample `k` of the series is then step `(k + 1) * every`.
pub fn run_sampled(
    config: &AbmConfig,
    steps: u64,
    every: u64,
    cluster: ClusterConfig,
    mut observe: impl FnMut(u64, &Abm),
) -> Result<MetricSeries, ConfigError> {
    let mut abm = Abm::new(config.clone())?;
    let stand_off = StandOffRule::agents(config.radius, config.params.v0);
    let mut series = MetricSeries::new(metric_space(config), config.radius, cluster, stand_off);
    let mut positions = Vec::with_capacity(config.agents);
    let mut headings = Vec::with_capacity(config.agents);
    let every = every.max(1);
    observe(0, &abm);
    for step in 1..=steps {
        abm.step();
        if step % every == 0 {
            positions.clear();
            headings.clear();
            for a in abm.agents() {
                positions.push(a.position());
                headings.push(a.heading);
            }
            series.record(&positions, &headings);
        } else if (step + 1) % every == 0 {
            // The step before a sample: its speeds are measured over one step.
            positions.clear();
            positions.extend(abm.agents().iter().map(|a| a.position()));
            series.set_previous(step as f64, &positions);
        }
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
    let mut series = run_recorded(config, steps, cluster, |_, _| {})?;
    Ok(series.summary_after(transient as usize))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampled_metrics_are_every_kth_step_of_the_recorded_ones() {
        let config = AbmConfig {
            agents: 6,
            ..AbmConfig::default()
        };
        let cluster = ClusterConfig::simulation();
        let mut full = run_recorded(&config, 120, cluster, |_, _| {}).unwrap();
        let mut observed = 0;
        let mut sampled = run_sampled(&config, 120, 7, cluster, |_, _| observed += 1).unwrap();
        assert_eq!(observed, 121, "every step is still observed");
        assert_eq!(sampled.len(), 120 / 7);
        // Sample k is step 7 (k + 1), the full series' entry 7 (k + 1) - 1.
        let steps = (0..sampled.len()).map(|k| 7 * (k + 1) - 1);
        assert_eq!(sampled.summary_after(0), full.summary_of(steps));
        assert_ne!(sampled.summary_after(0), full.summary_after(0));
    }
}
