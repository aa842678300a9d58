//! The runtimes' own log lines, caught. `libLiteRt.so` writes INFO and WARNING lines to stderr at
//! every environment, model and compilation (and exports no function to set its logger), and
//! TensorFlow Lite writes an ERROR line for a file it cannot read: they would bury the twin's
//! output and turn a one-line error into many. While a runtime loads or unloads a model, stderr
//! goes to a temporary file; the ERROR lines are handed back to be folded into the caller's error,
//! and any other program output caught meanwhile is written on.

use std::cell::Cell;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};
use std::os::fd::AsRawFd;
use std::sync::Mutex;

/// The prefixes of the runtimes' log lines.
const LITERT_LEVELS: [&str; 4] = ["VERBOSE: ", "INFO: ", "WARNING: ", "ERROR: "];

/// Runs `f` with stderr caught; returns its result and LiteRT's error lines (their text only).
/// Nested calls (a half-loaded engine dropped inside its own load) run inside the outer one.
pub(crate) fn quietly<T>(f: impl FnOnce() -> T) -> (T, Vec<String>) {
    thread_local!(static INSIDE: Cell<bool> = const { Cell::new(false) });
    if INSIDE.get() {
        return (f(), Vec::new());
    }
    // One redirection at a time: stderr is the process's, not the thread's.
    static STDERR: Mutex<()> = Mutex::new(());
    let _one_at_a_time = STDERR.lock().unwrap_or_else(|e| e.into_inner());
    let Some(mut caught) = Redirect::start() else {
        return (f(), Vec::new());
    };
    INSIDE.set(true);
    let result = f();
    INSIDE.set(false);
    let text = caught.finish();
    let mut errors = Vec::new();
    let mut others = String::new();
    for line in text.lines() {
        if let Some(error) = line.strip_prefix("ERROR: ") {
            // "[file.cc:123] message" -> "message"
            let message = error.split_once("] ").map_or(error, |(_, m)| m);
            errors.push(message.to_string());
        } else if !LITERT_LEVELS.iter().any(|p| line.starts_with(p)) {
            others.push_str(line);
            others.push('\n');
        }
    }
    if !others.is_empty() {
        let _ = std::io::stderr().write_all(others.as_bytes());
    }
    (result, errors)
}

/// Stderr pointed at a temporary file until `finish`.
struct Redirect {
    saved: libc::c_int,
    file: File,
}

impl Redirect {
    fn start() -> Option<Self> {
        let file = tempfile::tempfile().ok()?;
        let _ = std::io::stderr().flush();
        // SAFETY: plain descriptor calls on descriptors this process owns: 2 (stderr), the copy
        // `dup` returns, and the open temporary file.
        let saved = unsafe { libc::dup(2) };
        if saved < 0 {
            return None;
        }
        // SAFETY: as above.
        if unsafe { libc::dup2(file.as_raw_fd(), 2) } < 0 {
            // SAFETY: `saved` is ours and no longer needed.
            unsafe { libc::close(saved) };
            return None;
        }
        Some(Self { saved, file })
    }

    /// Puts stderr back and returns what was written meanwhile.
    fn finish(&mut self) -> String {
        self.restore();
        let mut text = String::new();
        let _ = self.file.seek(SeekFrom::Start(0));
        let _ = self.file.read_to_string(&mut text);
        text
    }

    fn restore(&mut self) {
        if self.saved >= 0 {
            // SAFETY: `saved` is the original stderr, duplicated in `start`; put back once,
            // then closed.
            unsafe {
                libc::dup2(self.saved, 2);
                libc::close(self.saved);
            }
            self.saved = -1;
        }
    }
}

impl Drop for Redirect {
    /// Stderr comes back even when the caught code panics.
    fn drop(&mut self) {
        self.restore();
    }
}
