//! A recording as flat tables, one row per robot per sample, for pandas, polars or R.
//!
//! - `poses`: every ground-truth pose sample (`/tf`), with the velocity since the robot's
//!   previous sample and its avoidance cause at that sample.
//! - `status`: every status sample: mode, avoidance cause, the seven IR values, motor targets,
//!   wheel and ground speeds, the vision model's v, dv and dpsi, contacts.
//! - `vision`: every camera cycle: how many boxes the controller got, how many were true, the
//!   visual projection field's set samples, dv and dpsi.
//! - `detections`: every box of every camera cycle, the controller's and the true ones.

use std::f64::consts::{PI, TAU};

use vswarm_controller::PixelBox;
use vswarm_output::{Column, Table};

use crate::reader::Recording;

/// The table names, in the order [`tables`] gives them.
pub const TABLE_NAMES: [&str; 4] = ["poses", "status", "vision", "detections"];

/// Every table of a recording, named as in [`TABLE_NAMES`].
pub fn tables(recording: &Recording) -> Vec<(&'static str, Table)> {
    vec![
        ("poses", poses(recording)),
        ("status", status(recording)),
        ("vision", vision(recording)),
        ("detections", detections(recording)),
    ]
}

/// `a - b` wrapped into (-pi, pi].
fn angle_difference(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    if d > PI { d - TAU } else { d }
}

fn poses(recording: &Recording) -> Table {
    let mut time = Vec::new();
    let mut robot = Vec::new();
    let (mut x, mut y, mut heading) = (Vec::new(), Vec::new(), Vec::new());
    let (mut vx, mut vy, mut turn_rate) = (Vec::new(), Vec::new(), Vec::new());
    let mut cause = Vec::new();
    let mut previous: std::collections::HashMap<usize, (f64, f64, f64, f64)> = Default::default();
    for (k, frame) in recording.poses.iter().enumerate() {
        let avoidance = recording
            .avoidance
            .get(k)
            .filter(|a| a.time.to_bits() == frame.time.to_bits());
        for (id, pose) in &frame.robots {
            time.push(frame.time);
            robot.push(*id as u64);
            x.push(pose.x);
            y.push(pose.y);
            heading.push(pose.theta);
            let velocity = match previous.get(id) {
                Some(&(t, px, py, ph)) if frame.time > t => {
                    let dt = frame.time - t;
                    (
                        (pose.x - px) / dt,
                        (pose.y - py) / dt,
                        angle_difference(pose.theta, ph) / dt,
                    )
                }
                _ => (f64::NAN, f64::NAN, f64::NAN),
            };
            vx.push(velocity.0);
            vy.push(velocity.1);
            turn_rate.push(velocity.2);
            previous.insert(*id, (frame.time, pose.x, pose.y, pose.theta));
            cause.push(avoidance.and_then(|a| {
                let i = a.robots.iter().position(|r| r == id)?;
                a.causes.get(i).cloned().flatten()
            }));
        }
    }
    let mut t = Table::default();
    t.push("time_s", Column::Numbers(time));
    t.push("robot", Column::Counts(robot));
    t.push("x_m", Column::Numbers(x));
    t.push("y_m", Column::Numbers(y));
    t.push("heading_rad", Column::Numbers(heading));
    t.push("vx_m_s", Column::Numbers(vx));
    t.push("vy_m_s", Column::Numbers(vy));
    t.push("turn_rate_rad_s", Column::Numbers(turn_rate));
    t.push("avoidance_cause", Column::OptionalTexts(cause));
    t
}

/// Every item of a per-robot series with its robot id, ordered by time then robot.
fn by_time<M>(
    series: &std::collections::BTreeMap<usize, Vec<M>>,
    time: impl Fn(&M) -> f64,
) -> Vec<(usize, &M)> {
    let mut rows: Vec<(usize, &M)> = series
        .iter()
        .flat_map(|(&id, messages)| messages.iter().map(move |m| (id, m)))
        .collect();
    rows.sort_by(|a, b| time(a.1).total_cmp(&time(b.1)).then(a.0.cmp(&b.0)));
    rows
}

