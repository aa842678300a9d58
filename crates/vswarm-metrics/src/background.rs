//! A [`MetricSeries`] filled on a thread of its own: the run hands over each sample and goes on,
//! the thread records the samples one after the other in the order given, so the series is the
//! one recorded on the run's thread, value for value.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use crate::stand_off::StandOffSample;
use crate::summary::MetricSeries;

/// Robot positions gathered before a batch of samples goes to the thread: a ten-robot run hands
/// over a batch every 13 simulated seconds, a thousand-robot run every 4 samples, so that waking
/// the thread costs next to nothing.
const BATCH_ROBOTS: usize = 4096;

/// Batches that may wait for the thread; the run blocks beyond that. A batch holds about 4096
/// robots' 26 bytes (one sample, for larger swarms), so the queue holds at most about 27 MB, or
/// 256 samples: 67 MB at 10,000 robots. A thousand-robot run ends with about a hundred samples
/// queued, which the summary then works out side by side.
const QUEUE_BATCHES: usize = 256;

/// One sample of robots, owned so that it can cross to the thread.
struct OwnedSample {
    time: f64,
    positions: Vec<[f64; 2]>,
    headings: Vec<f64>,
    avoiding: Vec<bool>,
    avoiding_robots: Vec<bool>,
    /// Whether the pairwise metrics wait for a summary that covers the sample.
    pairs_later: bool,
}

impl OwnedSample {
    /// Records the sample; `hurry` leaves its pairwise metrics for later whatever its time.
    fn record_into(&self, series: &mut MetricSeries, hurry: bool) {
        let sample = StandOffSample {
            time: self.time,
            positions: &self.positions,
            headings: &self.headings,
            avoiding: &self.avoiding,
        };
        if self.pairs_later || hurry {
            series.record_robots_pairs_later(&sample, &self.avoiding_robots);
        } else {
            series.record_robots(&sample, &self.avoiding_robots);
        }
    }
}

enum State {
    /// Samples go to the thread, which hands the series back when the queue closes.
    Recording {
        batches: SyncSender<Vec<OwnedSample>>,
        batch: Vec<OwnedSample>,
        batch_robots: usize,
        thread: JoinHandle<MetricSeries>,
    },
    /// The thread has ended (or never started): samples are recorded here.
    Here(Box<MetricSeries>),
}

/// A robot run's metric series, recorded on its own thread.
pub struct SeriesOnThread {
    state: Mutex<Option<State>>,
    /// Samples before this time leave their pairwise metrics for later.
    pairs_from: f64,
    /// Set when the series is asked for: the thread then leaves the pairwise metrics of the
    /// samples still queued to the summary, which works them out several at a time.
    hurry: Arc<AtomicBool>,
}

impl SeriesOnThread {
    /// Starts the thread that fills `series`; without a thread (the system refused one) the
    /// series is filled on the caller's.
    pub fn new(series: MetricSeries) -> Self {
        let (batches, queue) = sync_channel::<Vec<OwnedSample>>(QUEUE_BATCHES);
        let mut on_thread = series.clone();
        let hurry = Arc::new(AtomicBool::new(false));
        let hurried = Arc::clone(&hurry);
        let spawned = std::thread::Builder::new()
            .name("vswarm-metrics".into())
            .spawn(move || {
                for sample in queue.into_iter().flatten() {
                    sample.record_into(&mut on_thread, hurried.load(Ordering::Relaxed));
                }
                on_thread
            });
        let state = match spawned {
            Ok(thread) => State::Recording {
                batches,
                batch: Vec::new(),
                batch_robots: 0,
                thread,
            },
            Err(_) => State::Here(Box::new(series)),
        };
        Self {
            state: Mutex::new(Some(state)),
            pairs_from: f64::NEG_INFINITY,
            hurry,
        }
    }

