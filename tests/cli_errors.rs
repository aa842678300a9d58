//! Command lines clap cannot parse get clap's whole message: the allowed values, a similar
//! option's name, the missing argument, the usage line; runs that could only give nonsense are
//! refused in one line. Both exit with code 2.

mod common;

use common::{CLAP_FOOTER, assert_refused, vswarm};

/// Runs `args` and returns stderr, checking the refusal: exit code 2, nothing on stdout, clap's
/// message.
fn refused(args: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let o = vswarm(args, dir.path());
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(o.stdout.is_empty(), "{args:?} printed output");
    assert!(
        stderr.starts_with("error: ") && stderr.trim_end().ends_with(CLAP_FOOTER),
        "{args:?}: {stderr}"
    );
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "{args:?} left a file"
    );
    stderr
}

#[test]
fn a_bad_value_is_shown_with_the_allowed_ones() {
    let stderr = refused(&["run", "--vision", "detector"]);
    assert!(stderr.contains("'detector' for '--vision"), "{stderr}");
    assert!(
        stderr.contains("[possible values: oracle, render+gt, render+detector]"),
        "{stderr}"
    );
}

#[test]
fn a_misspelt_option_gets_the_similar_one() {
    let stderr = refused(&["run", "--beta", "1"]);
    assert!(stderr.contains("unexpected argument '--beta'"), "{stderr}");
    assert!(
        stderr.contains("a similar argument exists: '--beta0'"),
        "{stderr}"
    );
}

#[test]
fn a_missing_argument_is_named() {
    let stderr = refused(&["sil", "--duration", "2"]);
    assert!(
        stderr.contains("required arguments were not provided") && stderr.contains("--robot-bin"),
        "{stderr}"
    );
}

#[test]
fn runs_that_could_only_give_nonsense_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = ["run", "--out", "run.mcap"];
    for (args, needle) in [
        (&["--alpha0", "nan"][..], "'nan' for '--alpha0"),
        (&["--beta0", "inf"], "'inf' for '--beta0"),
        (&["--beta0=-inf"], "'-inf' for '--beta0"),
        (
            &["--transient", "100", "--duration", "5"],
            "--transient 100",
        ),
        (&["--transient", "5", "--duration", "5"], "--transient 5"),
        (
            &["--vision", "render+detector", "--models", "no/such/dir"],
            "--models no/such/dir: no such directory",
        ),
        // A pace only a live run keeps: without --live it would be ignored.
        (&["--speed", "4"], "--live"),
    ] {
        assert_refused(&run, args, needle, d, ".mcap");
    }
    let abm = ["abm", "--out", "abm.csv"];
    assert_refused(&abm, &["--alpha0", "nan"], "'nan' for '--alpha0", d, ".csv");
}