fn status(recording: &Recording) -> Table {
    let rows = by_time(&recording.status, |m| m.time);
    let numbers = |f: &dyn Fn(&crate::StatusMessage) -> f64| {
        Column::Numbers(rows.iter().map(|(_, m)| f(m)).collect())
    };
    let integers = |f: &dyn Fn(&crate::StatusMessage) -> i64| {
        Column::Integers(rows.iter().map(|(_, m)| f(m)).collect())
    };
    let mut t = Table::default();
    t.push("time_s", numbers(&|m| m.time));
    t.push(
        "robot",
        Column::Counts(rows.iter().map(|(id, _)| *id as u64).collect()),
    );
    t.push(
        "mode",
        Column::Texts(rows.iter().map(|(_, m)| m.mode.clone()).collect()),
    );
    t.push(
        "avoidance_cause",
        Column::OptionalTexts(
            rows.iter()
                .map(|(_, m)| m.avoidance_cause.clone())
                .collect(),
        ),
    );
    for sensor in 0..7 {
        t.push(
            &format!("prox_{sensor}"),
            integers(&|m| i64::from(m.prox[sensor])),
        );
    }
    t.push("target_left", integers(&|m| i64::from(m.targets[0])));
    t.push("target_right", integers(&|m| i64::from(m.targets[1])));
    t.push("wheel_speed_left_mm_s", numbers(&|m| m.wheel_speed_mm_s[0]));
    t.push(
        "wheel_speed_right_mm_s",
        numbers(&|m| m.wheel_speed_mm_s[1]),
    );
    t.push(
        "ground_speed_left_mm_s",
        numbers(&|m| m.ground_speed_mm_s[0]),
    );
    t.push(
        "ground_speed_right_mm_s",
        numbers(&|m| m.ground_speed_mm_s[1]),
    );
    t.push("v", numbers(&|m| m.v));
    t.push("dv", numbers(&|m| m.dv));
    t.push("dpsi", numbers(&|m| m.dpsi));
    t.push("x_m", numbers(&|m| m.position_m[0]));
    t.push("y_m", numbers(&|m| m.position_m[1]));
    t.push("heading_rad", numbers(&|m| m.heading_rad));
    t.push(
        "touching_wall",
        Column::Flags(rows.iter().map(|(_, m)| m.touching_wall).collect()),
    );
    t.push(
        "touching_robots",
        Column::Texts(
            rows.iter()
                .map(|(_, m)| {
                    let ids: Vec<String> = m.touching_robots.iter().map(usize::to_string).collect();
                    ids.join(" ")
                })
                .collect(),
        ),
    );
    t
}

fn vision(recording: &Recording) -> Table {
    let rows = by_time(&recording.vision, |m| m.time);
    let mut t = Table::default();
    t.push(
        "capture_time_s",
        Column::Numbers(rows.iter().map(|(_, m)| m.capture_time).collect()),
    );
    t.push(
        "time_s",
        Column::Numbers(rows.iter().map(|(_, m)| m.time).collect()),
    );
    t.push(
        "robot",
        Column::Counts(rows.iter().map(|(id, _)| *id as u64).collect()),
    );
    t.push(
        "detections",
        Column::Counts(
            rows.iter()
                .map(|(_, m)| m.detections.len() as u64)
                .collect(),
        ),
    );
    t.push(
        "true_boxes",
        Column::Counts(rows.iter().map(|(_, m)| m.truth.len() as u64).collect()),
    );
    t.push(
        "field_set_samples",
        Column::Counts(
            rows.iter()
                .map(|(_, m)| m.field_runs.iter().map(|[a, b]| (b - a) as u64).sum())
                .collect(),
        ),
    );
    t.push(
        "field_samples",
        Column::Counts(rows.iter().map(|(_, m)| m.field_len as u64).collect()),
    );
    t.push(
        "dv",
        Column::Numbers(rows.iter().map(|(_, m)| m.dv).collect()),
    );
    t.push(
        "dpsi",
        Column::Numbers(rows.iter().map(|(_, m)| m.dpsi).collect()),
    );
    t
}

/// What made a recording's detections, from its `vision` metadata: the camera oracle, the
/// renderer's exact boxes, or the detector on rendered frames (also for recordings that predate
/// the key).
fn detection_source(recording: &Recording) -> &'static str {
    match recording.metadata.get("vision").map(String::as_str) {
        Some("oracle") => "oracle",
        Some("render+gt" | "render-gt") => "render+gt",
        _ => "detector",
    }
}

fn detections(recording: &Recording) -> Table {
    let source = detection_source(recording);
    let mut boxes: Vec<(f64, f64, usize, &'static str, &PixelBox)> = Vec::new();
    for (id, m) in by_time(&recording.vision, |m| m.time) {
        boxes.extend(
            m.detections
                .iter()
                .map(|b| (m.capture_time, m.time, id, source, b)),
        );
        boxes.extend(
            m.truth
                .iter()
                .map(|b| (m.capture_time, m.time, id, "truth", b)),
        );
    }
    let numbers =
        |f: &dyn Fn(&PixelBox) -> f64| Column::Numbers(boxes.iter().map(|b| f(b.4)).collect());
    let mut t = Table::default();
    t.push(
        "capture_time_s",
        Column::Numbers(boxes.iter().map(|b| b.0).collect()),
    );
    t.push(
        "time_s",
        Column::Numbers(boxes.iter().map(|b| b.1).collect()),
    );
    t.push(
        "robot",
        Column::Counts(boxes.iter().map(|b| b.2 as u64).collect()),
    );
    t.push(
        "source",
        Column::Texts(boxes.iter().map(|b| b.3.to_string()).collect()),
    );
    t.push("xmin_px", numbers(&|b| b.xmin));
    t.push("ymin_px", numbers(&|b| b.ymin));
    t.push("xmax_px", numbers(&|b| b.xmax));
    t.push("ymax_px", numbers(&|b| b.ymax));
    t.push("score", numbers(&|b| b.score));
    t.push(
        "class",
        Column::Counts(boxes.iter().map(|b| u64::from(b.4.class)).collect()),
    );
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angle_differences_wrap_across_pi() {
        assert!((angle_difference(3.1, -3.1) - (6.2 - TAU)).abs() < 1e-12);
        assert!((angle_difference(-3.1, 3.1) - (TAU - 6.2)).abs() < 1e-12);
        assert_eq!(angle_difference(0.5, 0.25), 0.25);
    }
}
