//! The runtimes' own log lines, caught. `libLiteRt.so` writes INFO and WARNING lines to stderr at
//! every environment, model and compilation (and exports no function to set its logger), its GPU
//! accelerator writes absl-style lines, and TensorFlow Lite writes an ERROR line for a file it
//! cannot read: they would bury the twin's output and turn a one-line error into many. While a
//! runtime loads or unloads a model (at start-up and at the end, when nothing else writes),
//! stderr goes to a temporary file; the error lines are handed back to be folded into the caller's
//! error, the rest is dropped.

use std::cell::Cell;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};
use std::os::fd::AsRawFd;
use std::sync::Mutex;

/// Runs `f` with stderr caught; returns its result and the runtime's error messages.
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
    (result, text.lines().filter_map(error_message).collect())
}

/// The message of an error line: TensorFlow Lite's and LiteRT's `ERROR: [file:line] message`, or
/// absl's `E0000 00:00:... thread file:line] message`.
fn error_message(line: &str) -> Option<String> {
    let rest = line.strip_prefix("ERROR: ").or_else(|| {
        let absl = line.strip_prefix('E')?;
        absl.starts_with(|c: char| c.is_ascii_digit())
            .then_some(absl)
    })?;
    let message = rest.split_once("] ").map_or(rest, |(_, m)| m).trim();
    (!message.is_empty()).then(|| message.to_string())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_lines_of_both_formats_give_their_message() {
        assert_eq!(
            error_message("ERROR: [model_load.cc:335] Signature has incorrect number of outputs"),
            Some("Signature has incorrect number of outputs".into())
        );
        assert_eq!(
            error_message("ERROR: The model is not a valid Flatbuffer buffer"),
            Some("The model is not a valid Flatbuffer buffer".into())
        );
        assert_eq!(
            error_message(
                "E0000 00:00:1797516860.028875   26029 delegate_webgpu.cc:233] Failed to \
                 initialize WebGPU environment: INTERNAL: No adapters found"
            )
            .as_deref(),
            Some("Failed to initialize WebGPU environment: INTERNAL: No adapters found")
        );
        for other in [
            "INFO: [environment.cc:30] Creating",
            "Error-free",
            "WARNING: x",
            "",
        ] {
            assert_eq!(error_message(other), None, "{other}");
        }
    }
}
