//! Spawning, connecting and stepping the robot processes.

use std::collections::VecDeque;
use std::io::{BufRead, BufReader, BufWriter};
use std::os::unix::net::{UnixListener, UnixStream};
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::error::FleetError;
use vswarm_protocol::{
    CameraInput, PROTOCOL_VERSION, ProtocolError, RobotMessage, Tick, TwinMessage, read_message,
    write_message,
};
use vswarm_sim::{BrainInput, BrainOutput, Delivery, RemoteBrains};

/// Extra arguments for the robot of a given id.
pub type RobotArgs = Arc<dyn Fn(usize) -> Vec<String> + Send + Sync>;

/// How to start the robots.
#[derive(Clone)]
pub struct FleetOptions {
    /// The onboard binary.
    pub robot_bin: PathBuf,
    /// Arguments for every robot, after `--robot-id N --connect unix:PATH`.
    pub common_args: Vec<String>,
    /// Extra arguments per robot id.
    pub robot_args: RobotArgs,
    /// How long a robot may take to connect and to answer a tick.
    pub timeout: Duration,
    /// Whether robots get raw frames (they run their detector) rather than detections.
    pub frames: bool,
    /// Directory for the socket.
    pub socket_dir: PathBuf,
}

/// One robot's process, its connection and the last lines of its standard error.
struct RobotProcess {
    child: Child,
    link: Option<(BufReader<UnixStream>, BufWriter<UnixStream>)>,
    stderr: Arc<Mutex<VecDeque<String>>>,
    gone: bool,
}

impl RobotProcess {
    fn last_words(&self) -> String {
        let lines = self.stderr.lock().map(|l| l.clone()).unwrap_or_default();
        if lines.is_empty() {
            String::new()
        } else {
            format!(
                "; its last words: {}",
                lines.into_iter().collect::<Vec<_>>().join(" | ")
            )
        }
    }

    fn kill(&mut self) {
        self.link = None;
        let _ = self.child.kill();
        let _ = self.child.wait();
        self.gone = true;
    }

    /// Whether the robot was taken out or killed.
    fn gone(&self) -> bool {
        self.gone
    }
}

/// The robot processes of one run.
pub struct RobotFleet {
    robots: Vec<RobotProcess>,
    options: FleetOptions,
    socket: PathBuf,
    listener: UnixListener,
}

impl RobotFleet {
    /// Starts `count` robots (ids 0..count) and waits until each has connected and passed the
    /// handshake.
    pub fn start(count: usize, options: FleetOptions) -> Result<Self, FleetError> {
        let socket = options.socket_dir.join("twin.sock");
        let _ = std::fs::remove_file(&socket);
        let listener = UnixListener::bind(&socket)
            .map_err(|e| FleetError(format!("socket {}: {e}", socket.display())))?;
        listener
            .set_nonblocking(true)
            .map_err(|e| FleetError(e.to_string()))?;
        let mut fleet = Self {
            robots: Vec::new(),
            options,
            socket,
            listener,
        };
        for id in 0..count {
            fleet.spawn(id)?;
        }
        fleet.connect_all()?;
        Ok(fleet)
    }

