//! Physical checks of the simulated Thymio against the measured robots.

use std::path::PathBuf;

use vswarm_physics::{IrTarget, Pose2, Touching, World};
use vswarm_spec::{Arena, RobotModel, load_arena, load_robot_model};

/// The twin's default substep rate.
const SUBSTEP_HZ: f64 = 200.0;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn robot_model() -> RobotModel {
    load_robot_model(&root().join("robot_models/thymio2.toml")).unwrap()
}

fn arena(name: &str) -> Arena {
    load_arena(&root().join(format!("arenas/{name}.toml"))).unwrap()
}

fn run(world: &mut World, seconds: f64) {
    for _ in 0..(seconds * SUBSTEP_HZ).round() as usize {
        world.step();
    }
}

#[test]
fn hundred_units_for_ten_seconds_drive_36_cm_straight() {
    let mut world = World::new(&arena("open_30x30"), &robot_model(), SUBSTEP_HZ);
    let id = world.add_robot(Pose2::new(15.0, 15.0, 0.0), 1.0);
    world.set_motor_targets(id, 100, 100);
    run(&mut world, 10.0);
    let p = world.pose(id);
    let travelled = (p.x - 15.0).hypot(p.y - 15.0);
    assert!((travelled - 0.36).abs() < 0.02, "travelled {travelled} m");
    assert!((p.y - 15.0).abs() < 1e-6 && p.theta.abs() < 1e-6, "{p:?}");
}

#[test]
fn plus_minus_125_spins_in_place_at_48_deg_per_second() {
    let mut world = World::new(&arena("open_30x30"), &robot_model(), SUBSTEP_HZ);
    let id = world.add_robot(Pose2::new(15.0, 15.0, 0.0), 1.0);
    world.set_motor_targets(id, -125, 125);
    run(&mut world, 1.0);
    let (_, rate) = world.velocity(id);
    let deg_s = rate.to_degrees();
    assert!((deg_s - 48.25).abs() < 3.0, "spin {deg_s} deg/s");
    let p = world.pose(id);
    assert!((p.x - 15.0).hypot(p.y - 15.0) < 0.01, "drifted to {p:?}");
}

#[test]
fn full_speed_start_reaches_ninety_percent_in_finite_plausible_time() {
    let mut world = World::new(&arena("open_30x30"), &robot_model(), SUBSTEP_HZ);
    let id = world.add_robot(Pose2::new(15.0, 15.0, 0.0), 1.0);
    world.set_motor_targets(id, 500, 500);
    let full = 500.0 * 0.36 / 1000.0;
    let mut reached = None;
    for k in 1..=(2.0 * SUBSTEP_HZ) as usize {
        world.step();
        if world.velocity(id).0 >= 0.9 * full {
            reached = Some(k as f64 / SUBSTEP_HZ);
            break;
        }
    }
    let t = reached.expect("never reached 90 % of full speed in 2 s");
    assert!(t > 0.05 && t < 1.0, "90 % after {t} s");
}

#[test]
fn a_robot_driving_into_a_wall_stops_there_with_slipping_wheels() {
    let arena = arena("vswarm_9x6");
    let mut world = World::new(&arena, &robot_model(), SUBSTEP_HZ);
    // Facing the wall at x = 9 m from 0.5 m away.
    let id = world.add_robot(Pose2::new(8.5, 3.0, 0.0), 1.0);
    world.set_motor_targets(id, 300, 300);
    let mut deepest: f64 = 0.0;
    for _ in 0..(5.0 * SUBSTEP_HZ) as usize {
        world.step();
        deepest = deepest.max(world.pose(id).x + 0.08 - 9.0);
    }
    // The nose (8 cm ahead of the axle) never goes more than 2 mm into the wall.
    assert!(deepest < 0.002, "penetration {deepest} m");
    let (speed, _) = world.velocity(id);
    assert!(speed.abs() < 0.005, "still moving at {speed} m/s");
    let slip = world.wheels(id).slip();
    assert!(slip.iter().all(|s| *s > 0.09), "wheel slip {slip:?} m/s");
    let p = world.pose(id);
    assert!(p.x + 0.08 > 8.99, "stopped short at {p:?}");
    assert_eq!(
        world.touching(id),
        Touching {
            wall: true,
            robots: vec![]
        }
    );
}

#[test]
fn touching_names_what_a_body_is_pressed_against() {
    let mut world = World::new(&arena("open_30x30"), &robot_model(), SUBSTEP_HZ);
    let a = world.add_robot(Pose2::new(14.5, 15.0, 0.0), 1.0);
    let b = world.add_robot(Pose2::new(15.5, 15.0, std::f64::consts::PI), 1.0);
    let far = world.add_robot(Pose2::new(5.0, 5.0, 0.0), 1.0);
    world.step();
    assert_eq!(world.touching(a), Touching::default());
    world.set_motor_targets(a, 300, 300);
    world.set_motor_targets(b, 300, 300);
    run(&mut world, 6.0);
    assert_eq!(world.touching(a).robots, vec![b]);
    assert_eq!(world.touching(b).robots, vec![a]);
    assert!(!world.touching(a).wall);
    assert_eq!(world.touching(far), Touching::default());
}

