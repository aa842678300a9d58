//! Long outputs written in the open: `OUT.partial` beside `OUT`, locked while written, renamed to
//! `OUT` when complete. A run that is killed leaves `OUT.partial` for its user to see and recover.

use std::ffi::OsString;
use std::fs::{File, TryLockError};
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::atomic::{existing_parent, refuse_existing};
use crate::holder::held_by;

/// `OUT.partial`: where `OUT` is written until it is complete.
pub fn partial_path(out: &Path) -> PathBuf {
    let mut name: OsString = out.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

/// A file being written at `OUT.partial`, renamed to `OUT` by [`finish`](Self::finish). Dropped
/// unfinished, it stays where it is (what it holds may be worth recovering); use
/// [`discard`](Self::discard) for one that holds nothing of value.
#[derive(Debug)]
pub struct PartialFile {
    out: PathBuf,
    partial: PathBuf,
    writer: BufWriter<File>,
}

impl PartialFile {
    /// Opens `OUT.partial` for writing. Refused, with the reason: when `OUT` exists or
    /// `OUT.partial` holds a killed run's output (unless `replace`), and always when another
    /// process is writing `OUT.partial`.
    pub fn create(out: &Path, replace: bool) -> Result<Self, String> {
        existing_parent(out)?;
        let partial = partial_path(out);
        if !replace {
            refuse_existing(out)?;
        }
        let fail = |e: io::Error| format!("output {}: cannot write: {e}", partial.display());
        let file = crate::open_to_lock(&partial).map_err(fail)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let pid = held_by(&file);
                return Err(format!(
                    "output {}: {} is being written by another process{pid}; wait for it to end \
                     or choose another path",
                    out.display(),
                    partial.display()
                ));
            }
            Err(TryLockError::Error(e)) => return Err(fail(e)),
        }
        let left = file.metadata().map_err(fail)?.len();
        if left > 0 && !replace {
            return Err(format!(
                "output {}: {} holds {left} bytes left by a run that did not finish; recover \
                 them with `vswarm-twin recover {} --out FIXED.mcap`, or pass --force to \
                 replace them",
                out.display(),
                partial.display(),
                partial.display()
            ));
        }
        file.set_len(0).map_err(fail)?;
        Ok(Self {
            out: out.to_path_buf(),
            partial,
            writer: BufWriter::new(file),
        })
    }

    /// Where the file is being written.
    pub fn partial(&self) -> &Path {
        &self.partial
    }

    /// Where the file goes when finished.
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// Flushes, syncs and renames `OUT.partial` to `OUT`; returns `OUT`.
    pub fn finish(self) -> Result<PathBuf, String> {
        let Self {
            out,
            partial,
            writer,
        } = self;
        let fail = |e: io::Error| format!("writing {}: {e}", partial.display());
        let file = writer.into_inner().map_err(|e| fail(e.into_error()))?;
        file.sync_all().map_err(fail)?;
        std::fs::rename(&partial, &out)
            .map_err(|e| format!("renaming {} to {}: {e}", partial.display(), out.display()))?;
        Ok(out)
    }

    /// Removes `OUT.partial`: for a file abandoned before it held anything of value.
    pub fn discard(self) {
        let _ = std::fs::remove_file(&self.partial);
    }
}

impl Write for PartialFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }
}

impl Seek for PartialFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.writer.seek(pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_in_the_open_and_renamed_when_finished() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run.mcap");
        let mut file = PartialFile::create(&out, false).unwrap();
        file.write_all(b"abc").unwrap();
        file.flush().unwrap();
        let partial = dir.path().join("run.mcap.partial");
        assert_eq!(file.partial(), partial);
        assert_eq!(std::fs::read(&partial).unwrap(), b"abc");
        let busy = PartialFile::create(&out, true).unwrap_err();
        assert!(busy.contains("being written by another process"), "{busy}");
        assert_eq!(file.finish().unwrap(), out);
        assert!(!partial.exists());
        assert_eq!(std::fs::read(&out).unwrap(), b"abc");

        let exists = PartialFile::create(&out, false).unwrap_err();
        assert!(exists.contains("already exists"), "{exists}");
        let mut replaced = PartialFile::create(&out, true).unwrap();
        replaced.write_all(b"killed").unwrap();
        replaced.flush().unwrap();
        drop(replaced);
        assert_eq!(std::fs::read(&partial).unwrap(), b"killed");

        std::fs::remove_file(&out).unwrap();
        let left = PartialFile::create(&out, false).unwrap_err();
        assert!(
            left.contains("6 bytes left") && left.contains("recover"),
            "{left}"
        );
        let fresh = PartialFile::create(&out, true).unwrap();
        assert_eq!(std::fs::metadata(&partial).unwrap().len(), 0);
        fresh.discard();
        assert!(!partial.exists());
    }
}
