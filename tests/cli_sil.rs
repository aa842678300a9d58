//! Software in the loop from the command line: the same trajectories as an in-process run, robot
//! faults named and survived, no process left behind, versions checked.

mod common;

use std::io::{BufReader, BufWriter};
use std::os::unix::net::UnixListener;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use common::{json, vswarm};
use vswarm_protocol::{PROTOCOL_VERSION, RobotMessage, TwinMessage, read_message, write_message};
use vswarm_record::{FaultMessage, Recording};
use vswarm_spec::models::models_for_test;

const MODEL: &str = "thymio_ssd_fpnlite320_unwarped_uint8.tflite";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A copy of the robot binary at a path of this test's own, so that its processes can be told
/// from those of tests running beside it.
fn own_robot_bin(dir: &Path) -> PathBuf {
    let bin = dir.join("vswarm-robot");
    std::fs::copy(env!("CARGO_BIN_EXE_vswarm-robot"), &bin).unwrap();
    bin
}

/// Processes whose command line starts with `bin`.
fn processes_of(bin: &Path) -> Vec<String> {
    let needle = bin.to_string_lossy().into_owned();
    std::fs::read_dir("/proc")
        .unwrap()
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let cmdline = std::fs::read(e.path().join("cmdline")).ok()?;
            let first = cmdline.split(|b| *b == 0).next()?;
            (String::from_utf8_lossy(first) == needle)
                .then(|| e.file_name().to_string_lossy().into())
        })
        .collect()
}

/// The largest difference between two recordings' ground-truth poses (x, y, heading), which must
/// cover the same instants.
fn largest_pose_difference(a: &Recording, b: &Recording) -> f64 {
    assert_eq!(a.poses.len(), b.poses.len());
    let mut largest = 0.0f64;
    for (fa, fb) in a.poses.iter().zip(&b.poses) {
        assert_eq!(fa.time, fb.time);
        assert_eq!(fa.robots.len(), fb.robots.len());
        for ((ia, pa), (ib, pb)) in fa.robots.iter().zip(&fb.robots) {
            assert_eq!(ia, ib);
            for d in [pa.x - pb.x, pa.y - pb.y, pa.theta - pb.theta] {
                largest = largest.max(d.abs());
            }
        }
    }
    largest
}

/// Runs `common` once in process (`run.mcap`) and once in the loop (`sil.mcap`) in `dir`, checks
/// both succeeded and returns their JSON reports (empty objects without `--json`) and recordings.
fn run_and_sil(
    dir: &Path,
    bin: &Path,
    common: &[&str],
) -> ([serde_json::Value; 2], [Recording; 2]) {
    let sil_prefix = [
        "sil",
        "--robot-bin",
        bin.to_str().unwrap(),
        "--out",
        "sil.mcap",
        "--force",
    ];
    let reports = [
        &["run", "--out", "run.mcap", "--force"][..],
        &sil_prefix[..],
    ]
    .map(|prefix| {
        let o = vswarm(&[prefix, common].concat(), dir);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null)
    });
    let recordings = ["run.mcap", "sil.mcap"].map(|f| Recording::read(&dir.join(f)).unwrap());
    (reports, recordings)
}

#[test]
fn sil_gives_the_in_process_trajectories_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let bin = own_robot_bin(dir.path());
    let common = ["--duration", "30", "--seed", "4", "--json"];
    let ([run, sil], [a, b]) = run_and_sil(dir.path(), &bin, &common);
    assert_eq!(a.poses.len(), 900, "30 s at 30 Hz");
    let largest = largest_pose_difference(&a, &b);
    assert_eq!(largest, 0.0, "largest pose difference {largest}");
    assert_eq!(a.status, b.status, "prox, targets, wheels and modes");
    assert_eq!(a.vision, b.vision, "boxes, fields, dv and dpsi");
    assert!(run["polarization"].is_object(), "{run}");
    assert_eq!(run["polarization"], sil["polarization"]);
    assert!(processes_of(&bin).is_empty(), "robot processes left");
}

