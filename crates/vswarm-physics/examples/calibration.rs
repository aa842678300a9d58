//! Prints the simulated robot's calibration figures next to the measured robots' (the numbers the
//! physical tests check): `cargo run --release -p vswarm-physics --example calibration`.

use std::path::PathBuf;

use vswarm_physics::{Pose2, World};
use vswarm_spec::{load_arena, load_robot_model};

const HZ: f64 = 200.0;

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let model = load_robot_model(&root.join("robot_models/thymio2.toml")).expect("model");
    let open = load_arena(&root.join("arenas/open_30x30.toml")).expect("arena");
    let walled = load_arena(&root.join("arenas/vswarm_9x6.toml")).expect("arena");
    let steps = |s: f64| (s * HZ).round() as usize;

    let mut w = World::new(&open, &model, HZ);
    let id = w.add_robot(Pose2::new(15.0, 15.0, 0.0), 1.0);
    w.set_motor_targets(id, 100, 100);
    (0..steps(10.0)).for_each(|_| w.step());
    let p = w.pose(id);
    println!(
        "100 units for 10 s: {:.2} cm (measured robots: 36 cm), heading drift {:.2e} rad",
        (p.x - 15.0).hypot(p.y - 15.0) * 100.0,
        p.theta
    );

    let mut w = World::new(&open, &model, HZ);
    let id = w.add_robot(Pose2::new(15.0, 15.0, 0.0), 1.0);
    w.set_motor_targets(id, -125, 125);
    (0..steps(2.0)).for_each(|_| w.step());
    println!(
        "+-125 spin: {:.2} deg/s (measured: 48.25 deg/s)",
        w.velocity(id).1.to_degrees()
    );

    let mut w = World::new(&open, &model, HZ);
    let id = w.add_robot(Pose2::new(15.0, 15.0, 0.0), 1.0);
    w.set_motor_targets(id, 500, 500);
    let full = 500.0 * model.motors.forward_mm_s_per_unit / 1000.0;
    let mut k = 0;
    while w.velocity(id).0 < 0.9 * full && k < steps(5.0) {
        w.step();
        k += 1;
    }
    println!(
        "full-speed start: 90 % of {:.0} mm/s after {:.3} s",
        full * 1000.0,
        k as f64 / HZ
    );

    let mut w = World::new(&walled, &model, HZ);
    let id = w.add_robot(Pose2::new(8.5, 3.0, 0.0), 1.0);
    w.set_motor_targets(id, 300, 300);
    let mut deepest: f64 = f64::MIN;
    for _ in 0..steps(5.0) {
        w.step();
        deepest = deepest.max(w.pose(id).x + 0.08 - 9.0);
    }
    let slip = w.wheels(id).slip();
    println!(
        "pushing a wall at 300 units: nose {:.2} mm into the wall at most, speed {:.2} mm/s, wheel slip {:.1} / {:.1} mm/s",
        deepest * 1000.0,
        w.velocity(id).0 * 1000.0,
        slip[0] * 1000.0,
        slip[1] * 1000.0
    );

    let reflect = walled
        .inner_wall
        .as_ref()
        .map_or(1.0, |w| w.ir_reflectivity);
    print!("centre IR sensor facing the inner wall (reflectivity {reflect}):");
    for cm in [2.0, 4.0, 8.0, 12.0] {
        let mut w = World::new(&walled, &model, HZ);
        let id = w.add_robot(Pose2::new(9.0 - 0.0795 - cm / 100.0, 3.0, 0.0), 1.0);
        print!(" {cm} cm -> {:.0}", w.ir_readings(id)[2].value);
    }
    println!();
}
