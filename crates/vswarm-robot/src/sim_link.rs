//! The `sim` backend: the twin's lockstep link over a Unix socket or TCP on loopback.

use std::io::{BufReader, BufWriter, Read, Write};
use std::net::TcpStream;
use std::os::unix::net::UnixStream;

use image::RgbImage;
use vswarm_protocol::{
    CameraInput, PROTOCOL_VERSION, Reply, RobotMessage, TwinMessage, read_message, write_message,
};

use crate::error::HardwareError;
use crate::hardware::{Actuation, CameraFrame, Hardware, Sensed};

/// A misbehaviour to show on purpose, for the twin's fault tests.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    /// Abort the process at this simulated time.
    CrashAt(f64),
    /// Stop answering at this simulated time.
    HangAt(f64),
    /// Send bytes that are no message at this simulated time.
    GarbageAt(f64),
    /// Open a second connection to the twin at this simulated time, saying hello again under
    /// the same id, while going on answering on the first.
    ReconnectAt(f64),
}

/// A connection to the twin that has passed the handshake.
pub struct SimLink {
    reader: BufReader<Box<dyn Read + Send>>,
    writer: BufWriter<Box<dyn Write + Send>>,
    fault: Option<Fault>,
    address: String,
    robot_id: u32,
    /// The second connection a `reconnect` fault opened, kept open.
    second: Option<Box<dyn Write + Send>>,
}

type Halves = (Box<dyn Read + Send>, Box<dyn Write + Send>);

/// Opens `address` (`unix:PATH` or `tcp:HOST:PORT`) as a read and a write half.
fn open(address: &str) -> Result<Halves, HardwareError> {
    if let Some(path) = address.strip_prefix("unix:") {
        let s = UnixStream::connect(path)
            .map_err(|e| HardwareError(format!("connecting to {address}: {e}")))?;
        let w = s.try_clone().map_err(|e| HardwareError(e.to_string()))?;
        Ok((Box::new(s), Box::new(w)))
    } else if let Some(host) = address.strip_prefix("tcp:") {
        let s = TcpStream::connect(host)
            .map_err(|e| HardwareError(format!("connecting to {address}: {e}")))?;
        s.set_nodelay(true)
            .map_err(|e| HardwareError(e.to_string()))?;
        let w = s.try_clone().map_err(|e| HardwareError(e.to_string()))?;
        Ok((Box::new(s), Box::new(w)))
    } else {
        Err(HardwareError(format!(
            "--connect {address}: expected unix:PATH or tcp:HOST:PORT"
        )))
    }
}

/// The hello that opens a connection.
fn hello(robot_id: u32) -> RobotMessage {
    RobotMessage::Hello {
        robot_id,
        protocol_version: PROTOCOL_VERSION,
        binary_version: env!("CARGO_PKG_VERSION").into(),
    }
}

impl SimLink {
    /// Connects to `address` (`unix:PATH` or `tcp:HOST:PORT`), announces robot `robot_id` and
    /// checks the twin's protocol version.
    pub fn connect(address: &str, robot_id: u32) -> Result<Self, HardwareError> {
        let (reader, writer) = open(address)?;
        let mut link = Self {
            reader: BufReader::new(reader),
            writer: BufWriter::new(writer),
            fault: None,
            address: address.to_string(),
            robot_id,
            second: None,
        };
        write_message(&mut link.writer, &hello(robot_id))
            .map_err(|e| HardwareError(format!("sending hello: {e}")))?;
        match read_message::<TwinMessage>(&mut link.reader) {
            Ok(TwinMessage::Welcome { protocol_version })
                if protocol_version == PROTOCOL_VERSION =>
            {
                Ok(link)
            }
            Ok(TwinMessage::Welcome { protocol_version }) => Err(HardwareError(format!(
                "the twin speaks protocol version {protocol_version}; this robot binary speaks only version {PROTOCOL_VERSION}"
            ))),
            Ok(TwinMessage::Refused { reason }) => Err(HardwareError(format!(
                "the twin refused this robot: {reason}"
            ))),
            Ok(other) => Err(HardwareError(format!(
                "expected the twin's welcome, got {}",
                message_name(&other)
            ))),
            Err(e) => Err(HardwareError(format!(
                "waiting for the twin's welcome: {e}"
            ))),
        }
    }

