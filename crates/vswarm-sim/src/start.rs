//! The paper's initial condition: a polarised group centred near a random point close to a wall;
//! a swarm too large for that block is laid out wider along the wall and moved off it, as far as
//! needed, so that any swarm the floor can hold at the start spacing starts.

use std::f64::consts::{FRAC_PI_2, PI};

use rand::Rng;
use rand_distr::{Distribution, Normal};
use vswarm_physics::Pose2;
use vswarm_spec::{Arena, RobotModel};

use crate::config::StartConfig;

/// Clearance kept between robots, and between robots and walls, at the start, m.
const CLEARANCE_M: f64 = 0.02;

/// Places `n` robots on a grid around a point `wall_distance_m` from a randomly chosen side of the
/// floor, all heading along that side (random direction) with some noise. In an arena without walls
/// the group is centred on the floor. A group whose square block does not fit there gets more
/// columns along the wall and is moved away from it until it does; where the group fits as it is,
/// it is placed exactly as the robots' protocol says. Fails, naming the largest swarm that fits,
/// only when the floor cannot hold `n` robots at the spacing.
pub fn place_robots(
    arena: &Arena,
    model: &RobotModel,
    n: usize,
    start: &StartConfig,
    rng: &mut impl Rng,
) -> Result<Vec<Pose2>, String> {
    if n == 0 {
        return Ok(Vec::new());
    }
    let (w, d) = (arena.floor.width_m, arena.floor.depth_m);
    let reach = model.bounding_radius() + CLEARANCE_M;
    let min_gap = 2.0 * model.bounding_radius() + CLEARANCE_M;
    if n > 1 && start.spacing_m < min_gap {
        return Err(format!(
            "cannot place {n} robots: spacing {} m is below the {min_gap:.2} m two robots need",
            start.spacing_m
        ));
    }
    let capacity = grid_capacity(w, reach, start.spacing_m).saturating_mul(grid_capacity(
        d,
        reach,
        start.spacing_m,
    ));
    if n > capacity {
        return Err(format!(
            "cannot place {n} robots: the {w} x {d} m floor holds at most {capacity} at the start \
             spacing of {} m, {reach:.2} m clear of the walls; use --robots {capacity} or fewer, a \
             smaller spacing or a larger arena",
            start.spacing_m
        ));
    }
    let mut cols = (n as f64).sqrt().ceil() as usize;

    // The chosen wall (0: y = 0, 1: y = depth, 2: x = 0, 3: x = width), if there are walls.
    let mut wall = None;
    let (centre, heading) = if arena.inner_wall.is_none() {
        ([w / 2.0, d / 2.0], rng.random::<f64>() * 2.0 * PI)
    } else {
        let side = rng.random_range(0..4);
        let (length, depth) = if side < 2 { (w, d) } else { (d, w) };
        let most_cols = grid_capacity(length, reach, start.spacing_m);
        let most_rows = grid_capacity(depth, reach, start.spacing_m);
        cols = cols.max(n.div_ceil(most_rows)).min(most_cols);
        let half = (cols - 1) as f64 * start.spacing_m / 2.0 + reach;
        let s = half + rng.random::<f64>() * (length - 2.0 * half);
        let k = start.wall_distance_m;
        let sign = if rng.random::<bool>() { 0.0 } else { PI };
        wall = Some(side);
        match side {
            0 => ([s, k], sign),
            1 => ([s, d - k], sign),
            2 => ([k, s], FRAC_PI_2 + sign),
            _ => ([w - k, s], FRAC_PI_2 + sign),
        }
    };

    let noise = Normal::new(0.0, start.heading_noise_deg.to_radians().max(0.0))
        .map_err(|e| format!("heading noise {}: {e}", start.heading_noise_deg))?;
    let (s, c) = heading.sin_cos();
    let mut grid: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            [
                (i % cols) as f64 * start.spacing_m,
                (i / cols) as f64 * start.spacing_m,
            ]
        })
        .collect();
    // Centre the occupied grid cells (the last row may be partly filled) on the chosen point.
    let mean = [
        grid.iter().map(|g| g[0]).sum::<f64>() / n as f64,
        grid.iter().map(|g| g[1]).sum::<f64>() / n as f64,
    ];
    for g in &mut grid {
        g[0] -= mean[0];
        g[1] -= mean[1];
    }
    let mut poses: Vec<Pose2> = grid
        .iter()
        .map(|&[gx, gy]| {
            Pose2::new(
                centre[0] + c * gx - s * gy,
                centre[1] + s * gx + c * gy,
                heading + noise.sample(rng),
            )
        })
        .collect();

    if let Some(side) = wall {
        let axis = if side < 2 { 0 } else { 1 };
        keep_along_the_wall(&mut poses, axis, if axis == 0 { w } else { d }, reach);
        keep_off_the_wall(&mut poses, side, [w, d], reach);
    }
    for (i, p) in poses.iter().enumerate() {
        // A group moved flush to its clearance may sit a rounding error inside it.
        let clear = reach - 1e-9;
        let inside = p.x >= clear && p.y >= clear && p.x <= w - clear && p.y <= d - clear;
        if !inside {
            return Err(format!(
                "cannot place {n} robots: robot {i} at ({:.2}, {:.2}) m is outside the {w} x {d} m floor; \
                 reduce the number of robots, the spacing ({} m) or the wall distance ({} m)",
                p.x, p.y, start.spacing_m, start.wall_distance_m
            ));
        }
    }
    Ok(poses)
}

/// How many grid lines at `spacing` fit across `extent` keeping `reach` from both ends.
fn grid_capacity(extent: f64, reach: f64, spacing: f64) -> usize {
    let free = extent - 2.0 * reach;
    if free < 0.0 {
        0
    } else if spacing <= 0.0 {
        // One robot needs no spacing.
        1
    } else {
        // The tolerance keeps a line that lands exactly on the end.
        (free / spacing + 1e-9).floor() as usize + 1
    }
}

/// Moves the group straight away from wall `side` until every robot keeps `reach` from it: a
/// block deeper than twice the wall distance would otherwise cross the wall. Groups that keep
/// clear already do not move.
fn keep_off_the_wall(poses: &mut [Pose2], side: usize, [w, d]: [f64; 2], reach: f64) {
    let distance = |p: &Pose2| match side {
        0 => p.y,
        1 => d - p.y,
        2 => p.x,
        _ => w - p.x,
    };
    let nearest = poses.iter().map(distance).fold(f64::INFINITY, f64::min);
    if nearest >= reach {
        return;
    }
    let shift = reach - nearest;
    for p in poses {
        match side {
            0 => p.y += shift,
            1 => p.y -= shift,
            2 => p.x += shift,
            _ => p.x -= shift,
        }
    }
}

/// Slides the group along the wall (coordinate `axis`, of `length`) until every robot keeps
/// `reach` from the ends: the centre is drawn for a symmetric block, but a partly filled last row
/// shifts the occupied cells' mean off the block's middle. Groups that already fit do not move.
fn keep_along_the_wall(poses: &mut [Pose2], axis: usize, length: f64, reach: f64) {
    let coord = |p: &Pose2| if axis == 0 { p.x } else { p.y };
    let low = poses.iter().map(coord).fold(f64::INFINITY, f64::min);
    let high = poses.iter().map(coord).fold(f64::NEG_INFINITY, f64::max);
    let shift = if low < reach {
        reach - low
    } else if high > length - reach {
        length - reach - high
    } else {
        return;
    };
    for p in poses {
        if axis == 0 {
            p.x += shift;
        } else {
            p.y += shift;
        }
    }
}
