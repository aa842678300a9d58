//! Command lines clap cannot parse get clap's whole message: the allowed values, a similar
//! option's name, the missing argument, the usage line; and exit code 2.

mod common;

use common::{CLAP_FOOTER, vswarm};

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
