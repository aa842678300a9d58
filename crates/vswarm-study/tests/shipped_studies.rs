//! Every study file shipped in `studies/` loads and builds every run's configuration, and the
//! beta0 report's twin studies share the twin's seeds, repetition by repetition.

use std::path::{Path, PathBuf};

use vswarm_study::{ModelKind, Study};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn study_files(dir: &Path, found: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            study_files(&path, found);
        } else if path.extension().is_some_and(|e| e == "toml")
            && path.file_name() != Some("ladder.toml".as_ref())
        {
            found.push(path);
        }
    }
}

fn load(path: &Path) -> Study {
    let defaults = (
        root().join("arenas/vswarm_9x6.toml"),
        root().join("robot_models/thymio2.toml"),
    );
    Study::load(path, (&defaults.0, &defaults.1))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn every_shipped_study_builds_every_run() {
    let mut files = Vec::new();
    study_files(&root().join("studies"), &mut files);
    assert!(files.len() > 20, "{files:?}");
    for path in files {
        let study = load(&path);
        let (arena, robot) = match study.model {
            ModelKind::Abm => (None, None),
            ModelKind::Twin(_) => (
                Some(vswarm_spec::load_arena(&study.arena).unwrap()),
                Some(vswarm_spec::load_robot_model(&study.robot_model).unwrap()),
            ),
        };
        vswarm_study::sweep::setups(&study, arena.as_ref(), robot.as_ref(), &study.runs())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

#[test]
fn the_beta0_reports_twin_studies_share_the_twins_seeds() {
    let dir = root().join("studies/beta0_report");
    let seeds = |name: &str| -> Vec<u64> {
        let study = load(&dir.join(name));
        let mut by_repetition: Vec<u64> = Vec::new();
        for run in study.runs() {
            match by_repetition.get(run.repetition as usize) {
                Some(&seed) => assert_eq!(seed, run.seed, "{name}: one seed per repetition"),
                None => by_repetition.push(run.seed),
            }
        }
        by_repetition
    };
    let twin = seeds("twin.toml");
    for name in [
        "ideal_turning.toml",
        "no_robot_avoidance.toml",
        "exact_perception.toml",
        "fixed_controller.toml",
        "fitted_perception.toml",
    ] {
        let other = seeds(name);
        assert_eq!(other[..], twin[..other.len()], "{name}");
    }
}
