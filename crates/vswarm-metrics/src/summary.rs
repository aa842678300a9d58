//! Per-step metric series and their summaries over a window.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::cluster::{ClusterConfig, largest_cluster_of, pair_distances_into};
use crate::space::Space;
use crate::stand_off::{StandOffRule, StandOffSample, stand_off_percent};
use crate::swarm::{circularity, mean_of_pairs, overlap_fraction, polarization};

/// Mean and (population) standard deviation of a metric over a window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    pub mean: f64,
    pub std: f64,
}

impl Stat {
    /// The statistic of `values`; NaN for an empty window.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let (mut n, mut sum, mut sum_sq) = (0usize, 0.0, 0.0);
        for v in values {
            n += 1;
            sum += v;
            sum_sq += v * v;
        }
        if n == 0 {
            return Stat {
                mean: f64::NAN,
                std: f64::NAN,
            };
        }
        let mean = sum / n as f64;
        let var = (sum_sq / n as f64 - mean * mean).max(0.0);
        Stat {
            mean,
            std: var.sqrt(),
        }
    }
}

/// The summary of a run: one [`Stat`] per metric.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwarmSummary {
    pub polarization: Stat,
    pub mean_distance: Stat,
    /// Percent of agent-time overlapping another (R_o^sim, idealised model), or of robot-time in
    /// collision avoidance caused by another robot (R_o^exp, robots).
    pub overlap_percent: Stat,
    pub circularity: Stat,
    pub largest_cluster: Stat,
    /// Percent of robot-time standing off (stopped, not avoiding, another robot close ahead; see
    /// [`StandOffRule`]). Absent from summaries written before the measure: read as 0.
    #[serde(default)]
    pub stand_off_percent: Stat,
}

/// Swarms from this size on have their deferred samples worked out side by side: a sample's
/// clustering alone takes milliseconds then.
const SETTLE_IN_PARALLEL_FROM: usize = 128;

/// Swarms up to this size only: each sample worked on at once needs its own matrix of pairs
/// (64 MB at this size, 400 MB at 10,000 robots).
const SETTLE_IN_PARALLEL_UP_TO: usize = 4096;

/// Mean distance, circularity and largest cluster of one snapshot; `pairs` is scratch space.
fn pairwise_metrics(
    space: &Space,
    cluster: &ClusterConfig,
    positions: &[[f64; 2]],
    headings: &[f64],
    pairs: &mut Vec<f64>,
) -> [f64; 3] {
    pair_distances_into(positions, space, pairs);
    let mean_distance = mean_of_pairs(pairs);
    let circularity = circularity(positions, space);
    let largest = largest_cluster_of(pairs, headings, space, cluster) as f64;
    [mean_distance, circularity, largest]
}

/// Metrics recorded step by step.
#[derive(Clone, Debug)]
pub struct MetricSeries {
    space: Space,
    radius: f64,
    cluster: ClusterConfig,
    stand_off: StandOffRule,
    /// Time and positions of the latest sample, for speeds.
    previous: Option<(f64, Vec<[f64; 2]>)>,
    pub polarization: Vec<f64>,
    pub mean_distance: Vec<f64>,
    pub overlap_percent: Vec<f64>,
    pub circularity: Vec<f64>,
    pub largest_cluster: Vec<f64>,
    pub stand_off_percent: Vec<f64>,
    /// Samples whose pairwise metrics wait until a summary covers them (NaN until then).
    deferred: Vec<Deferred>,
    /// The pairs' distances of the latest sample, kept for its allocation.
    pairs: Vec<f64>,
}

/// The snapshot a sample's pairwise metrics (mean distance, circularity, largest cluster) are
/// worked out from, kept until a summary asks for them.
#[derive(Clone, Debug)]
struct Deferred {
    index: usize,
    positions: Vec<[f64; 2]>,
    headings: Vec<f64>,
}

impl MetricSeries {
    /// An empty series for agents of `radius` in `space`, standing off by `stand_off`.
    pub fn new(space: Space, radius: f64, cluster: ClusterConfig, stand_off: StandOffRule) -> Self {
        Self {
            space,
            radius,
            cluster,
            stand_off,
            previous: None,
            polarization: Vec::new(),
            mean_distance: Vec::new(),
            overlap_percent: Vec::new(),
            circularity: Vec::new(),
            largest_cluster: Vec::new(),
            stand_off_percent: Vec::new(),
            deferred: Vec::new(),
            pairs: Vec::new(),
        }
    }

    /// Number of recorded steps.
    pub fn len(&self) -> usize {
        self.polarization.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.polarization.is_empty()
    }

