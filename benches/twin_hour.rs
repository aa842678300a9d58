//! Speed of the physics twin (a bench command, not criterion: one run is seconds long).
//!
//! 1. Ten robots, oracle vision, one simulated hour, recording to MCAP at 30 Hz (LZ4, the
//!    default, and uncompressed), on one core, with chunks closed every simulated second (the
//!    default, for crash safety) and by size only; the same run without recording is the baseline of
//!    the same invocation; and the same two served live (`--live`, no client connected) against
//!    them. Each variant runs `--repeat N` times (default 3), interleaved, and the fastest and
//!    median times are reported: this machine's timings vary by 10-20 % between runs.
//! 2. The cost table: 10, 100, 1000 and 10,000 robots in the 60 x 40 m arena (oracle vision, IR
//!    and physics, no recording), and the idealised model at 10, 100 and 1000 agents, each case
//!    its own `vswarm-twin` process: wall time, robot-seconds per wall second, peak memory and the
//!    fitted growth exponent.
//!
//! Run with `cargo bench --bench twin_hour`; `-- --quick` shortens the hour to ten minutes and
//! `-- --hour-only` leaves out the cost table.

use std::path::PathBuf;
use std::time::Instant;

use vswarm_record::{Compression, McapRecorder, RecordingOptions, RunMetadata};
use vswarm_sim::{NoObserver, SimConfig, Simulation};
use vswarm_spec::{load_arena, load_robot_model};

/// The `vswarm-twin` binary's allocator, so that the in-process hour measures what the binary does.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Where a timed run goes: recorded (with this compression) or not, served live or not.
#[derive(Clone, Copy)]
struct Output {
    record: Option<Compression>,
    /// Encode and write the recording on its own thread (the default) or on the run's.
    writer_thread: bool,
    live: bool,
    /// Close chunks every simulated second (the default), or by size only.
    chunk_every_second: bool,
}

const NOTHING: Output = Output {
    record: None,
    writer_thread: true,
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
                    writer_thread: output.writer_thread,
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
        "twin_hour: 10 robots, oracle vision, {duration} simulated s, the run on one core \
         (the recording's writer thread on the other), {repeat} repeats"
    );
    let recording = |record, live| Output {
        record,
        writer_thread: true,
        live,
        chunk_every_second: true,
    };
    let variants = [
        (
            "recording at 30 Hz, lz4",
            recording(Some(Compression::Lz4), false),
        ),
        (
            "lz4 on the run's thread",
            Output {
                writer_thread: false,
                ..recording(Some(Compression::Lz4), false)
            },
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

    cost_table(quick);
}

/// One row of the cost table: a command's wall time and the peak memory of its process.
struct Cost {
    wall_s: f64,
    peak_mb: f64,
}

/// Runs `vswarm-twin` with `args` (its output discarded, its errors shown) and measures it, the
/// peak memory from the kernel's accounting of that one child.
#[expect(
    clippy::zombie_processes,
    reason = "reaped by wait4, which also gives the child's own rusage"
)]
fn measured(args: &[String]) -> Cost {
    let start = Instant::now();
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_vswarm-twin"))
        .args(args)
        .current_dir(root())
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("vswarm-twin runs");
    let (mut status, pid) = (0, child.id() as libc::pid_t);
    // SAFETY: wait4 reaps the child just spawned and fills the zeroed rusage it is given.
    let usage = unsafe {
        let mut usage: libc::rusage = std::mem::zeroed();
        assert_eq!(libc::wait4(pid, &mut status, 0, &mut usage), pid, "wait4");
        usage
    };
    let wall_s = start.elapsed().as_secs_f64();
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "{args:?} failed"
    );
    Cost {
        wall_s,
        peak_mb: usage.ru_maxrss as f64 / 1024.0,
    }
}