#[test]
fn two_robots_meeting_head_on_do_not_overlap() {
    let mut world = World::new(&arena("open_30x30"), &robot_model(), SUBSTEP_HZ);
    let a = world.add_robot(Pose2::new(14.5, 15.0, 0.0), 1.0);
    let b = world.add_robot(Pose2::new(15.5, 15.0, std::f64::consts::PI), 1.0);
    world.set_motor_targets(a, 400, 400);
    world.set_motor_targets(b, 400, 400);
    let mut closest = f64::MAX;
    for _ in 0..(6.0 * SUBSTEP_HZ) as usize {
        world.step();
        let (pa, pb) = (world.pose(a), world.pose(b));
        closest = closest.min((pb.x - pa.x).hypot(pb.y - pa.y));
    }
    // Nose to nose the axles are 16 cm apart.
    assert!(closest > 0.158, "axles came within {closest} m");
    assert!(closest < 0.17, "they never met: {closest} m");
}

#[test]
fn centre_sensor_facing_a_wall_follows_the_response_curve() {
    let model = robot_model();
    let arena = arena("vswarm_9x6");
    let reflectivity = arena.inner_wall.as_ref().unwrap().ir_reflectivity;
    let mut values = Vec::new();
    for gap_cm in [2.0, 4.0, 8.0, 12.0] {
        let mut world = World::new(&arena, &model, SUBSTEP_HZ);
        // Sensor 2 sits 7.95 cm ahead of the axle.
        let x = 9.0 - 0.0795 - gap_cm / 100.0;
        let id = world.add_robot(Pose2::new(x, 3.0, 0.0), 1.0);
        let reading = world.ir_readings(id)[2];
        let expected = reflectivity * world.ir_model().curve(gap_cm / 100.0);
        assert!(
            (reading.value - expected).abs() < 1.0,
            "{gap_cm} cm: {} vs curve {expected}",
            reading.value
        );
        if gap_cm < 9.0 {
            assert_eq!(reading.rays[1].unwrap().target, IrTarget::Wall);
        }
        values.push(reading.value);
    }
    assert!(values.windows(2).all(|w| w[0] > w[1]), "{values:?}");
    assert!(values[0] > 2000.0 && values[3] < 1.0, "{values:?}");
}

/// The whole swarm's readings (grid, in parallel from `PARALLEL_FROM` robots) are each robot's
/// own, in a crowd where most robots see a neighbour and some see nothing, with a removed
/// robot among them.
#[test]
fn every_robots_readings_at_once_are_each_robots_own() {
    let model = robot_model();
    let mut world = World::new(&arena("open_30x30"), &model, SUBSTEP_HZ);
    let robots = 2 * vswarm_physics::PARALLEL_FROM;
    for k in 0..robots {
        // Rows 0.2 m apart, in reach of the sensors, every fifth row 1 m further off.
        let (row, column) = (k / 16, k % 16);
        let y = 5.0 + 0.2 * row as f64 + if row % 5 == 4 { 1.0 } else { 0.0 };
        world.add_robot(
            Pose2::new(5.0 + 0.2 * column as f64, y, 0.3 * k as f64),
            1.0,
        );
    }
    world.remove_robot(17);
    let all = world.ir_readings_all();
    assert_eq!(all.len(), robots);
    assert!(all[17].is_empty());
    let mut seeing = 0;
    for id in world.robot_ids() {
        assert_eq!(all[id], world.ir_readings(id), "robot {id}");
        seeing += usize::from(all[id].iter().any(|r| r.value > 0.0));
    }
    assert!(
        seeing > robots / 2 && seeing < robots - 1,
        "{seeing} robots see something"
    );
}

#[test]
fn sensors_see_other_robots() {
    let model = robot_model();
    let mut world = World::new(&arena("open_30x30"), &model, SUBSTEP_HZ);
    let a = world.add_robot(Pose2::new(15.0, 15.0, 0.0), 1.0);
    let b = world.add_robot(Pose2::new(15.0 + 0.0795 + 0.03 + 0.03, 15.0, 0.0), 1.0);
    let reading = world.ir_readings(a)[2];
    assert_eq!(reading.nearest_target(), Some(IrTarget::Robot(b)));
    assert!(reading.value > 1000.0, "{reading:?}");
    // Nothing behind robot a.
    assert!(world.ir_readings(a)[5].value < 1.0);
    // The ablation: blind to robots, the same sensor reads nothing.
    world.set_ir_sees_robots(false);
    let blind = world.ir_readings(a)[2];
    assert_eq!(blind.nearest_target(), None, "{blind:?}");
    assert!(blind.value < 1.0, "{blind:?}");
}

#[test]
fn sensors_blind_to_robots_still_see_walls() {
    let model = robot_model();
    let mut world = World::new(&arena("vswarm_9x6"), &model, SUBSTEP_HZ);
    world.set_ir_sees_robots(false);
    let id = world.add_robot(Pose2::new(9.0 - 0.0795 - 0.03, 3.0, 0.0), 1.0);
    let reading = world.ir_readings(id)[2];
    assert_eq!(
        reading.nearest_target(),
        Some(IrTarget::Wall),
        "{reading:?}"
    );
    assert!(reading.value > 1000.0, "{reading:?}");
}
