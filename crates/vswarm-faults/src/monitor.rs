//! The fault monitor: conditions tracked per robot and kind over the status samples.

use std::collections::BTreeMap;

use crate::config::FaultConfig;
use crate::fault::{Fault, FaultKind, FaultReport};
use crate::sample::{Activity, StatusSample};

/// Slack for comparing durations built from sample times.
const TIME_TOLERANCE_S: f64 = 1e-9;

/// What a sample changed.
#[derive(Clone, Debug, PartialEq)]
pub enum FaultEvent {
    /// A condition has lasted long enough to be a fault (its `end_s` is `None`).
    Found(Fault),
    /// A fault's condition ended at this sample.
    Ended(Fault),
}

impl FaultEvent {
    /// The fault found or ended.
    pub fn fault(&self) -> &Fault {
        match self {
            FaultEvent::Found(f) | FaultEvent::Ended(f) => f,
        }
    }
}

/// A condition under way.
#[derive(Clone, Debug)]
struct Episode {
    first: StatusSample,
    first_index: usize,
    last: StatusSample,
    last_index: usize,
    modes: Vec<(Activity, usize)>,
    touching: Vec<String>,
    found: bool,
}

impl Episode {
    fn new(sample: &StatusSample, index: usize) -> Self {
        let mut e = Self {
            first: sample.clone(),
            first_index: index,
            last: sample.clone(),
            last_index: index,
            modes: Vec::new(),
            touching: Vec::new(),
            found: false,
        };
        e.note(sample);
        e
    }

    fn extend(&mut self, sample: &StatusSample, index: usize) {
        self.last = sample.clone();
        self.last_index = index;
        self.note(sample);
    }

    fn note(&mut self, sample: &StatusSample) {
        match self.modes.iter_mut().find(|(a, _)| *a == sample.activity) {
            Some((_, n)) => *n += 1,
            None => self.modes.push((sample.activity, 1)),
        }
        let mut add = |name: String| {
            if !self.touching.contains(&name) {
                self.touching.push(name);
            }
        };
        if sample.touching_wall {
            add("wall".to_string());
        }
        for r in &sample.touching_robots {
            add(format!("robot {r}"));
        }
    }

    fn fault(&self, kind: FaultKind, config: &FaultConfig, end_s: Option<f64>) -> Fault {
        let total = (self.last_index - self.first_index + 1) as f64;
        let mut modes: Vec<(String, f64)> = self
            .modes
            .iter()
            .map(|(a, n)| (a.name().to_string(), *n as f64 / total))
            .collect();
        modes.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        Fault {
            robot: self.first.robot,
            kind,
            start_s: self.first.time,
            end_s,
            duration_s: self.last.time - self.first.time,
            place_m: self.first.position_m,
            prox_at_start: self.first.prox,
            prox_at_end: self.last.prox,
            targets_at_end: self.last.targets,
            v_at_end: self.last.v,
            modes,
            touching: self.touching.clone(),
            rule: kind.rule(config),
        }
    }
}

/// One robot's samples and conditions.
#[derive(Clone, Debug, Default)]
struct Track {
    samples: usize,
    open: BTreeMap<FaultKind, Episode>,
    /// Sample index ranges (first, last) of faults, per kind.
    faulted: BTreeMap<FaultKind, Vec<(usize, usize)>>,
}

/// Watches status samples for conditions that last; see the crate's documentation.
#[derive(Clone, Debug)]
pub struct FaultMonitor {
    config: FaultConfig,
    robots: BTreeMap<usize, Track>,
    ended: Vec<Fault>,
}

impl FaultMonitor {
    /// A monitor with these thresholds (checked by the caller with [`FaultConfig::validate`]).
    pub fn new(config: FaultConfig) -> Self {
        Self {
            config,
            robots: BTreeMap::new(),
            ended: Vec::new(),
        }
    }

    /// The thresholds it applies.
    pub fn config(&self) -> &FaultConfig {
        &self.config
    }

