//! Every number in the project's own description files (robot model, arena, scenario, dataset
//! spec, studies) set to NaN or infinity in turn is refused by the command that reads it: exit 2,
//! one line naming the key. The files are walked, so a new key is covered without being listed
//! (of a long array, its first and last element).

mod common;

use std::path::Path;
use std::time::Duration;

use common::run_for_at_most;

use toml::Value;

/// A file, and the command line that reads it (`FILE` stands for the changed copy).
const FILES: &[(&str, &[&str])] = &[
    (
        "robot_models/thymio2.toml",
        &[
            "run",
            "--robot-model",
            "FILE",
            "--duration",
            "1",
            "--no-record",
        ],
    ),
    (
        "arenas/vswarm_9x6.toml",
        &["run", "--arena", "FILE", "--duration", "1", "--no-record"],
    ),
    (
        "scenarios/join_and_leave.toml",
        &[
            "run",
            "--scenario",
            "FILE",
            "--duration",
            "1",
            "--no-record",
        ],
    ),
    (
        "datasets/randomised.toml",
        &["dataset", "FILE", "--out", "out", "--no-progress"],
    ),
    (
        "robot_models/perception/thymio_ssd_fitted.toml",
        &[
            "run",
            "--perception",
            "FILE",
            "--duration",
            "1",
            "--no-record",
        ],
    ),
    (
        "studies/robot_beta0_abm.toml",
        &["sweep", "FILE", "--no-progress"],
    ),
    (
        "studies/robot_alpha0_twin.toml",
        &["sweep", "FILE", "--no-progress"],
    ),
];

/// Paths (as key names, with array indices) of every number in `value`; of an array longer
/// than eight, the first and the last.
fn number_paths(value: &Value, path: &mut Vec<String>, found: &mut Vec<Vec<String>>) {
    match value {
        Value::Table(t) => {
            for (k, v) in t {
                path.push(k.clone());
                number_paths(v, path, found);
                path.pop();
            }
        }
        Value::Array(a) => {
            // Of a long table of numbers (a fitted perception's), its two ends.
            let last = a.len().saturating_sub(1);
            let ends = a.len() > 8;
            for (i, v) in a.iter().enumerate() {
                if ends && i != 0 && i != last {
                    continue;
                }
                path.push(i.to_string());
                number_paths(v, path, found);
                path.pop();
            }
        }
        Value::Integer(_) | Value::Float(_) => found.push(path.clone()),
        _ => {}
    }
}

fn leaf<'a>(value: &'a mut Value, path: &[String]) -> &'a mut Value {
    path.iter().fold(value, |v, key| match v {
        Value::Table(t) => t.get_mut(key).unwrap(),
        Value::Array(a) => &mut a[key.parse::<usize>().unwrap()],
        _ => unreachable!(),
    })
}

#[test]
fn every_number_of_every_description_file_refuses_nan_and_infinity() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut failures = Vec::new();
    let mut walked = 0;
    for (file, command) in FILES {
        let original: Value = toml::from_str(&std::fs::read_to_string(root.join(file)).unwrap())
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        let mut paths = Vec::new();
        number_paths(&original, &mut Vec::new(), &mut paths);
        assert!(!paths.is_empty(), "{file} has no numbers");
        for path in paths {
            let key = path
                .iter()
                .rev()
                .find(|k| k.parse::<usize>().is_err())
                .unwrap()
                .clone();
            for bad in [f64::NAN, f64::INFINITY] {
                let dir = tempfile::tempdir().unwrap();
                let mut changed = original.clone();
                *leaf(&mut changed, &path) = Value::Float(bad);
                let name = Path::new(file).file_name().unwrap();
                let copy = dir.path().join(name);
                std::fs::write(&copy, toml::to_string(&changed).unwrap()).unwrap();
                let copy = copy.to_str().unwrap();
                let args: Vec<&str> = command
                    .iter()
                    .map(|a| if *a == "FILE" { copy } else { a })
                    .collect();
                let out = run_for_at_most(
                    env!("CARGO_BIN_EXE_vswarm-twin"),
                    &args,
                    dir.path(),
                    Duration::from_secs(20),
                );
                let (code, stderr) = (out.status.code(), String::from_utf8_lossy(&out.stderr));
                let one_line = stderr.trim_end().lines().count() == 1;
                if !(code == Some(2) && one_line && stderr.contains(&key)) {
                    failures.push(format!(
                        "{file} {} = {bad}: exit {code:?}: {}",
                        path.join("."),
                        stderr.trim_end()
                    ));
                }
                walked += 1;
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(walked >= 300, "{walked} cases");
}
