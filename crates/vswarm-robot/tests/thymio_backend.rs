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
    let mut robot = ThymioHardware::new(aseba, Some(camera), 100.0);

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
    // Instants 10 ms apart on the wall clock; the camera's two frames arrived (the newest wins
    // when both are waiting).
    assert!(times.windows(2).all(|w| w[1] - w[0] > 0.005), "{times:?}");
    assert!(
        frames_seen.last() == Some(&[255, 255, 255]),
        "{frames_seen:?}"
    );
    let motors = thymio.lock().unwrap().motors.clone();
    assert_eq!(motors.len(), 2 * INSTANTS, "two targets per instant");
    assert_eq!(motors[0].0, "motor.left.target");
    assert_eq!(motors[1].0, "motor.right.target");
    // Prox 2 at 2500 for three samples (0.2 s) triggers, and the next vision command starts the
    // avoidance: the LEDs went from green to red, each set once.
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
fn a_node_that_does_not_answer_is_named() {
    let Some((_bus, address)) = private_bus() else {
        return;
    };
    let aseba = AsebaLink::connect(Some(&address), "thymio-II").unwrap();
    let e = aseba.prox().unwrap_err().to_string();
    assert!(e.contains("prox.horizontal of thymio-II"), "{e}");
}