    /// Whether `kind`'s condition holds in `sample`.
    pub fn holds(&self, kind: FaultKind, s: &StatusSample) -> bool {
        let c = &self.config;
        match kind {
            FaultKind::HeldInAvoidance => s.activity != Activity::Vision,
            FaultKind::Stalled => {
                s.targets.iter().any(|t| t.abs() >= c.command_units)
                    && s.ground_speed_mm_s.iter().all(|g| g.abs() < c.still_mm_s)
            }
            FaultKind::Pressed => s.touching_wall || !s.touching_robots.is_empty(),
            FaultKind::NonFinite => ![s.v, s.dv, s.dpsi].iter().all(|x| x.is_finite()),
        }
    }

    /// Takes one robot's sample (samples of a robot in time order) and returns what it changed.
    pub fn observe(&mut self, sample: &StatusSample) -> Vec<FaultEvent> {
        let holding: Vec<(FaultKind, bool)> = FaultKind::ALL
            .iter()
            .map(|&k| (k, self.holds(k, sample)))
            .collect();
        let config = &self.config;
        let track = self.robots.entry(sample.robot).or_default();
        let index = track.samples;
        track.samples += 1;
        let mut events = Vec::new();
        for (kind, holds) in holding {
            if holds {
                let episode = track
                    .open
                    .entry(kind)
                    .and_modify(|e| e.extend(sample, index))
                    .or_insert_with(|| Episode::new(sample, index));
                let lasted = sample.time - episode.first.time + TIME_TOLERANCE_S >= config.after_s;
                if !episode.found && (kind.immediate() || lasted) {
                    episode.found = true;
                    events.push(FaultEvent::Found(episode.fault(kind, config, None)));
                }
            } else if let Some(episode) = track.open.remove(&kind)
                && episode.found
            {
                let fault = episode.fault(kind, config, Some(sample.time));
                track
                    .faulted
                    .entry(kind)
                    .or_default()
                    .push((episode.first_index, episode.last_index));
                self.ended.push(fault.clone());
                events.push(FaultEvent::Ended(fault));
            }
        }
        events
    }

    /// Every fault so far (those still under way with no end) and the share of robot-time they
    /// took.
    pub fn report(&self) -> FaultReport {
        let mut faults = self.ended.clone();
        let mut samples = 0;
        let mut in_any = 0;
        let mut in_kind: BTreeMap<FaultKind, usize> = BTreeMap::new();
        let mut robots_with_faults = 0;
        for track in self.robots.values() {
            samples += track.samples;
            let mut all: Vec<(usize, usize)> = Vec::new();
            for kind in FaultKind::ALL {
                let mut ranges = track.faulted.get(&kind).cloned().unwrap_or_default();
                if let Some(e) = track.open.get(&kind).filter(|e| e.found) {
                    faults.push(e.fault(kind, &self.config, None));
                    ranges.push((e.first_index, e.last_index));
                }
                *in_kind.entry(kind).or_default() += covered(&mut ranges.clone());
                all.extend(ranges);
            }
            let n = covered(&mut all);
            in_any += n;
            robots_with_faults += usize::from(n > 0);
        }
        faults.sort_by(|a, b| {
            a.start_s
                .total_cmp(&b.start_s)
                .then(a.robot.cmp(&b.robot))
                .then(a.kind.cmp(&b.kind))
        });
        let share = |n: usize| {
            if samples == 0 {
                0.0
            } else {
                n as f64 / samples as f64
            }
        };
        FaultReport {
            faults,
            robot_time_share: share(in_any),
            share_by_kind: FaultKind::ALL
                .iter()
                .map(|&k| (k, share(in_kind.get(&k).copied().unwrap_or(0))))
                .collect(),
            robots_with_faults,
            samples,
        }
    }
}

