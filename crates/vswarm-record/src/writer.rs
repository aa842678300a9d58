//! Writing a run as it goes: an [`Observer`] of the simulation.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use foxglove::messages::{
    CameraCalibration, CompressedImage, FrameTransforms, ImageAnnotations, Log, PosesInFrame,
    SceneUpdate,
};
use foxglove::{
    Channel, ChannelBuilder, Context, McapCompression, McapWriteOptions, McapWriter,
    McapWriterHandle, PartialMetadata, RawChannel, Schema,
};
use vswarm_controller::{Detection, PixelBox};
use vswarm_faults::{FaultEvent, precision};
use vswarm_output::PartialFile;
use vswarm_sim::{
    AvoidanceCause, FrameSample, Observer, PoseSample, RobotStatus, RunView, VisionSample,
};

use crate::error::RecordError;
use crate::events::{self, FAULT_EVENT_SCHEMA, FaultEventMessage};
use crate::frames;
use crate::live::LiveServer;
use crate::messages::{
    AVOIDANCE_SCHEMA, AvoidanceMessage, FAULT_SCHEMA, FaultMessage, LOG_SCHEMA, LogMessage,
    STATUS_SCHEMA, SWARM_SCHEMA, StatusMessage, SwarmMessage, VISION_SCHEMA, VisionMessage,
};
use crate::scene;
use crate::worker::{Job, LogWorker};
use crate::{
    AVOIDANCE_TOPIC, EVENT_MARKERS_TOPIC, EVENTS_TOPIC, FAULT_EVENTS_TOPIC, FAULTS_TOPIC,
    POSES_TOPIC, RUN_END_METADATA, RUN_METADATA, SCENE_TOPIC, SWARM_TOPIC, TF_TOPIC, log_topic,
    status_topic, vision_topic,
};

/// What the recording's metadata says about the run.
#[derive(Clone, Debug, Default)]
pub struct RunMetadata {
    /// Key-value pairs; the recorder adds `program_version` and the run's configuration.
    pub entries: BTreeMap<String, String>,
}

vswarm_spec::named_enum! {
    /// How the recording's chunks are compressed.
    pub enum Compression {
        /// Uncompressed chunks: the fastest to write, about 2.6 times the size of LZ4.
        None = "none",
        /// LZ4 (the default): about half the cost of zstd level 1 for this stream of small
        /// messages.
        Lz4 = "lz4",
        /// zstd level 1: the smallest files, slower to write.
        Zstd = "zstd",
    }
    default Lz4
}

/// How a recording file is written.
#[derive(Clone, Copy, Debug)]
pub struct RecordingOptions {
    /// Chunk compression.
    pub compression: Compression,
    /// Replace an existing `OUT`, or a killed run's `OUT.partial`, instead of refusing.
    pub replace_existing: bool,
    /// Simulated seconds after which the open chunk is closed (a killed run loses at most this
    /// much); `None` closes chunks by size only (1 MiB uncompressed, about 10 simulated seconds
    /// of the default run).
    pub chunk_interval_s: Option<f64>,
    /// Encode, compress and write on a thread of the recording's own (the default), or on the
    /// run's thread: the file's bytes are the same either way.
    pub writer_thread: bool,
}

/// The default chunk interval: one simulated second. Its cost on the default run is in
/// docs/benchmarks.md (`twin_hour`).
pub const CHUNK_INTERVAL_S: f64 = 1.0;

impl Default for RecordingOptions {
    fn default() -> Self {
        Self {
            compression: Compression::default(),
            replace_existing: false,
            chunk_interval_s: Some(CHUNK_INTERVAL_S),
            writer_thread: true,
        }
    }
}

struct RobotChannels {
    status: Arc<RawChannel>,
    log: Option<Arc<RawChannel>>,
    vision: Arc<RawChannel>,
    raw_image: Arc<Channel<CompressedImage>>,
    unwarped_image: Arc<Channel<CompressedImage>>,
    annotations: Arc<Channel<ImageAnnotations>>,
    calibration: Arc<Channel<CameraCalibration>>,
    /// Time from which the next frame is recorded, s.
    next_frame: f64,
    calibration_logged: bool,
}

