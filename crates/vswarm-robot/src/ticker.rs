//! Control instants at a fixed rate on the wall clock: instant k is due at k periods after the
//! start. An instant that comes late does not bring a burst of catch-up instants: the slots missed
//! meanwhile are skipped, so the controller never steps twice on the same readings to make up time.

use std::time::Duration;

/// The schedule of control instants.
pub struct Ticker {
    period: Duration,
    next_slot: u64,
}

impl Ticker {
    /// Instants every `period`, the first at the start.
    pub fn new(period: Duration) -> Self {
        Self {
            period,
            next_slot: 0,
        }
    }

    /// How long to wait, `elapsed` after the start, for the next instant (zero when it is due or
    /// late). A late instant runs now, and the slots it overran are skipped.
    pub fn wait(&mut self, elapsed: Duration) -> Duration {
        let due =
            Duration::from_nanos((self.period.as_nanos() as u64).saturating_mul(self.next_slot));
        if elapsed <= due {
            self.next_slot += 1;
            return due - elapsed;
        }
        let current = (elapsed.as_nanos() / self.period.as_nanos().max(1)) as u64;
        self.next_slot = current.max(self.next_slot) + 1;
        Duration::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: Duration = Duration::from_millis(1);

    #[test]
    fn on_time_instants_wait_for_their_slot() {
        let mut t = Ticker::new(10 * MS);
        assert_eq!(t.wait(Duration::ZERO), Duration::ZERO);
        assert_eq!(t.wait(3 * MS), 7 * MS);
        assert_eq!(t.wait(10 * MS), 10 * MS);
    }

    #[test]
    fn a_late_instant_runs_at_once_and_the_missed_slots_are_skipped() {
        let mut t = Ticker::new(10 * MS);
        assert_eq!(t.wait(Duration::ZERO), Duration::ZERO);
        // Slot 1 was due at 10 ms; at 35 ms slots 1-3 are overrun: one instant now, the next at 40.
        assert_eq!(t.wait(35 * MS), Duration::ZERO);
        assert_eq!(t.wait(36 * MS), 4 * MS);
        assert_eq!(t.wait(40 * MS), 10 * MS);
    }

    #[test]
    fn a_slightly_late_instant_keeps_the_grid() {
        let mut t = Ticker::new(10 * MS);
        t.wait(Duration::ZERO);
        assert_eq!(t.wait(12 * MS), Duration::ZERO);
        assert_eq!(t.wait(13 * MS), 7 * MS);
    }
}
