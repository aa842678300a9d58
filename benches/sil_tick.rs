//! The cost of software in the loop: one simulated minute of ten robots with oracle vision, run
//! in process and with each controller in its own `vswarm-robot` process over the lockstep link
//! (the baseline of the same invocation); the difference per controller tick is the lockstep
//! overhead. A bench command (`cargo bench --bench sil_tick`), not criterion: each run is long.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use vswarm_sil::{FleetOptions, RobotFleet};
use vswarm_sim::{NoObserver, SimConfig, Simulation};
use vswarm_spec::{load_arena, load_robot_model};

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let arena = load_arena(&root.join("arenas/vswarm_9x6.toml")).expect("arena");
    let model = load_robot_model(&root.join("robot_models/thymio2.toml")).expect("model");
    let config = SimConfig {
        duration_s: 60.0,
        ..SimConfig::default()
    };
    let ticks = config.duration_s * config.control_hz;
    let dir = tempfile::tempdir().expect("temp dir");
    println!("sil_tick: 10 robots, oracle vision, 60 simulated s, {ticks} controller ticks");
    for round in 0..3 {
        let start = Instant::now();
        let mut sim = Simulation::new(&arena, &model, &config).expect("setup");
        sim.run(&mut NoObserver, |_| false);
        let in_process = start.elapsed().as_secs_f64();

        let start = Instant::now();
        let sim = Simulation::new(&arena, &model, &config).expect("setup");
        let config_path = dir.path().join("controller.json");
        std::fs::write(
            &config_path,
            serde_json::to_string(&sim.onboard_controller_config()).expect("json"),
        )
        .expect("write");
        let fleet = RobotFleet::start(
            config.robots,
            FleetOptions {
                robot_bin: PathBuf::from(env!("CARGO_BIN_EXE_vswarm-robot")),
                common_args: vec![
                    "--controller-config".into(),
                    config_path.display().to_string(),
                ],
                robot_args: std::sync::Arc::new(|_| Vec::new()),
                timeout: Duration::from_secs(10),
                frames: false,
                socket_dir: dir.path().to_path_buf(),
            },
        )
        .expect("fleet");
        let connected = start.elapsed().as_secs_f64();
        let mut sim = sim.with_remote_brains(Box::new(fleet));
        sim.run(&mut NoObserver, |_| false);
        drop(sim);
        let sil = start.elapsed().as_secs_f64();
        println!(
            "  round {round}: in process {in_process:.3} s, sil {sil:.3} s (start-up {connected:.3} s): {:.1} us lockstep overhead per tick",
            (sil - connected - in_process) / ticks * 1e6
        );
    }
}
