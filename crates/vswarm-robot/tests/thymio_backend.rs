//! The real robot's backend without the robot: a fake asebamedulla on a private D-Bus daemon
//! stands in for the Thymio, a file of raw frames for the camera. Needs `dbus-daemon`; under CI
//! a missing one is a failure, elsewhere a skip.
#![cfg(feature = "thymio")]

mod fake_thymio;

use std::io::Write;
use std::sync::{Arc, Mutex};

use fake_thymio::{Thymio, private_bus, serve};

use vswarm_controller::{ControllerConfig, Mode, StepOutput};
use vswarm_robot::{Actuation, AsebaLink, CameraFrame, Hardware, PiCamera, ThymioHardware};

#[test]
fn the_backend_reads_prox_and_sets_motors_over_dbus_and_reads_camera_frames() {
    let Some((_bus, address)) = private_bus() else {
        return;
    };
    let thymio = Arc::new(Mutex::new(Thymio {
        prox: vec![0, 100, 2500, 100, 0, 0, 4000],
        ..Thymio::default()
    }));
    let _service = serve(&address, thymio.clone());

    let dir = tempfile::tempdir().unwrap();
    let frames = dir.path().join("frames.i420");
    let mut file = std::fs::File::create(&frames).unwrap();
    for y in [16u8, 235] {
        file.write_all(&vec![y; 320 * 200]).unwrap();
        file.write_all(&vec![128u8; 2 * 160 * 100]).unwrap();
    }
    drop(file);
    // Two frames, then a camera that stays on without delivering more.
    let command = format!("cat {}; exec sleep 60", frames.display());
    let camera = PiCamera::start(&command, 320, 200).unwrap();
    let aseba = AsebaLink::connect(Some(&address), "thymio-II").unwrap();
    let mut robot = ThymioHardware::new(aseba, Some(camera), 100.0, true);

    let mut controller = vswarm_controller::Controller::new(ControllerConfig::default());
    let mut frames_seen = Vec::new();
    let mut times = Vec::new();
    const INSTANTS: usize = 60;
    for instant in 0..INSTANTS {
        let sensed = robot.sense().unwrap().unwrap();
        assert_eq!(sensed.prox, [0, 100, 2500, 100, 0, 0, 4000]);
        times.push(sensed.time);
        if let Some(CameraFrame::Raw(f)) = &sensed.camera {
            frames_seen.push(f.get_pixel(10, 10).0);
        }
        // Empty detections every tenth instant stand in for the vision loop: the avoidance
        // routine starts only when a vision command arrives.
        let detections = (instant % 10 == 0).then_some(&[][..]);
        let step: StepOutput = controller.step(sensed.time, &sensed.prox, detections);
        robot
            .actuate(&Actuation {
                step: &step,
                detections: None,
                field: controller.field(),
                log: Vec::new(),
            })
            .unwrap();
        assert!(matches!(step.mode, Mode::Vision | Mode::Avoiding(_)));
    }
    // Instants on a 10 ms grid of the wall clock: instant k comes no earlier than its slot, so
    // the run spans at least the grid whatever the machine's load (a late instant skips the slots
    // it overran, tested in the ticker); the camera's two frames arrived (the newest wins when
    // both are waiting).
    assert!(times.windows(2).all(|w| w[1] > w[0]), "{times:?}");
    assert!(
        times[INSTANTS - 1] >= 0.010 * (INSTANTS - 1) as f64 * 0.999,
        "{times:?}"
    );
    assert!(
        frames_seen.last() == Some(&[255, 255, 255]),
        "{frames_seen:?}"
    );
    let motors = thymio.lock().unwrap().motors.clone();
    assert_eq!(motors.len(), 2 * INSTANTS, "two targets per instant");
    assert_eq!(motors[0].0, "motor.left.target");
    assert_eq!(motors[1].0, "motor.right.target");
    // Prox 2 at 2500 for three samples (0.2 s) triggers, and the next vision command starts the
    // avoidance: the LEDs (through the loaded script's event) went from green to red, each once.
    assert_eq!(thymio.lock().unwrap().leds, vec![[0, 32, 0], [32, 0, 0]]);
    drop(robot);
    let motors = thymio.lock().unwrap().motors.clone();
    assert_eq!(
        &motors[2 * INSTANTS..],
        &[
            ("motor.left.target".to_string(), 0),
            ("motor.right.target".to_string(), 0)
        ],
        "stopped when dropped"
    );
}

#[test]
fn the_fake_refuses_what_asebamedulla_refuses() {
    let Some((_bus, address)) = private_bus() else {
        return;
    };
    let _service = serve(&address, Arc::new(Mutex::new(Thymio::default())));
    let aseba = AsebaLink::connect(Some(&address), "thymio-II").unwrap();
    // The Thymio's LEDs are native functions: writing them as a variable is refused.
    let e = aseba.set("leds.top", &[0, 32, 0]).unwrap_err().to_string();
    assert!(
        e.contains("variable leds.top does not exists in node thymio-II"),
        "{e}"
    );
    let e = aseba.send_event("vswarm_leds", &[0, 32, 0]).unwrap_err();
    assert!(e.to_string().contains("no event named vswarm_leds"), "{e}");
    let e = aseba.load_scripts("/nonexistent.aesl").unwrap_err();
    assert!(
        e.to_string()
            .contains("file /nonexistent.aesl does not exists"),
        "{e}"
    );
}

#[test]
fn a_node_not_on_the_network_is_named_with_those_that_are() {
    let Some((_bus, address)) = private_bus() else {
        return;
    };
    let _service = serve(&address, Arc::new(Mutex::new(Thymio::default())));
    let e = AsebaLink::connect(Some(&address), "thymio-X")
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("node thymio-X is not on the Aseba network"),
        "{e}"
    );
    assert!(e.contains("lists thymio-II"), "{e}");
}

#[test]
fn a_bus_without_asebamedulla_is_named() {
    let Some((_bus, address)) = private_bus() else {
        return;
    };
    let e = AsebaLink::connect(Some(&address), "thymio-II")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("asebamedulla is not on the bus at"), "{e}");
}

#[test]
fn no_bus_is_named() {
    let e = AsebaLink::connect(Some("unix:path=/nonexistent/bus"), "thymio-II")
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("D-Bus: cannot connect to the bus at unix:path=/nonexistent/bus"),
        "{e}"
    );
}
