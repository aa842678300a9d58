//! Helpers shared by the command-line tests.

// Each test file uses only some of them.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The project's root, where its shipped files (studies, datasets, arenas) are.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the `vswarm-twin` binary with `args` in `dir`.
pub fn vswarm(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vswarm-twin"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

/// The one JSON object a successful command printed.
pub fn json(output: &Output) -> serde_json::Value {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("one JSON object")
}

/// Runs `prefix` + `args` in `dir` and checks that the command refused them: exit code 2, one
/// line on stderr containing `needle`, nothing on stdout, and no file ending in `extension` nor any
/// partial output left in `dir`.
pub fn assert_refused(prefix: &[&str], args: &[&str], needle: &str, dir: &Path, extension: &str) {
    let full: Vec<&str> = prefix.iter().chain(args).copied().collect();
    assert_refused_output(
        &vswarm(&full, dir),
        &format!("{args:?}"),
        needle,
        dir,
        extension,
    );
}

/// The last line of clap's messages for a command line it cannot parse.
pub const CLAP_FOOTER: &str = "For more information, try '--help'.";

/// Checks that `o` (of the command described by `what`, run in `dir`) is a refusal: exit code 2,
/// stderr containing `needle` on one line (or clap's own message, which names what is allowed and
/// ends with [`CLAP_FOOTER`]), nothing on stdout, and no file ending in `extension` nor any partial
/// output left in `dir`.
pub fn assert_refused_output(o: &Output, what: &str, needle: &str, dir: &Path, extension: &str) {
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{what}: {stderr}");
    let from_clap = stderr.starts_with("error: ") && stderr.trim_end().ends_with(CLAP_FOOTER);
    if !from_clap {
        assert_eq!(stderr.trim_end().lines().count(), 1, "{what}: {stderr}");
    }
    assert!(stderr.contains(needle), "{what}: {stderr}");
    assert!(o.stdout.is_empty(), "{what} printed output");
    let left: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| {
            n.ends_with(extension) || n.ends_with(".partial") || n.starts_with(".vswarm-partial")
        })
        .collect();
    assert!(left.is_empty(), "{what} left {left:?}");
}

/// Checks that a command succeeded, showing what it printed if not.
pub fn assert_ok(output: &Output) {
    assert!(
        output.status.success(),
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

/// `.json` files in `dir` (0 if it does not exist yet).
pub fn json_files(dir: &Path) -> usize {
    std::fs::read_dir(dir).map_or(0, |entries| {
        entries
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().ends_with(".json"))
            .count()
    })
}

/// Starts the `vswarm-twin` binary with `args` in `dir`, its output piped.
pub fn spawn(args: &[&str], dir: &Path) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_vswarm-twin"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts")
}

/// Sends signal `name` (INT, TERM, HUP, KILL) to process `pid`.
pub fn signal(pid: u32, name: &str) {
    let status = Command::new("kill")
        .args([&format!("-{name}"), &pid.to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success(), "kill -{name} {pid}");
}

/// Waits (polling every few milliseconds, for up to two minutes) until `condition` holds;
/// returns whether it did.
pub fn wait_until(mut condition: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    while !condition() {
        if start.elapsed() > Duration::from_secs(120) {
            return false;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    true
}

/// The size of the file at `path`, 0 if there is none.
pub fn file_size(path: &Path) -> u64 {
    std::fs::metadata(path).map_or(0, |m| m.len())
}

/// Starts the binary with `args` in `dir`, kills it (SIGKILL) as soon as `watched` holds
/// `at_least` `.json` files (or after two minutes), and returns how many it held then.
pub fn kill_once_written(args: &[&str], dir: &Path, watched: &Path, at_least: usize) -> usize {
    let mut child = Command::new(env!("CARGO_BIN_EXE_vswarm-twin"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary starts");
    let start = Instant::now();
    while json_files(watched) < at_least && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().expect("the child can be killed");
    child.wait().expect("the child is reaped");
    json_files(watched)
}

/// Whether the system's table of locks (`/proc/locks`) lists a lock held by `pid`: sandboxes
/// that keep none cannot name a lock's holder, and the CLI then leaves the pid out.
pub fn lock_table_lists(pid: u32) -> bool {
    std::fs::read_to_string("/proc/locks")
        .unwrap_or_default()
        .lines()
        .any(|l| l.split_whitespace().nth(4) == Some(pid.to_string().as_str()))
}

/// Python with the independent readers `modules` (comma-separated), or `None` with a skip
/// message; under CI (`CI=true`) their absence is a failure.
pub fn python_with(modules: &str) -> Option<()> {
    let probe = Command::new("python3")
        .args(["-c", &format!("import {modules}")])
        .output();
    if probe.is_ok_and(|o| o.status.success()) {
        return Some(());
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "CI must have the Python packages {modules} (.ci/run installs them)"
    );
    eprintln!("skipped: Python packages {modules} are not installed");
    None
}

/// Runs `program` with `args` in `dir` for at most `limit`, then kills it: the output of a
/// command that should have refused its input at once and did not.
pub fn run_for_at_most(program: &str, args: &[&str], dir: &Path, limit: Duration) -> Output {
    let mut child = Command::new(program)
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() && start.elapsed() < limit {
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = child.kill();
    child.wait_with_output().unwrap()
}
