//! The paper's summary metrics, named once: the key of each in JSON and the stem of its columns in
//! tables, the label it is printed and plotted with, its short symbol in the reports, its unit, and
//! which way is better when an optimum is located by it.

use crate::summary::{Stat, SwarmSummary};

vswarm_spec::named_enum! {
    /// One metric of a [`SwarmSummary`], in the summary's order.
    pub enum Metric {
        /// Polarization P: the length of the mean heading vector, 0 (disordered) to 1 (aligned).
        Polarization = "polarization",
        /// Mean distance between the agents' centres, in metres.
        MeanDistance = "mean_distance",
        /// R_o: percent of agent-time overlapping another (R_o^sim, idealised model), or of
        /// robot-time in collision avoidance caused by another robot (R_o^exp, robots).
        Overlap = "overlap_percent",
        /// Circularity of the swarm's convex hull, 0 to 1.
        Circularity = "circularity",
        /// Size of the largest polarised cluster (Ward linkage), in agents.
        LargestCluster = "largest_cluster",
        /// Percent of robot-time standing off: stopped, not avoiding, another robot close ahead.
        StandOff = "stand_off_percent",
    }
}

/// Which way a metric is better, where an optimum is located by it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Better {
    Larger,
    Smaller,
}

impl Metric {
    /// The label it is printed and plotted with.
    pub fn label(self) -> &'static str {
        match self {
            Metric::Polarization => "polarization P",
            Metric::MeanDistance => "mean distance (m)",
            Metric::Overlap => "R_o (%)",
            Metric::Circularity => "circularity",
            Metric::LargestCluster => "largest cluster",
            Metric::StandOff => "stand-off (%)",
        }
    }

    /// Its short name in the reports' columns and sentences.
    pub fn symbol(self) -> &'static str {
        match self {
            Metric::Polarization => "P",
            Metric::MeanDistance => "mean distance",
            Metric::Overlap => "R_o",
            Metric::Circularity => "circularity",
            Metric::LargestCluster => "largest cluster",
            Metric::StandOff => "stand-off",
        }
    }

    /// Its unit ("" where it has none).
    pub fn unit(self) -> &'static str {
        match self {
            Metric::MeanDistance => "m",
            Metric::Overlap | Metric::StandOff => "%",
            Metric::LargestCluster => "agents",
            Metric::Polarization | Metric::Circularity => "",
        }
    }

    /// Which way is better when a gain's optimum is located by this metric; `None` for the
    /// metrics no optimum is located by.
    pub fn better(self) -> Option<Better> {
        match self {
            Metric::Polarization | Metric::LargestCluster => Some(Better::Larger),
            Metric::MeanDistance | Metric::Overlap => Some(Better::Smaller),
            Metric::Circularity | Metric::StandOff => None,
        }
    }

    /// Its statistic in `summary`.
    pub fn of(self, summary: &SwarmSummary) -> Stat {
        match self {
            Metric::Polarization => summary.polarization,
            Metric::MeanDistance => summary.mean_distance,
            Metric::Overlap => summary.overlap_percent,
            Metric::Circularity => summary.circularity,
            Metric::LargestCluster => summary.largest_cluster,
            Metric::StandOff => summary.stand_off_percent,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_metric_reads_the_summary_field_its_name_is_the_key_of() {
        let summary = SwarmSummary {
            polarization: Stat {
                mean: 1.0,
                std: 0.0,
            },
            mean_distance: Stat {
                mean: 2.0,
                std: 0.0,
            },
            overlap_percent: Stat {
                mean: 3.0,
                std: 0.0,
            },
            circularity: Stat {
                mean: 4.0,
                std: 0.0,
            },
            largest_cluster: Stat {
                mean: 5.0,
                std: 0.0,
            },
            stand_off_percent: Stat {
                mean: 6.0,
                std: 0.0,
            },
        };
        let json = serde_json::to_value(summary).unwrap();
        assert_eq!(json.as_object().unwrap().len(), Metric::ALL.len());
        for metric in Metric::ALL {
            assert_eq!(
                json[metric.name()]["mean"].as_f64(),
                Some(metric.of(&summary).mean),
                "{metric}"
            );
        }
    }
}
