//! Output files that appear only when complete: written to a temporary file beside the target and
//! renamed into place at the end.

use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use crate::error::CliError;

/// An output file under construction; dropped without [`finish`](Self::finish), it leaves nothing.
pub struct OutputFile {
    path: PathBuf,
    writer: BufWriter<NamedTempFile>,
}

impl OutputFile {
    /// Checks that `path` can be written and opens its temporary sibling.
    pub fn create(path: &Path) -> Result<Self, CliError> {
        let parent = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !parent.is_dir() {
            return Err(CliError::bad_input(format!(
                "output {}: directory {} does not exist",
                path.display(),
                parent.display()
            )));
        }
        if path.is_dir() {
            return Err(CliError::bad_input(format!(
                "output {} is a directory, expected a file path",
                path.display()
            )));
        }
        let file = tempfile::Builder::new()
            .prefix(".vswarm-partial-")
            .tempfile_in(&parent)
            .map_err(|e| {
                CliError::bad_input(format!("output {}: cannot write: {e}", path.display()))
            })?;
        Ok(Self {
            path: path.to_path_buf(),
            writer: BufWriter::new(file),
        })
    }

    /// Flushes and renames the file into place.
    pub fn finish(self) -> Result<(), CliError> {
        let path = self.path.clone();
        let fail = |e: io::Error| CliError::failed(format!("writing {}: {e}", path.display()));
        let file = self.writer.into_inner().map_err(|e| fail(e.into_error()))?;
        file.as_file().sync_all().map_err(fail)?;
        let file = file.persist(&path).map_err(|e| fail(e.error))?;
        set_readable(&file).map_err(fail)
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

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }
}
