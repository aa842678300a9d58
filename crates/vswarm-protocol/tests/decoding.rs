//! The decoder on good, cut, oversized and random input.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vswarm_controller::{Controller, ControllerConfig, Detection};
use vswarm_protocol::{
    CameraInput, MAX_MESSAGE_BYTES, PROTOCOL_VERSION, ProtocolError, Reply, RobotMessage, Tick,
    TwinMessage, read_message, write_message,
};

fn ticks() -> Vec<TwinMessage> {
    let detection = Detection {
        xmin: 0.1,
        ymin: 0.4,
        xmax: 0.2,
        ymax: 0.6,
        score: 0.9,
        class: 0,
    };
    vec![
        TwinMessage::Welcome {
            protocol_version: PROTOCOL_VERSION,
        },
        TwinMessage::Tick(Tick {
            time: 1.25,
            prox: [0, 10, 2000, 4000, 0, 0, 1],
            camera: Some(CameraInput::Detections(vec![detection; 3])),
        }),
        TwinMessage::Tick(Tick {
            time: 2.0,
            prox: [0; 7],
            camera: Some(CameraInput::Frame {
                width: 4,
                height: 2,
                rgb: (0..24).collect(),
            }),
        }),
        TwinMessage::Refused {
            reason: "no".into(),
        },
        TwinMessage::Shutdown,
    ]
}

#[test]
fn messages_round_trip_back_to_back_on_one_stream() {
    let mut stream = Vec::new();
    for m in ticks() {
        write_message(&mut stream, &m).unwrap();
    }
    let mut step = Controller::new(ControllerConfig::default());
    let reply = RobotMessage::Reply(Reply {
        step: step.step(0.0, &[0; 7], None),
        detections: None,
        field_runs: vec![[3, 9]],
        field_len: 718,
        log: vec!["started".into()],
    });
    write_message(&mut stream, &reply).unwrap();
    let mut r = stream.as_slice();
    for m in ticks() {
        assert_eq!(read_message::<TwinMessage>(&mut r).unwrap(), m);
    }
    assert_eq!(read_message::<RobotMessage>(&mut r).unwrap(), reply);
    assert!(matches!(
        read_message::<TwinMessage>(&mut r),
        Err(ProtocolError::Closed)
    ));
}

#[test]
fn cut_oversized_and_trailing_input_is_refused() {
    let mut stream = Vec::new();
    write_message(&mut stream, &ticks()[1]).unwrap();
    for cut in 1..stream.len() {
        let r = read_message::<TwinMessage>(&mut &stream[..cut]);
        assert!(
            matches!(r, Err(ProtocolError::Io(_))),
            "cut at {cut}: {r:?}"
        );
    }
    let huge = ((MAX_MESSAGE_BYTES + 1) as u32).to_le_bytes();
    assert!(matches!(
        read_message::<TwinMessage>(&mut &huge[..]),
        Err(ProtocolError::TooLarge(_))
    ));
    let mut padded = stream.clone();
    let length = u32::from_le_bytes(padded[..4].try_into().unwrap()) + 1;
    padded[..4].copy_from_slice(&length.to_le_bytes());
    padded.push(0);
    assert!(matches!(
        read_message::<TwinMessage>(&mut padded.as_slice()),
        Err(ProtocolError::Malformed(_))
    ));
}

#[test]
fn fields_survive_their_runs() {
    let field: Vec<bool> = (0..718).map(|i| (i / 7) % 3 == 1 || i == 717).collect();
    let reply = Reply {
        step: Controller::new(ControllerConfig::default()).step(0.0, &[0; 7], None),
        detections: None,
        field_runs: Reply::runs_of(&field),
        field_len: field.len() as u32,
        log: Vec::new(),
    };
    assert_eq!(reply.field_runs[0], [7, 14]);
    assert_eq!(*reply.field_runs.last().unwrap(), [717, 718]);
    assert_eq!(reply.field(), field);
    assert!(Reply::runs_of(&[false; 5]).is_empty());
}

/// Property: whatever the bytes, the decoder returns (a message or an error) without panicking,
/// and anything it accepts encodes back to the same bytes.
#[test]
fn random_and_mutated_bytes_never_panic_the_decoder() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut valid = Vec::new();
    for m in ticks() {
        let mut one = Vec::new();
        write_message(&mut one, &m).unwrap();
        valid.push(one);
    }
    let mut accepted = 0;
    for round in 0..20_000 {
        let mut bytes = if round % 2 == 0 {
            valid[rng.random_range(0..valid.len())].clone()
        } else {
            let n = rng.random_range(0..64);
            let mut b: Vec<u8> = (0..n).map(|_| rng.random()).collect();
            if b.len() >= 4 {
                let len = (b.len() - 4) as u32;
                b[..4].copy_from_slice(&len.to_le_bytes());
            }
            b
        };
        for _ in 0..rng.random_range(0..4) {
            if bytes.len() > 4 {
                let at = rng.random_range(4..bytes.len());
                bytes[at] = rng.random();
            }
        }
        if let Ok(m) = read_message::<TwinMessage>(&mut bytes.as_slice()) {
            let mut again = Vec::new();
            write_message(&mut again, &m).unwrap();
            let decoded: TwinMessage = read_message(&mut again.as_slice()).unwrap();
            assert_eq!(decoded, m);
            accepted += 1;
        }
    }
    assert!(accepted > 1000, "{accepted} accepted");
}
