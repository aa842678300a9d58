//! The recording's writer thread: the run hands it the logging of each message as a job, and it
//! runs them one after the other in the order given, so that encoding, compression and writing
//! overlap the simulation while the file's bytes stay those written on the run's own thread.

use std::sync::mpsc::{SyncSender, sync_channel};
use std::thread::JoinHandle;

/// One message's logging (or a chunk's closing), run on the writer thread.
pub(crate) type Job = Box<dyn FnOnce() + Send>;

/// Jobs that may wait for the writer thread: the run blocks beyond that, so that a slow disk
/// bounds the memory the queue takes (a rendered run's camera frames are the largest jobs).
const QUEUE_JOBS: usize = 1024;

/// A thread running the jobs it is sent, in order, until it is finished.
pub(crate) struct LogWorker {
    jobs: Option<SyncSender<Job>>,
    thread: Option<JoinHandle<()>>,
}

impl LogWorker {
    /// Starts the thread; `None` if the system refuses one (the caller then runs jobs itself).
    pub(crate) fn start() -> Option<Self> {
        let (jobs, queue) = sync_channel::<Job>(QUEUE_JOBS);
        let thread = std::thread::Builder::new()
            .name("vswarm-record".into())
            .spawn(move || {
                for job in queue {
                    job();
                }
            })
            .ok()?;
        Some(Self {
            jobs: Some(jobs),
            thread: Some(thread),
        })
    }

    /// Queues `job` after the jobs sent before it; runs it here if the thread has ended (it only
    /// ends early by a panic in a job, which `finish` then reports).
    pub(crate) fn submit(&self, job: Job) {
        if let Some(jobs) = &self.jobs
            && let Err(unsent) = jobs.send(job)
        {
            (unsent.0)();
        }
    }

    /// Runs every queued job and ends the thread; `Err` if a job panicked.
    pub(crate) fn finish(&mut self) -> Result<(), String> {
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
            worker.submit(Box::new(move || log.lock().unwrap().push(k)));
        }
        worker.finish().unwrap();
        assert_eq!(*log.lock().unwrap(), (0..5000).collect::<Vec<_>>());
    }

    #[test]
    fn a_panicking_job_is_reported_by_finish() {
        let mut worker = LogWorker::start().expect("a thread");
        worker.submit(Box::new(|| panic!("a job fails")));
        assert!(worker.finish().is_err());
    }
}