    /// Records the metrics of one snapshot of agents (one step after the previous one); overlap is
    /// R_o^sim (discs closer than `2 radius`).
    pub fn record(&mut self, positions: &[[f64; 2]], headings: &[f64]) {
        let overlap = 100.0 * overlap_fraction(positions, &self.space, self.radius);
        let time = self.previous.as_ref().map_or(0.0, |(t, _)| t + 1.0);
        let avoiding = vec![false; positions.len()];
        let sample = StandOffSample {
            time,
            positions,
            headings,
            avoiding: &avoiding,
        };
        self.record_with(&sample, overlap, false);
    }

    /// Keeps `positions` at `time` as the snapshot the next [`record`](Self::record) (at
    /// `time + 1`) measures speeds against: for series that record only some steps, so that the
    /// stand-off speed stays the speed over one step.
    pub fn set_previous(&mut self, time: f64, positions: &[[f64; 2]]) {
        let (kept_time, kept) = self.previous.get_or_insert_with(|| (0.0, Vec::new()));
        *kept_time = time;
        kept.clear();
        kept.extend_from_slice(positions);
    }

    /// Records one snapshot of robots at `sample.time`; overlap is R_o^exp, the percent of robots
    /// in collision avoidance caused by another robot.
    pub fn record_robots(&mut self, sample: &StandOffSample, avoiding_robots: &[bool]) {
        self.record_with(sample, Self::robot_overlap(avoiding_robots), false);
    }

    /// [`record_robots`](Self::record_robots), leaving the sample's pairwise metrics (mean
    /// distance, circularity, largest cluster, the costly ones) to the first summary that covers
    /// it: for samples that a summary is not expected to cover, such as those of the transient.
    pub fn record_robots_pairs_later(&mut self, sample: &StandOffSample, avoiding_robots: &[bool]) {
        self.record_with(sample, Self::robot_overlap(avoiding_robots), true);
    }

    fn robot_overlap(avoiding_robots: &[bool]) -> f64 {
        let n = avoiding_robots.len().max(1) as f64;
        let avoiding = avoiding_robots.iter().filter(|&&a| a).count() as f64;
        100.0 * avoiding / n
    }

    fn record_with(&mut self, sample: &StandOffSample, overlap: f64, pairs_later: bool) {
        let (positions, headings) = (sample.positions, sample.headings);
        let previous = self.previous.as_ref().map(|(t, p)| (*t, p.as_slice()));
        self.stand_off_percent.push(stand_off_percent(
            &self.stand_off,
            &self.space,
            previous,
            sample,
        ));
        let (time, kept) = self.previous.get_or_insert_with(|| (0.0, Vec::new()));
        *time = sample.time;
        kept.clear();
        kept.extend_from_slice(positions);
        self.polarization.push(polarization(headings));
        self.overlap_percent.push(overlap);
        let [mean_distance, circularity, largest_cluster] = if pairs_later {
            self.deferred.push(Deferred {
                index: self.mean_distance.len(),
                positions: positions.to_vec(),
                headings: headings.to_vec(),
            });
            [f64::NAN; 3]
        } else {
            self.pairwise(positions, headings)
        };
        self.mean_distance.push(mean_distance);
        self.circularity.push(circularity);
        self.largest_cluster.push(largest_cluster);
    }

    /// Mean distance, circularity and largest cluster of one snapshot.
    fn pairwise(&mut self, positions: &[[f64; 2]], headings: &[f64]) -> [f64; 3] {
        pairwise_metrics(
            &self.space,
            &self.cluster,
            positions,
            headings,
            &mut self.pairs,
        )
    }

    /// Works out the pairwise metrics of the deferred samples among `steps`, several samples
    /// side by side for swarms of hundreds to thousands (each sample's values are the same
    /// either way).
    fn settle(&mut self, steps: impl Iterator<Item = usize>) {
        if self.deferred.is_empty() {
            return;
        }
        let len = self.len();
        let mut wanted = vec![false; len];
        for i in steps.filter(|&i| i < len) {
            wanted[i] = true;
        }
        let (due, kept): (Vec<Deferred>, Vec<Deferred>) = std::mem::take(&mut self.deferred)
            .into_iter()
            .partition(|sample| wanted[sample.index]);
        self.deferred = kept;
        let (space, cluster) = (&self.space, &self.cluster);
        let work_out = |pairs: &mut Vec<f64>, sample: &Deferred| {
            pairwise_metrics(space, cluster, &sample.positions, &sample.headings, pairs)
        };
        let agents = due.first().map_or(0, |sample| sample.positions.len());
        let side_by_side =
            due.len() > 1 && (SETTLE_IN_PARALLEL_FROM..=SETTLE_IN_PARALLEL_UP_TO).contains(&agents);
        let values: Vec<[f64; 3]> = if side_by_side {
            due.par_iter().map_init(Vec::new, work_out).collect()
        } else {
            due.iter()
                .map(|sample| work_out(&mut self.pairs, sample))
                .collect()
        };
        for (sample, [mean_distance, circularity, largest]) in due.iter().zip(values) {
            self.mean_distance[sample.index] = mean_distance;
            self.circularity[sample.index] = circularity;
            self.largest_cluster[sample.index] = largest;
        }
    }

