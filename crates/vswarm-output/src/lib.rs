//! Output files others can rely on.
//!
//! - [`AtomicFile`]: a file that appears only when complete (a table, a report, a label file).
//! - [`PartialFile`]: a long recording, written in the open as `OUT.partial` so that a killed run
//!   leaves what it wrote where its user can see and recover it, renamed to `OUT` when complete.
//! - [`Table`]: named columns written whole as CSV or Parquet.
//! - [`OutputLock`]: one writer per output directory; a second is refused, naming the holder, and a
//!   lock left by a process that is gone is taken over.
//!
//! Every file is created with mode 0666 less the umask, as `open(2)` would: under umask 022 a
//! colleague or a job under another user can read it.

mod atomic;
mod holder;
mod lock;
mod partial;
mod table;

pub use atomic::{AtomicFile, refuse_existing, write_atomically};
pub use lock::OutputLock;
pub use partial::{PartialFile, partial_path};
pub use table::{Column, Table, read_csv};

/// Mode asked for at creation; the kernel takes the umask off.
#[cfg(unix)]
const CREATE_MODE: u32 = 0o666;

/// Opens `path` for reading and writing, created (0666 less the umask) if missing, its contents
/// kept: for a file that is locked before anything is decided about what it holds.
fn open_to_lock(path: &std::path::Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true).write(true).create(true).truncate(false);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.mode(CREATE_MODE);
    }
    options.open(path)
}
