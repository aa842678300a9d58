//! The recording written on its own thread holds the same bytes as one written on the run's
//! thread, and a recorder dropped unfinished still leaves what its thread had written.

use std::path::{Path, PathBuf};

use vswarm_record::{McapRecorder, Recording, RecordingOptions, RunMetadata};
use vswarm_sim::{SimConfig, Simulation};
use vswarm_spec::{load_arena, load_robot_model};

fn simulation(duration_s: f64) -> Simulation {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let arena = load_arena(&root.join("arenas/vswarm_9x6.toml")).unwrap();
    let model = load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap();
    let config = SimConfig {
        duration_s,
        ..SimConfig::default()
    };
    Simulation::new(&arena, &model, &config).unwrap()
}

fn recorder(path: &Path, writer_thread: bool) -> McapRecorder {
    let options = RecordingOptions {
        writer_thread,
        ..RecordingOptions::default()
    };
    McapRecorder::create_with_options(path, RunMetadata::default(), options).unwrap()
}

#[test]
fn the_writer_thread_writes_the_bytes_the_runs_thread_writes() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = |writer_thread: bool| {
        let path = dir.path().join(format!("run-{writer_thread}.mcap"));
        let mut recorder = recorder(&path, writer_thread);
        simulation(20.0).run(&mut recorder, |_| false);
        let written = recorder.finish().unwrap().expect("a file");
        std::fs::read(written).unwrap()
    };
    let (threaded, inline) = (bytes(true), bytes(false));
    assert!(threaded.len() > 100_000, "{} bytes", threaded.len());
    assert!(threaded == inline, "the recordings differ");
    let recording = Recording::from_bytes(&threaded).unwrap();
    assert_eq!(recording.poses.len(), 600, "30 Hz for 20 s");
}

#[test]
fn a_recorder_dropped_unfinished_leaves_a_readable_partial_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dropped.mcap");
    let mut recorder = recorder(&path, true);
    simulation(5.0).run(&mut recorder, |_| false);
    drop(recorder);
    let partial = vswarm_output::partial_path(&path);
    let recording = Recording::read(&partial).unwrap();
    assert!(
        recording.poses.len() > 100,
        "{} pose frames",
        recording.poses.len()
    );
}
