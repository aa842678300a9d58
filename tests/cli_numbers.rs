//! Every numeric option of every command of both programs (`vswarm-twin`, `vswarm-robot`), found
//! from their own `--help`, refuses NaN,
//! infinity and a negative value with exit 2 and one line naming the option, the value and what
//! is allowed (the shared rule, `vswarm_spec::Range`). An option that takes something other than
//! a number is listed below by name, so a new numeric option is walked without being listed.

mod common;

use common::run_for_at_most;

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

/// Options whose value is not a number: paths, names, choices, addresses, pairs.
const NOT_NUMBERS: &[&str] = &[
    "arena",
    "robot-model",
    "params",
    "vision",
    "perception",
    "out",
    "scenario",
    "live",
    "compression",
    "avoidance-fix",
    "models",
    "model",
    "calibration",
    "calibrations",
    "detector-runtime",
    "detector-accelerator",
    "detector-kernels",
    "robot-bin",
    "robot-arg",
    "boundary",
    "update-order",
    "cluster-input",
    "cluster-distance",
    "emit-slurm",
    "shard-dir",
    "twin",
    "idealised",
    "ablation",
    "reference",
    "source",
    "split",
    "format",
    "ladder",
    "alpha0-idealised",
    "alpha0-twin",
    "parameter",
    "json",
    "out-dir",
    "against",
    "check",
    "run",
    "record",
    "speed",
    "backend",
    "connect",
    "controller-config",
    "maps",
    "dbus-address",
    "thymio-node",
    "camera-command",
];

/// Options whose value is a number but may also be a word (checked separately below).
const NUMBER_OR_WORD: &[&str] = &["speed"];

/// The subcommands listed under "Commands:" in `help`, without `help` itself.
fn subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(String::from)
        .collect()
}

/// The options of `help` that take a value, as (name, whether the usage line requires it).
fn value_options(help: &str) -> Vec<(String, bool)> {
    let usage = help
        .lines()
        .find(|l| l.starts_with("Usage:"))
        .unwrap_or_default();
    help.lines()
        .filter_map(|l| {
            // "--threads <N>" or "-j, --threads <N>"
            let l = l.trim_start();
            let l = match l.strip_prefix("--") {
                Some(rest) => rest,
                None => l.strip_prefix('-')?.split_once(", --")?.1,
            };
            let (name, rest) = l.split_once(' ')?;
            (rest.starts_with('<') || rest.starts_with("[<")).then(|| {
                let required = usage.contains(&format!("--{name} <"));
                (name.to_string(), required)
            })
        })
        .collect()
}

/// The usage line's required positional arguments, as a placeholder each.
fn positional_placeholders(help: &str) -> Vec<String> {
    let usage = help
        .lines()
        .find(|l| l.starts_with("Usage:"))
        .unwrap_or_default();
    let mut placeholders = Vec::new();
    let words: Vec<&str> = usage.split_whitespace().collect();
    for (k, word) in words.iter().enumerate() {
        let option_value = k > 0 && words[k - 1].starts_with("--");
        if word.starts_with('<') && word.ends_with('>') && !option_value && *word != "<COMMAND>" {
            placeholders.push("placeholder".to_string());
        }
    }
    placeholders
}

/// The two programs.
const PROGRAMS: [&str; 2] = [
    env!("CARGO_BIN_EXE_vswarm-twin"),
    env!("CARGO_BIN_EXE_vswarm-robot"),
];