/// Writes a run to an MCAP file, serves it live, or both; finish with [`McapRecorder::finish`]
/// or no file is left.
pub struct McapRecorder {
    context: Arc<Context>,
    /// The recording and its final path; `None` when the run is only served live.
    file: Option<(Arc<McapWriterHandle<PartialFile>>, PathBuf)>,
    /// The thread that logs the messages, when there is one; without, they are logged here.
    worker: Option<LogWorker>,
    /// The first error a job met.
    job_error: Arc<Mutex<Option<String>>>,
    /// Simulated time at which the open chunk is closed, s, and the interval.
    next_chunk_close: f64,
    chunk_interval_s: f64,
    live: Option<LiveServer>,
    /// The whole scene as it stands, for clients that subscribe late.
    live_scene: Option<SceneUpdate>,
    swarm: Arc<RawChannel>,
    tf: Arc<Channel<FrameTransforms>>,
    poses: Arc<Channel<PosesInFrame>>,
    scene: Arc<Channel<SceneUpdate>>,
    avoidance: Arc<RawChannel>,
    faults: Option<Arc<RawChannel>>,
    events: Arc<Channel<Log>>,
    event_markers: Arc<Channel<SceneUpdate>>,
    fault_events: Arc<RawChannel>,
    robots: Vec<RobotChannels>,
    metadata: RunMetadata,
    error: Option<String>,
    messages: u64,
    /// Pose samples recorded: a recording without any holds nothing worth keeping.
    samples: u64,
    frame_size: (f64, f64),
    /// Seconds between recorded camera frames of one robot; `None` records none.
    frame_interval: Option<f64>,
    /// The robots the scene shows.
    scene_robots: Vec<usize>,
}

fn json_channel(
    context: &Arc<Context>,
    topic: String,
    name: &str,
    schema: &'static str,
) -> Arc<RawChannel> {
    ChannelBuilder::new(topic)
        .context(context)
        .message_encoding("json")
        .schema(Schema::new(name, "jsonschema", schema.as_bytes()))
        .build_raw()
        .expect("message encoding is set")
}

