//! Start placement for swarms of any size: the robots' protocol where its block fits, a wider
//! block moved off the wall where it does not, and a refusal naming the largest swarm that fits.

use std::path::PathBuf;

use rand::SeedableRng;
use vswarm_physics::Pose2;
use vswarm_sim::place_robots;
use vswarm_spec::{Arena, RobotModel, load_arena, load_robot_model};

const SPACING_M: f64 = 0.4;

/// The Thymio's bounding radius (8.00003 cm, to the corner of its hull) and the 2 cm start
/// clearance.
fn reach() -> f64 {
    model().bounding_radius() + 0.02
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn model() -> RobotModel {
    load_robot_model(&root().join("robot_models/thymio2.toml")).unwrap()
}

fn arena(name: &str) -> Arena {
    load_arena(&root().join(format!("arenas/{name}.toml"))).unwrap()
}

fn place(arena: &Arena, n: usize, seed: u64) -> Result<Vec<Pose2>, String> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    place_robots(arena, &model(), n, &Default::default(), &mut rng)
}

/// Distances of the group's nearest robot to the four walls.
fn nearest_to_walls(poses: &[Pose2], [w, d]: [f64; 2]) -> [f64; 4] {
    let min = |f: &dyn Fn(&Pose2) -> f64| poses.iter().map(f).fold(f64::INFINITY, f64::min);
    [
        min(&|p| p.y),
        min(&|p| d - p.y),
        min(&|p| p.x),
        min(&|p| w - p.x),
    ]
}

/// Every robot clear of the walls, no two closer than the spacing, all heading one way.
fn assert_sound_start(poses: &[Pose2], [w, d]: [f64; 2], what: &str) {
    let reach = reach() - 1e-9;
    for p in poses {
        assert!(
            p.x >= reach && p.y >= reach && p.x <= w - reach && p.y <= d - reach,
            "{what}: {p:?} outside"
        );
    }
    // Closest pair by a sweep along x: only robots less than the spacing apart in x can be
    // closer than it.
    let mut by_x: Vec<&Pose2> = poses.iter().collect();
    by_x.sort_by(|a, b| a.x.total_cmp(&b.x));
    let mut closest = f64::INFINITY;
    for (i, a) in by_x.iter().enumerate() {
        for b in by_x[i + 1..].iter().take_while(|b| b.x - a.x < SPACING_M) {
            closest = closest.min((a.x - b.x).hypot(a.y - b.y));
        }
    }
    assert!(
        closest >= SPACING_M - 1e-9,
        "{what}: two robots {closest} m apart"
    );
    let n = poses.len() as f64;
    let (s, c) = poses.iter().fold((0.0, 0.0), |(s, c), p| {
        (s + p.theta.sin(), c + p.theta.cos())
    });
    assert!((s / n).hypot(c / n) > 0.9, "{what}: not polarised");
}

#[test]
fn any_swarm_the_floor_holds_starts_clear_of_the_walls_and_of_each_other() {
    // Capacities at 0.4 m spacing, 0.1000031 m clear of the walls: 9 x 6 m holds 22 x 15 (a
    // 23rd column would need 0.2000062 m more than 22 x 0.4 m), 18 x 12 m 45 x 30, 60 x 40 m
    // 150 x 100 (its full block is checked for a few seeds only).
    for (name, size, capacity) in [
        ("vswarm_9x6", [9.0, 6.0], 330),
        ("vswarm_18x12", [18.0, 12.0], 1350),
        ("vswarm_60x40", [60.0, 40.0], 15000),
    ] {
        let arena = arena(name);
        for n in [
            1,
            2,
            10,
            37,
            50,
            100,
            200,
            capacity / 2,
            capacity - 1,
            capacity,
        ] {
            if n > capacity {
                continue;
            }
            let seeds = if n > 2000 { 2 } else { 12 };
            for seed in 0..seeds {
                let poses = place(&arena, n, seed)
                    .unwrap_or_else(|e| panic!("{name}, {n} robots, seed {seed}: {e}"));
                assert_eq!(poses.len(), n);
                assert_sound_start(&poses, size, &format!("{name}, {n} robots, seed {seed}"));
            }
        }
        let refused = place(&arena, capacity + 1, 0).unwrap_err();
        assert!(
            refused.contains(&format!("holds at most {capacity}"))
                && refused.contains(&format!("--robots {capacity} or fewer")),
            "{refused}"
        );
    }
}

#[test]
fn a_block_that_fits_keeps_the_protocol_and_a_deeper_one_moves_off_the_wall() {
    let arena = arena("vswarm_18x12");
    for seed in 0..200 {
        // 20 robots: 5 x 4 at 0.4 m reach 0.6 m either side of a centre 1 m from the wall.
        let poses = place(&arena, 20, seed).unwrap();
        let cx = poses.iter().map(|p| p.x).sum::<f64>() / 20.0;
        let cy = poses.iter().map(|p| p.y).sum::<f64>() / 20.0;
        assert!(
            [cx, 18.0 - cx, cy, 12.0 - cy]
                .iter()
                .any(|d| (d - 1.0).abs() < 1e-9),
            "seed {seed}: centre ({cx}, {cy}) is 1 m from no wall"
        );
        // 200 robots: 15 x 14 would cross the wall from a centre 1 m off it, so the block stands
        // at the start clearance from the wall it was put at.
        let poses = place(&arena, 200, seed).unwrap();
        let nearest = nearest_to_walls(&poses, [18.0, 12.0]);
        assert!(
            nearest.iter().any(|d| (d - reach()).abs() < 1e-9),
            "seed {seed}: nearest to the walls {nearest:?}"
        );
    }
}

#[test]
fn a_narrow_floor_takes_a_wide_block() {
    // 9 x 6 m: the protocol's square block of 300 (18 x 17) is deeper than the 15 rows the short
    // side holds, so the block widens along a long wall or fills a short one.
    let arena = arena("vswarm_9x6");
    for seed in 0..40 {
        let poses = place(&arena, 300, seed).unwrap();
        assert_sound_start(&poses, [9.0, 6.0], &format!("seed {seed}"));
    }
}
