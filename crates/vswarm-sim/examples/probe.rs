use std::path::PathBuf;
use vswarm_sim::{NoObserver, SimConfig, Simulation};
use vswarm_spec::{load_arena, load_robot_model};
fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut model = load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap();
    let arena = load_arena(&root.join(std::env::var("ARENA").unwrap_or("arenas/vswarm_9x6.toml".into()))).unwrap();
    let a: Vec<f64> = std::env::args().skip(1).map(|x| x.parse().unwrap()).collect();
    // args: alpha0 beta0 fx virtual_fov(0 = auto match) v0
    let fx = a[2];
    model.camera.unwarped_fx = fx; model.camera.unwarped_fy = fx;
    let mut ps = vec![];
    for seed in 0..3 {
        let mut config = SimConfig { duration_s: 600.0, seed, ..SimConfig::default() };
        config.controller.vision = vswarm_controller::VisionParams::paper_with_speed(a[0], a[1], a[4]);
        let vf = if a[3] == 0.0 { 2.0 * (160.0f64 / fx).atan() * 718.0 / 320.0 } else { a[3] };
        config.controller.vpf.virtual_fov_rad = vf;
        let mut sim = Simulation::new(&arena, &model, &config).unwrap();
        sim.run(&mut NoObserver, |_| false);
        let s = sim.summary(300.0).all;
        ps.push((s.polarization.mean, s.largest_cluster.mean, s.mean_distance.mean));
    }
    let n = ps.len() as f64;
    println!("alpha0 {} beta0 {} fx {} vfov {} v0 {}: P {:.3} C {:.2} D {:.2}", a[0], a[1], fx, a[3], a[4],
        ps.iter().map(|p| p.0).sum::<f64>()/n, ps.iter().map(|p| p.1).sum::<f64>()/n, ps.iter().map(|p| p.2).sum::<f64>()/n);
}
