//! Nothing lost: a run killed outright (SIGKILL, out of memory, power) leaves `OUT.partial`, which
//! `recover` makes whole and `analyze` reads with a warning; SIGTERM finishes a recording the
//! official reader reads; no output is silently replaced or written by two processes at once.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{file_size, json, lock_table_lists, signal, spawn, vswarm, wait_until};

/// Python with the official `mcap` package, or `None` with the reason said (a failure under CI).
fn python_mcap() -> Option<()> {
    let probe = Command::new("python3")
        .args(["-c", "import mcap.stream_reader, mcap.reader"])
        .output();
    if probe.is_ok_and(|o| o.status.success()) {
        return Some(());
    }
    assert!(
        std::env::var("CI").is_err(),
        "CI must have the Python `mcap` package (pip install mcap)"
    );
    eprintln!("skipped the official reader's part: pip install mcap");
    None
}

/// Messages the official Python stream reader reads from `file` before it stops, and whether it
/// stopped early.
fn official_stream_count(file: &Path) -> (u64, bool) {
    let script = r#"
import sys
from mcap.stream_reader import StreamReader
from mcap.records import Message
n, cut = 0, False
try:
    with open(sys.argv[1], "rb") as f:
        for record in StreamReader(f).records:
            if isinstance(record, Message):
                n += 1
except Exception:
    cut = True
print(n, int(cut))
"#;
    let o = python(script, file);
    let text = String::from_utf8_lossy(&o.stdout);
    let mut fields = text.split_whitespace();
    let n = fields.next().unwrap().parse().unwrap();
    (n, fields.next() == Some("1"))
}

/// Messages counted by the official indexed reader from the summary, which a whole file has.
fn official_summary_count(file: &Path) -> u64 {
    let script = r#"
import sys
from mcap.reader import make_reader
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f)
    summary = reader.get_summary()
    n = sum(1 for _ in reader.iter_messages())
    assert n == summary.statistics.message_count, (n, summary.statistics.message_count)
print(n)
"#;
    String::from_utf8_lossy(&python(script, file).stdout)
        .trim()
        .parse()
        .unwrap()
}

