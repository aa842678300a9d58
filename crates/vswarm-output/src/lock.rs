//! One writer per output directory: an `flock`ed lock file naming its holder.

use std::fs::{File, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::holder::held_by;

/// Name of the lock file inside a locked directory.
const LOCK_FILE: &str = "vswarm-twin.lock";

/// Held while a command writes into a directory; released (and its file removed) when dropped.
/// The kernel releases it too when the process dies, so a lock is never stuck.
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
    file: File,
}

/// Whether `file` is still the file at `path` (a releasing holder removes it before unlocking).
fn is_still_at(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (file, path);
        true
    }
}

/// The first line of a lock file's text, or a placeholder.
fn described(text: &str) -> String {
    let line = text.lines().next().unwrap_or("").trim();
    if line.is_empty() {
        "an unnamed process".to_string()
    } else {
        line.to_string()
    }
}

impl OutputLock {
    /// Locks `dir` for `holder` (a line saying who: pid and command). Returns the lock and, when a
    /// lock left by a process that is gone was taken over, a note saying so. A directory locked
    /// by a live process is refused, naming it.
    pub fn acquire(dir: &Path, holder: &str) -> Result<(Self, Option<String>), String> {
        let path = dir.join(LOCK_FILE);
        let fail = |e: std::io::Error| format!("output {}: cannot lock: {e}", dir.display());
        loop {
            let mut file = crate::open_to_lock(&path).map_err(fail)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    let mut text = String::new();
                    let _ = file.read_to_string(&mut text);
                    let pid = held_by(&file);
                    return Err(format!(
                        "output {} is being written by another process{pid}: {}; wait for it to \
                         end or choose another output (lock file {})",
                        dir.display(),
                        described(&text),
                        path.display()
                    ));
                }
                Err(TryLockError::Error(e)) => return Err(fail(e)),
            }
            if !is_still_at(&file, &path) {
                continue;
            }
            let mut previous = String::new();
            file.read_to_string(&mut previous).map_err(fail)?;
            let note = (!previous.trim().is_empty()).then(|| {
                format!(
                    "took over the lock {} left by {}, which is no longer running",
                    path.display(),
                    described(&previous)
                )
            });
            file.set_len(0).map_err(fail)?;
            file.rewind().map_err(fail)?;
            writeln!(file, "{holder}").map_err(fail)?;
            file.sync_data().map_err(fail)?;
            return Ok((Self { path, file }, note));
        }
    }

    /// A holder line for this process: its pid and command line.
    pub fn this_process() -> String {
        let command: Vec<String> = std::env::args().collect();
        format!("pid {}: {}", std::process::id(), command.join(" "))
    }

    /// The lock file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_holder_at_a_time_and_stale_locks_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let (first, note) = OutputLock::acquire(dir.path(), "pid 1: first").unwrap();
        assert_eq!(note, None);
        let refused = OutputLock::acquire(dir.path(), "pid 2: second").unwrap_err();
        assert!(refused.contains("pid 1: first"), "{refused}");
        assert!(
            refused.contains(&format!("pid {}", std::process::id())),
            "{refused}"
        );
        drop(first);
        assert!(!dir.path().join(LOCK_FILE).exists());

        std::fs::write(dir.path().join(LOCK_FILE), "pid 77: killed\n").unwrap();
        let (second, note) = OutputLock::acquire(dir.path(), "pid 2: second").unwrap();
        let note = note.expect("a stale lock is noted");
        assert!(note.contains("pid 77: killed"), "{note}");
        assert_eq!(
            std::fs::read_to_string(second.path()).unwrap(),
            "pid 2: second\n"
        );
    }

    #[test]
    fn an_empty_lock_left_by_a_holder_killed_while_taking_it_is_taken_without_a_note() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(LOCK_FILE), "").unwrap();
        let (lock, note) = OutputLock::acquire(dir.path(), "pid 3: third").unwrap();
        assert_eq!(note, None);
        assert_eq!(
            std::fs::read_to_string(lock.path()).unwrap(),
            "pid 3: third\n"
        );
    }
}