/// Number of indices in the union of the inclusive ranges.
fn covered(ranges: &mut [(usize, usize)]) -> usize {
    ranges.sort_unstable();
    let mut total = 0;
    let mut reach: Option<usize> = None;
    for &(first, last) in ranges.iter() {
        let from = match reach {
            Some(r) if r >= first => r + 1,
            _ => first,
        };
        if last >= from {
            total += last - from + 1;
        }
        reach = Some(reach.map_or(last, |r| r.max(last)));
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use vswarm_controller::avoidance::Manoeuvre;

    /// Robot `robot` at `time`, driving freely in vision mode.
    fn driving(robot: usize, time: f64) -> StatusSample {
        StatusSample {
            robot,
            time,
            position_m: [1.0, 2.0],
            prox: [0; 7],
            targets: [90, 90],
            ground_speed_mm_s: [32.0, 32.0],
            activity: Activity::Vision,
            v: 90.0,
            dv: 0.0,
            dpsi: 0.0,
            touching_wall: false,
            touching_robots: vec![],
        }
    }

    /// The back-stop deadlock: stopped with a wall behind, 0.5 s stops and short holds.
    fn deadlocked(robot: usize, time: f64, k: usize) -> StatusSample {
        StatusSample {
            activity: if k % 7 == 6 {
                Activity::Holding
            } else {
                Activity::Avoiding(Manoeuvre::BackStop)
            },
            prox: [0, 0, 0, 0, 0, 2147, 2010],
            targets: [0, 0],
            ground_speed_mm_s: [0.0, 0.0],
            v: 76.0,
            position_m: [8.1, 0.3],
            ..driving(robot, time)
        }
    }

    fn feed(
        monitor: &mut FaultMonitor,
        samples: impl IntoIterator<Item = StatusSample>,
    ) -> Vec<FaultEvent> {
        samples
            .into_iter()
            .flat_map(|s| monitor.observe(&s))
            .collect()
    }

    #[test]
    fn free_driving_has_no_fault() {
        let mut m = FaultMonitor::new(FaultConfig::default());
        let events = feed(&mut m, (0..600).map(|k| driving(3, k as f64 * 0.1)));
        assert!(events.is_empty());
        let r = m.report();
        assert!(r.faults.is_empty());
        assert_eq!(r.robot_time_share, 0.0);
        assert_eq!(r.samples, 600);
    }

    #[test]
    fn a_deadlock_is_found_after_the_threshold_and_held_to_the_end() {
        let mut m = FaultMonitor::new(FaultConfig::default());
        // 20 s of driving, then stuck from 20.0 s to the end at 59.9 s.
        let samples = (0..600).map(|k| {
            let t = k as f64 * 0.1;
            if k < 200 {
                driving(7, t)
            } else {
                deadlocked(7, t, k)
            }
        });
        let events = feed(&mut m, samples);
        assert_eq!(events.len(), 1, "{events:?}");
        let FaultEvent::Found(found) = &events[0] else {
            panic!("{events:?}")
        };
        assert_eq!(found.kind, FaultKind::HeldInAvoidance);
        assert!((found.start_s - 20.0).abs() < 1e-9);
        // Found at the sample 5 s after the start.
        assert!((found.duration_s - 5.0).abs() < 1e-9, "{found:?}");
        let r = m.report();
        assert_eq!(r.faults.len(), 1);
        let f = &r.faults[0];
        assert_eq!(f.end_s, None);
        assert!((f.duration_s - 39.9).abs() < 1e-9);
        assert_eq!(f.main_mode(), Some("back-stop"));
        assert_eq!(f.prox_at_end[5], 2147);
        assert_eq!(f.v_at_end, 76.0);
        assert_eq!(f.place_m, [8.1, 0.3]);
        // 400 of 600 samples.
        assert!((r.robot_time_share - 400.0 / 600.0).abs() < 1e-12);
        assert_eq!(r.robots_with_faults, 1);
        assert!(
            f.describe()
                .contains("robot 7 held-in-avoidance from 20.0 s to the end")
        );
    }

    #[test]
    fn conditions_shorter_than_the_threshold_are_not_faults() {
        let mut m = FaultMonitor::new(FaultConfig::default());
        // An avoidance over 4.8 s (49 samples), then driving again: nothing.
        let samples = (0..200).map(|k| {
            let t = k as f64 * 0.1;
            if (10..59).contains(&k) {
                deadlocked(0, t, k)
            } else {
                driving(0, t)
            }
        });
        assert!(feed(&mut m, samples).is_empty());
        // 5.0 s exactly (51 samples from 1.0 to 6.0 s) is one.
        let mut m = FaultMonitor::new(FaultConfig::default());
        let samples = (0..200).map(|k| {
            let t = k as f64 * 0.1;
            if (10..61).contains(&k) {
                deadlocked(0, t, k)
            } else {
                driving(0, t)
            }
        });
        let events = feed(&mut m, samples);
        assert_eq!(events.len(), 2, "{events:?}");
        let FaultEvent::Ended(f) = &events[1] else {
            panic!("{events:?}")
        };
        assert!((f.end_s.unwrap() - 6.1).abs() < 1e-9, "{f:?}");
        assert!((f.duration_s - 5.0).abs() < 1e-9);
    }

    #[test]
    fn a_robot_pushing_a_wall_is_stalled_and_pressed() {
        let mut m = FaultMonitor::new(FaultConfig::default());
        let pushing = |k: usize| StatusSample {
            targets: [300, 300],
            ground_speed_mm_s: [0.4, -0.2],
            touching_wall: true,
            ..driving(2, k as f64 * 0.1)
        };
        feed(&mut m, (0..100).map(pushing));
        let r = m.report();
        let kinds: Vec<_> = r.faults.iter().map(|f| f.kind).collect();
        assert_eq!(kinds, vec![FaultKind::Stalled, FaultKind::Pressed]);
        assert_eq!(r.faults[1].touching, vec!["wall".to_string()]);
        // The same samples: the union counts each once.
        assert_eq!(r.robot_time_share, 1.0);
        assert_eq!(r.share_of(FaultKind::Stalled), 1.0);
        assert_eq!(r.share_of(FaultKind::HeldInAvoidance), 0.0);
        // Turning in place is motion: opposite ground speeds above the threshold.
        let mut m = FaultMonitor::new(FaultConfig::default());
        let spinning = |k: usize| StatusSample {
            targets: [125, -125],
            ground_speed_mm_s: [43.0, -43.0],
            ..driving(2, k as f64 * 0.1)
        };
        feed(&mut m, (0..100).map(spinning));
        assert!(m.report().faults.is_empty());
    }

    #[test]
    fn non_finite_values_are_faults_at_once_and_robots_are_kept_apart() {
        let mut m = FaultMonitor::new(FaultConfig::default());
        let mut events = Vec::new();
        for k in 0..30 {
            let t = k as f64 * 0.1;
            let mut broken = driving(1, t);
            if (10..12).contains(&k) {
                broken.dpsi = f64::NAN;
            }
            events.extend(m.observe(&broken));
            events.extend(m.observe(&driving(4, t)));
        }
        let found: Vec<_> = events
            .iter()
            .map(|e| (matches!(e, FaultEvent::Found(_)), e.fault().robot))
            .collect();
        assert_eq!(found, vec![(true, 1), (false, 1)]);
        let r = m.report();
        assert_eq!(r.faults[0].kind, FaultKind::NonFinite);
        assert!((r.faults[0].end_s.unwrap() - 1.2).abs() < 1e-9);
        assert!((r.robot_time_share - 2.0 / 60.0).abs() < 1e-12);
        assert_eq!(r.robots_with_faults, 1);
    }

    #[test]
    fn covered_counts_a_union() {
        assert_eq!(covered(&mut []), 0);
        assert_eq!(covered(&mut [(0, 9)]), 10);
        assert_eq!(covered(&mut [(5, 9), (0, 6)]), 10);
        assert_eq!(covered(&mut [(0, 2), (4, 4), (1, 3)]), 5);
        assert_eq!(covered(&mut [(0, 9), (2, 3)]), 10);
    }
}
