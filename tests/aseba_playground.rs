//! The onboard binary on Aseba's own Thymio: `vswarm-robot --backend thymio` against
//! `asebaplayground` and `asebamedulla` on a private bus (`tests/aseba_stack`), its camera a
//! command streaming I420 frames rendered by the twin (`view --i420`). It must read prox through
//! medulla, set motor targets the simulated robot follows, avoid the wall it faces, show its mode on
//! the top LEDs, and end with a named error and exit 2 when the bus, the node or medulla is
//! missing. The figures it prints are in docs/testing.md.

mod aseba_stack;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use aseba_stack::{AsebaStack, available};
use vswarm_spec::models::models_for_test;

const MODEL: &str = "thymio_ssd_fpnlite320_unwarped_uint8.tflite";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn robot(args: &[&str], stderr: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_vswarm-robot"))
        .args(["--robot-id", "0", "--backend", "thymio"])
        .args(args)
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(stderr).unwrap())
        .spawn()
        .unwrap()
}

/// Waits for `child` to end, at most `limit`; its exit code.
fn exit_code(child: &mut Child, limit: Duration) -> Option<i32> {
    let start = Instant::now();
    while start.elapsed() < limit {
        if let Some(status) = child.try_wait().unwrap() {
            return status.code();
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = child.kill();
    None
}

/// Whether this binary has the thymio backend; if not, why the test is skipped (a failure under
/// CI, whose test command builds with `--all-features`).
fn has_thymio_backend(test: &str) -> bool {
    let o = Command::new(env!("CARGO_BIN_EXE_vswarm-robot"))
        .args([
            "--robot-id",
            "0",
            "--backend",
            "thymio",
            "--dbus-address",
            "unix:path=/none",
        ])
        .output()
        .unwrap();
    let built_without = String::from_utf8_lossy(&o.stderr).contains("without the `thymio` feature");
    if built_without {
        assert!(
            std::env::var("CI").is_err(),
            "{test}: CI builds with --all-features"
        );
        eprintln!("skipped {test}: vswarm-robot was built without the thymio feature");
    }
    !built_without
}

/// One reading of the simulated Thymio, taken through medulla while the robot runs.
struct Sample {
    prox: Vec<i64>,
    targets: [i64; 2],
    speeds: [i64; 2],
    leds: Vec<i64>,
}

fn sample(stack: &AsebaStack) -> Option<Sample> {
    let one = |v: &str| stack.get(v).ok()?.first().copied();
    Some(Sample {
        prox: stack.get("prox.horizontal").ok()?,
        targets: [one("motor.left.target")?, one("motor.right.target")?],
        speeds: [one("motor.left.speed")?, one("motor.right.speed")?],
        leds: stack.get("vswarm_leds_shown").unwrap_or_default(),
    })
}

#[test]
fn the_onboard_binary_drives_aseba_s_thymio_to_the_wall_and_avoids_it() {
    const TEST: &str = "aseba playground drive";
    if !available(TEST) || !has_thymio_backend(TEST) {
        return;
    }
    let Some(models) = models_for_test(&root(), MODEL, TEST) else {
        return;
    };
    // The Thymio 25 cm from the wall at y = 0, facing it (the onboard speed ramps up over
    // seconds: it reaches the wall after about 14 s).
    let stack = AsebaStack::start([150.0, 100.0], [75.0, 25.0, -std::f64::consts::FRAC_PI_2]);
    // The fake's variable list is the playground Thymio's (before any script is loaded).
    let fake: Vec<String> =
        include_str!("../crates/vswarm-robot/tests/fake_thymio/thymio_variables.txt")
            .lines()
            .map(String::from)
            .collect();
    assert_eq!(stack.variables(), fake, "the fake Thymio's variables");

    // A frame of five robots rendered by the twin through robot 1's fisheye, as the camera's bytes.
    let frames = stack.dir.path().join("frames");
    std::fs::create_dir(&frames).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_vswarm-twin"))
        .args([
            "view",
            "--seed",
            "3",
            "--robots",
            "5",
            "--no-detector",
            "--i420",
        ])
        .arg("--out-dir")
        .arg(&frames)
        .arg("--models")
        .arg(&models)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let frame = frames.join("raw.i420");
    assert_eq!(std::fs::metadata(&frame).unwrap().len(), 320 * 200 * 3 / 2);
    let camera = format!("while :; do cat '{}'; sleep 0.2; done", frame.display());
    let maps = models.join("calibration/robot1_unwarp_maps.npz");
    let stderr = stack.log("robot.err");
    let mut child = robot(
        &[
            "--dbus-address",
            &stack.address,
            "--camera-command",
            &camera,
            "--model",
            &models.join(MODEL).to_string_lossy(),
            "--maps",
            &maps.to_string_lossy(),
        ],
        &stderr,
    );

    let start = Instant::now();
    let mut samples = Vec::new();
    let mut avoiding_since = None;
    while start.elapsed() < Duration::from_secs(40) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "{}",
            std::fs::read_to_string(&stderr).unwrap()
        );
        if let Some(s) = sample(&stack) {
            samples.push(s);
        }
        let log = std::fs::read_to_string(&stderr).unwrap();
        if avoiding_since.is_none() && log.contains("mode Avoiding") {
            avoiding_since = Some(samples.len());
        }
        if avoiding_since.is_some_and(|at| samples.len() > at + 15) {
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let log = std::fs::read_to_string(&stderr).unwrap();
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert_eq!(
        exit_code(&mut child, Duration::from_secs(10)),
        Some(0),
        "{log}"
    );
    let after = sample(&stack).unwrap();
    assert_eq!(after.targets, [0, 0], "stopped at the end");

    // The prox values reached the controller through medulla: it saw the wall and avoided it.
    let at = avoiding_since.unwrap_or_else(|| panic!("never avoided the wall: {log}"));
    // (The test samples every 0.3-0.4 s, so the peak it sees is a lower bound of what the robot
    // read 10 times a second.)
    let front_max = samples
        .iter()
        .flat_map(|s| s.prox[..5].to_vec())
        .max()
        .unwrap();
    assert!(front_max >= 1000, "front prox peaked at {front_max}");
    // Driving to the wall, the measured wheel speeds follow the targets.
    let driving: Vec<&Sample> = samples[..at]
        .iter()
        .filter(|s| s.targets.iter().all(|t| t.abs() >= 5))
        .collect();
    let trace: Vec<String> = samples
        .iter()
        .map(|s| format!("{:?} {:?} {:?} {:?}", s.prox, s.targets, s.speeds, s.leds))
        .collect();
    assert!(
        driving.len() >= 5,
        "{} driving samples before the wall (of {at}): {log}\n{}",
        driving.len(),
        trace.join("\n")
    );
    // Target and speed are read by separate calls, so single pairs are noisy at these low
    // speeds; their means over the approach must agree.
    let mean = |f: &dyn Fn(&Sample) -> [i64; 2]| {
        driving
            .iter()
            .flat_map(|s| f(s).map(|v| v as f64))
            .sum::<f64>()
            / (2 * driving.len()) as f64
    };
    let mean_target = mean(&|s| s.targets);
    let mean_speed = mean(&|s| s.speeds);
    let mean_error = mean(&|s| {
        [
            (s.speeds[0] - s.targets[0]).abs(),
            (s.speeds[1] - s.targets[1]).abs(),
        ]
    });
    assert!(
        (mean_speed / mean_target - 1.0).abs() < 0.25,
        "mean wheel speed {mean_speed:.1} against mean target {mean_target:.1}"
    );
    // At the wall the routine turns or backs it away: the wheels differ or go backwards, and the
    // front reading falls below the threshold again.
    let avoiding = &samples[at..];
    assert!(
        avoiding
            .iter()
            .any(|s| s.targets[0] != s.targets[1] || s.targets.iter().all(|t| *t <= 0)),
        "the targets did not turn or stop the robot at the wall"
    );
    let last_front = *avoiding.last().unwrap().prox[..5].iter().max().unwrap();
    assert!(
        last_front < 2000,
        "still facing the wall ({last_front}) after the avoidance"
    );
    // The mode LEDs, through the loaded script: green while following vision, then red.
    let green = samples.iter().position(|s| s.leds == [0, 32, 0]);
    let red = samples.iter().position(|s| s.leds == [32, 0, 0]);
    assert!(
        matches!((green, red), (Some(g), Some(r)) if g < r),
        "LEDs green at {green:?}, red at {red:?}"
    );
    eprintln!(
        "figures: front prox at the wall up to {front_max}; mean wheel speed {mean_speed:.1} \
         against mean target {mean_target:.1}, off by {mean_error:.1} on average, over {} samples; \
         front prox {last_front} after the avoidance; {} samples in {:.1} s",
        driving.len(),
        samples.len(),
        start.elapsed().as_secs_f64()
    );
}

#[test]
fn a_missing_bus_node_or_medulla_is_named_with_exit_2() {
    const TEST: &str = "aseba playground faults";
    if !available(TEST) || !has_thymio_backend(TEST) {
        return;
    }
    let mut stack = AsebaStack::start([100.0, 100.0], [50.0, 50.0, 0.0]);
    let cases: [(&str, Vec<String>, &str); 2] = [
        (
            "no bus",
            vec![
                "--dbus-address".into(),
                format!("unix:path={}", stack.log("no-such-bus").display()),
            ],
            "D-Bus: cannot connect to the bus at unix:path=",
        ),
        (
            "a wrong node",
            vec![
                "--dbus-address".into(),
                stack.address.clone(),
                "--thymio-node".into(),
                "thymio-X".into(),
            ],
            "node thymio-X is not on the Aseba network (asebamedulla on the bus at",
        ),
    ];
    for (what, args, needle) in cases {
        let err = stack.log(&format!("{}.err", what.replace(' ', "-")));
        let mut args: Vec<&str> = args.iter().map(String::as_str).collect();
        args.push("--no-camera");
        let mut child = robot(&args, &err);
        let code = exit_code(&mut child, Duration::from_secs(20));
        let text = std::fs::read_to_string(&err).unwrap();
        assert_eq!(code, Some(2), "{what}: {text}");
        assert!(text.contains(needle), "{what}: {text}");
        assert!(
            text.contains("lists thymio-II") || what != "a wrong node",
            "{text}"
        );
    }

    // medulla killed mid-run: the next reading fails, named, and the robot ends with exit 2.
    let err = stack.log("medulla-gone.err");
    let mut child = robot(&["--dbus-address", &stack.address, "--no-camera"], &err);
    std::thread::sleep(Duration::from_secs(2));
    assert!(
        child.try_wait().unwrap().is_none(),
        "{}",
        std::fs::read_to_string(&err).unwrap()
    );
    stack.medulla.kill();
    let code = exit_code(&mut child, Duration::from_secs(20));
    let text = std::fs::read_to_string(&err).unwrap();
    assert_eq!(code, Some(2), "{text}");
    assert!(text.contains("asebamedulla is not on the bus at"), "{text}");
    assert!(text.contains("the motors could not be stopped"), "{text}");
}
