//! Who holds the lock on a file: the kernel's table of locks, read on Linux.

use std::fs::File;

/// The process holding an `flock` on `file`, where the system says (Linux's `/proc/locks`).
fn lock_holder(file: &File) -> Option<u32> {
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::fs::MetadataExt;
        let meta = file.metadata().ok()?;
        let table = std::fs::read_to_string("/proc/locks").ok()?;
        holder_in_table(&table, device_numbers(meta.dev()), meta.ino()).or_else(|| {
            // Several locks on this inode number, none under this file's device (an overlay
            // file system lists locks under the underlying one): the holder is the one of them
            // that has this very file open.
            let mut holders = table
                .lines()
                .filter_map(granted_lock)
                .filter(|((_, _, ino), _)| *ino == meta.ino())
                .map(|(_, pid)| pid)
                .filter(|&pid| has_open(pid, meta.dev(), meta.ino()));
            match (holders.next(), holders.next()) {
                (Some(pid), None) => Some(pid),
                _ => None,
            }
        })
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

/// Whether process `pid` has the file `(dev, ino)` open (as far as this process may look).
#[cfg(target_os = "linux")]
fn has_open(pid: u32, dev: u64, ino: u64) -> bool {
    use std::os::unix::fs::MetadataExt;
    let Ok(fds) = std::fs::read_dir(format!("/proc/{pid}/fd")) else {
        return false;
    };
    fds.flatten()
        .any(|fd| std::fs::metadata(fd.path()).is_ok_and(|m| m.dev() == dev && m.ino() == ino))
}

/// Linux's major and minor device numbers of a `st_dev`.
#[cfg(target_os = "linux")]
fn device_numbers(dev: u64) -> (u64, u64) {
    let major = ((dev >> 8) & 0xfff) | ((dev >> 32) & !0xfff);
    let minor = (dev & 0xff) | ((dev >> 12) & !0xff);
    (major, minor)
}

/// The pid of the granted lock on `(major, minor, inode)` in a `/proc/locks` table; waiting
/// requests (`->`) are not holders. Where no line has the device (overlay file systems list the
/// lock under the underlying device), the one granted lock on that inode, if only one.
fn holder_in_table(table: &str, (major, minor): (u64, u64), inode: u64) -> Option<u32> {
    let granted: Vec<((u64, u64, u64), u32)> = table.lines().filter_map(granted_lock).collect();
    let exact = granted
        .iter()
        .find(|((ma, mi, ino), _)| (*ma, *mi, *ino) == (major, minor, inode));
    if let Some((_, pid)) = exact {
        return Some(*pid);
    }
    let mut on_inode = granted.iter().filter(|((_, _, ino), _)| *ino == inode);
    match (on_inode.next(), on_inode.next()) {
        (Some((_, pid)), None) => Some(*pid),
        _ => None,
    }
}

/// `((major, minor, inode), pid)` of one granted lock in a `/proc/locks` line.
fn granted_lock(line: &str) -> Option<((u64, u64, u64), u32)> {
    let fields: Vec<&str> = line.split_whitespace().collect();
    if fields.get(1) == Some(&"->") || fields.len() < 6 {
        return None;
    }
    let mut id = fields[5].split(':');
    let ma = u64::from_str_radix(id.next()?, 16).ok()?;
    let mi = u64::from_str_radix(id.next()?, 16).ok()?;
    let ino: u64 = id.next()?.parse().ok()?;
    Some(((ma, mi, ino), fields[4].parse().ok()?))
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
        assert_eq!(
            holder_in_table(table, (0, 0x30), 77),
            None,
            "two locks on inode 77"
        );
        assert_eq!(holder_in_table(table, (0, 0x30), 99), None);
        let overlay = "1: FLOCK  ADVISORY  WRITE 4242 00:2f:77 0 EOF\n";
        assert_eq!(holder_in_table(overlay, (0, 0x30), 77), Some(4242));
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_process_is_seen_to_have_its_open_files_open() {
        use std::os::unix::fs::MetadataExt;
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        let open = File::create(&a).unwrap();
        std::fs::write(&b, "closed").unwrap();
        let (meta_a, meta_b) = (open.metadata().unwrap(), std::fs::metadata(&b).unwrap());
        let pid = std::process::id();
        assert!(has_open(pid, meta_a.dev(), meta_a.ino()));
        assert!(!has_open(pid, meta_b.dev(), meta_b.ino()));
        assert!(
            !has_open(u32::MAX, meta_a.dev(), meta_a.ino()),
            "no such process"
        );
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn names_this_process_as_the_holder() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f");
        let held = File::create(&path).unwrap();
        held.try_lock().unwrap();
        let other = File::open(&path).unwrap();
        let pid = std::process::id();
        let table = std::fs::read_to_string("/proc/locks").unwrap_or_default();
        use std::os::unix::fs::MetadataExt;
        let inode = other.metadata().unwrap().ino();
        let listed = table
            .lines()
            .filter_map(granted_lock)
            .any(|((_, _, ino), p)| ino == inode && p == pid);
        if !listed {
            // Sandboxes (gVisor, some CI runners) keep no table of flocks: there the holder is
            // not named, which the messages allow for.
            eprintln!("skipped: this system's /proc/locks does not list this process's flock");
            assert_eq!(lock_holder(&other), None);
            return;
        }
        let again = std::fs::read_to_string("/proc/locks").unwrap_or_default();
        assert_eq!(
            lock_holder(&other),
            Some(pid),
            "inode {inode}, dev {:?}; /proc/locks before:\n{table}\nand after:\n{again}",
            device_numbers(other.metadata().unwrap().dev())
        );
    }
}
