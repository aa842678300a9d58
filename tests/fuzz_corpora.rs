//! The fuzz targets' corpora replayed on stable: every committed input (the seeds and the inputs
//! that once crashed a decoder, kept as regressions) goes through the same check as under
//! libFuzzer (`fuzz/checks.rs`). `cargo test --test fuzz_corpora -- --ignored` writes the seeds
//! again from the project's own files and messages.

#[path = "../fuzz/checks.rs"]
mod checks;

use std::path::{Path, PathBuf};

fn corpus(target: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target)
}

/// Runs `check` on every file of the target's corpus; returns how many there were.
fn replay(target: &str, check: fn(&[u8])) -> usize {
    let mut files: Vec<PathBuf> = std::fs::read_dir(corpus(target))
        .unwrap_or_else(|e| panic!("fuzz/corpus/{target}: {e}"))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    for file in &files {
        let data = std::fs::read(file).unwrap();
        let caught = std::panic::catch_unwind(|| check(&data));
        assert!(caught.is_ok(), "{target}: {} panics", file.display());
    }
    files.len()
}

#[test]
fn protocol_corpus() {
    assert!(replay("protocol", checks::protocol) >= 4);
}

#[test]
fn recording_corpus() {
    assert!(replay("recording", checks::recording) >= 2);
}

#[test]
fn recover_corpus() {
    assert!(replay("recover", checks::recover) >= 2);
}

#[test]
fn toml_files_corpus() {
    assert!(replay("toml_files", checks::toml_files) >= 7);
}

#[test]
fn npz_maps_corpus() {
    assert!(replay("npz_maps", checks::npz_maps) >= 1);
}

#[test]
fn model_corpus() {
    assert!(replay("model", checks::model) >= 1);
}

/// Writes the seed corpora: real protocol traffic, a short recording and its cut-off copy, every
/// TOML file the project ships (behind its kind byte), and small model-like inputs. The `.npz`
/// seed is written by numpy (see docs/testing.md).
#[test]
#[ignore = "writes the seed corpora; run by hand"]
fn write_seed_corpora() {
    use vswarm_controller::{Controller, ControllerConfig, Detection};
    use vswarm_protocol::{
        CameraInput, PROTOCOL_VERSION, Reply, RobotMessage, Tick, TwinMessage, write_message,
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let seed = |target: &str, name: &str, bytes: &[u8]| {
        std::fs::create_dir_all(corpus(target)).unwrap();
        std::fs::write(corpus(target).join(name), bytes).unwrap();
    };

    let detection = Detection {
        ymin: 0.4,
        xmin: 0.1,
        ymax: 0.6,
        xmax: 0.2,
        score: 0.9,
        class: 0,
    };
    let mut controller = Controller::new(ControllerConfig::default());
    let step = controller.step(0.1, &[0, 0, 2500, 0, 0, 0, 0], Some(&[detection]));
    let mut robot = Vec::new();
    write_message(
        &mut robot,
        &RobotMessage::Hello {
            robot_id: 3,
            protocol_version: PROTOCOL_VERSION,
            binary_version: "0.1.0".into(),
        },
    )
    .unwrap();
    write_message(
        &mut robot,
        &RobotMessage::Reply(Reply {
            step,
            detections: Some(vec![detection]),
            field_runs: Reply::runs_of(controller.field()),
            field_len: controller.field().len() as u32,
            log: vec!["t 0.100 s: mode Vision".into()],
        }),
    )
    .unwrap();
    seed("protocol", "robot_hello_reply", &robot);
    let mut twin = Vec::new();
    for message in [
        TwinMessage::Welcome {
            protocol_version: PROTOCOL_VERSION,
        },
        TwinMessage::Tick(Tick {
            time: 0.1,
            prox: [0, 0, 2500, 0, 0, 0, 0],
            camera: Some(CameraInput::Detections(vec![detection])),
        }),
        TwinMessage::Tick(Tick {
            time: 0.2,
            prox: [0; 7],
            camera: Some(CameraInput::Frame {
                width: 2,
                height: 2,
                rgb: vec![7; 12],
            }),
        }),
        TwinMessage::Refused {
            reason: "no".into(),
        },
        TwinMessage::Shutdown,
    ] {
        let mut one = Vec::new();
        write_message(&mut one, &message).unwrap();
        twin.extend_from_slice(&one);
    }
    seed("protocol", "twin_messages", &twin);
    seed("protocol", "empty", b"");
    seed(
        "protocol",
        "huge_length",
        &[0xff, 0xff, 0xff, 0x7f, 1, 2, 3],
    );

    let dir = tempfile::tempdir().unwrap();
    let recording = dir.path().join("seed.mcap");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vswarm-twin"))
        .args([
            "run",
            "--robots",
            "2",
            "--duration",
            "2",
            "--record-hz",
            "4",
        ])
        .args(["--status-hz", "2", "--out", recording.to_str().unwrap()])
        .current_dir(root)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(&recording).unwrap();
    for target in ["recording", "recover"] {
        seed(target, "whole.mcap", &bytes);
        seed(target, "cut.mcap", &bytes[..bytes.len() * 2 / 3]);
    }

    let kinds = [
        (0u8, "arenas"),
        (1, "robot_models/thymio2.toml"),
        (2, "scenarios"),
        (3, "robot_models/perception"),
        (4, "robot_models/calibration/robot1.toml"),
        (6, "studies/smoke.toml"),
        (6, "studies/robot_beta0_twin.toml"),
    ];
    for (kind, place) in kinds {
        let place = root.join(place);
        let files: Vec<PathBuf> = if place.is_dir() {
            std::fs::read_dir(&place)
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect()
        } else {
            vec![place]
        };
        for file in files {
            let mut data = vec![kind];
            data.extend(std::fs::read(&file).unwrap());
            let name = file.file_name().unwrap().to_string_lossy().into_owned();
            seed("toml_files", &format!("{kind}_{name}"), &data);
        }
    }
    seed(
        "toml_files",
        "5_dataset_spec.toml",
        b"\x05name = \"t\"\nseed = 4\nframes = 24\nvariants = [\"unwarped\", \"raw\"]\nsplit = [0.6, 0.2, 0.2]\n",
    );

    seed("model", "empty", b"");
    seed(
        "model",
        "crash-litert-flatbuffer-header",
        b"\x1c\x00\x00\x00TFL3\x00\x00\x00\x00",
    );
}