    /// Starts the process of robot `id` (the next id in turn).
    fn spawn(&mut self, id: usize) -> Result<(), FleetError> {
        let options = &self.options;
        let mut command = Command::new(&options.robot_bin);
        command
            .arg("--robot-id")
            .arg(id.to_string())
            .arg("--connect")
            .arg(format!("unix:{}", self.socket.display()))
            .args(&options.common_args)
            .args((options.robot_args)(id))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            // Its own process group: a Ctrl-C at the terminal reaches the twin, which then shuts
            // the robots down.
            .process_group(0);
        let mut child = command.spawn().map_err(|e| {
            FleetError(format!(
                "--robot-bin {}: cannot start robot {id}: {e}",
                options.robot_bin.display()
            ))
        })?;
        let stderr = Arc::new(Mutex::new(VecDeque::new()));
        if let Some(pipe) = child.stderr.take() {
            let lines = stderr.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(pipe).lines().map_while(Result::ok) {
                    if let Ok(mut l) = lines.lock() {
                        l.push_back(line);
                        if l.len() > 5 {
                            l.pop_front();
                        }
                    }
                }
            });
        }
        self.robots.push(RobotProcess {
            child,
            link: None,
            stderr,
            gone: false,
        });
        Ok(())
    }

    /// Waits until every started robot has connected and passed the handshake.
    fn connect_all(&mut self) -> Result<(), FleetError> {
        let deadline = Instant::now() + self.options.timeout;
        while self.robots.iter().any(|r| r.link.is_none() && !r.gone()) {
            for (id, robot) in self.robots.iter_mut().enumerate() {
                if robot.link.is_none()
                    && !robot.gone
                    && let Ok(Some(status)) = robot.child.try_wait()
                {
                    std::thread::sleep(Duration::from_millis(50));
                    return Err(FleetError(format!(
                        "robot {id} exited before connecting ({status}){}",
                        robot.last_words()
                    )));
                }
            }
            match self.listener.accept() {
                Ok((stream, _)) => self.handshake(stream)?,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                    if Instant::now() > deadline {
                        let missing: Vec<String> = self
                            .robots
                            .iter()
                            .enumerate()
                            .filter(|(_, r)| r.link.is_none() && !r.gone())
                            .map(|(i, _)| i.to_string())
                            .collect();
                        return Err(FleetError(format!(
                            "robots {} did not connect within {:?}",
                            missing.join(", "),
                            self.options.timeout
                        )));
                    }
                    std::thread::sleep(Duration::from_millis(5));
                }
                Err(e) => return Err(FleetError(format!("accepting a robot: {e}"))),
            }
        }
        Ok(())
    }

    /// Reads a connection's hello, answers it and files the link under its robot id.
    fn handshake(&mut self, stream: UnixStream) -> Result<(), FleetError> {
        stream
            .set_nonblocking(false)
            .and_then(|()| stream.set_read_timeout(Some(self.options.timeout)))
            .map_err(|e| FleetError(e.to_string()))?;
        let writer = stream.try_clone().map_err(|e| FleetError(e.to_string()))?;
        let mut reader = BufReader::new(stream);
        let mut writer = BufWriter::new(writer);
        let hello = read_message::<RobotMessage>(&mut reader)
            .map_err(|e| FleetError(format!("a robot's hello: {e}")))?;
        let RobotMessage::Hello {
            robot_id,
            protocol_version,
            binary_version,
        } = hello
        else {
            return Err(FleetError("a robot spoke before saying hello".into()));
        };
        let id = robot_id as usize;
        let refuse = |writer: &mut BufWriter<UnixStream>, reason: String| {
            let _ = write_message(
                writer,
                &TwinMessage::Refused {
                    reason: reason.clone(),
                },
            );
            FleetError(reason)
        };
        if id >= self.robots.len() || self.robots[id].link.is_some() {
            return Err(refuse(
                &mut writer,
                format!("robot id {robot_id}: not expected (or already connected)"),
            ));
        }
        if protocol_version != PROTOCOL_VERSION {
            return Err(refuse(
                &mut writer,
                format!(
                    "robot {id} (binary {binary_version}) speaks protocol version {protocol_version}; the twin speaks {PROTOCOL_VERSION}"
                ),
            ));
        }
        write_message(
            &mut writer,
            &TwinMessage::Welcome {
                protocol_version: PROTOCOL_VERSION,
            },
        )
        .map_err(|e| FleetError(format!("welcoming robot {id}: {e}")))?;
        self.robots[id].link = Some((reader, writer));
        Ok(())
    }

    /// Why robot `id`'s exchange failed, in words.
    fn failure(&mut self, id: usize, error: &ProtocolError) -> String {
        let robot = &mut self.robots[id];
        std::thread::sleep(Duration::from_millis(20));
        let reason = if let Ok(Some(status)) = robot.child.try_wait() {
            format!("robot {id}: process exited ({status})")
        } else if error.is_timeout() {
            format!(
                "robot {id}: no answer within {:?} (hung)",
                self.options.timeout
            )
        } else {
            format!("robot {id}: {error}")
        };
        let reason = format!("{reason}{}", robot.last_words());
        robot.kill();
        reason
    }

    /// Accepts the connections opened since the start, which no robot may open: each is refused,
    /// and a connected robot that opened one is failed (killed, its motors held at 0 from then
    /// on), with the reason returned under its id. Connections that name no connected robot are
    /// refused and dropped.
    fn refuse_late_connections(&mut self) -> Vec<(usize, String)> {
        let mut failed = Vec::new();
        while let Ok((stream, _)) = self.listener.accept() {
            let Some((id, mut writer)) = self.late_hello(stream) else {
                continue;
            };
            let reason = format!(
                "robot {id}: opened a second connection to the twin and said hello again; a \
                 robot keeps the one connection it started with"
            );
            let _ = write_message(
                &mut writer,
                &TwinMessage::Refused {
                    reason: reason.clone(),
                },
            );
            let robot = &mut self.robots[id];
            let reason = format!("{reason}{}", robot.last_words());
            robot.kill();
            failed.push((id, reason));
        }
        failed
    }

    /// The connected robot a late connection's hello names, and the connection's writer; `None`
    /// (the connection refused or dropped) when it names none or says no hello in time.
    fn late_hello(&mut self, stream: UnixStream) -> Option<(usize, BufWriter<UnixStream>)> {
        stream.set_nonblocking(false).ok()?;
        stream.set_read_timeout(Some(self.options.timeout)).ok()?;
        let mut writer = BufWriter::new(stream.try_clone().ok()?);
        let mut reader = BufReader::new(stream);
        let id = match read_message::<RobotMessage>(&mut reader) {
            Ok(RobotMessage::Hello { robot_id, .. }) => robot_id as usize,
            _ => return None,
        };
        if self.robots.get(id).is_some_and(|r| r.link.is_some()) {
            Some((id, writer))
        } else {
            let _ = write_message(
                &mut writer,
                &TwinMessage::Refused {
                    reason: format!("robot id {id}: not expected"),
                },
            );
            None
        }
    }

    /// The process ids of the robots still running.
    pub fn live_process_ids(&mut self) -> Vec<u32> {
        self.robots
            .iter_mut()
            .filter_map(|r| matches!(r.child.try_wait(), Ok(None)).then(|| r.child.id()))
            .collect()
    }
}