/// Least-squares slope of log(cost) against log(size).
fn growth_exponent(points: &[(f64, f64)]) -> f64 {
    let logs: Vec<(f64, f64)> = points.iter().map(|(n, c)| (n.ln(), c.ln())).collect();
    let k = logs.len() as f64;
    let (mx, my) = (
        logs.iter().map(|p| p.0).sum::<f64>() / k,
        logs.iter().map(|p| p.1).sum::<f64>() / k,
    );
    let sxy: f64 = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// The cost of the twin and of the idealised model against swarm size, each case a separate
/// process (so that its peak memory is its own), wall time including start-up.
fn cost_table(quick: bool) {
    println!(
        "cost_table: arenas/vswarm_60x40.toml, oracle vision, IR, physics, no recording, 2 threads"
    );
    println!("  robots  simulated s    wall s  wall s per sim s  robot-s per wall s  peak MB");
    let cases: &[(usize, f64)] = if quick {
        &[(10, 60.0), (100, 20.0), (1000, 5.0)]
    } else {
        &[(10, 120.0), (100, 40.0), (1000, 20.0), (10_000, 1.0)]
    };
    let mut points = Vec::new();
    for &(robots, duration) in cases {
        let args: Vec<String> = [
            "run",
            "--arena",
            "arenas/vswarm_60x40.toml",
            "--robots",
            &robots.to_string(),
            "--duration",
            &duration.to_string(),
            "--no-record",
            "--json",
        ]
        .iter()
        .map(|a| a.to_string())
        .collect();
        let cost = measured(&args);
        let per_second = cost.wall_s / duration;
        points.push((robots as f64, per_second));
        println!(
            "  {robots:>6}  {duration:>11.0}  {:>8.2}  {per_second:>16.4}  {:>18.0}  {:>7.0}",
            cost.wall_s,
            robots as f64 * duration / cost.wall_s,
            cost.peak_mb
        );
    }
    println!(
        "  growth exponent of wall s per sim s in robots: {:.2}",
        growth_exponent(&points)
    );

    println!(
        "cost_table: idealised model (vswarm-twin abm, torus), density of the default ten scaled \
         (arena 900 sqrt(N/10) px, start disc 100 sqrt(N/10) px), 2 threads"
    );
    println!("  agents   steps  metrics every    wall s  ms per step  steps per wall s  peak MB");
    let cases: &[(usize, u64, u64)] = if quick {
        &[
            (10, 20_000, 1),
            (10, 20_000, 20_000),
            (100, 1000, 1),
            (100, 2000, 2000),
            (1000, 10, 1),
            (1000, 300, 300),
        ]
    } else {
        &[
            (10, 100_000, 1),
            (10, 100_000, 100_000),
            (100, 2000, 1),
            (100, 10_000, 10_000),
            (1000, 20, 1),
            (1000, 1000, 1000),
        ]
    };
    let (mut with_metrics, mut model_only) = (Vec::new(), Vec::new());
    for &(agents, steps, every) in cases {
        let scale = (agents as f64 / 10.0).sqrt();
        let args: Vec<String> = [
            "abm".to_string(),
            "--agents".into(),
            agents.to_string(),
            "--steps".into(),
            steps.to_string(),
            "--arena-size".into(),
            format!("{}", 900.0 * scale),
            "--init-radius".into(),
            format!("{}", 100.0 * scale),
            "--metrics-every".into(),
            every.to_string(),
            "--transient".into(),
            "0".into(),
            "--json".into(),
        ]
        .to_vec();
        let cost = measured(&args);
        let per_step = cost.wall_s / steps as f64;
        if every == 1 {
            with_metrics.push((agents as f64, per_step));
        } else {
            model_only.push((agents as f64, per_step));
        }
        let every = if every == steps {
            "last step".to_string()
        } else {
            format!("{every} step")
        };
        println!(
            "  {agents:>6}  {steps:>6}  {every:>13}  {:>8.2}  {:>11.4}  {:>16.1}  {:>7.0}",
            cost.wall_s,
            1e3 * per_step,
            1.0 / per_step,
            cost.peak_mb
        );
    }
    println!(
        "  growth exponent of wall s per step in agents: {:.2} with the metrics every step, \
         {:.2} with them at the last step only",
        growth_exponent(&with_metrics),
        growth_exponent(&model_only)
    );
    rendered_frame_among_a_thousand();
}

/// One rendered camera frame (raw fisheye, blur, noise, unwarp, boxes) of a robot among 1000 in
/// the 60 x 40 m arena, against the same robot among its 9 nearest: median of 40 frames each.
fn rendered_frame_among_a_thousand() {
    use vswarm_camera::{FrameCamera, UnwarpMaps};
    use vswarm_render::{Look, RobotCamera, Scene, SceneOptions, render_view};
    use vswarm_spec::load_calibration;
    let arena = load_arena(&root().join("arenas/vswarm_60x40.toml")).expect("arena");
    let model = load_robot_model(&root().join("robot_models/thymio2.toml")).expect("model");
    let k = load_calibration(&root().join("robot_models/calibration/robot1.toml"))
        .expect("calibration");
    let raw = FrameCamera::new(k.fisheye, 320, 200);
    let unwarped = FrameCamera::new(k.unwarped, 320, 200);
    let maps = UnwarpMaps::from_models(&raw, &unwarped);
    let camera = RobotCamera::new(raw, unwarped, maps, model.camera.mount);
    let scene = Scene::new(&arena, &model, &SceneOptions::default());
    let crowd: Vec<[f64; 3]> = (0..1000)
        .map(|i| {
            [
                10.0 + 1.5 * (i % 25) as f64,
                5.0 + 0.75 * (i / 25) as f64,
                0.37 * i as f64,
            ]
        })
        .collect();
    let viewer = 512;
    let mut near: Vec<[f64; 3]> = crowd.clone();
    let eye = crowd[viewer];
    near.sort_by(|a, b| {
        let d = |p: &[f64; 3]| (p[0] - eye[0]).hypot(p[1] - eye[1]);
        d(a).total_cmp(&d(b))
    });
    near.truncate(10);
    let median_ms = |robots: &[[f64; 3]], viewer: usize| {
        let mut times: Vec<f64> = (0..40)
            .map(|k| {
                let start = Instant::now();
                std::hint::black_box(render_view(
                    &scene,
                    robots,
                    viewer,
                    &camera,
                    &Look::default(),
                    k,
                ));
                1e3 * start.elapsed().as_secs_f64()
            })
            .collect();
        times.sort_by(f64::total_cmp);
        times[times.len() / 2]
    };
    let (among_all, among_ten) = (median_ms(&crowd, viewer), median_ms(&near, 0));
    println!(
        "rendered frame + unwarp, 320 x 200, 2 threads: {among_all:.2} ms among 1000 robots in \
         60 x 40 m, {among_ten:.2} ms among the nearest 10 (median of 40)"
    );
}