/// A value rounded to three decimals (0.001 mm/s, 0.001 px): far below what matters, and short to
/// write and compress.
fn thousandths(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// Controller quantities to six decimals: exact enough for any analysis, short to write.
fn millionths(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

fn nanos(time: f64) -> u64 {
    (time * 1e9).round().max(0.0) as u64
}

impl McapRecorder {
    /// Opens `path.partial` with the default options: refused when `path` exists.
    pub fn create(path: &Path, metadata: RunMetadata) -> Result<Self, RecordError> {
        Self::create_with_options(path, metadata, RecordingOptions::default())
    }

    /// [`create`](Self::create) with the given options.
    pub fn create_with_options(
        path: &Path,
        metadata: RunMetadata,
        options: RecordingOptions,
    ) -> Result<Self, RecordError> {
        let file = PartialFile::create(path, options.replace_existing).map_err(RecordError)?;
        let context = Context::new();
        let mut recorder = Self::on_context(context.clone(), metadata);
        let compression = match options.compression {
            Compression::None => None,
            Compression::Lz4 => Some(McapCompression::Lz4),
            Compression::Zstd => Some(McapCompression::Zstd),
        };
        // Single-threaded compression: the same bytes on every machine, whatever its core count.
        let mcap_options = McapWriteOptions::default()
            .compression(compression)
            .compression_level(1)
            .compression_threads(0);
        let writer = McapWriter::with_options(mcap_options)
            .context(&context)
            .create(file)
            .map_err(|e| RecordError(format!("output {}: {e}", path.display())))?;
        recorder.file = Some((Arc::new(writer), path.to_path_buf()));
        if options.writer_thread {
            recorder.worker = LogWorker::start();
        }
        if let Some(interval) = options.chunk_interval_s.filter(|&i| i > 0.0) {
            recorder.chunk_interval_s = interval;
            recorder.next_chunk_close = interval;
        }
        Ok(recorder)
    }

    /// A recorder that writes no file: for a run that is only served live.
    pub fn unrecorded(metadata: RunMetadata) -> Self {
        Self::on_context(Context::new(), metadata)
    }

    /// Also serves the run live at `address` (Foxglove's WebSocket protocol).
    pub fn serving(mut self, address: std::net::SocketAddr) -> Result<Self, RecordError> {
        self.live = Some(LiveServer::start(&self.context, address)?);
        Ok(self)
    }

    /// The live server, when serving.
    pub fn live(&self) -> Option<&LiveServer> {
        self.live.as_ref()
    }

    fn on_context(context: Arc<Context>, metadata: RunMetadata) -> Self {
        let avoidance = json_channel(
            &context,
            AVOIDANCE_TOPIC.into(),
            "vswarm.Avoidance",
            AVOIDANCE_SCHEMA,
        );
        let swarm = json_channel(&context, SWARM_TOPIC.into(), "vswarm.Swarm", SWARM_SCHEMA);
        let fault_events = json_channel(
            &context,
            FAULT_EVENTS_TOPIC.into(),
            "vswarm.FaultEvent",
            FAULT_EVENT_SCHEMA,
        );
        Self {
            avoidance,
            swarm,
            faults: None,
            events: Arc::new(ChannelBuilder::new(EVENTS_TOPIC).context(&context).build()),
            event_markers: Arc::new(
                ChannelBuilder::new(EVENT_MARKERS_TOPIC)
                    .context(&context)
                    .build(),
            ),
            fault_events,
            tf: Arc::new(ChannelBuilder::new(TF_TOPIC).context(&context).build()),
            poses: Arc::new(ChannelBuilder::new(POSES_TOPIC).context(&context).build()),
            scene: Arc::new(ChannelBuilder::new(SCENE_TOPIC).context(&context).build()),
            context,
            file: None,
            worker: None,
            job_error: Arc::default(),
            next_chunk_close: f64::INFINITY,
            chunk_interval_s: f64::INFINITY,
            live: None,
            live_scene: None,
            robots: Vec::new(),
            metadata,
            error: None,
            messages: 0,
            samples: 0,
            frame_size: (1.0, 1.0),
            frame_interval: None,
            scene_robots: Vec::new(),
        }
    }

    /// Records each robot's camera frames (raw and unwarped JPEG, boxes) at up to `hz` per
    /// second (rendered vision sources only); 0 records none.
    pub fn with_frame_rate(mut self, hz: f64) -> Self {
        self.frame_interval = (hz > 0.0).then(|| 1.0 / hz);
        self
    }

    fn robot(&mut self, id: usize) -> &RobotChannels {
        while self.robots.len() <= id {
            let k = self.robots.len();
            let channels = RobotChannels {
                status: json_channel(
                    &self.context,
                    status_topic(k),
                    "vswarm.RobotStatus",
                    STATUS_SCHEMA,
                ),
                log: None,
                vision: json_channel(
                    &self.context,
                    vision_topic(k),
                    "vswarm.VisionCycle",
                    VISION_SCHEMA,
                ),
                raw_image: Arc::new(
                    ChannelBuilder::new(frames::raw_image_topic(k))
                        .context(&self.context)
                        .build(),
                ),
                unwarped_image: Arc::new(
                    ChannelBuilder::new(frames::unwarped_image_topic(k))
                        .context(&self.context)
                        .build(),
                ),
                annotations: Arc::new(
                    ChannelBuilder::new(frames::annotations_topic(k))
                        .context(&self.context)
                        .build(),
                ),
                calibration: Arc::new(
                    ChannelBuilder::new(frames::calibration_topic(k))
                        .context(&self.context)
                        .build(),
                ),
                next_frame: 0.0,
                calibration_logged: false,
            };
            self.robots.push(channels);
        }
        &self.robots[id]
    }

    /// Runs `job` on the writer thread, after every job submitted before it, or here when there
    /// is none.
    fn submit(&self, job: impl FnOnce() + Send + 'static) {
        self.submit_carrying(job, 0);
    }

    /// [`submit`](Self::submit) for a job that holds `bytes` of payload (a camera frame), which
    /// counts towards the bound of the writer's queue.
    fn submit_carrying(&self, job: impl FnOnce() + Send + 'static, bytes: usize) {
        match &self.worker {
            Some(worker) => worker.submit(Box::new(job) as Job, bytes),
            None => job(),
        }
    }

    /// A slot for the first error of a job.
    fn errors(&self) -> Arc<Mutex<Option<String>>> {
        self.job_error.clone()
    }

    /// Logs `msg` on a typed `channel` at `time` (ns).
    fn log<T>(&mut self, channel: &Arc<Channel<T>>, time: u64, msg: T)
    where
        T: foxglove::Encode + Send + Sync + 'static,
    {
        self.log_carrying(channel, time, msg, 0);
    }

    /// [`log`](Self::log) for a message that holds `bytes` of payload (a camera frame).
    fn log_carrying<T>(&mut self, channel: &Arc<Channel<T>>, time: u64, msg: T, bytes: usize)
    where
        T: foxglove::Encode + Send + Sync + 'static,
    {
        let channel = channel.clone();
        self.messages += 1;
        self.submit_carrying(move || channel.log_with_time(&msg, time), bytes);
    }

    /// Logs `msg` as JSON on `channel` at `time` (s).
    fn log_json<T>(&mut self, channel: &Arc<RawChannel>, time: f64, msg: T)
    where
        T: serde::Serialize + Send + 'static,
    {
        self.log_json_built(channel, time, move || msg);
    }

    /// [`log_json`](Self::log_json) of the message `build` makes, built on the writer thread.
    fn log_json_built<T>(
        &mut self,
        channel: &Arc<RawChannel>,
        time: f64,
        build: impl FnOnce() -> T + Send + 'static,
    ) where
        T: serde::Serialize,
    {
        let (channel, errors) = (channel.clone(), self.errors());
        self.messages += 1;
        self.submit(move || log_json_now(&channel, time, &build(), &errors));
    }

    /// Writes the record that says how the run ended ([`RUN_END_METADATA`]): call it once, just
    /// before [`finish`](Self::finish).
    pub fn end_of_run(&mut self, entries: BTreeMap<String, String>) {
        if let Some((w, _)) = &self.file {
            let (w, errors) = (w.clone(), self.errors());
            self.submit(move || {
                if let Err(e) = w.write_metadata(RUN_END_METADATA, entries) {
                    note_error(&errors, format!("writing the end-of-run metadata: {e}"));
                }
            });
        }
    }

    /// Messages written so far.
    pub fn message_count(&self) -> u64 {
        self.messages
    }

    /// Stops serving, closes the file and renames it into place; `None` without a file.
    pub fn finish(mut self) -> Result<Option<PathBuf>, RecordError> {
        self.drain();
        if let Some(live) = self.live.take() {
            live.stop();
        }
        let Some((writer, path)) = self.file.take() else {
            return self.error.take().map_or(Ok(None), |e| Err(RecordError(e)));
        };
        let closed = close(writer);
        let kept = |e: &dyn fmt::Display| {
            RecordError(format!(
                "writing {}: {e}; what was written is kept in {}",
                path.display(),
                vswarm_output::partial_path(&path).display()
            ))
        };
        if let Some(e) = self.error.take() {
            return Err(kept(&e));
        }
        let file = closed.map_err(|e| kept(&e))?;
        file.finish().map(Some).map_err(RecordError)
    }

    /// Waits for the writer thread to log everything submitted and ends it, keeping its first
    /// error.
    fn drain(&mut self) {
        if let Some(mut worker) = self.worker.take()
            && let Err(e) = worker.finish()
        {
            self.error.get_or_insert(e);
        }
        if let Some(e) = self.job_error.lock().map_or(None, |mut e| e.take()) {
            self.error.get_or_insert(e);
        }
    }

    /// Closes the open chunk once a simulated second has passed, so that a killed run's
    /// partial file keeps all but its last second.
    fn close_chunk_if_due(&mut self, time: f64) {
        if time < self.next_chunk_close {
            return;
        }
        let interval = self.chunk_interval_s;
        self.next_chunk_close = ((time / interval).floor() + 1.0) * interval;
        if let Some((w, _)) = &self.file {
            let (w, errors) = (w.clone(), self.errors());
            self.submit(move || {
                if let Err(e) = w.flush() {
                    note_error(&errors, format!("closing a chunk: {e}"));
                }
            });
        }
        if let Some(worker) = &self.worker {
            worker.send_pending();
        }
    }

    /// Whether nothing would take a message: no file and no live client (an unwatched live run
    /// then costs next to nothing).
    fn unheard(&self) -> bool {
        self.file.is_none() && self.live.as_ref().is_none_or(|l| l.clients() == 0)
    }

    /// Sends the current scene to live clients that subscribed to it since the last call.
    fn serve_late_subscribers(&self, time: u64) {
        let (Some(live), Some(scene)) = (&self.live, &self.live_scene) else {
            return;
        };
        for sink in live.take_scene_subscribers() {
            let (channel, scene) = (self.scene.clone(), scene.clone());
            self.submit(move || {
                channel.log_with_meta_to_sink(
                    &scene,
                    PartialMetadata {
                        log_time: Some(time),
                    },
                    Some(sink),
                )
            });
        }
    }
}

/// A recorder dropped unfinished (a run abandoned on an error, a panic) leaves its `OUT.partial`
/// for `recover` once it holds a pose sample, and removes it while it holds none.
impl Drop for McapRecorder {
    fn drop(&mut self) {
        self.drain();
        if let Some((writer, _)) = self.file.take()
            && let Ok(file) = close(writer)
            && self.samples == 0
        {
            file.discard();
        }
    }
}

thread_local! {
    /// Reused for every JSON message a thread encodes.
    static JSON_BUFFER: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Encodes `msg` as JSON and logs it on `channel` at `time` (s), here and now; an encoding
/// error goes to `errors`.
fn log_json_now<T: serde::Serialize>(
    channel: &RawChannel,
    time: f64,
    msg: &T,
    errors: &Mutex<Option<String>>,
) {
    JSON_BUFFER.with_borrow_mut(|bytes| {
        bytes.clear();
        match serde_json::to_writer(&mut *bytes, msg) {
            Ok(()) => channel.log_with_meta(
                bytes,
                PartialMetadata {
                    log_time: Some(nanos(time)),
                },
            ),
            Err(e) => note_error(errors, format!("encoding a message: {e}")),
        }
    })
}

/// Keeps `error` unless an earlier one is kept.
fn note_error(slot: &Mutex<Option<String>>, error: String) {
    if let Ok(mut slot) = slot.lock() {
        slot.get_or_insert(error);
    }
}

/// Closes the recording once no job holds its writer any more (after the writer thread ended).
fn close(writer: Arc<McapWriterHandle<PartialFile>>) -> Result<PartialFile, String> {
    match Arc::try_unwrap(writer) {
        Ok(writer) => writer.close().map_err(|e| e.to_string()),
        Err(_) => Err("the recording's writer is still in use".into()),
    }
}

/// A [`VisionSample`]'s parts, copied for the writer thread.
struct OwnedVision {
    capture_time: f64,
    time: f64,
    detections: Vec<Detection>,
    truth: Vec<[f64; 4]>,
    field: Vec<bool>,
    dv: f64,
    dpsi: f64,
}

impl OwnedVision {
    /// The recorded message, boxes in pixels of a frame `(width, height)`.
    fn message(&self, (w, h): (f64, f64)) -> VisionMessage {
        VisionMessage {
            capture_time: self.capture_time,
            time: self.time,
            detections: self
                .detections
                .iter()
                .map(|d| PixelBox {
                    xmin: thousandths(d.xmin * w),
                    ymin: thousandths(d.ymin * h),
                    xmax: thousandths(d.xmax * w),
                    ymax: thousandths(d.ymax * h),
                    score: d.score,
                    class: d.class,
                })
                .collect(),
            truth: self
                .truth
                .iter()
                .map(|b| PixelBox {
                    xmin: thousandths(b[0]),
                    ymin: thousandths(b[1]),
                    xmax: thousandths(b[2]),
                    ymax: thousandths(b[3]),
                    score: 1.0,
                    class: 0,
                })
                .collect(),
            field_runs: vswarm_controller::vpf::set_runs(&self.field),
            field_len: self.field.len(),
            dv: millionths(self.dv),
            dpsi: millionths(self.dpsi),
        }
    }
}

fn cause_name(cause: AvoidanceCause) -> &'static str {
    match cause {
        AvoidanceCause::Robot => "robot",
        AvoidanceCause::Wall => "wall",
    }
}

impl Observer for McapRecorder {
    fn start(&mut self, run: &RunView) {
        let mut entries = self.metadata.entries.clone();
        entries.insert("program_version".into(), env!("CARGO_PKG_VERSION").into());
        entries.insert("seed".into(), run.config.seed.to_string());
        match serde_json::to_string(run.config) {
            Ok(c) => {
                entries.insert("sim_config".into(), c);
            }
            Err(e) => {
                self.error
                    .get_or_insert(format!("encoding the config: {e}"));
            }
        }
        entries.insert("arena".into(), run.arena.name.clone());
        entries.insert("robot_model".into(), run.model.name.clone());
        if let Some((w, _)) = &self.file {
            let (w, errors) = (w.clone(), self.errors());
            self.submit(move || {
                if let Err(e) = w.write_metadata(RUN_METADATA, entries) {
                    note_error(&errors, format!("writing metadata: {e}"));
                }
            });
        }
        let camera = &run.model.camera;
        self.frame_size = (camera.width_px as f64, camera.height_px as f64);
        let ids: Vec<usize> = run.robots.iter().map(|(id, _)| *id).collect();
        for &id in &ids {
            self.robot(id);
        }
        let update = scene::scene(run.arena, run.model, &ids, 0);
        if self.live.is_some() {
            self.live_scene = Some(update.clone());
        }
        let scene = self.scene.clone();
        self.log(&scene, 0, update);
        let events = self.events.clone();
        self.log(&events, 0, events::monitor_line(&run.config.faults));
        let markers = self.event_markers.clone();
        self.log(&markers, 0, SceneUpdate::default());
        self.scene_robots = ids;
    }

    fn poses(&mut self, sample: &PoseSample) {
        let t = nanos(sample.time);
        self.serve_late_subscribers(t);
        if self.unheard() {
            return;
        }
        // The sample's four messages are built on the writer thread, from a copy of the poses.
        let (tf, poses) = (self.tf.clone(), self.poses.clone());
        let (avoidance_channel, swarm_channel) = (self.avoidance.clone(), self.swarm.clone());
        let errors = self.errors();
        let (time, robots, causes) = (
            sample.time,
            sample.robots.to_vec(),
            sample.avoidance.to_vec(),
        );
        self.messages += 4;
        self.samples += 1;
        self.submit(move || {
            let transforms = FrameTransforms {
                transforms: scene::transforms(&robots, t),
            };
            tf.log_with_time(&transforms, t);
            poses.log_with_time(&scene::poses(&robots, t), t);
            let avoidance = AvoidanceMessage {
                time,
                robots: robots.iter().map(|(id, _)| *id).collect(),
                causes: causes
                    .iter()
                    .map(|c| c.map(|c| cause_name(c).to_string()))
                    .collect(),
            };
            log_json_now(&avoidance_channel, time, &avoidance, &errors);
            let headings: Vec<f64> = robots.iter().map(|(_, p)| p.theta).collect();
            let swarm = SwarmMessage {
                time,
                polarization: millionths(vswarm_metrics::polarization(&headings)),
                avoiding: causes.iter().filter(|c| c.is_some()).count(),
            };
            log_json_now(&swarm_channel, time, &swarm, &errors);
        });
        self.close_chunk_if_due(sample.time);
    }

    fn status(&mut self, s: &RobotStatus) {
        if self.unheard() {
            return;
        }
        let mut msg = StatusMessage::of(
            &s.sample(),
            s.wheels.regulated.map(precision::speed_mm_s),
            precision::controller_value(s.pose.theta),
        );
        msg.avoidance_cause = s.avoidance_cause.map(|c| cause_name(c).into());
        let channel = self.robot(s.robot).status.clone();
        self.log_json(&channel, s.time, msg);
    }

    fn behaviour_fault(&mut self, event: &FaultEvent) {
        if self.unheard() {
            return;
        }
        let time = match event {
            FaultEvent::Found(f) => f.start_s + f.duration_s,
            FaultEvent::Ended(f) => f.end_s.unwrap_or(f.start_s + f.duration_s),
        };
        let t = nanos(time);
        let (events, markers) = (self.events.clone(), self.event_markers.clone());
        self.log(&events, t, events::log_line(event, t));
        self.log(&markers, t, events::marker(event, t));
        let channel = self.fault_events.clone();
        self.log_json(&channel, time, FaultEventMessage::of(event));
    }

    fn robots_changed(&mut self, run: &RunView) {
        let ids: Vec<usize> = run.robots.iter().map(|(id, _)| *id).collect();
        for &id in &ids {
            self.robot(id);
        }
        let gone: Vec<usize> = self
            .scene_robots
            .iter()
            .copied()
            .filter(|id| !ids.contains(id))
            .collect();
        let t = nanos(run.time);
        let update = scene::scene_change(run.arena, run.model, &ids, &gone, t);
        let scene = self.scene.clone();
        self.log(&scene, t, update);
        if self.live.is_some() {
            self.live_scene = Some(scene::scene(run.arena, run.model, &ids, t));
        }
        self.scene_robots = ids;
    }

    fn fault(&mut self, robot: usize, time: f64, reason: &str) {
        let context = self.context.clone();
        let channel = self
            .faults
            .get_or_insert_with(|| {
                json_channel(
                    &context,
                    FAULTS_TOPIC.into(),
                    "vswarm.RobotFault",
                    FAULT_SCHEMA,
                )
            })
            .clone();
        let msg = FaultMessage {
            time,
            robot,
            reason: reason.into(),
        };
        self.log_json(&channel, time, msg);
    }

    fn log(&mut self, robot: usize, time: f64, line: &str) {
        let context = self.context.clone();
        self.robot(robot);
        let channel = self.robots[robot]
            .log
            .get_or_insert_with(|| {
                json_channel(&context, log_topic(robot), "vswarm.RobotLog", LOG_SCHEMA)
            })
            .clone();
        let msg = LogMessage {
            time,
            line: line.into(),
        };
        self.log_json(&channel, time, msg);
    }

    fn vision(&mut self, v: &VisionSample) {
        if self.unheard() {
            return;
        }
        // The message is built on the writer thread, from a copy of the sample.
        let sample = OwnedVision {
            capture_time: v.capture_time,
            time: v.time,
            detections: v.detections.to_vec(),
            truth: v.truth.to_vec(),
            field: v.field.to_vec(),
            dv: v.dv,
            dpsi: v.dpsi,
        };
        let frame_size = self.frame_size;
        let channel = self.robot(v.robot).vision.clone();
        self.log_json_built(&channel, v.time, move || sample.message(frame_size));
    }

    fn frame(&mut self, f: &FrameSample) {
        let Some(interval) = self.frame_interval else {
            return;
        };
        if self.unheard() {
            return;
        }
        let size = self.frame_size;
        let lens = f.frame.lens;
        if f.time + 1e-9 < self.robot(f.robot).next_frame {
            return;
        }
        let t = nanos(f.time);
        let frame_id = format!("robot{}_camera", f.robot);
        let (raw, unwarped) = match (
            frames::compressed(&f.frame.raw, frame_id.clone(), t),
            frames::compressed(&f.frame.unwarped, frame_id.clone(), t),
        ) {
            (Ok(r), Ok(u)) => (r, u),
            (Err(e), _) | (_, Err(e)) => {
                self.error.get_or_insert(e);
                return;
            }
        };
        let notes = frames::annotations(&f.frame.detections, &f.frame.truth, size, t);
        let channels = self.robot(f.robot);
        let first = !channels.calibration_logged;
        let (calibration, raw_image, unwarped_image, annotations) = (
            channels.calibration.clone(),
            channels.raw_image.clone(),
            channels.unwarped_image.clone(),
            channels.annotations.clone(),
        );
        if first {
            let (w, h) = (f.frame.raw.width(), f.frame.raw.height());
            self.log(&calibration, t, frames::calibration(&lens, w, h, frame_id));
        }
        let (raw_bytes, unwarped_bytes) = (raw.data.len(), unwarped.data.len());
        self.log_carrying(&raw_image, t, raw, raw_bytes);
        self.log_carrying(&unwarped_image, t, unwarped, unwarped_bytes);
        self.log(&annotations, t, notes);
        let robot = &mut self.robots[f.robot];
        robot.next_frame = f.time + interval;
        robot.calibration_logged = true;
    }
}