#[test]
fn sil_finds_the_faults_of_the_onboard_binary_and_its_fix_frees_the_robot() {
    // A preferred speed of -90 drives the lone robot backwards into a wall, where the onboard
    // back-stop holds it; the robot process's step-forward fix lets it go.
    let dir = tempfile::tempdir().unwrap();
    let bin = own_robot_bin(dir.path());
    std::fs::write(dir.path().join("reverse.json"), r#"{"V0": -90}"#).unwrap();
    let common = [
        "--robots",
        "1",
        "--duration",
        "120",
        "--params",
        "reverse.json",
        "--json",
    ];
    let ([run, sil], _) = run_and_sil(dir.path(), &bin, &common);
    assert_eq!(sil["faults"], run["faults"]);
    let held: Vec<_> = sil["faults"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["kind"] == "held-in-avoidance")
        .collect();
    assert_eq!(held.len(), 1, "{sil}");
    assert_eq!(held[0]["modes"][0][0], "back-stop");
    let o = vswarm(
        &[
            &["sil", "--robot-bin", bin.to_str().unwrap(), "--no-record"][..],
            &common,
            &["--avoidance-fix", "step-forward"],
        ]
        .concat(),
        dir.path(),
    );
    let fixed = json(&o);
    assert!(
        fixed["faults"]
            .as_array()
            .unwrap()
            .iter()
            .all(|f| f["kind"] != "held-in-avoidance"),
        "{fixed}"
    );
    assert!(processes_of(&bin).is_empty(), "robot processes left");
}

#[test]
#[cfg_attr(
    models_missing,
    ignore = "needs the shared model data: ../shared/models or VSWARM_MODELS"
)]
fn sil_with_the_real_detector_in_the_robots_matches_the_in_process_pipeline() {
    let Some(models) = models_for_test(root(), MODEL, "render+detector sil") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let bin = own_robot_bin(dir.path());
    let model = models.join(MODEL);
    // The same runtime on both sides: the robots get the twin's detector flags.
    for runtime in ["litert", "tflitec"] {
        let common = [
            "--vision",
            "render+detector",
            "--model",
            model.to_str().unwrap(),
            "--detector-runtime",
            runtime,
            "--duration",
            "2",
            "--robots",
            "3",
            "--seed",
            "2",
            "--frame-record-hz",
            "0",
        ];
        let (_, [a, b]) = run_and_sil(dir.path(), &bin, &common);
        assert_eq!(largest_pose_difference(&a, &b), 0.0, "{runtime}");
        assert_eq!(
            a.vision, b.vision,
            "{runtime}: the robots' own detections equal the twin's"
        );
        let detections: usize = b
            .vision
            .values()
            .flatten()
            .map(|v| v.detections.len())
            .sum();
        assert!(
            detections > 0,
            "{runtime}: the detector found nothing in 2 s"
        );
    }
}

fn faults(recording: &Path) -> Vec<FaultMessage> {
    Recording::read(recording).unwrap().faults
}

#[test]
fn robots_join_and_leave_alike_in_process_and_in_the_loop() {
    let dir = tempfile::tempdir().unwrap();
    let bin = own_robot_bin(dir.path());
    let scenario = root().join("scenarios/join_and_leave.toml");
    let common = [
        "--duration",
        "130",
        "--scenario",
        scenario.to_str().unwrap(),
    ];
    let (_, [a, b]) = run_and_sil(dir.path(), &bin, &common);
    assert_eq!(largest_pose_difference(&a, &b), 0.0);
    let ids_at = |t: f64| -> Vec<usize> {
        let frame = a.poses.iter().find(|f| f.time >= t).unwrap();
        frame.robots.iter().map(|(id, _)| *id).collect()
    };
    assert_eq!(ids_at(59.0), (0..10).collect::<Vec<_>>());
    assert_eq!(ids_at(61.0), (0..11).collect::<Vec<_>>());
    assert!(!ids_at(91.0).contains(&3) && ids_at(91.0).len() == 10);
    assert!(ids_at(121.0).contains(&11) && ids_at(121.0).len() == 11);
    // The newcomer drives off: it moved well away from where it was put down.
    let newcomer = |t: f64| {
        let frame = a.poses.iter().find(|f| f.time >= t).unwrap();
        frame.robots.iter().find(|(id, _)| *id == 10).unwrap().1
    };
    let (p0, p1) = (newcomer(60.5), newcomer(89.0));
    assert!((p1.x - p0.x).hypot(p1.y - p0.y) > 0.3, "{p0:?} -> {p1:?}");
    assert!(processes_of(&bin).is_empty(), "robot processes left");
}

