//! Aseba's own Thymio for the onboard binary's tests, brought up as a user would and owned by the
//! test: a private D-Bus daemon, Xvfb, `asebaplayground` (Aseba's Enki-based simulator running the
//! Thymio's Aseba VM) with a playground file the test writes, and `asebamedulla` serving the robot
//! on the private bus. Every process ends when the stack is dropped, also when a test fails.
//! Needs Debian's `aseba`, `xvfb` and `dbus` and the en_US.UTF-8 locale (medulla's LoadScripts
//! aborts without it); under CI a missing one is a failure, elsewhere a skip.

use std::io::{BufRead, BufReader};
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A child process killed and reaped when dropped.
pub struct Owned(Child);

impl Owned {
    fn spawn(command: &mut Command, what: &str) -> Self {
        Self(
            command
                .spawn()
                .unwrap_or_else(|e| panic!("starting {what}: {e}")),
        )
    }

    /// Kills the process now (a fault under test).
    pub fn kill(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

impl Drop for Owned {
    fn drop(&mut self) {
        self.kill();
    }
}

/// The running stack.
pub struct AsebaStack {
    pub medulla: Owned,
    _playground: Owned,
    _xvfb: Owned,
    _bus: Owned,
    /// The private bus's address (for `--dbus-address`).
    pub address: String,
    pub dir: tempfile::TempDir,
}

/// Whether every program the stack needs is here; if not, why the test is skipped (a failure
/// under CI).
pub fn available(test: &str) -> bool {
    let missing: Vec<&str> = [
        "Xvfb",
        "asebaplayground",
        "asebamedulla",
        "dbus-daemon",
        "dbus-send",
    ]
    .into_iter()
    .filter(|p| {
        Command::new("sh")
            .args(["-c", &format!("command -v {p}")])
            .output()
            .map_or(true, |o| !o.status.success())
    })
    .collect();
    let locales = Command::new("locale").arg("-a").output();
    let has_locale = locales.is_ok_and(|o| {
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .any(|l| l.eq_ignore_ascii_case("en_US.utf8") || l == "en_US.UTF-8")
    });
    let why = match (missing.is_empty(), has_locale) {
        (true, true) => return true,
        (false, _) => format!(
            "{} not installed (apt-get install aseba xvfb dbus)",
            missing.join(", ")
        ),
        (true, false) => "the en_US.UTF-8 locale is not installed (asebamedulla's LoadScripts \
                          aborts without it: apt-get install locales, then locale-gen)"
            .to_string(),
    };
    assert!(
        std::env::var("CI").is_err(),
        "{test}: CI must have Aseba's stack: {why}"
    );
    eprintln!("skipped {test}: {why}");
    false
}

/// A free TCP port on the loopback interface.
fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn wait_for(what: &str, limit: Duration, mut ready: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ready() {
        assert!(start.elapsed() < limit, "{what}: not ready after {limit:?}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// A playground of `w x h` cm (walls at its edges) with one Thymio, node `thymio-II`, at
/// (`x`, `y`) cm heading `angle` rad, listening on `port`.
fn playground_file(w: f64, h: f64, robot: [f64; 3], port: u16) -> String {
    format!(
        "<!DOCTYPE aseba-playground>\n<aseba-playground>\n\
         <color name=\"wall\" r=\"0.9\" g=\"0.9\" b=\"0.9\"/>\n\
         <world w=\"{w}\" h=\"{h}\" color=\"wall\"/>\n\
         <robot type=\"thymio2\" x=\"{}\" y=\"{}\" angle=\"{}\" port=\"{port}\" \
         name=\"thymio-II\" nodeId=\"1\"/>\n</aseba-playground>\n",
        robot[0], robot[1], robot[2]
    )
}

impl AsebaStack {
    /// Brings the stack up with one Thymio at `robot` = (x cm, y cm, heading rad) in a
    /// `world` = (w, h) cm playground.
    pub fn start(world: [f64; 2], robot: [f64; 3]) -> Self {
        let dir = tempfile::tempdir().unwrap();
        let log = |name: &str| std::fs::File::create(dir.path().join(name)).unwrap();
        let mut bus = Command::new("dbus-daemon");
        bus.args(["--session", "--nofork", "--print-address=1"])
            .stdout(Stdio::piped())
            .stderr(log("dbus.log"));
        let mut bus = Owned::spawn(&mut bus, "dbus-daemon");
        let mut address = String::new();
        BufReader::new(bus.0.stdout.take().unwrap())
            .read_line(&mut address)
            .unwrap();
        let address = address.trim().to_string();

        let mut xvfb = Command::new("Xvfb");
        xvfb.args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "640x480x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(log("xvfb.log"));
        let mut xvfb = Owned::spawn(&mut xvfb, "Xvfb");
        let mut display = String::new();
        BufReader::new(xvfb.0.stdout.take().unwrap())
            .read_line(&mut display)
            .unwrap();
        let display = format!(":{}", display.trim());

        let port = free_port();
        let file = dir.path().join("wall.playground");
        std::fs::write(&file, playground_file(world[0], world[1], robot, port)).unwrap();
        let mut playground = Command::new("asebaplayground");
        playground
            .arg(&file)
            .env("DISPLAY", &display)
            .env("HOME", dir.path())
            .env("XDG_RUNTIME_DIR", dir.path())
            .stdout(log("playground.log"))
            .stderr(log("playground.err"));
        let playground = Owned::spawn(&mut playground, "asebaplayground");
        // The playground's Thymio takes one connection: no probe of its port, but medulla started
        // again (up to three times) when it has not found the node within 10 s.
        wait_for("the playground's Thymio", Duration::from_secs(60), || {
            ["playground.log", "playground.err"].iter().any(|log| {
                std::fs::read_to_string(dir.path().join(log)).is_ok_and(|l| l.contains("thymio-II"))
            })
        });
        let mut stack = Self {
            medulla: Self::start_medulla(dir.path(), &address, port),
            _playground: playground,
            _xvfb: xvfb,
            _bus: bus,
            address,
            dir,
        };
        for attempt in 1.. {
            let start = Instant::now();
            let mut last = Err(String::new());
            while start.elapsed() < Duration::from_secs(10) {
                last = stack.call("GetNodesList", &[]);
                if last.as_ref().is_ok_and(|o| o.contains("thymio-II")) {
                    return stack;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
            assert!(
                attempt < 3,
                "asebamedulla's node list after {attempt} starts: {last:?}; its log: {}; the \
                 playground's: {}",
                stack.read_log("medulla.err"),
                stack.read_log("playground.err")
            );
            stack.medulla = Self::start_medulla(stack.dir.path(), &stack.address, port);
        }
        unreachable!()
    }

    fn start_medulla(dir: &Path, address: &str, robot_port: u16) -> Owned {
        let log = |name: &str| std::fs::File::create(dir.join(name)).unwrap();
        // medulla's own port must differ from the robot's, or it aborts ("Cannot bind socket").
        let mut medulla = Command::new("asebamedulla");
        medulla
            .args([
                "-p",
                &free_port().to_string(),
                &format!("tcp:localhost;{robot_port}"),
            ])
            .env("DBUS_SESSION_BUS_ADDRESS", address)
            .stdout(log("medulla.log"))
            .stderr(log("medulla.err"));
        Owned::spawn(&mut medulla, "asebamedulla")
    }

    /// Calls `method` of asebamedulla through `dbus-send`: its printed reply, or the error line.
    pub fn call(&self, method: &str, args: &[&str]) -> Result<String, String> {
        let o: Output = Command::new("dbus-send")
            .args([
                &format!("--bus={}", self.address),
                "--print-reply",
                "--reply-timeout=2000",
                "--dest=ch.epfl.mobots.Aseba",
                "/",
                &format!("ch.epfl.mobots.AsebaNetwork.{method}"),
            ])
            .args(args)
            .output()
            .unwrap();
        if o.status.success() {
            Ok(String::from_utf8_lossy(&o.stdout).into_owned())
        } else {
            Err(String::from_utf8_lossy(&o.stderr).trim().to_string())
        }
    }

    /// A variable of node `thymio-II`.
    pub fn get(&self, variable: &str) -> Result<Vec<i64>, String> {
        let reply = self.call(
            "GetVariable",
            &["string:thymio-II", &format!("string:{variable}")],
        )?;
        Ok(reply
            .split("int16 ")
            .skip(1)
            .filter_map(|v| v.split_whitespace().next()?.parse().ok())
            .collect())
    }

    /// The names `GetVariablesList` gives for node `thymio-II`, each once, in its order.
    pub fn variables(&self) -> Vec<String> {
        let reply = self
            .call("GetVariablesList", &["string:thymio-II"])
            .unwrap();
        let mut names: Vec<String> = Vec::new();
        for name in reply.split("string \"").skip(1) {
            let name = name.split('"').next().unwrap().to_string();
            if !names.contains(&name) {
                names.push(name);
            }
        }
        names
    }

    /// What one of the stack's logs holds.
    pub fn read_log(&self, name: &str) -> String {
        std::fs::read_to_string(self.log(name)).unwrap_or_default()
    }

    /// Path of one of the stack's logs.
    pub fn log(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
}
