//! The IR sentinel: samples the proximity sensors at a fixed rate and raises avoidance triggers.

use serde::{Deserialize, Serialize};

use crate::Prox;

/// Slack for comparing a due time with a clock built by adding floating-point ticks.
const TIME_TOLERANCE_S: f64 = 1e-9;

/// Sampling and trigger settings of the sentinel.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SentinelConfig {
    /// Seconds between samples (0.1 onboard).
    pub period_s: f64,
    /// A sensor above this value counts as an obstacle.
    pub threshold: i32,
    /// Consecutive samples over the threshold needed for a trigger.
    pub consecutive: u32,
}

impl Default for SentinelConfig {
    fn default() -> Self {
        Self {
            period_s: 0.1,
            threshold: 2000,
            consecutive: 3,
        }
    }
}

/// Which side of the robot raised an avoidance trigger, with the sample that raised it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Trigger {
    Front(Prox),
    Back(Prox),
}

impl Trigger {
    /// The reading that raised the trigger, which the avoidance routine decides on.
    pub fn reading(&self) -> &Prox {
        match self {
            Trigger::Front(p) | Trigger::Back(p) => p,
        }
    }
}

/// The sentinel's sampling schedule and its window of recent samples.
///
/// The window slides without reset: while an obstacle stays, every sample triggers again. It
/// starts as if two all-zero samples had been taken.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Sentinel {
    first_sample_time: Option<f64>,
    samples_taken: u64,
    /// Consecutive samples, up to this one, with some front (0-4) or back (5-6) sensor over.
    front_run: u32,
    back_run: u32,
}

impl Sentinel {
    /// Whether a sample is due at `time`: samples are due at `t0 + k * period` with `t0` the first
    /// call's time.
    pub fn due(&self, config: &SentinelConfig, time: f64) -> bool {
        match self.first_sample_time {
            None => true,
            Some(t0) => time + TIME_TOLERANCE_S >= t0 + config.period_s * self.samples_taken as f64,
        }
    }

    /// Takes a sample if one is due at `time`, returning the message it sends (`None` inside, a
    /// trigger or not, if a sample was taken); a call after several due times takes one sample.
    pub fn observe(
        &mut self,
        config: &SentinelConfig,
        time: f64,
        prox: &Prox,
    ) -> Option<Option<Trigger>> {
        if !self.due(config, time) {
            return None;
        }
        let t0 = *self.first_sample_time.get_or_insert(time);
        self.samples_taken =
            ((time - t0) / config.period_s + TIME_TOLERANCE_S / config.period_s).floor() as u64 + 1;
        Some(self.sample(config, prox))
    }

    /// Takes one sample now: front before back, each needing `consecutive` samples in a row with
    /// some sensor of that side over the threshold (not necessarily the same sensor).
    pub fn sample(&mut self, config: &SentinelConfig, prox: &Prox) -> Option<Trigger> {
        let over =
            |range: std::ops::Range<usize>| prox[range].iter().any(|&p| p > config.threshold);
        self.front_run = if over(0..5) {
            self.front_run.saturating_add(1)
        } else {
            0
        };
        self.back_run = if over(5..7) {
            self.back_run.saturating_add(1)
        } else {
            0
        };
        if self.front_run >= config.consecutive {
            Some(Trigger::Front(*prox))
        } else if self.back_run >= config.consecutive {
            Some(Trigger::Back(*prox))
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NEAR_FRONT: Prox = [0, 0, 2500, 0, 0, 0, 0];
    const NEAR_BACK: Prox = [0, 0, 0, 0, 0, 2100, 0];
    const CLEAR: Prox = [0, 0, 2000, 0, 0, 0, 0];

    #[test]
    fn three_consecutive_samples_trigger_at_ten_hertz() {
        let cfg = SentinelConfig::default();
        let mut s = Sentinel::default();
        // Called at 100 Hz: samples at 0.0, 0.1, 0.2; the trigger comes with the third.
        let mut fired_at = None;
        for k in 0..30 {
            let t = k as f64 * 0.01;
            if let Some(Some(tr)) = s.observe(&cfg, t, &NEAR_FRONT) {
                fired_at = Some((t, tr));
                break;
            }
        }
        let (t, tr) = fired_at.expect("no trigger");
        assert!((t - 0.2).abs() < 1e-9, "fired at {t}");
        assert_eq!(tr, Trigger::Front(NEAR_FRONT));
    }

    #[test]
    fn the_window_slides_without_reset_and_the_threshold_is_strict() {
        let cfg = SentinelConfig::default();
        let mut s = Sentinel::default();
        let seq = [NEAR_FRONT, NEAR_FRONT, CLEAR, NEAR_FRONT, NEAR_FRONT];
        for p in &seq {
            assert_eq!(s.sample(&cfg, p), None);
        }
        for _ in 0..3 {
            assert_eq!(
                s.sample(&cfg, &NEAR_FRONT),
                Some(Trigger::Front(NEAR_FRONT))
            );
        }
        // Different front sensors in a row count as one run.
        let mut s = Sentinel::default();
        let left: Prox = [2100, 0, 0, 0, 0, 0, 0];
        let right: Prox = [0, 0, 0, 0, 2100, 0, 0];
        s.sample(&cfg, &left);
        s.sample(&cfg, &right);
        assert_eq!(s.sample(&cfg, &left), Some(Trigger::Front(left)));
    }

    #[test]
    fn back_triggers_only_without_a_front_trigger() {
        let cfg = SentinelConfig::default();
        let mut s = Sentinel::default();
        assert_eq!(s.sample(&cfg, &NEAR_BACK), None);
        assert_eq!(s.sample(&cfg, &NEAR_BACK), None);
        assert_eq!(s.sample(&cfg, &NEAR_BACK), Some(Trigger::Back(NEAR_BACK)));
        let both: Prox = [0, 3000, 0, 0, 0, 2500, 2500];
        let mut s = Sentinel::default();
        s.sample(&cfg, &both);
        s.sample(&cfg, &both);
        assert_eq!(s.sample(&cfg, &both), Some(Trigger::Front(both)));
    }

    #[test]
    fn calls_between_due_times_take_no_sample() {
        let cfg = SentinelConfig::default();
        let mut s = Sentinel::default();
        assert_eq!(s.observe(&cfg, 0.0, &NEAR_FRONT), Some(None));
        for k in 1..3 {
            // Further calls within the period take no sample.
            assert_eq!(s.observe(&cfg, 0.03 * k as f64, &NEAR_FRONT), None);
        }
        assert_eq!(s.observe(&cfg, 0.1, &NEAR_FRONT), Some(None));
        assert!(
            s.observe(&cfg, 0.2, &NEAR_FRONT)
                .is_some_and(|m| m.is_some())
        );
    }

    /// Found missing by cargo-mutants (docs/testing.md): the tolerance also counts the samples
    /// taken, so a call half a nanosecond before a due time takes that sample and the next is
    /// due a whole period later.
    #[test]
    fn a_sample_a_fraction_of_a_nanosecond_early_counts_as_due() {
        let cfg = SentinelConfig::default();
        let mut s = Sentinel::default();
        assert!(s.observe(&cfg, 0.0, &CLEAR).is_some());
        let early = 0.3 - 5e-10;
        assert!(s.due(&cfg, early));
        assert!(s.observe(&cfg, early, &CLEAR).is_some());
        assert_eq!(s.samples_taken, 4);
        assert!(!s.due(&cfg, 0.35));
        assert!(s.due(&cfg, 0.4));
    }
}
