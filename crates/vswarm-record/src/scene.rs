//! Foxglove messages of the scene: arena and robot shapes, robot transforms and poses.

use foxglove::messages::{
    Color, CubePrimitive, FrameTransform, Pose, PosesInFrame, Quaternion, SceneEntity,
    SceneEntityDeletion, SceneUpdate, Timestamp, Vector3, scene_entity_deletion,
};
use vswarm_physics::Pose2;
use vswarm_spec::{Arena, RobotModel};

use crate::robot_frame;

/// The frame of the arena (the floor's corner, x along its width, z up).
pub const WORLD_FRAME: &str = "world";

pub(crate) fn timestamp(nanos: u64) -> Timestamp {
    Timestamp::new(
        (nanos / 1_000_000_000) as u32,
        (nanos % 1_000_000_000) as u32,
    )
}

fn yaw(theta: f64) -> Quaternion {
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: (theta / 2.0).sin(),
        w: (theta / 2.0).cos(),
    }
}

fn cube(centre: [f64; 3], size: [f64; 3], colour: [f64; 3], yaw_rad: f64) -> CubePrimitive {
    CubePrimitive {
        pose: Some(Pose {
            position: Some(Vector3 {
                x: centre[0],
                y: centre[1],
                z: centre[2],
            }),
            orientation: Some(yaw(yaw_rad)),
        }),
        size: Some(Vector3 {
            x: size[0],
            y: size[1],
            z: size[2],
        }),
        color: Some(Color {
            r: colour[0],
            g: colour[1],
            b: colour[2],
            a: 1.0,
        }),
    }
}

/// The arena's floor and walls, and one frame-locked entity per robot.
pub(crate) fn scene(
    arena: &Arena,
    model: &RobotModel,
    robots: &[usize],
    nanos: u64,
) -> SceneUpdate {
    let (w, d) = (arena.floor.width_m, arena.floor.depth_m);
    let mut cubes = vec![cube(
        [w / 2.0, d / 2.0, -0.005],
        [w, d, 0.01],
        arena.floor.colour,
        0.0,
    )];
    for wall in arena.walls() {
        let (t, g, h) = (wall.thickness_m, wall.gap_m, wall.height_m);
        let long = w + 2.0 * (g + t);
        let short = d + 2.0 * (g + t);
        cubes.push(cube(
            [w / 2.0, -g - t / 2.0, h / 2.0],
            [long, t, h],
            wall.colour,
            0.0,
        ));
        cubes.push(cube(
            [w / 2.0, d + g + t / 2.0, h / 2.0],
            [long, t, h],
            wall.colour,
            0.0,
        ));
        cubes.push(cube(
            [-g - t / 2.0, d / 2.0, h / 2.0],
            [t, short, h],
            wall.colour,
            0.0,
        ));
        cubes.push(cube(
            [w + g + t / 2.0, d / 2.0, h / 2.0],
            [t, short, h],
            wall.colour,
            0.0,
        ));
    }
    let mut entities = vec![SceneEntity {
        timestamp: Some(timestamp(nanos)),
        frame_id: WORLD_FRAME.into(),
        id: "arena".into(),
        cubes,
        ..Default::default()
    }];
    let b = &model.body;
    let (xs, ys) = (
        b.footprint.iter().map(|p| p[0]),
        b.footprint.iter().map(|p| p[1]),
    );
    let (x0, x1) = (
        xs.clone().fold(f64::MAX, f64::min),
        xs.fold(f64::MIN, f64::max),
    );
    let (y0, y1) = (
        ys.clone().fold(f64::MAX, f64::min),
        ys.fold(f64::MIN, f64::max),
    );
    let (cx, len, wid) = ((x0 + x1) / 2.0, x1 - x0, y1 - y0);
    let scaffold = b.height_m - b.thymio_height_m;
    for &id in robots {
        entities.push(SceneEntity {
            timestamp: Some(timestamp(nanos)),
            frame_id: robot_frame(id),
            id: robot_frame(id),
            frame_locked: true,
            cubes: vec![
                cube(
                    [cx, 0.0, b.thymio_height_m / 2.0],
                    [len, wid, b.thymio_height_m],
                    [0.95, 0.95, 0.95],
                    0.0,
                ),
                cube(
                    [cx, 0.0, b.thymio_height_m + scaffold / 2.0],
                    [0.6 * len, 0.6 * wid, scaffold],
                    [0.3, 0.5, 0.3],
                    0.0,
                ),
            ],
            ..Default::default()
        });
    }
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

/// World-to-robot transforms of the robots present.
pub(crate) fn transforms(robots: &[(usize, Pose2)], nanos: u64) -> Vec<FrameTransform> {
    robots
        .iter()
        .map(|&(id, p)| FrameTransform {
            timestamp: Some(timestamp(nanos)),
            parent_frame_id: WORLD_FRAME.into(),
            child_frame_id: robot_frame(id),
            translation: Some(Vector3 {
                x: p.x,
                y: p.y,
                z: 0.0,
            }),
            rotation: Some(yaw(p.theta)),
        })
        .collect()
}

/// The robots' poses in the world frame.
pub(crate) fn poses(robots: &[(usize, Pose2)], nanos: u64) -> PosesInFrame {
    PosesInFrame {
        timestamp: Some(timestamp(nanos)),
        frame_id: WORLD_FRAME.into(),
        poses: robots
            .iter()
            .map(|&(_, p)| Pose {
                position: Some(Vector3 {
                    x: p.x,
                    y: p.y,
                    z: 0.0,
                }),
                orientation: Some(yaw(p.theta)),
            })
            .collect(),
    }
}

/// A robot's heading from a yaw quaternion.
pub(crate) fn heading_of(q: &Quaternion) -> f64 {
    2.0 * q.z.atan2(q.w)
}

/// The scene after robots entered or left: every present robot's entity again, and the removal
/// of the entities of `gone`.
pub(crate) fn scene_change(
    arena: &Arena,
    model: &RobotModel,
    present: &[usize],
    gone: &[usize],
    nanos: u64,
) -> SceneUpdate {
    let mut update = scene(arena, model, present, nanos);
    update.deletions = gone
        .iter()
        .map(|&id| SceneEntityDeletion {
            timestamp: Some(timestamp(nanos)),
            r#type: scene_entity_deletion::Type::MatchingId as i32,
            id: robot_frame(id),
        })
        .collect();
    update
}
