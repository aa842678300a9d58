//! The recording's writer thread: the run hands it the logging of each message as a job, and it
//! runs them one after the other in the order given, so that encoding, compression and writing
//! overlap the simulation while the file's bytes stay those written on the run's own thread.
//!
//! Jobs cross in batches, so that waking the thread (a system call each time it waits) is paid
//! once per batch rather than once per message: a batch goes when it holds [`BATCH_JOBS`] jobs or
//! [`BATCH_BYTES`] of payload, when its first job has waited [`BATCH_WAIT`] (so that a live view at
//! real time lags by no more), and whenever the caller asks ([`LogWorker::send_pending`], at every
//! chunk close).

use std::sync::Mutex;
use std::sync::mpsc::{SyncSender, sync_channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// One message's logging (or a chunk's closing), run on the writer thread.
pub(crate) type Job = Box<dyn FnOnce() + Send>;

/// Jobs gathered before they cross to the thread. Ten recorded robots submit about 300 jobs a
/// simulated second, so that a batch mostly goes at the chunk close; with 64 a batch, waking the
/// thread took 2.4 % of the run's thread.
const BATCH_JOBS: usize = 1024;

/// Payload (as the submitter counts it: camera frames) after which a batch goes however few jobs
/// it holds, so that the queue's [`QUEUE_BATCHES`] bound the memory waiting in it to about 16 MiB.
const BATCH_BYTES: usize = 1 << 20;

/// The longest a job waits to be sent with its batch.
const BATCH_WAIT: Duration = Duration::from_millis(20);

/// Batches that may wait for the writer thread: the run blocks beyond that, so that a slow disk
/// bounds the memory the queue takes (a rendered run's camera frames are the largest jobs).
const QUEUE_BATCHES: usize = 16;

/// Jobs not sent yet, the payload they carry and when the first of them came.
#[derive(Default)]
struct Pending {
    jobs: Vec<Job>,
    bytes: usize,
    since: Option<Instant>,
}

/// A thread running the jobs it is sent, in order, until it is finished.
pub(crate) struct LogWorker {
    jobs: Option<SyncSender<Vec<Job>>>,
    pending: Mutex<Pending>,
    thread: Option<JoinHandle<()>>,
}

impl LogWorker {
    /// Starts the thread; `None` if the system refuses one (the caller then runs jobs itself).
    pub(crate) fn start() -> Option<Self> {
        let (jobs, queue) = sync_channel::<Vec<Job>>(QUEUE_BATCHES);
        let thread = std::thread::Builder::new()
            .name("vswarm-record".into())
            .spawn(move || {
                for job in queue.into_iter().flatten() {
                    job();
                }
            })
            .ok()?;
        Some(Self {
            jobs: Some(jobs),
            pending: Mutex::new(Pending::default()),
            thread: Some(thread),
        })
    }

    /// Queues `job`, which holds `bytes` of payload, after the jobs submitted before it; runs it
    /// here if the thread has ended (it only ends early by a panic in a job, which `finish` then
    /// reports).
    pub(crate) fn submit(&self, job: Job, bytes: usize) {
        let mut pending = self.pending.lock().unwrap_or_else(|e| e.into_inner());
        pending.jobs.push(job);
        pending.bytes += bytes;
        let since = *pending.since.get_or_insert_with(Instant::now);
        if pending.jobs.len() >= BATCH_JOBS
            || pending.bytes >= BATCH_BYTES
            || since.elapsed() >= BATCH_WAIT
        {
            self.send(&mut pending);
        }
    }

    /// Sends the jobs gathered so far to the thread now.
    pub(crate) fn send_pending(&self) {
        let mut pending = self.pending.lock().unwrap_or_else(|e| e.into_inner());
        self.send(&mut pending);
    }

    fn send(&self, pending: &mut Pending) {
        pending.since = None;
        pending.bytes = 0;
        if pending.jobs.is_empty() {
            return;
        }
        let batch = std::mem::take(&mut pending.jobs);
        match &self.jobs {
            Some(jobs) => {
                if let Err(unsent) = jobs.send(batch) {
                    unsent.0.into_iter().for_each(|job| job());
                }
            }
            None => batch.into_iter().for_each(|job| job()),
        }
    }

    /// Runs every queued job and ends the thread; `Err` if a job panicked.
    pub(crate) fn finish(&mut self) -> Result<(), String> {
        self.send_pending();
        self.jobs.take();
        match self.thread.take().map(JoinHandle::join) {
            Some(Err(_)) => Err("the recording's writer thread failed".into()),
            _ => Ok(()),
        }
    }
}

impl Drop for LogWorker {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    #[test]
    fn jobs_run_in_the_order_sent_and_all_before_finish_returns() {
        let log = Arc::new(Mutex::new(Vec::new()));
        let mut worker = LogWorker::start().expect("a thread");
        for k in 0..5000 {
            let log = log.clone();
            worker.submit(Box::new(move || log.lock().unwrap().push(k)), 0);
        }
        worker.finish().unwrap();
        assert_eq!(*log.lock().unwrap(), (0..5000).collect::<Vec<_>>());
    }

    /// Whether `done` turns true within a few seconds.
    fn soon(done: &Arc<Mutex<bool>>) -> bool {
        for _ in 0..500 {
            if *done.lock().unwrap() {
                return true;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        false
    }

    #[test]
    fn a_job_reaches_the_thread_when_asked_and_after_waiting_without_finish() {
        let worker = LogWorker::start().expect("a thread");
        // Asked: what a chunk close does, so that a killed run's file holds every closed chunk.
        let asked = Arc::new(Mutex::new(false));
        let flag = asked.clone();
        worker.submit(Box::new(move || *flag.lock().unwrap() = true), 0);
        std::thread::sleep(Duration::from_millis(50));
        assert!(!*asked.lock().unwrap(), "a lone job waits for its batch");
        worker.send_pending();
        assert!(soon(&asked), "a sent batch runs");
        // Waited: the next job after BATCH_WAIT takes the batch along.
        let waited = Arc::new(Mutex::new(false));
        let flag = waited.clone();
        worker.submit(Box::new(move || *flag.lock().unwrap() = true), 0);
        std::thread::sleep(BATCH_WAIT * 2);
        worker.submit(Box::new(|| {}), 0);
        assert!(soon(&waited), "a batch whose first job waited is sent");
    }

    #[test]
    fn a_batch_goes_when_its_jobs_or_its_payload_reach_the_bound() {
        let worker = LogWorker::start().expect("a thread");
        let flag_job = |flag: &Arc<Mutex<bool>>| -> Job {
            let flag = flag.clone();
            Box::new(move || *flag.lock().unwrap() = true)
        };
        let heavy = Arc::new(Mutex::new(false));
        worker.submit(flag_job(&heavy), BATCH_BYTES / 2);
        std::thread::sleep(Duration::from_millis(5));
        assert!(!*heavy.lock().unwrap(), "half the payload bound waits");
        worker.submit(Box::new(|| {}), BATCH_BYTES / 2);
        assert!(soon(&heavy), "a batch holding the payload bound is sent");
        let many = Arc::new(Mutex::new(false));
        worker.submit(flag_job(&many), 0);
        for _ in 2..BATCH_JOBS {
            worker.submit(Box::new(|| {}), 0);
        }
        std::thread::sleep(Duration::from_millis(5));
        assert!(!*many.lock().unwrap(), "a batch one job short waits");
        worker.submit(Box::new(|| {}), 0);
        assert!(soon(&many), "a full batch is sent");
    }

    #[test]
    fn a_panicking_job_is_reported_by_finish() {
        let mut worker = LogWorker::start().expect("a thread");
        worker.submit(Box::new(|| panic!("a job fails")), 0);
        assert!(worker.finish().is_err());
    }
}