    /// Makes the link misbehave as `fault` says once its time has come (the twin's fault tests).
    pub fn with_fault(mut self, fault: Option<Fault>) -> Self {
        self.fault = fault;
        self
    }

    /// Acts out the fault due at simulated `time`, if any; true when the tick is to be left
    /// unanswered.
    fn misbehave(&mut self, time: f64) -> Result<bool, HardwareError> {
        match self.fault {
            Some(Fault::CrashAt(t)) if time >= t => std::process::abort(),
            Some(Fault::HangAt(t)) if time >= t => loop {
                std::thread::sleep(std::time::Duration::from_secs(3600));
            },
            Some(Fault::GarbageAt(t)) if time >= t => {
                // A length prefix and bytes that decode to no message.
                let garbage = [12, 0, 0, 0, 0xff, 0xfe, 0xfd, 0xfc, 1, 2, 3, 4, 5, 6, 7, 8];
                self.writer
                    .write_all(&garbage)
                    .and_then(|()| self.writer.flush())
                    .map_err(|e| HardwareError(e.to_string()))?;
                Ok(true)
            }
            Some(Fault::ReconnectAt(t)) if time >= t && self.second.is_none() => {
                // The hello goes out and its answer is never awaited: the tick is answered on
                // the first connection as if nothing happened.
                let (_, mut second) = open(&self.address)?;
                write_message(&mut second, &hello(self.robot_id))
                    .map_err(|e| HardwareError(format!("a second hello: {e}")))?;
                self.second = Some(second);
                Ok(false)
            }
            _ => Ok(false),
        }
    }
}

fn message_name(m: &TwinMessage) -> &'static str {
    match m {
        TwinMessage::Welcome { .. } => "a welcome",
        TwinMessage::Refused { .. } => "a refusal",
        TwinMessage::Tick(_) => "a tick",
        TwinMessage::Shutdown => "a shutdown",
    }
}

impl Hardware for SimLink {
    fn sense(&mut self) -> Result<Option<Sensed>, HardwareError> {
        match read_message::<TwinMessage>(&mut self.reader) {
            Ok(TwinMessage::Tick(tick)) if self.misbehave(tick.time)? => self.sense(),
            Ok(TwinMessage::Tick(tick)) => {
                let camera = match tick.camera {
                    None => None,
                    Some(CameraInput::Detections(d)) => Some(CameraFrame::Detections(d)),
                    Some(CameraInput::Frame { width, height, rgb }) => Some(CameraFrame::Raw(
                        RgbImage::from_raw(width, height, rgb).ok_or_else(|| {
                            HardwareError(format!(
                                "a {width} x {height} frame with the wrong number of bytes"
                            ))
                        })?,
                    )),
                };
                Ok(Some(Sensed {
                    time: tick.time,
                    prox: tick.prox,
                    camera,
                }))
            }
            Ok(TwinMessage::Shutdown) => Ok(None),
            Ok(other) => Err(HardwareError(format!(
                "expected a tick, got {}",
                message_name(&other)
            ))),
            Err(e) => Err(HardwareError(format!("reading the twin's tick: {e}"))),
        }
    }

    fn actuate(&mut self, a: &Actuation) -> Result<(), HardwareError> {
        let reply = Reply {
            step: *a.step,
            detections: a.detections.map(<[_]>::to_vec),
            field_runs: Reply::runs_of(a.field),
            field_len: a.field.len() as u32,
            log: a.log.clone(),
        };
        write_message(&mut self.writer, &RobotMessage::Reply(reply))
            .map_err(|e| HardwareError(format!("sending the reply: {e}")))
    }
}
