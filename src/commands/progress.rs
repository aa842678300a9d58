//! The commands' progress bars and stop flags, one of each for every command.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A bar of `len` steps drawn as `{bar:40}` followed by `after` (indicatif's template keys, such
/// as `{pos}/{len} runs, eta {eta}`).
pub fn progress_bar(len: u64, after: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template(&format!("{{bar:40}} {after}")) {
        bar.set_style(style);
    }
    bar
}

/// A progress bar that appears only once its job has run for a while, and only where stderr is
/// a terminal: a short run prints nothing, a long one its share done and the time left.
pub struct LateProgressBar {
    bar: ProgressBar,
    started: Instant,
    delay: Duration,
    shown: bool,
}

impl LateProgressBar {
    /// A bar like [`progress_bar`]'s, drawn from `delay` after now on.
    pub fn new(len: u64, after: &str, delay: Duration) -> Self {
        let bar = progress_bar(len, after);
        bar.set_draw_target(ProgressDrawTarget::hidden());
        LateProgressBar {
            bar,
            started: Instant::now(),
            delay,
            shown: false,
        }
    }

    /// Moves the bar to `position` with `message` (its `{msg}`), showing it once the delay has
    /// passed.
    pub fn set_position(&mut self, position: u64, message: String) {
        if !self.shown && self.started.elapsed() >= self.delay {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown = true;
        }
        self.bar.set_message(message);
        self.bar.set_position(position);
    }

    /// Removes the bar.
    pub fn finish_and_clear(&self) {
        self.bar.finish_and_clear();
    }
}

/// A flag raised by Ctrl-C, SIGTERM or SIGHUP: the command stops at the next point where its
/// outputs are whole.
pub fn stop_on_signals() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    // A second handler cannot be installed (tests run one command per process); ignore that.
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    stop
}