    /// The summary over the steps from `transient` to the end.
    pub fn summary_after(&mut self, transient: usize) -> SwarmSummary {
        self.summary_of(transient..self.len())
    }

    /// The summary over the given steps (working out the pairwise metrics of any of them that
    /// were recorded with those left for later).
    pub fn summary_of(&mut self, steps: impl Iterator<Item = usize> + Clone) -> SwarmSummary {
        self.settle(steps.clone());
        let stat = |series: &[f64]| Stat::of(steps.clone().filter_map(|i| series.get(i).copied()));
        SwarmSummary {
            polarization: stat(&self.polarization),
            mean_distance: stat(&self.mean_distance),
            overlap_percent: stat(&self.overlap_percent),
            circularity: stat(&self.circularity),
            largest_cluster: stat(&self.largest_cluster),
            stand_off_percent: stat(&self.stand_off_percent),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stat_is_the_population_mean_and_std() {
        let s = Stat::of([1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.mean, 2.5);
        assert!((s.std - 1.25f64.sqrt()).abs() < 1e-12);
        assert!(Stat::of([]).mean.is_nan());
    }

    #[test]
    fn summary_covers_only_the_window_after_the_transient() {
        let space = Space::Torus {
            width: 900.0,
            height: 900.0,
        };
        let mut series = MetricSeries::new(
            space,
            5.5,
            ClusterConfig::simulation(),
            StandOffRule::agents(5.5, 1.0),
        );
        let positions = [[100.0, 100.0], [160.0, 100.0], [130.0, 150.0]];
        series.record(&positions, &[0.0, std::f64::consts::PI, 1.0]);
        for step in 1..4 {
            let sample = StandOffSample {
                time: step as f64,
                positions: &positions,
                headings: &[0.2; 3],
                avoiding: &[true, false, false],
            };
            series.record_robots(&sample, &[true, false, false]);
        }
        let s = series.summary_after(1);
        assert!((s.polarization.mean - 1.0).abs() < 1e-12);
        assert!(s.polarization.std < 1e-12);
        assert_eq!(s.largest_cluster.mean, 3.0);
        assert!((s.overlap_percent.mean - 100.0 / 3.0).abs() < 1e-9);
        // Robot 0, stopped with robot 1 ahead, is avoiding; robots 1 and 2 are stopped with
        // nobody within 45 degrees ahead: no stand-off.
        assert_eq!(s.stand_off_percent.mean, 0.0);
        let whole = series.summary_after(0);
        assert!(whole.polarization.mean < 1.0);
    }

    /// A series for robots of radius 0.1 m in the 9 x 6 m arena.
    fn robots_in_the_arena() -> MetricSeries {
        let space = Space::Bounded {
            width: 9.0,
            height: 6.0,
        };
        MetricSeries::new(space, 0.1, ClusterConfig::robot(9.0), StandOffRule::ROBOTS)
    }

    /// Known answers, found missing by cargo-mutants (docs/testing.md): what one step records.
    #[test]
    fn each_step_records_the_overlap_percent_and_the_stand_off_one_step_later() {
        use std::f64::consts::PI;
        let mut series = robots_in_the_arena();
        assert!(series.is_empty());
        // Two discs of radius 0.1 touching (0.15 apart), stopped and facing each other, and a
        // third far off.
        let positions = [[2.0, 3.0], [2.15, 3.0], [7.0, 3.0]];
        let headings = [0.0, PI, 0.0];
        series.record(&positions, &headings);
        assert!(!series.is_empty());
        assert!((series.overlap_percent[0] - 200.0 / 3.0).abs() < 1e-12);
        // The first step has no speed; the second, one step later, finds the two standing off.
        series.record(&positions, &headings);
        assert_eq!(series.stand_off_percent, [0.0, 200.0 / 3.0]);
        assert_eq!(series.len(), 2);
    }

    #[test]
    fn pairwise_metrics_left_for_later_give_the_same_summaries() {
        let (mut now, mut later) = (robots_in_the_arena(), robots_in_the_arena());
        for step in 0..40 {
            let t = step as f64 * 0.1;
            let positions: Vec<[f64; 2]> = (0..9)
                .map(|i| {
                    let i = i as f64;
                    [1.0 + 0.7 * i + 0.05 * t, 3.0 + (0.9 * t + i).sin()]
                })
                .collect();
            let headings: Vec<f64> = (0..9).map(|i| 0.4 * i as f64 + t).collect();
            let avoiding: Vec<bool> = (0..9).map(|i| (step + i) % 5 == 0).collect();
            let sample = StandOffSample {
                time: t,
                positions: &positions,
                headings: &headings,
                avoiding: &avoiding,
            };
            now.record_robots(&sample, &avoiding);
            if step < 25 {
                later.record_robots_pairs_later(&sample, &avoiding);
            } else {
                later.record_robots(&sample, &avoiding);
            }
        }
        assert!(later.mean_distance[..25].iter().all(|d| d.is_nan()));
        let bits = |s: SwarmSummary| format!("{s:?}");
        // The expected window, then earlier ones (a run stopped early), then a window with gaps.
        assert_eq!(bits(later.summary_after(25)), bits(now.summary_after(25)));
        assert!(later.mean_distance[..25].iter().all(|d| d.is_nan()));
        assert_eq!(bits(later.summary_after(12)), bits(now.summary_after(12)));
        assert!(later.mean_distance[..12].iter().all(|d| d.is_nan()));
        let gaps = (0..40).filter(|i| i % 3 == 0);
        assert_eq!(
            bits(later.summary_of(gaps.clone())),
            bits(now.summary_of(gaps))
        );
        assert_eq!(bits(later.summary_after(0)), bits(now.summary_after(0)));
        assert_eq!(later.mean_distance, now.mean_distance);
        assert_eq!(later.largest_cluster, now.largest_cluster);
        assert_eq!(later.circularity, now.circularity);
    }

    /// Deferred samples of a swarm large enough to be settled side by side get the values
    /// recorded one by one, bit for bit.
    #[test]
    fn deferred_samples_of_a_large_swarm_settle_to_the_same_bits() {
        let n = SETTLE_IN_PARALLEL_FROM + 7;
        let (mut now, mut later) = (robots_in_the_arena(), robots_in_the_arena());
        for step in 0..9 {
            let t = step as f64 * 0.1;
            let positions: Vec<[f64; 2]> = (0..n)
                .map(|i| {
                    let i = i as f64;
                    [
                        0.5 + (0.61 * i + t) % 8.0,
                        0.5 + (0.37 * i * i + 0.3 * t) % 5.0,
                    ]
                })
                .collect();
            let headings: Vec<f64> = (0..n).map(|i| (0.05 * i as f64).sin() + t).collect();
            let avoiding = vec![false; n];
            let sample = StandOffSample {
                time: t,
                positions: &positions,
                headings: &headings,
                avoiding: &avoiding,
            };
            now.record_robots(&sample, &avoiding);
            later.record_robots_pairs_later(&sample, &avoiding);
        }
        let bits = |s: SwarmSummary| format!("{s:?}");
        assert_eq!(bits(later.summary_after(2)), bits(now.summary_after(2)));
        assert!(later.largest_cluster[..2].iter().all(|c| c.is_nan()));
        let bits_of = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits_of(&later.mean_distance[2..]),
            bits_of(&now.mean_distance[2..])
        );
        assert_eq!(
            bits_of(&later.circularity[2..]),
            bits_of(&now.circularity[2..])
        );
        assert_eq!(later.largest_cluster[2..], now.largest_cluster[2..]);
        assert!(now.largest_cluster.iter().any(|&c| c > 1.0 && c < n as f64));
    }

    #[test]
    fn robots_overlap_as_the_percent_avoiding_a_robot() {
        let mut series = robots_in_the_arena();
        let positions = [[1.0, 1.0], [3.0, 1.0], [5.0, 1.0], [7.0, 1.0]];
        let sample = StandOffSample {
            time: 0.0,
            positions: &positions,
            headings: &[0.0; 4],
            avoiding: &[false; 4],
        };
        series.record_robots(&sample, &[false, true, false, false]);
        series.record_robots(&sample, &[true, true, false, false]);
        assert_eq!(series.overlap_percent, [25.0, 50.0]);
    }
}
