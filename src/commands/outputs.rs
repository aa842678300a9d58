//! One writer per output directory, for the commands that write into one.

use std::path::Path;

use vswarm_output::OutputLock;

use crate::error::CliError;

/// Locks `dir` for this process until the lock is dropped: a directory another live process
/// is writing is refused (exit 2, naming it); a lock left by a killed one is taken over, with a
/// note on stderr.
pub fn lock_output(dir: &Path) -> Result<OutputLock, CliError> {
    let (lock, note) =
        OutputLock::acquire(dir, &OutputLock::this_process()).map_err(CliError::bad_input)?;
    if let Some(note) = note {
        eprintln!("note: {note}");
    }
    Ok(lock)
}
