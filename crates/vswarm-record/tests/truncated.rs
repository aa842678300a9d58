//! A recording cut off anywhere (a killed run) reads up to its last complete chunk: the chunks
//! close every simulated second, reading never fails past the header, and `recover` writes a whole
//! file holding exactly what was read.

use std::path::PathBuf;

use vswarm_record::{McapRecorder, Recording, RunMetadata, recover};
use vswarm_sim::{SimConfig, Simulation};
use vswarm_spec::{load_arena, load_robot_model};

fn recording(dir: &std::path::Path) -> Vec<u8> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let arena = load_arena(&root.join("arenas/vswarm_9x6.toml")).unwrap();
    let model = load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap();
    let config = SimConfig {
        duration_s: 12.0,
        robots: 4,
        ..SimConfig::default()
    };
    let path = dir.join("whole.mcap");
    let mut recorder = McapRecorder::create(&path, RunMetadata::default()).unwrap();
    Simulation::new(&arena, &model, &config)
        .unwrap()
        .run(&mut recorder, |_| false);
    recorder.finish().unwrap();
    std::fs::read(&path).unwrap()
}

#[test]
fn a_cut_recording_reads_to_its_last_whole_second_and_recovers_whole() {
    let dir = tempfile::tempdir().unwrap();
    let whole = recording(dir.path());
    let full = Recording::from_bytes(&whole).unwrap();
    assert!(full.partial.is_none());
    assert_eq!(full.poses.len(), 360);

    let mut last_poses = 0;
    let mut seconds_seen = Vec::new();
    for cut in (whole.len() / 40..whole.len()).step_by(whole.len() / 40) {
        let Ok(read) = Recording::from_bytes(&whole[..cut]) else {
            // Only a cut before the first pose sample's chunk may fail, and only as "no poses".
            assert_eq!(last_poses, 0, "cut at {cut} failed after poses were read");
            continue;
        };
        let Some(partial) = read.partial.clone() else {
            // Cut in the summary, after the data end record: every message is there.
            assert_eq!(read.poses, full.poses, "cut at {cut}");
            continue;
        };
        assert!(read.poses.len() >= last_poses, "cut at {cut}");
        last_poses = read.poses.len();
        assert_eq!(read.poses, full.poses[..read.poses.len()]);
        assert_eq!(read.avoidance.len(), read.poses.len());
        assert!(
            read.metadata.contains_key("sim_config"),
            "metadata comes first"
        );
        let until = partial.last_time_s.unwrap();
        // The readable part ends at a whole simulated second (a chunk close), or at the run's
        // end when only the summary is cut off.
        let last = read.poses.last().unwrap().time;
        let run_end = full.poses.last().unwrap().time;
        let whole_second = ((last * 30.0).round() as u64).is_multiple_of(30);
        assert!(
            (until - last).abs() < 1e-9 && (whole_second || last == run_end),
            "cut at {cut}: read up to {until} s, last pose at {last} s"
        );
        seconds_seen.push(last.round() as u64);

        let cut_path = dir.path().join("cut.mcap.partial");
        std::fs::write(&cut_path, &whole[..cut]).unwrap();
        let fixed = dir.path().join("fixed.mcap");
        let recovery = recover(&cut_path, &fixed, true).unwrap();
        assert_eq!(recovery.end, partial);
        let again = Recording::read(&fixed).unwrap();
        assert!(again.partial.is_none());
        assert_eq!(again.poses, read.poses);
        assert_eq!(again.status, read.status);
        assert_eq!(again.metadata, read.metadata);
    }
    seconds_seen.dedup();
    assert!(
        seconds_seen.len() >= 8,
        "cuts ended at seconds {seconds_seen:?}"
    );
}

#[test]
fn what_is_not_a_recording_is_an_error_not_a_panic() {
    for bytes in [
        &b""[..],
        b"\x89MCAP0\r\n",
        b"not an mcap file at all",
        &[0u8; 64],
    ] {
        assert!(Recording::from_bytes(bytes).is_err());
    }
}