#[test]
fn crashed_hung_garbled_and_reconnecting_robots_are_named_and_the_rest_go_on() {
    let dir = tempfile::tempdir().unwrap();
    let bin = own_robot_bin(dir.path());
    let o = vswarm(
        &[
            "sil",
            "--robot-bin",
            bin.to_str().unwrap(),
            "--robots",
            "5",
            "--duration",
            "12",
            "--robot-timeout",
            "1",
            "--robot-arg",
            "1=--fault=crash@4",
            "--robot-arg",
            "2=--fault=hang@5",
            "--robot-arg",
            "3=--fault=garbage@6",
            "--robot-arg",
            "4=--fault=reconnect@7",
            "--out",
            "f.mcap",
            "--json",
        ],
        dir.path(),
    );
    // The run goes on without them, then says so in its exit status.
    assert_eq!(o.status.code(), Some(1));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["simulated_s"], 12.0);
    // Said in the report and on stderr, not only in the recording.
    let failures = report["robot_failures"].as_array().unwrap();
    let failed: Vec<u64> = failures
        .iter()
        .map(|f| f["robot"].as_u64().unwrap())
        .collect();
    assert_eq!(failed, [1, 2, 3, 4], "{report}");
    assert!((failures[0]["time_s"].as_f64().unwrap() - 4.0).abs() < 0.05);
    assert!(failures[0]["reason"].as_str().unwrap().contains("exited"));
    let stderr = String::from_utf8_lossy(&o.stderr);
    for id in 1..5 {
        assert!(
            stderr.contains(&format!("robot {id} stopped answering at")),
            "{stderr}"
        );
    }
    assert!(
        stderr.contains("error: robots that failed during the run: 1, 2, 3, 4"),
        "{stderr}"
    );
    let found = faults(&dir.path().join("f.mcap"));
    let robots: Vec<usize> = found.iter().map(|f| f.robot).collect();
    assert_eq!(robots, vec![1, 2, 3, 4], "{found:?}");
    assert!(found[0].reason.contains("exited"), "{}", found[0].reason);
    assert!(found[1].reason.contains("no answer"), "{}", found[1].reason);
    assert!(found[2].reason.contains("malformed"), "{}", found[2].reason);
    assert!(
        found[3].reason.contains("opened a second connection"),
        "{}",
        found[3].reason
    );
    assert!((found[0].time - 4.0).abs() < 0.05 && (found[2].time - 6.0).abs() < 0.05);
    assert!((found[3].time - 7.0).abs() < 0.05, "{}", found[3].time);
    let r = Recording::read(&dir.path().join("f.mcap")).unwrap();
    let last = |id: usize| r.status[&id].last().unwrap().targets;
    assert_ne!(last(0), [0, 0], "the healthy robot still drives");
    for id in 1..5 {
        assert_eq!(last(id), [0, 0], "dead robot {id} stopped");
    }
    assert!(processes_of(&bin).is_empty(), "robot processes left");
}

