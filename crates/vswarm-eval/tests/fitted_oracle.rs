//! The oracle driven by the shipped fitted perception, used as fitted, reproduces the fit's recall
//! by box height on fresh scenes; and a fitted file is refused when it is of another format, lacks
//! a key or holds a probability outside [0, 1].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vswarm_controller::DetectionConfig;
use vswarm_eval::{FitTally, random_scene};
use vswarm_physics::Pose2;
use vswarm_sim::Oracle;
use vswarm_spec::{load_arena, load_fitted_perception, load_robot_model, parse_fitted_perception};

/// Fresh scenes of the check: enough that every judged bin holds hundreds of boxes.
const SCENES: usize = 20_000;
/// Bins with fewer true boxes (in the fit or the fresh scenes) are not judged.
const JUDGED_BOXES: usize = 200;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn shipped() -> PathBuf {
    root().join("robot_models/perception/thymio_ssd_fitted.toml")
}

#[test]
fn the_fitted_oracle_reproduces_the_fitted_recall_by_height() {
    let fitted = load_fitted_perception(&shipped()).unwrap();
    let model = load_robot_model(&root().join("robot_models/thymio2.toml")).unwrap();
    let arena = load_arena(&root().join("arenas/vswarm_9x6.toml")).unwrap();
    let oracle = Oracle::new(&model).with_fitted(Arc::new(fitted.clone()));
    let frame = [model.camera.width_px as f64, model.camera.height_px as f64];
    let onboard = DetectionConfig {
        max_detections: model.detector.max_detections,
        score_threshold: model.detector.score_threshold,
        frame_width: frame[0],
        frame_height: frame[1],
        ..DetectionConfig::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(fitted.provenance.seed.wrapping_add(1_000_003));
    let mut tally = FitTally::default();
    for _ in 0..SCENES {
        let others = rng.random_range(1..=9);
        let scene = random_scene(&arena, others, &mut rng);
        let poses: Vec<(usize, Pose2)> = scene
            .robots
            .iter()
            .enumerate()
            .map(|(k, r)| (k, Pose2::new(r[0], r[1], r[2])))
            .collect();
        let truth = oracle.truth(0, &poses);
        let drawn = onboard.postprocess(&oracle.detections(&truth, &mut rng));
        tally.add_frame(&truth, &drawn, frame, |_| false);
    }
    let fresh = tally.finish(fitted.provenance.clone());
    let mut judged = 0;
    for (now, then) in fresh.by_height.iter().zip(&fitted.by_height) {
        println!(
            "from {:>4} px: fitted {:.3} ({:>5} boxes), oracle {:.3} ({:>5} boxes)",
            then.height_from_px, then.recall, then.boxes, now.recall, now.boxes
        );
        if now.boxes < JUDGED_BOXES || then.boxes < JUDGED_BOXES {
            continue;
        }
        judged += 1;
        assert!(
            (now.recall - then.recall).abs() <= 0.05,
            "boxes from {} px: fitted recall {:.3} ({} boxes), oracle {:.3} ({} boxes)",
            then.height_from_px,
            then.recall,
            then.boxes,
            now.recall,
            now.boxes
        );
    }
    assert!(judged >= 6, "only {judged} height bins hold enough boxes");
    let found: f64 = fresh.by_height.iter().map(|b| b.recall).sum();
    assert!(found > 0.0, "the fitted oracle found nothing");
}

fn refusal(edit: impl Fn(String) -> String) -> String {
    let text = std::fs::read_to_string(shipped()).unwrap();
    parse_fitted_perception(&edit(text))
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_fitted_files_are_refused_with_the_key_at_fault() {
    let other_format = refusal(|t| t.replacen("format = 1", "format = 7", 1));
    assert!(
        other_format.contains("key `format`") && other_format.contains("7"),
        "{other_format}"
    );
    let missing = refusal(|t| {
        t.lines()
            .filter(|l| !l.starts_with("model_sha256"))
            .collect::<Vec<_>>()
            .join("\n")
    });
    assert!(missing.contains("model_sha256"), "{missing}");
    let improbable = refusal(|t| {
        let at = t.find("found = ").unwrap();
        let end = at + t[at..].find('\n').unwrap();
        format!("{}found = 1.5{}", &t[..at], &t[end..])
    });
    assert!(
        improbable.contains("detection.cells[0].found") && improbable.contains("[0, 1]"),
        "{improbable}"
    );
}
