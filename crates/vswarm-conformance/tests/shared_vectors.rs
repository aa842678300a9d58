//! The controller against the robots' reference vectors in `../shared/conformance`: every case of
//! every file, at the files' own tolerances.

use std::path::PathBuf;

fn shared_conformance() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/conformance");
    if dir.is_dir() {
        return Some(dir);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "{} is missing: the conformance vectors are required under CI",
        dir.display()
    );
    eprintln!(
        "skipped: {} is missing (the shared conformance vectors)",
        dir.display()
    );
    None
}

#[test]
fn every_reference_case_passes() {
    let Some(dir) = shared_conformance() else {
        return;
    };
    let report = vswarm_conformance::run_dir(&dir).unwrap();
    let names: Vec<&str> = report.files.iter().map(|f| f.file.as_str()).collect();
    assert_eq!(names, vswarm_conformance::FILES, "every file is run");
    assert!(report.files.iter().all(|f| f.cases > 0));
    assert_eq!(report.failed, 0, "\n{report}");
}