fn python(script: &str, file: &Path) -> Output {
    let o = Command::new("python3")
        .args(["-c", script, file.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// SIGTERM (Slurm at the end of a job's time) into an hour-long run: exit 0, `interrupted` in
/// the report, and a whole recording the official reader reads through its summary.
#[test]
fn sigterm_finishes_a_recording_the_official_reader_reads() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let child = spawn(
        &["run", "--duration", "3600", "--json", "--out", "t.mcap"],
        d,
    );
    assert!(wait_until(|| file_size(&d.join("t.mcap.partial")) > 0));
    signal(child.id(), "TERM");
    let out = child.wait_with_output().unwrap();
    let report = json(&out);
    assert_eq!(report["interrupted"], true);
    assert!(d.join("t.mcap").exists() && !d.join("t.mcap.partial").exists());
    let analyzed = json(&vswarm(&["analyze", "t.mcap", "--json"], d));
    assert!(analyzed.get("partial_until_s").is_none());
    if python_mcap().is_some() {
        assert!(official_summary_count(&d.join("t.mcap")) > 0);
    }
}

/// SIGKILL: `OUT.partial` stays, a new run will not overwrite it, `recover` rewrites it whole
/// with what the official stream reader gets from it, and `analyze` reads it with a warning.
#[test]
fn sigkill_leaves_a_partial_recording_that_recover_and_analyze_read() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let partial = d.join("t.mcap.partial");
    let mut child = spawn(&["run", "--duration", "3600", "--out", "t.mcap"], d);
    // Several chunks: one closes every simulated second.
    assert!(wait_until(|| file_size(&partial) > 400_000));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(partial.exists() && !d.join("t.mcap").exists());

    let again = vswarm(&["run", "--duration", "2", "--out", "t.mcap"], d);
    let err = String::from_utf8_lossy(&again.stderr);
    assert_eq!(again.status.code(), Some(2), "{err}");
    assert!(
        err.contains("left by a run that did not finish") && err.contains("recover"),
        "{err}"
    );

    let o = vswarm(&["recover", "t.mcap.partial", "--out", "fixed.mcap"], d);
    common::assert_ok(&o);
    let said = String::from_utf8_lossy(&o.stdout);
    let recovered: u64 = said
        .strip_prefix("recovered ")
        .and_then(|s| s.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{said}"));
    // The kill lands between records or inside one, as it happens: both are read.
    assert!(
        said.contains("up to t = ")
            && (said.contains("cut off") || said.contains("the file ends there")),
        "{said}"
    );
    // A record cut in the middle, made sure of by cutting the file short.
    let bytes = std::fs::read(&partial).unwrap();
    std::fs::write(d.join("cut.mcap.partial"), &bytes[..bytes.len() - 100]).unwrap();
    let o = vswarm(
        &["recover", "cut.mcap.partial", "--out", "cut_fixed.mcap"],
        d,
    );
    common::assert_ok(&o);
    let said_cut = String::from_utf8_lossy(&o.stdout);
    assert!(
        said_cut.contains("up to t = ") && said_cut.contains("cut off"),
        "{said_cut}"
    );
    let refused = vswarm(&["recover", "t.mcap.partial", "--out", "fixed.mcap"], d);
    assert_eq!(refused.status.code(), Some(2));

    let fixed = json(&vswarm(&["analyze", "fixed.mcap", "--json"], d));
    let read = vswarm(&["analyze", "t.mcap.partial", "--json"], d);
    let warning = String::from_utf8_lossy(&read.stderr);
    assert!(
        warning.contains("warning: t.mcap.partial is a partial recording")
            && warning.contains("read up to t = "),
        "{warning}"
    );
    let partial_report = json(&read);
    assert!(partial_report["steps"].as_u64().unwrap() > 100);
    assert!(partial_report["partial_until_s"].as_f64().unwrap() > 1.0);
    assert_eq!(partial_report["polarization"], fixed["polarization"]);
    assert_eq!(partial_report["steps"], fixed["steps"]);

    if python_mcap().is_some() {
        let (streamed, cut) = official_stream_count(&partial);
        assert!(cut, "the partial file ends in a cut-off chunk");
        let whole = official_summary_count(&d.join("fixed.mcap"));
        assert_eq!(whole, recovered);
        assert!(
            whole as f64 >= 0.99 * streamed as f64,
            "recovered {whole} of the {streamed} messages the stream reader gets"
        );
    }
}

/// A finished recording is not replaced without `--force`; a recording being written is not
/// written by a second run even with it, and the refusal names the writer.
#[test]
fn recordings_are_not_replaced_silently_nor_written_twice() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    common::assert_ok(&vswarm(&["run", "--duration", "2", "--robots", "2"], d));
    let first = std::fs::read(d.join("run.mcap")).unwrap();
    let o = vswarm(&["run", "--duration", "3", "--robots", "2"], d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("run.mcap already exists") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(std::fs::read(d.join("run.mcap")).unwrap(), first);
    common::assert_ok(&vswarm(
        &["run", "--duration", "3", "--robots", "2", "--force"],
        d,
    ));
    assert_ne!(std::fs::read(d.join("run.mcap")).unwrap(), first);

    let long = spawn(&["run", "--duration", "3600", "--out", "busy.mcap"], d);
    assert!(wait_until(|| file_size(&d.join("busy.mcap.partial")) > 0));
    let o = vswarm(
        &["run", "--duration", "2", "--out", "busy.mcap", "--force"],
        d,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("is being written by another process")
            && (err.contains(&format!("pid {}", long.id())) || !lock_table_lists(long.id())),
        "{err}"
    );
    signal(long.id(), "TERM");
    let out = long.wait_with_output().unwrap();
    assert!(out.status.success());
    assert!(d.join("busy.mcap").exists());
}

const SLOW_STUDY: &str = "name = \"slow\"\nmodel = \"twin\"\nseed = 1\nrepetitions = 2\n\
    duration_s = 300\ntransient_s = 10\n[sweep]\nbeta0 = [0.5, 1.5]\n";
const OTHER_STUDY: &str = "name = \"other\"\nmodel = \"twin\"\nseed = 2\nrepetitions = 1\n\
    duration_s = 20\ntransient_s = 5\n[sweep]\nalpha0 = [0.5, 1.0, 1.5]\n";

/// Two sweeps of different studies into one `--out`: the second is refused (exit 2, naming the
/// first), and the first's tables are whole.
#[test]
fn a_second_sweep_into_a_busy_output_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("slow.toml"), SLOW_STUDY).unwrap();
    std::fs::write(d.join("other.toml"), OTHER_STUDY).unwrap();
    let first = spawn(
        &[
            "sweep",
            "slow.toml",
            "--out",
            "out",
            "--no-progress",
            "--threads",
            "1",
        ],
        d,
    );
    assert!(wait_until(|| d.join("out/vswarm-twin.lock").exists()));
    let o = vswarm(&["sweep", "other.toml", "--out", "out", "--no-progress"], d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("output out is being written by another process")
            && err.contains(&format!("pid {}", first.id()))
            && err.contains("slow.toml"),
        "{err}"
    );
    let out = first.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = std::fs::read_to_string(d.join("out/results.csv")).unwrap();
    assert_eq!(table.lines().count(), 1 + 4, "{table}");
    assert_eq!(common::json_files(&d.join("out/runs")), 4);
    assert!(!d.join("out/vswarm-twin.lock").exists());
}

/// A lock left by a killed sweep is taken over with a note, and the sweep resumes.
#[test]
fn a_killed_sweeps_lock_is_taken_over_with_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("other.toml"), OTHER_STUDY).unwrap();
    let mut child = spawn(&["sweep", "other.toml", "--out", "out", "--no-progress"], d);
    // The lock file is created, then locked, then given its holder line: a kill in between
    // leaves an empty file naming no one, which is taken over without a note (there is no one to
    // name). So the kill waits for the holder line.
    let lock = d.join("out/vswarm-twin.lock");
    assert!(wait_until(
        || std::fs::read_to_string(&lock).is_ok_and(|t| t.ends_with('\n'))
    ));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(d.join("out/vswarm-twin.lock").exists());
    let o = vswarm(&["sweep", "other.toml", "--out", "out", "--no-progress"], d);
    common::assert_ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("note: took over the lock") && err.contains("no longer running"),
        "{err}"
    );
}
