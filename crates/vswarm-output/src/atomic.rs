//! Files that appear only when complete: written to a hidden sibling and renamed into place.

use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

/// A file under construction at `path`; dropped unfinished, it leaves nothing behind.
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    writer: BufWriter<NamedTempFile>,
}

/// The directory a file at `path` goes into, which must exist.
pub(crate) fn existing_parent(path: &Path) -> Result<PathBuf, String> {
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
    Ok(parent)
}

impl AtomicFile {
    /// Checks that `path` can be written and opens its hidden sibling; the error names the path.
    pub fn create(path: &Path) -> Result<Self, String> {
        let parent = existing_parent(path)?;
        let mut builder = tempfile::Builder::new();
        builder.prefix(".vswarm-partial-");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(crate::CREATE_MODE));
        }
        let file = builder
            .tempfile_in(&parent)
            .map_err(|e| format!("output {}: cannot write: {e}", path.display()))?;
        Ok(Self {
            path: path.to_path_buf(),
            writer: BufWriter::new(file),
        })
    }

    /// The path the file will have when finished.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes, syncs and renames the file into place, replacing what was there; returns its path.
    pub fn finish(self) -> Result<PathBuf, String> {
        let path = self.path;
        let fail = |e: io::Error| format!("writing {}: {e}", path.display());
        let file = self.writer.into_inner().map_err(|e| fail(e.into_error()))?;
        file.as_file().sync_all().map_err(fail)?;
        file.persist(&path).map_err(|e| fail(e.error))?;
        Ok(path)
    }
}

/// Refuses an output path that exists: the one message for outputs not replaced without
/// `--force`.
pub fn refuse_existing(path: &Path) -> Result<(), String> {
    if path.exists() {
        return Err(format!(
            "output {} already exists; choose another path or pass --force to replace it",
            path.display()
        ));
    }
    Ok(())
}

/// Writes `bytes` to `path` whole, or not at all.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(bytes)
        .map_err(|e| format!("writing {}: {e}", path.display()))?;
    file.finish().map(|_| ())
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }
}

impl Seek for AtomicFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.writer.seek(pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn appears_only_when_finished() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        let mut f = AtomicFile::create(&target).unwrap();
        f.write_all(b"hello").unwrap();
        assert!(!target.exists());
        assert_eq!(f.finish().unwrap(), target);
        assert_eq!(std::fs::read(&target).unwrap(), b"hello");
        drop(AtomicFile::create(&dir.path().join("dropped.txt")).unwrap());
        assert_eq!(names(dir.path()), ["out.txt"]);
        write_atomically(&target, b"again").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"again");
        let err = AtomicFile::create(&dir.path().join("no/such/dir/x")).unwrap_err();
        assert!(err.contains("does not exist"), "{err}");
        let err = AtomicFile::create(dir.path()).unwrap_err();
        assert!(err.contains("is a directory"), "{err}");
    }
}