#[test]
fn a_robot_process_killed_from_outside_is_named_and_the_rest_go_on() {
    let dir = tempfile::tempdir().unwrap();
    let bin = own_robot_bin(dir.path());
    let child = common::spawn(
        &[
            "sil",
            "--robot-bin",
            bin.to_str().unwrap(),
            "--robots",
            "3",
            "--duration",
            "1200",
            "--json",
            "--out",
            "k.mcap",
            "--allow-robot-failures",
        ],
        dir.path(),
    );
    let robot_1 = || {
        processes_of(&bin).into_iter().find(|pid| {
            let cmdline = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
            let args: Vec<&[u8]> = cmdline.split(|b| *b == 0).collect();
            args.windows(2)
                .any(|w| w[0] == b"--robot-id" && w[1] == b"1")
        })
    };
    // Killed once the run is under way: the robots connected and the recording started.
    let partial = dir.path().join("k.mcap.partial");
    assert!(common::wait_until(
        || robot_1().is_some() && common::file_size(&partial) > 0
    ));
    let victim = robot_1().expect("robot 1 runs");
    common::signal(victim.parse().unwrap(), "KILL");
    let o = child.wait_with_output().unwrap();
    let report = json(&o);
    assert_eq!(report["simulated_s"], 1200.0);
    let found = faults(&dir.path().join("k.mcap"));
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].robot, 1);
    assert!(
        found[0].reason.contains("exited") && found[0].reason.contains("signal: 9"),
        "{}",
        found[0].reason
    );
    assert!(processes_of(&bin).is_empty(), "robot processes left");
}

#[test]
fn fail_fast_ends_the_run_at_the_first_fault() {
    let dir = tempfile::tempdir().unwrap();
    let bin = own_robot_bin(dir.path());
    let o = vswarm(
        &[
            "sil",
            "--robot-bin",
            bin.to_str().unwrap(),
            "--robots",
            "3",
            "--duration",
            "20",
            "--robot-arg",
            "2=--fault=crash@3",
            "--fail-fast",
            "--out",
            "f.mcap",
        ],
        dir.path(),
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("robot 2") && stderr.contains("--fail-fast"),
        "{stderr}"
    );
    assert!(processes_of(&bin).is_empty(), "robot processes left");
}

#[test]
fn ctrl_c_leaves_a_valid_recording_and_no_robot_process() {
    let dir = tempfile::tempdir().unwrap();
    let bin = own_robot_bin(dir.path());
    let child = common::spawn(
        &[
            "sil",
            "--robot-bin",
            bin.to_str().unwrap(),
            "--duration",
            "36000",
            "--json",
            "--out",
            "long.mcap",
        ],
        dir.path(),
    );
    let partial = dir.path().join("long.mcap.partial");
    assert!(
        common::wait_until(|| common::file_size(&partial) > 0),
        "the run starts"
    );
    assert_eq!(
        processes_of(&bin).len(),
        10,
        "ten robot processes while running"
    );
    common::signal(child.id(), "INT");
    let o = child.wait_with_output().unwrap();
    let report = json(&o);
    assert_eq!(report["interrupted"], true);
    let r = Recording::read(&dir.path().join("long.mcap")).unwrap();
    assert!(!r.poses.is_empty());
    assert!(processes_of(&bin).is_empty(), "robot processes left");
}

#[test]
fn the_robot_refuses_a_protocol_version_it_does_not_speak() {
    let dir = tempfile::tempdir().unwrap();
    let socket = dir.path().join("fake-twin.sock");
    let listener = UnixListener::bind(&socket).unwrap();
    let robot = Command::new(env!("CARGO_BIN_EXE_vswarm-robot"))
        .args(["--robot-id", "7", "--connect"])
        .arg(format!("unix:{}", socket.display()))
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (stream, _) = listener.accept().unwrap();
    let mut reader = BufReader::new(stream.try_clone().unwrap());
    let mut writer = BufWriter::new(stream);
    let hello: RobotMessage = read_message(&mut reader).unwrap();
    assert!(matches!(
        hello,
        RobotMessage::Hello {
            robot_id: 7,
            protocol_version: PROTOCOL_VERSION,
            ..
        }
    ));
    write_message(
        &mut writer,
        &TwinMessage::Welcome {
            protocol_version: 99,
        },
    )
    .unwrap();
    let o = robot.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("protocol version 99")
            && stderr.contains(&format!("only version {PROTOCOL_VERSION}")),
        "{stderr}"
    );
}

#[test]
fn a_missing_robot_binary_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    common::assert_refused(
        &["sil", "--robot-bin", "no/such/vswarm-robot"],
        &[],
        "no/such/vswarm-robot",
        dir.path(),
        ".mcap",
    );
}