fn help_of(program: &str, path: &[String], dir: &Path) -> String {
    let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
    args.push("--help");
    let o = Command::new(program)
        .args(&args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{args:?} --help");
    String::from_utf8(o.stdout).unwrap()
}

/// Every program and command path (`vswarm-twin run`, `vswarm-twin sweep collect`,
/// `vswarm-robot`, ...) with its help text.
fn commands(dir: &Path) -> Vec<(&'static str, Vec<String>, String)> {
    let mut found = Vec::new();
    let mut queue: Vec<(&'static str, Vec<String>)> = Vec::new();
    for program in PROGRAMS {
        let top = help_of(program, &[], dir);
        let subs = subcommands(&top);
        if subs.is_empty() {
            found.push((program, Vec::new(), top));
        }
        queue.extend(subs.into_iter().map(|c| (program, vec![c])));
    }
    while let Some((program, path)) = queue.pop() {
        let help = help_of(program, &path, dir);
        for sub in subcommands(&help) {
            let mut deeper = path.clone();
            deeper.push(sub);
            queue.push((program, deeper));
        }
        found.push((program, path, help));
    }
    found
}

/// Runs `path` with placeholders for what it requires and `--option value`, in an empty
/// directory; a command that has not ended after a few seconds took the value and is stopped.
fn refusal(
    program: &str,
    path: &[String],
    help: &str,
    option: &str,
    value: &str,
    dir: &Path,
) -> Result<String, String> {
    let mut args: Vec<String> = path.to_vec();
    args.extend(positional_placeholders(help));
    for (name, required) in value_options(help) {
        if required && name != option {
            // A value every option takes: a number, a path, a name.
            args.push(format!("--{name}"));
            args.push("0".into());
        }
    }
    args.push(format!("--{option}"));
    args.push(value.into());
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let here = tempfile::tempdir_in(dir).unwrap();
    let o = run_for_at_most(program, &refs, here.path(), Duration::from_secs(10));
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    let one_line = stderr.trim_end().lines().count() == 1;
    let names_it = stderr.contains(&format!("--{option}")) && stderr.contains(value);
    if o.status.code() == Some(2) && one_line && names_it && stderr.contains("expected") {
        Ok(stderr)
    } else {
        Err(format!("{refs:?}: exit {:?}: {stderr}", o.status.code()))
    }
}

#[test]
fn every_numeric_option_refuses_nan_infinity_and_negatives_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let mut walked = BTreeSet::new();
    let mut seen = BTreeSet::new();
    let mut failures = Vec::new();
    for (program, path, help) in commands(dir.path()) {
        for (option, _) in value_options(&help) {
            seen.insert(option.clone());
            if NOT_NUMBERS.contains(&option.as_str()) {
                continue;
            }
            let name = Path::new(program).file_name().unwrap().to_string_lossy();
            let shown = std::iter::once(name.as_ref())
                .chain(path.iter().map(String::as_str))
                .collect::<Vec<_>>()
                .join(" ");
            walked.insert(format!("{shown} --{option}"));
            for value in ["nan", "inf", "-inf", "-1", "-0.5"] {
                if let Err(e) = refusal(program, &path, &help, &option, value, dir.path()) {
                    failures.push(e);
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // Not vacuous: the walk found the options of run, abm, sweep, dataset and sil.
    for expected in [
        "vswarm-twin run --duration",
        "vswarm-twin run --substep-hz",
        "vswarm-twin run --start-spacing",
        "vswarm-twin run --seed",
        "vswarm-twin abm --radius",
        "vswarm-twin abm --beta0",
        "vswarm-twin sweep --target-ci",
        "vswarm-twin dataset --threads",
        "vswarm-twin sil --robot-timeout",
        "vswarm-robot --robot-id",
        "vswarm-robot --control-hz",
        "vswarm-robot --detector-threads",
    ] {
        assert!(
            walked.contains(expected),
            "{expected} not walked: {walked:?}"
        );
    }
    assert!(walked.len() >= 50, "{} options walked", walked.len());
    // The list of non-numeric options names only options that exist.
    let stale: Vec<&&str> = NOT_NUMBERS.iter().filter(|n| !seen.contains(**n)).collect();
    assert!(
        stale.is_empty(),
        "listed but no command has them: {stale:?}"
    );
}

#[test]
fn options_that_take_a_number_or_a_word_refuse_bad_numbers_too() {
    let dir = tempfile::tempdir().unwrap();
    let mut walked = 0;
    for (program, path, help) in commands(dir.path()) {
        for (option, _) in value_options(&help) {
            if !NUMBER_OR_WORD.contains(&option.as_str()) {
                continue;
            }
            for value in ["nan", "inf", "-1"] {
                refusal(program, &path, &help, &option, value, dir.path()).unwrap();
            }
            walked += 1;
        }
    }
    assert!(walked >= 2, "run and sil have --speed");
}
