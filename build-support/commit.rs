//! For the main package's build script: the commit the binary is built from, as the
//! `VSWARM_COMMIT` environment variable at compile time (`unknown` outside a git checkout), so
//! that recordings can name the code that made them.

use std::path::Path;
use std::process::Command;

/// Sets `VSWARM_COMMIT` and asks to be rerun when the checked-out commit changes.
pub fn declare(project_root: &Path) {
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .current_dir(project_root)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    println!("cargo::rustc-env=VSWARM_COMMIT={commit}");
    // HEAD names the branch; the branch's ref (loose or packed) names the commit.
    for name in ["HEAD", "packed-refs"] {
        if let Some(path) = git(&["rev-parse", "--git-path", name]) {
            watch(&project_root.join(path));
        }
    }
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"])
        && let Some(path) = git(&["rev-parse", "--git-path", &branch])
    {
        watch(&project_root.join(path));
    }
}

fn watch(path: &Path) {
    if path.exists() {
        println!("cargo::rerun-if-changed={}", path.display());
    }
}
