//! Speed of the physics twin (a bench command, not criterion: one run is seconds long).
//!
//! 1. Ten robots, oracle vision, one simulated hour, recording to MCAP at 30 Hz (LZ4, the
//!    default, and uncompressed), on one core, with chunks closed every simulated second (the
//!    default, for crash safety) and by size only; the same run without recording is the baseline of
//!    the same invocation; and the same two served live (`--live`, no client connected) against
//!    them. Each variant runs `--repeat N` times (default 3), interleaved, and the fastest and
//!    median times are reported: this machine's timings vary by 10-20 % between runs.
//! 2. Scaling with 10, 50 and 200 robots in the 18 x 12 m arena (two simulated minutes each,
//!    without recording), as seconds of wall time per simulated hour.
//!
//! Run with `cargo bench --bench twin_hour`; `-- --quick` shortens the hour to ten minutes and
//! `-- --hour-only` leaves out the scaling runs.

use std::path::PathBuf;
use std::time::Instant;

use vswarm_record::{Compression, McapRecorder, RecordingOptions, RunMetadata};
use vswarm_sim::{NoObserver, SimConfig, Simulation, StartConfig};
use vswarm_spec::{load_arena, load_robot_model};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Where a timed run goes: recorded (with this compression) or not, served live or not.
#[derive(Clone, Copy)]
struct Output {
    record: Option<Compression>,
    live: bool,
    /// Close chunks every simulated second (the default), or by size only.
    chunk_every_second: bool,
}

const NOTHING: Output = Output {
    record: None,
    live: false,
    chunk_every_second: true,
};

/// Wall seconds, messages recorded and the recording's size in bytes.
fn timed(arena: &str, config: &SimConfig, output: Output) -> (f64, u64, u64) {
    let arena = load_arena(&root().join(arena)).expect("arena");
    let model = load_robot_model(&root().join("robot_models/thymio2.toml")).expect("model");
    let dir = tempfile::tempdir().expect("temp dir");
    let start = Instant::now();
    let mut sim = Simulation::new(&arena, &model, config).expect("setup");
    let recorder = match output.record {
        Some(compression) => Some(
            McapRecorder::create_with_options(
                &dir.path().join("bench.mcap"),
                RunMetadata::default(),
                RecordingOptions {
                    compression,
                    chunk_interval_s: output.chunk_every_second.then_some(1.0),
                    ..RecordingOptions::default()
                },
            )
            .expect("recorder"),
        ),
        None => output
            .live
            .then(|| McapRecorder::unrecorded(RunMetadata::default())),
    };
    let recorder = recorder.map(|r| {
        if output.live {
            r.serving("127.0.0.1:0".parse().expect("address"))
                .expect("live server")
        } else {
            r
        }
    });
    let (messages, file) = if let Some(mut recorder) = recorder {
        sim.run(&mut recorder, |_| false);
        let count = recorder.message_count();
        (count, recorder.finish().expect("finish"))
    } else {
        sim.run(&mut NoObserver, |_| false);
        (0, None)
    };
    let wall = start.elapsed().as_secs_f64();
    let bytes = file.map_or(0, |f| std::fs::metadata(f).expect("recording").len());
    (wall, messages, bytes)
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let duration = if quick { 600.0 } else { 3600.0 };
    let config = SimConfig {
        duration_s: duration,
        ..SimConfig::default()
    };
    let repeat: usize = std::env::args()
        .skip_while(|a| a != "--repeat")
        .nth(1)
        .and_then(|n| n.parse().ok())
        .unwrap_or(3);
    println!(
        "twin_hour: 10 robots, oracle vision, {duration} simulated s, one core, {repeat} repeats"
    );
    let recording = |record, live| Output {
        record,
        live,
        chunk_every_second: true,
    };
    let variants = [
        (
            "recording at 30 Hz, lz4",
            recording(Some(Compression::Lz4), false),
        ),
        (
            "lz4, chunks by size only",
            Output {
                chunk_every_second: false,
                ..recording(Some(Compression::Lz4), false)
            },
        ),
        (
            "recording, uncompressed",
            recording(Some(Compression::None), false),
        ),
        ("no recording (baseline)", NOTHING),
        (
            "lz4 recording, live",
            recording(Some(Compression::Lz4), true),
        ),
        ("live only, no client", recording(None, true)),
    ];
    let mut walls = vec![Vec::new(); variants.len()];
    let mut sizes = vec![0; variants.len()];
    let mut messages = 0;
    for _ in 0..repeat {
        for (k, (_, record)) in variants.iter().enumerate() {
            let (wall, count, bytes) = timed("arenas/vswarm_9x6.toml", &config, *record);
            walls[k].push(wall);
            sizes[k] = bytes;
            messages = messages.max(count);
        }
    }
    for (((name, _), times), bytes) in variants.iter().zip(&mut walls).zip(&sizes) {
        times.sort_by(f64::total_cmp);
        let (best, median) = (times[0], times[times.len() / 2]);
        let size = if *bytes > 0 {
            format!(", {:.1} MB", *bytes as f64 / 1e6)
        } else {
            String::new()
        };
        println!(
            "  {name:<26} best {best:>6.2} s ({:>5.0}x real time, {:>5.2} s per simulated hour), median {median:>6.2} s ({:>5.0}x){size}",
            duration / best,
            best * 3600.0 / duration,
            duration / median,
        );
    }
    println!("  messages recorded: {messages}");
    if std::env::args().any(|a| a == "--hour-only") {
        return;
    }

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
        let (wall, _, _) = timed("arenas/vswarm_18x12.toml", &config, NOTHING);
        println!(
            "  {robots:>4} robots {wall:>7.2} s wall, {:>7.2} s per simulated hour, {:>6.0}x real time",
            wall * 30.0,
            120.0 / wall
        );
    }
}
