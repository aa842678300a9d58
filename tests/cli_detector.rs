//! The detector runtimes from the command line: both run the real model, agree on rendered
//! frames, and every way of getting the runtime wrong is refused in one line.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{assert_refused_output, json};
use vswarm_spec::models::models_for_test;

const MODEL: &str = "thymio_ssd_fpnlite320_unwarped_uint8.tflite";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn twin(args: &[&str], dir: &Path, env: &[(&str, &Path)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_vswarm-twin"));
    command.args(args).current_dir(dir);
    for (key, value) in env {
        command.env(key, value);
    }
    command.output().expect("the binary runs")
}

/// Exit code 2, one line on stderr containing `needle`, no output, no recording left.
fn assert_refused_with(output: &Output, needle: &str, dir: &Path) {
    assert_refused_output(output, needle, needle, dir, ".mcap");
}

const RUN: [&str; 7] = [
    "run",
    "--vision",
    "render+detector",
    "--duration",
    "1",
    "--out",
    "x.mcap",
];

#[test]
fn a_wrong_runtime_library_or_model_is_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let junk = dir.path().join("junk.tflite");
    std::fs::write(&junk, b"not a flatbuffer").unwrap();
    let model = ["--model", junk.to_str().unwrap()];
    let run = |extra: &[&str], env: &[(&str, &Path)]| {
        twin(&[&RUN[..], &model, extra].concat(), dir.path(), env)
    };

    let o = run(&["--detector-runtime", "tensorflow"], &[]);
    assert_refused_with(
        &o,
        "unknown detector runtime 'tensorflow': expected litert or tflitec",
        dir.path(),
    );
    let o = run(&["--detector-accelerator", "tpu"], &[]);
    assert_refused_with(&o, "expected cpu or gpu", dir.path());
    let o = run(
        &[
            "--detector-runtime",
            "tflitec",
            "--detector-accelerator",
            "gpu",
        ],
        &[],
    );
    assert_refused_with(&o, "needs runtime 'litert'", dir.path());

    let missing = dir.path().join("nowhere/libLiteRt.so");
    let o = run(&[], &[("VSWARM_LITERT_LIB", &missing)]);
    assert_refused_with(
        &o,
        "no such file; expected LiteRT 2.1.4's libLiteRt.so",
        dir.path(),
    );
    let fake = dir.path().join("libLiteRt.so");
    std::fs::write(&fake, b"\x7fELF not really").unwrap();
    let o = run(&[], &[("VSWARM_LITERT_LIB", &fake)]);
    assert_refused_with(&o, "is not LiteRT 2.1.4's libLiteRt.so", dir.path());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("scripts/fetch-litert"),
        "says how to fetch it"
    );

    for runtime in ["litert", "tflitec"] {
        let o = run(&["--detector-runtime", runtime], &[]);
        assert_refused_with(&o, "junk.tflite: not a TFLite model", dir.path());
    }
}

#[test]
fn the_robot_binary_takes_and_checks_the_same_flags() {
    let dir = tempfile::tempdir().unwrap();
    let junk = dir.path().join("junk.tflite");
    std::fs::write(&junk, b"not a flatbuffer").unwrap();
    let robot = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_vswarm-robot"))
            .args([
                "--robot-id",
                "0",
                "--connect",
                "unix:/nonexistent.sock",
                "--model",
            ])
            .arg(&junk)
            .args(args)
            .output()
            .unwrap()
    };
    let o = robot(&["--detector-runtime", "onnx"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown detector runtime 'onnx'"));
    for runtime in ["litert", "tflitec"] {
        let o = robot(&["--detector-runtime", runtime]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(
            stderr.contains("junk.tflite: not a TFLite model"),
            "{stderr}"
        );
    }
}

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn both_runtimes_drive_a_rendered_run_and_name_themselves_in_its_report() {
    let Some(models) = models_for_test(root(), MODEL, "detector runtimes run") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = models.join(MODEL);
    for (runtime, name) in [
        ("litert", "litert (cpu, xnnpack kernels, 1 thread)"),
        ("tflitec", "tflitec (1 thread)"),
    ] {
        let args = [
            &RUN[..4],
            &["1", "--robots", "3", "--no-record", "--json"],
            &["--model", model.to_str().unwrap()],
            &["--detector-runtime", runtime],
        ]
        .concat();
        let report = json(&twin(&args, dir.path(), &[]));
        assert_eq!(report["detector"], name);
        assert_eq!(report["simulated_s"], 1.0);
    }
}

/// On a machine without a Vulkan adapter LiteRT's GPU accelerator cannot compile the model: that
/// must be one clear line, not a silent CPU run. Where a GPU is usable, the run goes through on it.
#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn the_gpu_accelerator_runs_or_says_plainly_why_not() {
    let Some(models) = models_for_test(root(), MODEL, "detector gpu") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = models.join(MODEL);
    let args = [
        &RUN[..4],
        &["1", "--robots", "2", "--no-record", "--json"],
        &["--model", model.to_str().unwrap()],
        &["--detector-accelerator", "gpu"],
    ]
    .concat();
    let o = twin(&args, dir.path(), &[]);
    if o.status.success() {
        assert_eq!(json(&o)["detector"], "litert (gpu)");
    } else {
        assert_refused_with(&o, "cannot compile the model for the gpu", dir.path());
    }
}

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn the_runtimes_agree_on_most_rendered_frames() {
    let Some(models) = models_for_test(root(), MODEL, "detector agreement") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = models.join(MODEL);
    let report = json(&twin(
        &[
            "detector-agreement",
            "--frames",
            "200",
            "--seed",
            "0",
            "--json",
            "--model",
            model.to_str().unwrap(),
        ],
        dir.path(),
        &[],
    ));
    assert_eq!(report["frames"], 200);
    assert_eq!(report["a"], "litert (cpu, xnnpack kernels, 1 thread)");
    assert_eq!(report["b"], "tflitec (1 thread)");
    let agreement = report["agreement"].as_f64().unwrap();
    // 0.89 here; 0.924 on 1000 frames of seed 1 (docs/vision.md). A 200-frame sample is +-0.04 at 95 %,
    // so the guard sits below that.
    assert!(agreement >= 0.85, "{report}");
    assert!(report["matched"].as_u64().unwrap() > 100, "{report}");
}
