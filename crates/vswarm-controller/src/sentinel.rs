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

/// The sentinel's sampling schedule and counters.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Sentinel {
    first_sample_time: Option<f64>,
    samples_taken: u64,
    front_count: u32,
    back_count: u32,
}

impl Sentinel {
    /// Takes a sample if one is due at `time` and reports a trigger if it completes one.
    ///
    /// Samples are due at `t0 + k * period` with `t0` the first call's time; a call that comes
    /// after several due times takes one sample. Front sensors (0-4) take precedence over back
    /// sensors (5-6); a trigger resets both counters.
    pub fn observe(&mut self, config: &SentinelConfig, time: f64, prox: &Prox) -> Option<Trigger> {
        let t0 = *self.first_sample_time.get_or_insert(time);
        let due = t0 + config.period_s * self.samples_taken as f64;
        if time + TIME_TOLERANCE_S < due {
            return None;
        }
        self.samples_taken =
            ((time - t0) / config.period_s + TIME_TOLERANCE_S / config.period_s).floor() as u64 + 1;

        let over =
            |range: std::ops::Range<usize>| prox[range].iter().any(|&p| p > config.threshold);
        self.front_count = if over(0..5) { self.front_count + 1 } else { 0 };
        self.back_count = if over(5..7) { self.back_count + 1 } else { 0 };
        let trigger = if self.front_count >= config.consecutive {
            Some(Trigger::Front(*prox))
        } else if self.back_count >= config.consecutive {
            Some(Trigger::Back(*prox))
        } else {
            None
        };
        if trigger.is_some() {
            self.front_count = 0;
            self.back_count = 0;
        }
        trigger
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
            if let Some(tr) = s.observe(&cfg, t, &NEAR_FRONT) {
                fired_at = Some((t, tr));
                break;
            }
        }
        let (t, tr) = fired_at.expect("no trigger");
        assert!((t - 0.2).abs() < 1e-9, "fired at {t}");
        assert_eq!(tr, Trigger::Front(NEAR_FRONT));
    }

    #[test]
    fn a_clear_sample_resets_the_count_and_threshold_is_strict() {
        let cfg = SentinelConfig::default();
        let mut s = Sentinel::default();
        let seq = [NEAR_FRONT, NEAR_FRONT, CLEAR, NEAR_FRONT, NEAR_FRONT];
        for (k, p) in seq.iter().enumerate() {
            assert_eq!(s.observe(&cfg, k as f64 * 0.1, p), None);
        }
        assert!(s.observe(&cfg, 0.5, &NEAR_FRONT).is_some());
    }

    #[test]
    fn back_triggers_only_without_a_front_trigger() {
        let cfg = SentinelConfig::default();
        let mut s = Sentinel::default();
        assert_eq!(s.observe(&cfg, 0.0, &NEAR_BACK), None);
        assert_eq!(s.observe(&cfg, 0.1, &NEAR_BACK), None);
        assert_eq!(
            s.observe(&cfg, 0.2, &NEAR_BACK),
            Some(Trigger::Back(NEAR_BACK))
        );
        let both: Prox = [0, 3000, 0, 0, 0, 2500, 2500];
        let mut s = Sentinel::default();
        s.observe(&cfg, 0.0, &both);
        s.observe(&cfg, 0.1, &both);
        assert_eq!(s.observe(&cfg, 0.2, &both), Some(Trigger::Front(both)));
    }

    #[test]
    fn calls_between_due_times_take_no_sample() {
        let cfg = SentinelConfig::default();
        let mut s = Sentinel::default();
        for k in 0..3 {
            // Three calls within one period are one sample.
            assert_eq!(s.observe(&cfg, 0.03 * k as f64, &NEAR_FRONT), None);
        }
        assert_eq!(s.observe(&cfg, 0.1, &NEAR_FRONT), None);
        assert!(s.observe(&cfg, 0.2, &NEAR_FRONT).is_some());
    }
}
