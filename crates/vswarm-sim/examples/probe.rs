use std::path::PathBuf;
use vswarm_sim::{NoObserver, SimConfig, Simulation};
use vswarm_spec::{load_arena, load_robot_model};
fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let model = load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap();
    let arena = load_arena(&root.join("arenas/vswarm_9x6.toml")).unwrap();
    let config = SimConfig {
        duration_s: 3600.0,
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(&arena, &model, &config).unwrap();
    let t0 = std::time::Instant::now();
    let mut next = 300.0;
    let mut last = 0.0;
    sim.run(&mut NoObserver, |s| {
        if s.time() >= next {
            let m = s.metrics();
            let i = m.len() - 1;
            let e = t0.elapsed().as_secs_f64();
            println!(
                "t {:5.0} wall {:.2} (+{:.2}) P {:.2} D {:.2} C {:.0}",
                s.time(),
                e,
                e - last,
                m.polarization[i],
                m.mean_distance[i],
                m.largest_cluster[i]
            );
            last = e;
            next += 300.0;
        }
        false
    });
}
