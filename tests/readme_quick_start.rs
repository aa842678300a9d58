//! The README's quick start stays true: it fits in its first 60 lines, and every `vswarm-twin`
//! command in it runs (with the test build's binaries, in a scratch directory; a bare `--live`
//! gets a free port so that the test does not depend on 8765 being free).

use std::path::Path;
use std::process::Command;

use vswarm_spec::models::models_for_test;

const MODEL: &str = "thymio_ssd_fpnlite320_unwarped_uint8.tflite";

/// The shell commands of the README's fenced `sh` blocks within its first `lines` lines.
fn quick_start_commands(lines: usize) -> Vec<String> {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let mut commands = Vec::new();
    let mut in_block = false;
    for line in readme.lines().take(lines) {
        match line.trim() {
            "```sh" => in_block = true,
            "```" => in_block = false,
            command if in_block && !command.is_empty() => commands.push(command.to_string()),
            _ => {}
        }
    }
    commands
}

#[test]
fn the_quick_start_fits_the_first_screen_and_builds_runs_and_tests() {
    let commands = quick_start_commands(60);
    let build = "scripts/fetch-litert && cargo build --release && target/release/vswarm-twin run";
    let test = "scripts/fetch-litert && cargo test --workspace --all-features --no-fail-fast";
    assert!(commands.iter().any(|c| c == build), "{commands:?}");
    assert!(commands.iter().any(|c| c == test), "{commands:?}");
    assert!(
        commands.iter().any(|c| c.contains("--live")),
        "the quick start shows how to watch a run live: {commands:?}"
    );
}

#[test]
fn every_quick_start_command_of_the_twin_runs() {
    let twin = env!("CARGO_BIN_EXE_vswarm-twin");
    let robot = env!("CARGO_BIN_EXE_vswarm-robot");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let models = models_for_test(root, MODEL, "the quick start's rendered run");
    let dir = tempfile::tempdir().unwrap();
    let mut ran = 0;
    for command in quick_start_commands(60) {
        let command = command.rsplit("&& ").next().unwrap();
        let Some(args) = command.strip_prefix("target/release/vswarm-twin ") else {
            continue;
        };
        let mut words: Vec<String> = args
            .split_whitespace()
            .map(|w| w.replace("target/release/vswarm-robot", robot))
            .collect();
        if let Some(k) = words.iter().position(|w| w == "--live")
            && words.get(k + 1).is_none_or(|next| next.starts_with("--"))
        {
            words.insert(k + 1, "127.0.0.1:0".into());
        }
        if words.iter().any(|w| w == "render+detector") && models.is_none() {
            continue;
        }
        let o = Command::new(twin)
            .args(&words)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "`{command}`: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        ran += 1;
    }
    assert!(ran >= 4, "only {ran} twin commands in the quick start");
}
