//! For build scripts of packages with tests that need the shared model data: sets the cfg
//! `models_missing` when the data is absent and the build is not under CI, so that those tests
//! are marked ignored, with the reason, instead of passing without having run. Under CI
//! (`CI=true`) the cfg is never set and a missing model fails the tests.

use std::path::PathBuf;

/// The detector model every model test loads; the calibration maps sit beside it.
const MODEL: &str = "thymio_ssd_fpnlite320_unwarped_uint8.tflite";

/// Declares the cfg and sets it when the model data is missing outside CI. `project_root` is the
/// workspace's root, relative to the package's manifest.
pub fn declare(project_root: &str) {
    println!("cargo::rustc-check-cfg=cfg(models_missing)");
    println!("cargo::rerun-if-env-changed=VSWARM_MODELS");
    println!("cargo::rerun-if-env-changed=CI");
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let root = manifest.join(project_root);
    // As `vswarm_spec::models::models_dir`, which a build script cannot call.
    let dir = match std::env::var_os("VSWARM_MODELS") {
        Some(dir) => PathBuf::from(dir),
        None => root.join("../shared/models"),
    };
    // The folder above the data exists wherever the project is checked out beside `shared`;
    // watching it sees the data arrive or go. Elsewhere only the build script is watched (data
    // put there later is seen after `cargo clean`, or through VSWARM_MODELS).
    match dir.parent().filter(|p| p.is_dir()) {
        Some(above) => println!("cargo::rerun-if-changed={}", above.display()),
        None => println!("cargo::rerun-if-changed=build.rs"),
    }
    let present = dir.join(MODEL).is_file() && dir.join("calibration").is_dir();
    let under_ci = std::env::var("CI").is_ok_and(|v| v == "true");
    if !present && !under_ci {
        println!("cargo::rustc-cfg=models_missing");
    }
}
