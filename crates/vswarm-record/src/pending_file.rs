//! Output files that appear only when complete: written to a temporary file beside the target and
//! renamed into place at the end. Dropped unfinished, they leave nothing behind.

use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

/// A file under construction at `path`.
#[derive(Debug)]
pub struct PendingFile {
    path: PathBuf,
    writer: BufWriter<NamedTempFile>,
}

impl PendingFile {
    /// Checks that `path` can be written and opens its temporary sibling; the error says why not,
    /// naming the path.
    pub fn create(path: &Path) -> Result<Self, String> {
        let parent = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !parent.is_dir() {
            return Err(format!(
                "output {}: directory {} does not exist",
                path.display(),
                parent.display()
            ));
        }
        if path.is_dir() {
            return Err(format!(
                "output {} is a directory, expected a file path",
                path.display()
            ));
        }
        let file = tempfile::Builder::new()
            .prefix(".vswarm-partial-")
            .tempfile_in(&parent)
            .map_err(|e| format!("output {}: cannot write: {e}", path.display()))?;
        Ok(Self {
            path: path.to_path_buf(),
            writer: BufWriter::new(file),
        })
    }

    /// Flushes, renames the file into place with the usual permissions, and returns its path.
    pub fn finish(self) -> Result<PathBuf, String> {
        let path = self.path;
        let fail = |e: io::Error| format!("writing {}: {e}", path.display());
        let file = self.writer.into_inner().map_err(|e| fail(e.into_error()))?;
        file.as_file().sync_all().map_err(fail)?;
        let file = file.persist(&path).map_err(|e| fail(e.error))?;
        set_readable(&file).map_err(fail)?;
        Ok(path)
    }
}

impl Write for PendingFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }
}

impl Seek for PendingFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.writer.seek(pos)
    }
}

/// Temporary files are created private; a finished output gets the usual permissions.
#[cfg(unix)]
fn set_readable(file: &std::fs::File) -> io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    file.set_permissions(std::fs::Permissions::from_mode(0o644))
}

#[cfg(not(unix))]
fn set_readable(_file: &std::fs::File) -> io::Result<()> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn appears_only_when_finished() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        let mut f = PendingFile::create(&target).unwrap();
        f.write_all(b"hello").unwrap();
        assert!(!target.exists());
        assert_eq!(f.finish().unwrap(), target);
        assert_eq!(std::fs::read(&target).unwrap(), b"hello");
        let dropped = PendingFile::create(&dir.path().join("dropped.txt")).unwrap();
        drop(dropped);
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out.txt")]);
        assert!(
            PendingFile::create(&dir.path().join("no/such/dir/x"))
                .unwrap_err()
                .contains("does not exist")
        );
    }
}
