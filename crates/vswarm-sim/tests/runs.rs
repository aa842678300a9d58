//! Whole twin runs: determinism, placement, oracle geometry and the swarm's behaviour.

use std::path::PathBuf;

use vswarm_physics::Pose2;
use vswarm_sim::{NoObserver, Oracle, SimConfig, Simulation, place_robots};
use vswarm_spec::{Arena, RobotModel, load_arena, load_robot_model};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn model() -> RobotModel {
    load_robot_model(&root().join("robot_models/thymio2.toml")).unwrap()
}

fn arena() -> Arena {
    load_arena(&root().join("arenas/vswarm_9x6.toml")).unwrap()
}

fn run(config: &SimConfig) -> Simulation {
    let mut sim = Simulation::new(&arena(), &model(), config).unwrap();
    sim.run(&mut NoObserver, |_| false);
    sim
}

#[test]
fn same_seed_same_trajectories_other_seed_other_ones() {
    let config = SimConfig {
        duration_s: 20.0,
        seed: 4,
        ..SimConfig::default()
    };
    let a = run(&config).poses();
    let b = run(&config).poses();
    let c = run(&SimConfig { seed: 5, ..config }).poses();
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn robots_start_polarised_near_a_wall_and_inside() {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let arena = arena();
    let model = model();
    let poses = place_robots(&arena, &model, 10, &Default::default(), &mut rng).unwrap();
    let mean_sin: f64 = poses.iter().map(|p| p.theta.sin()).sum::<f64>() / 10.0;
    let mean_cos: f64 = poses.iter().map(|p| p.theta.cos()).sum::<f64>() / 10.0;
    assert!(mean_sin.hypot(mean_cos) > 0.9);
    let cx = poses.iter().map(|p| p.x).sum::<f64>() / 10.0;
    let cy = poses.iter().map(|p| p.y).sum::<f64>() / 10.0;
    let to_walls = [cx, 9.0 - cx, cy, 6.0 - cy];
    assert!(
        to_walls.iter().any(|d| (d - 1.0).abs() < 1e-9),
        "centre {cx}, {cy}: 1 m from no wall"
    );
    let too_many = place_robots(&arena, &model, 400, &Default::default(), &mut rng);
    assert!(too_many.unwrap_err().contains("cannot place 400 robots"));
}

#[test]
fn oracle_sees_a_robot_ahead_centred_and_hides_one_behind_it() {
    let oracle = Oracle::new(&model());
    let robots = vec![
        (0, Pose2::new(1.0, 3.0, 0.0)),
        (1, Pose2::new(2.0, 3.0, 0.0)),
        (2, Pose2::new(3.0, 3.0, 0.0)),
        (3, Pose2::new(0.5, 3.0, 0.0)),
    ];
    let boxes = oracle.truth(0, &robots);
    // Robot 1 dead ahead; robot 2 straight behind it is hidden; robot 3 behind the camera.
    assert_eq!(boxes.len(), 1, "{boxes:?}");
    let b = boxes[0];
    assert_eq!(b.robot, 1);
    let centre = (b.xmin + b.xmax) / 2.0;
    assert!((centre - 160.0).abs() < 0.5, "{b:?}");
    // The widest point of the 11 cm robot at ~0.97 m through fx = 120: about 13.6 px.
    let width = b.xmax - b.xmin;
    assert!((width - 120.0 * 0.11 / 0.97).abs() < 1.5, "{b:?}");
}

#[test]
fn ten_minutes_of_the_default_run_move_the_swarm_together() {
    let sim = run(&SimConfig::default());
    let s = sim.summary(300.0);
    assert!(s.all.polarization.mean > 0.5, "{s:?}");
    // Nobody escaped the arena or overlapped another robot by more than a few mm.
    let poses = sim.poses();
    assert_eq!(poses.len(), 10);
    for (i, (_, a)) in poses.iter().enumerate() {
        assert!(a.x > 0.0 && a.x < 9.0 && a.y > 0.0 && a.y < 6.0, "{a:?}");
        for (_, b) in &poses[i + 1..] {
            assert!((a.x - b.x).hypot(a.y - b.y) > 0.08, "{a:?} {b:?}");
        }
    }
}

#[test]
fn a_robot_turns_towards_a_far_neighbour_ahead_on_its_left() {
    // The neighbour 1.7 m ahead and 28 degrees to the left drives away straight (it sees nobody);
    // the follower's heading must swing left, towards it.
    let poses = [Pose2::new(3.0, 3.0, 0.0), Pose2::new(4.5, 3.8, 0.0)];
    let config = SimConfig {
        duration_s: 20.0,
        ..SimConfig::default()
    };
    let mut sim = Simulation::with_poses(&arena(), &model(), &config, &poses).unwrap();
    sim.run(&mut NoObserver, |_| false);
    let follower = sim.poses()[0].1;
    assert!(follower.theta > 0.05, "follower heading {follower:?}");
    let leader = sim.poses()[1].1;
    assert!(leader.theta.abs() < 0.05, "leader heading {leader:?}");
}
