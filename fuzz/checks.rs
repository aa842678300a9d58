//! What each fuzz target checks of one input, shared by the fuzz targets (`fuzz_targets/`) and by
//! the stable replay of their corpora (`tests/fuzz_corpora.rs`). A check returns normally for
//! every input: a panic is a finding.

// Each fuzz target uses one of these.
#![allow(dead_code)]

use std::io::Write;
use std::path::Path;

/// The robot protocol's framing and messages, both directions.
pub fn protocol(data: &[u8]) {
    use vswarm_protocol::{RobotMessage, TwinMessage, read_message};
    let mut twin_side = data;
    while read_message::<RobotMessage>(&mut twin_side).is_ok() {}
    let mut robot_side = data;
    while read_message::<TwinMessage>(&mut robot_side).is_ok() {}
}

/// A recording's bytes, as `analyze` reads them.
pub fn recording(data: &[u8]) {
    let _ = vswarm_record::Recording::from_bytes(data);
}

/// `recover`: what it writes is a whole recording holding what the reader read from the input.
pub fn recover(data: &[u8]) {
    use vswarm_record::{Recording, recover_bytes};
    let Ok((_, whole)) = recover_bytes(data) else {
        return;
    };
    let again = Recording::from_bytes(&whole);
    if let Ok(read) = Recording::from_bytes(data) {
        let again = again.expect("a recovered readable recording reads");
        assert!(again.partial.is_none(), "a recovered file is whole");
        assert_eq!(again.poses, read.poses);
        assert_eq!(again.metadata, read.metadata);
    }
}

/// Every kind of TOML file the twin reads; the first byte picks the kind, the rest is the text.
pub fn toml_files(data: &[u8]) {
    let Some((&kind, text)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(text) else {
        return;
    };
    let path = Path::new("fuzz.toml");
    match kind % 7 {
        0 => drop(vswarm_spec::parse_arena(text)),
        1 => drop(vswarm_spec::parse_robot_model(text)),
        2 => drop(vswarm_spec::parse_scenario(text)),
        3 => drop(vswarm_spec::parse_fitted_perception(text)),
        4 => drop(vswarm_spec::parse_calibration(text)),
        5 => drop(vswarm_dataset::DatasetSpec::parse(text, path)),
        _ => {
            let files = (Path::new("arena.toml"), Path::new("robot.toml"));
            if let Ok(study) = vswarm_study::Study::parse(text, path, files) {
                // A study that parses also lists its runs.
                let _ = study.runs().len();
            }
        }
    }
}

/// A robot's unwarp maps (`.npz`).
pub fn npz_maps(data: &[u8]) {
    let _ = vswarm_camera::UnwarpMaps::read_npz(std::io::Cursor::new(data), Path::new("fuzz.npz"));
}

/// Detector model files, loaded and checked by both runtimes.
pub fn model(data: &[u8]) {
    use vswarm_detector::{Detector, DetectorOptions, Runtime};
    let shm = Path::new("/dev/shm");
    let mut file = if shm.is_dir() {
        tempfile::NamedTempFile::new_in(shm)
    } else {
        tempfile::NamedTempFile::new()
    }
    .expect("a scratch file");
    file.write_all(data).expect("a scratch file");
    for runtime in [Runtime::Litert, Runtime::Tflitec] {
        let options = DetectorOptions {
            runtime,
            ..DetectorOptions::default()
        };
        let _ = Detector::load(file.path(), &options);
    }
}
