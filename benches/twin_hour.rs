//! Speed of the physics twin (a bench command, not criterion: one run is seconds long).
//!
//! 1. Ten robots, oracle vision, one simulated hour, recording to MCAP at 30 Hz, on one core;
//!    the same run without recording is the baseline of the same invocation.
//! 2. Scaling with 10, 50 and 200 robots in the 18 x 12 m arena (two simulated minutes each,
//!    without recording), as seconds of wall time per simulated hour.
//!
//! Run with `cargo bench --bench twin_hour`; `-- --quick` shortens the hour to ten minutes.

use std::path::PathBuf;
use std::time::Instant;

use vswarm_record::{McapRecorder, RunMetadata};
use vswarm_sim::{NoObserver, SimConfig, Simulation, StartConfig};
use vswarm_spec::{load_arena, load_robot_model};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn timed(arena: &str, config: &SimConfig, record: bool) -> (f64, u64) {
    let arena = load_arena(&root().join(arena)).expect("arena");
    let model = load_robot_model(&root().join("robot_models/thymio2.toml")).expect("model");
    let dir = tempfile::tempdir().expect("temp dir");
    let start = Instant::now();
    let mut sim = Simulation::new(&arena, &model, config).expect("setup");
    let messages = if record {
        let mut recorder =
            McapRecorder::create(&dir.path().join("bench.mcap"), RunMetadata::default())
                .expect("recorder");
        sim.run(&mut recorder, |_| false);
        let count = recorder.message_count();
        recorder.finish().expect("finish");
        count
    } else {
        sim.run(&mut NoObserver, |_| false);
        0
    };
    (start.elapsed().as_secs_f64(), messages)
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let duration = if quick { 600.0 } else { 3600.0 };
    let config = SimConfig {
        duration_s: duration,
        ..SimConfig::default()
    };
    println!("twin_hour: 10 robots, oracle vision, {duration} simulated s, one core");
    let (recorded, messages) = timed("arenas/vswarm_9x6.toml", &config, true);
    let (bare, _) = timed("arenas/vswarm_9x6.toml", &config, false);
    for (name, wall) in [
        ("recording at 30 Hz", recorded),
        ("no recording (baseline)", bare),
    ] {
        println!(
            "  {name:<26} {wall:>7.2} s wall, {:>6.0}x real time, {:>6.2} s per simulated hour",
            duration / wall,
            wall * 3600.0 / duration
        );
    }
    println!("  messages recorded: {messages}");

    println!("twin_scaling: arenas/vswarm_18x12.toml, 120 simulated s, no recording");
    for robots in [10, 50, 200] {
        let config = SimConfig {
            robots,
            duration_s: 120.0,
            start: StartConfig {
                wall_distance_m: 4.0,
                ..StartConfig::default()
            },
            ..SimConfig::default()
        };
        let (wall, _) = timed("arenas/vswarm_18x12.toml", &config, false);
        println!(
            "  {robots:>4} robots {wall:>7.2} s wall, {:>7.2} s per simulated hour, {:>6.0}x real time",
            wall * 30.0,
            120.0 / wall
        );
    }
}
