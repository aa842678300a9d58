//! Who holds the lock on a file: the kernel's table of locks, read on Linux.

use std::fs::File;

/// The process holding an `flock` on `file`, where the system says (Linux's `/proc/locks`).
fn lock_holder(file: &File) -> Option<u32> {
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::fs::MetadataExt;
        let meta = file.metadata().ok()?;
        let table = std::fs::read_to_string("/proc/locks").ok()?;
        holder_in_table(&table, device_numbers(meta.dev()), meta.ino())
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = file;
        None
    }
}

/// " (pid N)" naming the holder of the lock on `file`, or nothing where the system does not say.
pub(crate) fn held_by(file: &File) -> String {
    lock_holder(file)
        .map(|p| format!(" (pid {p})"))
        .unwrap_or_default()
}

/// Linux's major and minor device numbers of a `st_dev`.
#[cfg(target_os = "linux")]
fn device_numbers(dev: u64) -> (u64, u64) {
    let major = ((dev >> 8) & 0xfff) | ((dev >> 32) & !0xfff);
    let minor = (dev & 0xff) | ((dev >> 12) & !0xff);
    (major, minor)
}

/// The pid of the granted lock on `(major, minor, inode)` in a `/proc/locks` table; waiting
/// requests (`->`) are not holders.
fn holder_in_table(table: &str, (major, minor): (u64, u64), inode: u64) -> Option<u32> {
    table.lines().find_map(|line| {
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.get(1) == Some(&"->") || fields.len() < 6 {
            return None;
        }
        let mut id = fields[5].split(':');
        let ma = u64::from_str_radix(id.next()?, 16).ok()?;
        let mi = u64::from_str_radix(id.next()?, 16).ok()?;
        let ino: u64 = id.next()?.parse().ok()?;
        (ma == major && mi == minor && ino == inode).then(|| fields[4].parse().ok())?
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_holder_from_the_table() {
        let table = "1: FLOCK  ADVISORY  WRITE 4242 00:2f:77 0 EOF\n\
                     1: -> FLOCK  ADVISORY  WRITE 5151 00:2f:77 0 EOF\n\
                     2: POSIX  ADVISORY  WRITE 99 08:01:77 0 EOF\n";
        assert_eq!(holder_in_table(table, (0, 0x2f), 77), Some(4242));
        assert_eq!(holder_in_table(table, (8, 1), 77), Some(99));
        assert_eq!(holder_in_table(table, (0, 0x2f), 78), None);
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn names_this_process_as_the_holder() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f");
        let held = File::create(&path).unwrap();
        held.try_lock().unwrap();
        let other = File::open(&path).unwrap();
        assert_eq!(lock_holder(&other), Some(std::process::id()));
    }
}
