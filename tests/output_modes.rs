//! Outputs readable as the umask says: under umask 022 every file `run`, `sweep`, `dataset`,
//! `fit-detector`, `abm` and `recover` write is 0644 and every directory 0755, so a colleague
//! or a job under another user can read them.
#![cfg(unix)]

mod common;

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use vswarm_spec::models::models_for_test;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the binary with `args` in `dir` under umask 022.
fn under_umask_022(args: &[&str], dir: &Path) -> Output {
    let o = Command::new("sh")
        .arg("-c")
        .arg("umask 022 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_vswarm-twin"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    common::assert_ok(&o);
    o
}

/// Every file and directory below `path` (itself included), with its permission bits.
fn modes(path: &Path) -> Vec<(PathBuf, u32)> {
    let meta = std::fs::metadata(path).unwrap();
    let mut all = vec![(path.to_path_buf(), meta.permissions().mode() & 0o777)];
    if meta.is_dir() {
        for entry in std::fs::read_dir(path).unwrap() {
            all.extend(modes(&entry.unwrap().path()));
        }
    }
    all
}

fn assert_readable(path: &Path) {
    let all = modes(path);
    assert!(!all.is_empty());
    for (p, mode) in all {
        let want = if p.is_dir() { 0o755 } else { 0o644 };
        assert_eq!(mode, want, "{} is {mode:o}", p.display());
    }
}

#[test]
fn run_recover_sweep_dataset_and_abm_outputs_follow_the_umask() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    under_umask_022(&["run", "--duration", "3", "--robots", "3", "--json"], d);
    assert_readable(&d.join("run.mcap"));
    under_umask_022(&["recover", "run.mcap", "--out", "again.mcap"], d);
    assert_readable(&d.join("again.mcap"));
    under_umask_022(&["abm", "--steps", "50", "--out", "abm.csv", "--json"], d);
    assert_readable(&d.join("abm.csv"));

    let study = root().join("studies/smoke.toml");
    under_umask_022(
        &[
            "sweep",
            study.to_str().unwrap(),
            "--out",
            "sweep",
            "--no-progress",
        ],
        d,
    );
    let sweep = d.join("sweep");
    for written in [
        "results.csv",
        "results.parquet",
        "aggregate.csv",
        "runs",
        "plots",
    ] {
        assert!(sweep.join(written).exists(), "{written}");
    }
    assert_readable(&sweep);

    std::fs::write(
        d.join("spec.toml"),
        "name = \"t\"\nseed = 4\nframes = 6\nvariants = [\"unwarped\", \"raw\"]\n",
    )
    .unwrap();
    under_umask_022(
        &["dataset", "spec.toml", "--out", "dataset", "--no-progress"],
        d,
    );
    assert!(d.join("dataset/README.md").exists());
    assert_readable(&d.join("dataset"));
}

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn fit_detector_output_follows_the_umask() {
    const MODEL: &str = "thymio_ssd_fpnlite320_unwarped_uint8.tflite";
    let Some(models) = models_for_test(root(), MODEL, "fit-detector under umask 022") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = models.join(MODEL);
    under_umask_022(
        &[
            "fit-detector",
            "--scenes",
            "8",
            "--out",
            "fit.toml",
            "--model",
            model.to_str().unwrap(),
        ],
        dir.path(),
    );
    assert_readable(&dir.path().join("fit.toml"));
}
