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
fn ten_robots_fit_the_default_arena_for_every_seed() {
    use rand::SeedableRng;
    let (arena, model) = (arena(), model());
    let reach = model.bounding_radius() + 0.02;
    for seed in 0..2000 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let poses = place_robots(&arena, &model, 10, &Default::default(), &mut rng)
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        for p in &poses {
            assert!(
                p.x >= reach && p.x <= 9.0 - reach && p.y >= reach && p.y <= 6.0 - reach,
                "seed {seed}: {p:?}"
            );
        }
        // The group keeps its grid and its distance from the chosen wall (a group at the end of
        // a wall slides along it, not away from it).
        let d = (poses[1].x - poses[0].x).hypot(poses[1].y - poses[0].y);
        assert!((d - 0.4).abs() < 1e-9, "seed {seed}: spacing {d}");
        let cx = poses.iter().map(|p| p.x).sum::<f64>() / 10.0;
        let cy = poses.iter().map(|p| p.y).sum::<f64>() / 10.0;
        let to_walls = [cx, 9.0 - cx, cy, 6.0 - cy];
        assert!(
            to_walls.iter().any(|w| (w - 1.0).abs() < 1e-9),
            "seed {seed}: centre {cx}, {cy}"
        );
    }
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
    // The widest points of the 11 cm robot (its rear corners, 0.94 m from the camera) through
    // the cylindrical frame's 320/pi px per rad: about 11.9 px.
    let width = b.xmax - b.xmin;
    let expected = 320.0 / std::f64::consts::PI * 2.0 * (0.055f64 / 0.94).atan();
    assert!(
        (width - expected).abs() < 0.05,
        "{b:?}, expected width {expected}"
    );
}

#[test]
fn oracle_sees_half_a_turn_around_the_heading() {
    let oracle = Oracle::new(&model());
    let eye = (0, Pose2::new(3.0, 3.0, 0.0));
    let seen_at = |x: f64, y: f64| oracle.truth(0, &[eye, (1, Pose2::new(x, y, 0.0))]);
    // 80 degrees to the left: near the left edge of the frame (column 160 - 80 * 320 / 180; the
    // box's centre lies 2 px inwards, as the robot's front arc reaches farther than its rear).
    let left = seen_at(
        3.03 + 1.0 * 80f64.to_radians().cos(),
        3.0 + 80f64.to_radians().sin(),
    );
    assert_eq!(left.len(), 1, "{left:?}");
    let centre = (left[0].xmin + left[0].xmax) / 2.0;
    assert!(
        (centre - (160.0 - 80.0 * 320.0 / 180.0)).abs() < 3.0,
        "{left:?}"
    );
    // 90 degrees to the right: cut by the right edge.
    let right = seen_at(3.03, 2.0);
    assert_eq!(right.len(), 1, "{right:?}");
    assert!(
        right[0].xmax == 320.0 && right[0].xmin < 320.0 && right[0].xmin > 310.0,
        "{right:?}"
    );
    // 110 degrees off the heading: out of view.
    let behind = seen_at(
        3.03 + 110f64.to_radians().cos(),
        3.0 - 110f64.to_radians().sin(),
    );
    assert!(behind.is_empty(), "{behind:?}");
}

