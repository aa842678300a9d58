use std::path::PathBuf;
use vswarm_sim::{NoObserver, SimConfig, Simulation};
use vswarm_spec::{load_arena, load_robot_model};
fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let model = load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap();
    let arena = load_arena(&root.join("arenas/vswarm_9x6.toml")).unwrap();
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let mut config = SimConfig {
        duration_s: 600.0,
        ..SimConfig::default()
    };
    if args.len() >= 2 {
        config.controller.vision = vswarm_controller::VisionParams::paper(args[0], args[1]);
    }
    let mut sim = Simulation::new(&arena, &model, &config).unwrap();
    let t0 = std::time::Instant::now();
    let mut next = 0.0;
    sim.run(&mut NoObserver, |s| {
        if s.time() >= next {
            let m = s.metrics();
            if !m.is_empty() {
                let i = m.len() - 1;
                println!(
                    "t {:5.0} P {:.2} D {:.2} C {:.0} Ro {:.0}",
                    s.time(),
                    m.polarization[i],
                    m.mean_distance[i],
                    m.largest_cluster[i],
                    m.overlap_percent[i]
                );
            }
            next += 60.0;
        }
        false
    });
    println!("wall {:?}", t0.elapsed());
}
