//! A recording read back with this crate's reader holds exactly what the run reported.

use std::path::PathBuf;

use vswarm_physics::Pose2;
use vswarm_record::{McapRecorder, Recording, RunMetadata};
use vswarm_sim::{Observer, PoseSample, RobotStatus, RunView, SimConfig, Simulation, VisionSample};
use vswarm_spec::{load_arena, load_robot_model};

/// Forwards everything to the recorder and keeps a copy.
struct Tee {
    recorder: McapRecorder,
    poses: Vec<(f64, Vec<(usize, Pose2)>)>,
    status: Vec<RobotStatus>,
    vision: Vec<(usize, f64, usize)>,
}

impl Observer for Tee {
    fn start(&mut self, run: &RunView) {
        self.recorder.start(run);
    }
    fn poses(&mut self, s: &PoseSample) {
        self.poses.push((s.time, s.robots.to_vec()));
        self.recorder.poses(s);
    }
    fn status(&mut self, s: &RobotStatus) {
        self.status.push(s.clone());
        self.recorder.status(s);
    }
    fn vision(&mut self, v: &VisionSample) {
        self.vision.push((v.robot, v.time, v.detections.len()));
        self.recorder.vision(v);
    }
}

#[test]
fn write_read_back_compare_counts_and_values() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let arena = load_arena(&root.join("arenas/vswarm_9x6.toml")).unwrap();
    let model = load_robot_model(&root.join("robot_models/thymio2.toml")).unwrap();
    let config = SimConfig {
        duration_s: 20.0,
        seed: 11,
        ..SimConfig::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rt.mcap");
    let mut metadata = RunMetadata::default();
    metadata.entries.insert("note".into(), "round trip".into());
    let mut tee = Tee {
        recorder: McapRecorder::create(&path, metadata).unwrap(),
        poses: Vec::new(),
        status: Vec::new(),
        vision: Vec::new(),
    };
    let mut sim = Simulation::new(&arena, &model, &config).unwrap();
    sim.run(&mut tee, |_| false);
    tee.recorder.finish().unwrap();

    let rec = Recording::read(&path).unwrap();
    assert_eq!(rec.metadata["note"], "round trip");
    assert_eq!(rec.metadata["seed"], "11");
    assert!(rec.metadata["sim_config"].contains("\"duration_s\":20.0"));

    // 20 s at 30 Hz.
    assert_eq!(tee.poses.len(), 600);
    assert_eq!(rec.poses.len(), tee.poses.len());
    for (read, (time, robots)) in rec.poses.iter().zip(&tee.poses) {
        assert!((read.time - time).abs() < 1e-9);
        assert_eq!(read.robots.len(), robots.len());
        for ((id_r, p_r), (id, p)) in read.robots.iter().zip(robots) {
            assert_eq!(id_r, id);
            assert!((p_r.x - p.x).abs() < 1e-12 && (p_r.y - p.y).abs() < 1e-12);
            let dtheta = (p_r.theta - p.theta).rem_euclid(std::f64::consts::TAU);
            assert!(dtheta.min(std::f64::consts::TAU - dtheta) < 1e-9);
        }
    }
    let status_count: usize = rec.status.values().map(Vec::len).sum();
    assert_eq!(status_count, tee.status.len());
    for s in &tee.status {
        let read = rec.status[&s.robot]
            .iter()
            .find(|m| (m.time - s.time).abs() < 1e-12)
            .unwrap();
        assert_eq!(read.prox, s.prox);
        assert_eq!(read.targets, [s.targets.left, s.targets.right]);
        // Controller quantities are recorded to six decimals.
        assert!(
            (read.dpsi - s.dpsi).abs() <= 5e-7,
            "{} vs {}",
            read.dpsi,
            s.dpsi
        );
        assert!((read.v - s.v).abs() <= 5e-7, "{} vs {}", read.v, s.v);
    }
    let vision_count: usize = rec.vision.values().map(Vec::len).sum();
    assert_eq!(vision_count, tee.vision.len());
    // 5 Hz for 20 s, minus the frames still in flight: about 100 per robot.
    assert!(rec.vision[&0].len() >= 99, "{}", rec.vision[&0].len());
    for &(robot, time, boxes) in &tee.vision {
        let read = rec.vision[&robot]
            .iter()
            .find(|m| (m.time - time).abs() < 1e-12)
            .unwrap();
        assert_eq!(read.detections.len(), boxes);
        assert_eq!(read.field_len, 718);
    }
    assert_eq!(rec.topic_counts["/scene"], 1);
    assert_eq!(rec.topic_counts["/robots/poses"], 600);
    assert_eq!(rec.avoidance.len(), 600);
    // Statuses at 10 Hz: every third pose sample.
    assert_eq!(rec.status[&0].len(), 200);
}