#[test]
fn ten_minutes_of_the_default_run_keep_robots_inside_and_apart() {
    let sim = run(&SimConfig::default());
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
fn the_paper_parameters_order_the_swarm_beyond_chance_and_turning_does_it() {
    // Random headings give a polarization of about 0.28 for ten robots. Over four seeds the
    // second half of ten minutes must be clearly more ordered, some run must flock (the others
    // lose robots to stand-offs, see docs/findings.md), and the same runs without turning (beta0 = 0)
    // must be clearly less ordered.
    let polarizations = |beta0: f64| -> Vec<f64> {
        (0..4)
            .map(|seed| {
                let mut config = SimConfig {
                    seed,
                    ..SimConfig::default()
                };
                config.controller.vision.bet0 = beta0;
                run(&config).summary(300.0).all.polarization.mean
            })
            .collect()
    };
    let mean = |p: &[f64]| p.iter().sum::<f64>() / p.len() as f64;
    let turning = polarizations(SimConfig::default().controller.vision.bet0);
    let straight = polarizations(0.0);
    let best = turning.iter().cloned().fold(0.0, f64::max);
    assert!(mean(&turning) > 0.5 && best > 0.75, "{turning:?}");
    assert!(
        mean(&turning) > mean(&straight) + 0.15,
        "turning {turning:?}, beta0 = 0 {straight:?}"
    );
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

#[test]
fn ideal_turning_turns_at_the_idealised_rate_where_the_onboard_mapping_barely_turns() {
    // The follower of the test above, 4 s in: it starts at rest, where the onboard mapping
    // cannot turn it; ideal turning turns it at dpsi / 0.31 s whatever its speed.
    let poses = [Pose2::new(3.0, 3.0, 0.0), Pose2::new(4.5, 3.8, 0.0)];
    let heading_after = |ideal_turning: Option<vswarm_sim::IdealTurning>| {
        let config = SimConfig {
            duration_s: 4.0,
            ideal_turning,
            ..SimConfig::default()
        };
        let mut sim = Simulation::with_poses(&arena(), &model(), &config, &poses).unwrap();
        sim.run(&mut NoObserver, |_| false);
        sim.poses()[0].1.theta
    };
    let onboard = heading_after(None);
    let ideal = heading_after(Some(vswarm_sim::IdealTurning::default()));
    assert!(
        ideal > 0.05 && ideal > 5.0 * onboard.abs(),
        "ideal {ideal}, onboard {onboard}"
    );
}

#[test]
fn a_follower_closes_up_to_the_equilibrium_distance_behind_a_leader() {
    // Leader 1.5 m ahead on an open floor: the follower speeds up and settles where the leader's
    // box is about 2 ALP1 wide in the virtual field (~15 px: just under 1 m).
    let open = load_arena(&root().join("arenas/open_30x30.toml")).unwrap();
    let poses = [Pose2::new(10.0, 15.0, 0.0), Pose2::new(11.5, 15.0, 0.0)];
    let config = SimConfig {
        duration_s: 120.0,
        ..SimConfig::default()
    };
    let mut sim = Simulation::with_poses(&open, &model(), &config, &poses).unwrap();
    sim.run(&mut NoObserver, |_| false);
    let p = sim.poses();
    let gap = (p[1].1.x - p[0].1.x).hypot(p[1].1.y - p[0].1.y);
    assert!((0.8..1.1).contains(&gap), "following at {gap} m");
    let (v_follower, _) = sim.world().velocity(0);
    let (v_leader, _) = sim.world().velocity(1);
    assert!(
        (v_follower - v_leader).abs() < 0.002,
        "{v_follower} vs {v_leader} m/s"
    );
}

#[test]
fn the_detector_error_model_misses_small_boxes_and_adds_false_positives() {
    use rand::SeedableRng;
    let mut m = model();
    m.detector.errors.enabled = true;
    m.detector.errors.false_positives_per_frame = 0.5;
    let oracle = Oracle::new(&m);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    // One robot 0.5 m ahead (about 28 px wide, above the 20 px reference: 5 % misses) and one
    // 3 m ahead to the side (about 4 px: mostly missed).
    let robots = vec![
        (0, Pose2::new(1.0, 3.0, 0.0)),
        (1, Pose2::new(1.5, 3.0, 0.0)),
        (2, Pose2::new(4.0, 4.2, 0.0)),
    ];
    let truth = oracle.truth(0, &robots);
    assert_eq!(truth.len(), 2, "{truth:?}");
    let (mut near_seen, mut far_seen, mut extra, frames) = (0, 0, 0, 2000);
    for _ in 0..frames {
        let dets = oracle.detections(&truth, &mut rng);
        for d in &dets {
            let centre = (d.xmin + d.xmax) / 2.0 * 320.0;
            let near_centre = (truth[0].xmin + truth[0].xmax) / 2.0;
            let far_centre = (truth[1].xmin + truth[1].xmax) / 2.0;
            if (centre - near_centre).abs() < 3.0 {
                near_seen += 1;
            } else if (centre - far_centre).abs() < 3.0 {
                far_seen += 1;
            } else {
                extra += 1;
            }
        }
    }
    let near_rate = near_seen as f64 / frames as f64;
    let far_rate = far_seen as f64 / frames as f64;
    let fp_rate = extra as f64 / frames as f64;
    assert!(
        (near_rate - 0.95).abs() < 0.02,
        "near box found in {near_rate} of frames"
    );
    assert!(
        far_rate < near_rate - 0.2,
        "far {far_rate} vs near {near_rate}"
    );
    assert!(
        (fp_rate - 0.5).abs() < 0.1,
        "false positives per frame {fp_rate}"
    );
}

#[test]
fn two_robots_facing_each_other_settle_in_a_stand_off() {
    // The onboard controller slows for a large box ahead and turns only in proportion to its speed
    // (left/right = KAP v (1 +- dpsi / pi)): two robots meeting head-on settle where GAM V0 balances
    // the mass term, a little over half a metre apart, and stay there facing each other, creeping
    // by a few motor units at most (the box grows in whole pixels).
    let open = load_arena(&root().join("arenas/open_30x30.toml")).unwrap();
    let poses = [
        Pose2::new(10.0, 15.0, 0.0),
        Pose2::new(11.5, 15.0, std::f64::consts::PI),
    ];
    let gap_after = |seconds: f64| {
        let config = SimConfig {
            duration_s: seconds,
            ..SimConfig::default()
        };
        let mut sim = Simulation::with_poses(&open, &model(), &config, &poses).unwrap();
        sim.run(&mut NoObserver, |_| false);
        let p = sim.poses();
        let speeds = [sim.world().velocity(0).0, sim.world().velocity(1).0];
        (
            (p[1].1.x - p[0].1.x).hypot(p[1].1.y - p[0].1.y),
            speeds,
            p[0].1.theta,
        )
    };
    let (early, _, _) = gap_after(200.0);
    let (late, speeds, heading) = gap_after(300.0);
    assert!((0.5..0.75).contains(&late), "stand-off at {late} m");
    assert!((late - early).abs() < 0.01, "gap {early} m then {late} m");
    assert!(
        speeds.iter().all(|v| v.abs() < 0.003),
        "speeds {speeds:?} m/s"
    );
    assert!(heading.abs() < 0.05, "heading {heading}");
}

/// Robots started 20 cm apart avoid each other now and then (0.27 % of robot-time here); with the
/// IR sensors blind to robots (the ablation) none ever avoids a robot, so R_o^exp is 0.
#[test]
fn ir_blind_to_robots_leaves_no_robot_avoidance() {
    let crowded = SimConfig {
        duration_s: 60.0,
        seed: 12107104031289375422,
        start: vswarm_sim::StartConfig {
            spacing_m: 0.2,
            ..Default::default()
        },
        ..SimConfig::default()
    };
    let seeing = run(&crowded).summary(0.0).all.overlap_percent.mean;
    let blind = run(&SimConfig {
        ir_sees_robots: false,
        ..crowded
    })
    .summary(0.0)
    .all
    .overlap_percent
    .mean;
    assert!(seeing > 0.0, "R_o^exp {seeing} % with robots seen");
    assert_eq!(blind, 0.0);
}
