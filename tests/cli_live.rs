//! `run --live`: an independent Foxglove WebSocket client (Python, `tests/live/foxglove_client.py`)
//! connects to a live run, gets the server info and the channel advertisements, subscribes to /tf
//! and /scene and decodes them with the advertised schemas, while the run ends on its own and
//! writes its recording; and every bad live argument is refused in one line without a recording.

mod common;

use std::net::TcpListener;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{assert_refused, vswarm};

fn client_script() -> &'static Path {
    Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/live/foxglove_client.py"
    ))
}

/// Whether the client's Python packages are here; under CI their absence is a failure.
fn client_available() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import websockets, google.protobuf"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "python3 with websockets and protobuf is needed under CI (.ci/run installs them)"
        );
        eprintln!("skipped: python3 with websockets and protobuf is not installed");
    }
    ok
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn a_foxglove_client_watches_a_live_run_that_still_ends_and_records() {
    if !client_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let address = format!("127.0.0.1:{}", free_port());
    let started = Instant::now();
    let run = Command::new(env!("CARGO_BIN_EXE_vswarm-twin"))
        .args([
            "run",
            "--live",
            &address,
            "--duration",
            "20",
            "--speed",
            "4",
            "--out",
            "live.mcap",
            "--json",
        ])
        .current_dir(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let client = Command::new("python3")
        .arg(client_script())
        .arg(format!("ws://{address}"))
        .output()
        .unwrap();
    let run = run.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(
        stderr.contains(&format!("serving live at ws://{address}")),
        "{stderr}"
    );
    assert!(
        client.status.success(),
        "{}",
        String::from_utf8_lossy(&client.stderr)
    );
    let seen: serde_json::Value = serde_json::from_slice(&client.stdout).unwrap();
    assert_eq!(seen["subprotocol"], "foxglove.sdk.v1");
    let topics: Vec<&str> = seen["topics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_str().unwrap())
        .collect();
    for topic in [
        "/tf",
        "/scene",
        "/swarm",
        "/robots/avoidance",
        "/robot0/status",
    ] {
        assert!(
            topics.contains(&topic),
            "{topic} not advertised: {topics:?}"
        );
    }
    assert_eq!(seen["tf_encoding"], "protobuf");
    assert_eq!(seen["tf_schema"], "foxglove.FrameTransforms");
    assert_eq!(seen["tf_frames"].as_array().unwrap().len(), 10, "{seen}");
    assert!(seen["scene_entities"].as_u64().unwrap() > 10, "{seen}");

    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(report["simulated_s"], 20.0);
    assert_eq!(report["interrupted"], false);
    assert!(dir.path().join("live.mcap").metadata().unwrap().len() > 1000);
    // Paced at 4x, 20 simulated seconds take about 5 s; this only guards against a hang.
    assert!(started.elapsed() < Duration::from_secs(120));
}

#[test]
fn bad_live_arguments_are_refused_without_a_recording() {
    let dir = tempfile::tempdir().unwrap();
    let taken = TcpListener::bind("127.0.0.1:0").unwrap();
    let in_use = taken.local_addr().unwrap().to_string();
    let base = ["run", "--duration", "5", "--out", "x.mcap"];
    assert_refused(
        &base,
        &["--live", &in_use],
        &format!("--live {in_use}: cannot serve"),
        dir.path(),
        ".mcap",
    );
    assert_refused(
        &base,
        &["--live", "localhost:port"],
        "expected HOST:PORT with an IP address",
        dir.path(),
        ".mcap",
    );
    for speed in ["0", "-2", "fast"] {
        assert_refused(
            &base,
            &["--live", "--speed", speed],
            &format!("expected a finite number > 0 (times real time) or max, got `{speed}`"),
            dir.path(),
            ".mcap",
        );
    }
    // Without --live no server is started: a busy default port does not matter (the bind fails
    // only when something else holds the port already, which keeps it busy just the same).
    let _default_port = TcpListener::bind("127.0.0.1:8765");
    let o = vswarm(&["run", "--duration", "1", "--no-record"], dir.path());
    assert!(o.status.success());
}

/// Topics a layout's panels read: message paths up to their first field, image and annotation
/// topics, and the 3D panel's topics.
fn layout_topics(layout: &serde_json::Value) -> Vec<String> {
    let mut topics = Vec::new();
    for panel in layout["configById"].as_object().unwrap().values() {
        for path in panel["paths"].as_array().into_iter().flatten() {
            let value = path["value"].as_str().unwrap();
            topics.push(value.split('.').next().unwrap().to_string());
        }
        if let Some(image) = panel["imageMode"]["imageTopic"].as_str() {
            topics.push(image.to_string());
        }
        for key in ["annotations"] {
            if let Some(map) = panel["imageMode"][key].as_object() {
                topics.extend(map.keys().cloned());
            }
        }
        if let Some(map) = panel["topics"].as_object() {
            topics.extend(map.keys().cloned());
        }
        if let Some(topic) = panel["topicToRender"].as_str() {
            topics.push(topic.to_string());
        }
    }
    topics.sort();
    topics.dedup();
    topics
}

#[test]
fn the_foxglove_layout_reads_topics_a_rendered_recording_has() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/foxglove/vswarm.json"))
            .unwrap();
    let layout: serde_json::Value = serde_json::from_str(&text).unwrap();
    let wanted = layout_topics(&layout);
    assert!(wanted.len() >= 10, "{wanted:?}");
    let dir = tempfile::tempdir().unwrap();
    let o = vswarm(
        &[
            "run",
            "--vision",
            "render+gt",
            "--duration",
            "2",
            "--out",
            "r.mcap",
        ],
        dir.path(),
    );
    common::assert_ok(&o);
    let bytes = std::fs::read(dir.path().join("r.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let recorded: Vec<String> = summary.channels.values().map(|c| c.topic.clone()).collect();
    for topic in &wanted {
        assert!(
            recorded.contains(topic),
            "the layout reads {topic}, the recording has {recorded:?}"
        );
    }
}