impl RemoteBrains for RobotFleet {
    fn step_all(&mut self, inputs: &[BrainInput]) -> Vec<Result<BrainOutput, String>> {
        let mut results: Vec<Option<Result<BrainOutput, String>>> = vec![None; inputs.len()];
        for (id, reason) in self.refuse_late_connections() {
            if let Some(k) = inputs.iter().position(|input| input.robot == id) {
                results[k] = Some(Err(reason));
            }
        }
        // Every robot gets its tick before any answer is read, so that they work in parallel.
        for (k, input) in inputs.iter().enumerate() {
            if results[k].is_some() {
                continue;
            }
            let id = input.robot;
            let camera = input.camera.map(|c| match c {
                Delivery::Detections(d) => CameraInput::Detections(d.to_vec()),
                Delivery::Frame(raw) => CameraInput::Frame {
                    width: raw.width(),
                    height: raw.height(),
                    rgb: raw.as_raw().clone(),
                },
            });
            let tick = TwinMessage::Tick(Tick {
                time: input.time,
                prox: *input.prox,
                camera,
            });
            let sent = match self.robots.get_mut(id).and_then(|r| r.link.as_mut()) {
                Some((_, writer)) => write_message(writer, &tick),
                None => {
                    results[k] = Some(Err(format!("robot {id}: not connected")));
                    continue;
                }
            };
            if let Err(e) = sent {
                results[k] = Some(Err(self.failure(id, &e)));
            }
        }
        for (k, input) in inputs.iter().enumerate() {
            if results[k].is_some() {
                continue;
            }
            let id = input.robot;
            let Some((reader, _)) = self.robots[id].link.as_mut() else {
                results[k] = Some(Err(format!("robot {id}: not connected")));
                continue;
            };
            results[k] = Some(match read_message::<RobotMessage>(reader) {
                Ok(RobotMessage::Reply(reply)) => Ok(BrainOutput {
                    field: reply.field(),
                    step: reply.step,
                    detections: reply.detections,
                    log: reply.log,
                }),
                Ok(RobotMessage::Hello { .. }) => {
                    let e = ProtocolError::Malformed("a second hello instead of a reply".into());
                    Err(self.failure(id, &e))
                }
                Err(e) => Err(self.failure(id, &e)),
            });
        }
        results
            .into_iter()
            .map(|r| r.expect("every input answered"))
            .collect()
    }

    fn wants_frames(&self) -> bool {
        self.options.frames
    }

    fn add_robot(&mut self, robot: usize) -> Result<(), String> {
        if robot != self.robots.len() {
            return Err(format!(
                "robot {robot}: the next robot's id is {}",
                self.robots.len()
            ));
        }
        let started = self.spawn(robot).and_then(|()| self.connect_all());
        if let Err(e) = started {
            if let Some(r) = self.robots.get_mut(robot) {
                r.kill();
            }
            return Err(e.to_string());
        }
        Ok(())
    }

    fn remove_robot(&mut self, robot: usize) {
        if let Some(r) = self.robots.get_mut(robot) {
            if let Some((_, writer)) = r.link.as_mut() {
                let _ = write_message(writer, &TwinMessage::Shutdown);
            }
            r.link = None;
            let deadline = Instant::now() + Duration::from_secs(1);
            while Instant::now() < deadline && matches!(r.child.try_wait(), Ok(None)) {
                std::thread::sleep(Duration::from_millis(2));
            }
            r.kill();
        }
    }
}

impl Drop for RobotFleet {
    fn drop(&mut self) {
        for robot in &mut self.robots {
            if let Some((_, writer)) = robot.link.as_mut() {
                let _ = write_message(writer, &TwinMessage::Shutdown);
            }
            robot.link = None;
        }
        let deadline = Instant::now() + Duration::from_secs(2);
        for robot in &mut self.robots {
            while Instant::now() < deadline && matches!(robot.child.try_wait(), Ok(None)) {
                std::thread::sleep(Duration::from_millis(5));
            }
            let _ = robot.child.kill();
            let _ = robot.child.wait();
        }
        let _ = std::fs::remove_file(&self.socket);
    }
}
