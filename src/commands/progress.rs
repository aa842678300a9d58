//! The commands' progress bars and stop flags, one of each for every command.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressStyle};

/// A bar of `len` steps drawn as `{bar:40}` followed by `after` (indicatif's template keys, such
/// as `{pos}/{len} runs, eta {eta}`).
pub fn progress_bar(len: u64, after: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template(&format!("{{bar:40}} {after}")) {
        bar.set_style(style);
    }
    bar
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