    /// Samples taken before `time` leave their pairwise metrics (the costly ones) to the first
    /// summary that covers them ([`MetricSeries::record_robots_pairs_later`]): for a run whose
    /// summary is expected to start at `time`. Summaries come out the same either way.
    pub fn leave_pairs_before(&mut self, time: f64) {
        self.pairs_from = time;
    }

    /// Records one snapshot of robots, as [`MetricSeries::record_robots`] does.
    pub fn record_robots(&self, sample: &StandOffSample, avoiding_robots: &[bool]) {
        let owned = OwnedSample {
            time: sample.time,
            positions: sample.positions.to_vec(),
            headings: sample.headings.to_vec(),
            avoiding: sample.avoiding.to_vec(),
            avoiding_robots: avoiding_robots.to_vec(),
            pairs_later: sample.time < self.pairs_from,
        };
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        match state.as_mut() {
            Some(State::Recording {
                batches,
                batch,
                batch_robots,
                ..
            }) => {
                *batch_robots += owned.positions.len().max(1);
                batch.push(owned);
                if *batch_robots >= BATCH_ROBOTS {
                    *batch_robots = 0;
                    // An error means the thread is gone (a panic, reported when the series is read).
                    let _ = batches.send(std::mem::take(batch));
                }
            }
            Some(State::Here(series)) => owned.record_into(series, false),
            None => {}
        }
    }

    /// Calls `read` with the series of every sample recorded so far (waiting for the thread to
    /// record them and ending it: later samples are recorded on the caller's thread). Samples
    /// still queued then leave their pairwise metrics (NaN in the series) to the summaries.
    ///
    /// # Panics
    /// If the thread panicked while recording (a bug in a metric), with its message.
    pub fn with_series<R>(&self, read: impl FnOnce(&mut MetricSeries) -> R) -> R {
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        if matches!(state.as_ref(), Some(State::Recording { .. }))
            && let Some(State::Recording {
                batches,
                batch,
                thread,
                ..
            }) = state.take()
        {
            self.hurry.store(true, Ordering::Relaxed);
            let _ = batches.send(batch);
            drop(batches);
            match thread.join() {
                Ok(series) => *state = Some(State::Here(Box::new(series))),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
        match state.as_mut() {
            Some(State::Here(series)) => read(series),
            _ => unreachable!("the series is here once the thread has ended"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ClusterConfig, Space, StandOffRule};

    #[test]
    fn the_series_on_a_thread_is_the_series_recorded_here() {
        let space = Space::Bounded {
            width: 9.0,
            height: 6.0,
        };
        let series = MetricSeries::new(
            space,
            0.055,
            ClusterConfig::robot(9f64.hypot(6.0)),
            StandOffRule::ROBOTS,
        );
        let mut here = series.clone();
        let mut thread = SeriesOnThread::new(series);
        // Samples before 2 s leave their pairwise metrics for the summaries below.
        thread.leave_pairs_before(2.0);
        for step in 0..300 {
            let t = step as f64 / 30.0;
            let positions: Vec<[f64; 2]> = (0..12)
                .map(|i| {
                    let i = i as f64;
                    [1.0 + 0.5 * i + 0.01 * t * i, 2.0 + (t + i).sin()]
                })
                .collect();
            let headings: Vec<f64> = (0..12).map(|i| 0.1 * i as f64 + 0.02 * t).collect();
            let avoiding: Vec<bool> = (0..12).map(|i| (step + i) % 7 == 0).collect();
            let sample = StandOffSample {
                time: t,
                positions: &positions,
                headings: &headings,
                avoiding: &avoiding,
            };
            here.record_robots(&sample, &avoiding);
            thread.record_robots(&sample, &avoiding);
            if step == 150 {
                // Read halfway: the rest is recorded on this thread.
                assert_eq!(thread.with_series(|s| s.len()), 151);
            }
        }
        let (a, b) = (
            here.summary_after(0),
            thread.with_series(|s| s.summary_after(0)),
        );
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
        assert_eq!(thread.with_series(|s| s.len()), 300);
    }
}
