//! The run loop.

use std::collections::VecDeque;

use image::RgbImage;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use vswarm_controller::{
    Controller, ControllerConfig, Detection, Mode, PROX_COUNT, Prox, StepOutput,
};
use vswarm_faults::{FaultMonitor, FaultReport};
use vswarm_metrics::{
    ClusterConfig, MetricSeries, SeriesOnThread, Space, StandOffRule, StandOffSample, SwarmSummary,
};
use vswarm_physics::{IrReading, IrTarget, Pose2, World};
use vswarm_spec::{Arena, Range, RobotModel, Scenario, ScenarioEvent};

use crate::brains::{BrainInput, BrainOutput, Delivery, RemoteBrains};
use crate::config::{SimConfig, VisionSource};
use crate::error::SetupError;
use crate::observer::FrameSample;
use crate::observer::{AvoidanceCause, Observer, PoseSample, RobotStatus, RunView, VisionSample};
use crate::oracle::Oracle;
use crate::rates::Rates;
use crate::start::place_robots;
use crate::turning::IdealTurning;
use crate::vision::RenderRig;

/// Random stream of the start placement and calibration spread; robots use their id's stream.
const SETUP_STREAM: u64 = u64::MAX;

/// The end-of-run metrics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Over the samples after the transient.
    pub all: SwarmSummary,
    /// Over the samples after the transient at which no robot was avoiding a wall (the paper's
    /// robot analysis); `None` if there were none.
    pub without_wall_avoidance: Option<SwarmSummary>,
    pub samples: usize,
    pub samples_without_wall_avoidance: usize,
}

struct Pending {
    deliver_tick: u64,
    capture_time: f64,
    detections: Vec<Detection>,
    truth: Vec<[f64; 4]>,
    /// The raw frame, for robots that run their own detector.
    raw: Option<RgbImage>,
}

struct SimRobot {
    controller: Controller,
    prox: Prox,
    readings: Vec<IrReading>,
    pending: VecDeque<Pending>,
    rng: ChaCha8Rng,
    cause: Option<AvoidanceCause>,
    last: Option<StepOutput>,
    /// Why the robot's brain stopped answering, if it did: its motors are then held at 0.
    dead: Option<String>,
    /// When it stopped answering, simulated s.
    dead_at: f64,
}

impl SimRobot {
    /// Robot `id` of a run seeded `seed`, at rest, with its own random stream.
    fn new(config: &ControllerConfig, seed: u64, id: usize) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(id as u64);
        Self {
            controller: Controller::new(config.clone()),
            prox: [0; PROX_COUNT],
            readings: Vec::new(),
            pending: VecDeque::new(),
            rng,
            cause: None,
            last: None,
            dead: None,
            dead_at: f64::NAN,
        }
    }
}

/// A robot's speed gain, drawn within the model's calibration spread.
fn motor_gain(model: &RobotModel, rng: &mut ChaCha8Rng) -> f64 {
    let spread = model.motors.calibration_spread;
    1.0 + spread * (2.0 * rng.random::<f64>() - 1.0)
}

/// A twin run: the physics world with one onboard controller per robot on a common clock.
pub struct Simulation {
    config: SimConfig,
    arena: Arena,
    model: RobotModel,
    rates: Rates,
    world: World,
    oracle: Oracle,
    rig: Option<RenderRig>,
    /// A rendering failure that ended the run early.
    failure: Option<String>,
    robots: Vec<Option<SimRobot>>,
    substep: u64,
    control_tick: u64,
    end_substep: u64,
    next_record: u64,
    records_per_status: u64,
    /// The metric series, recorded on a thread of its own as the run goes.
    metrics: SeriesOnThread,
    wall_avoidance: Vec<bool>,
    /// Controllers running outside this process, when set.
    remote: Option<Box<dyn RemoteBrains>>,
    /// Scenario events still to come, in time order.
    events: VecDeque<ScenarioEvent>,
    controller_config: ControllerConfig,
    faults: FaultMonitor,
}

impl Simulation {
    /// Sets up the arena, places the robots by the paper's initial condition and starts their
    /// controllers.
    pub fn new(arena: &Arena, model: &RobotModel, config: &SimConfig) -> Result<Self, SetupError> {
        Self::build(arena, model, config, None, None)
    }

    /// Like [`new`](Self::new), for the rendered vision sources, which draw frames with `rig`.
    pub fn rendered(
        arena: &Arena,
        model: &RobotModel,
        config: &SimConfig,
        rig: RenderRig,
    ) -> Result<Self, SetupError> {
        Self::build(arena, model, config, None, Some(rig))
    }

    /// Like [`new`](Self::new), with the robots at the given poses instead (`config.robots` is
    /// ignored).
    pub fn with_poses(
        arena: &Arena,
        model: &RobotModel,
        config: &SimConfig,
        poses: &[Pose2],
    ) -> Result<Self, SetupError> {
        Self::build(arena, model, config, Some(poses), None)
    }

    fn build(
        arena: &Arena,
        model: &RobotModel,
        config: &SimConfig,
        given: Option<&[Pose2]>,
        rig: Option<RenderRig>,
    ) -> Result<Self, SetupError> {
        let camera_hz = config.camera_hz.unwrap_or(model.camera.rate_hz);
        let rates = Rates::new(
            config.substep_hz,
            config.control_hz,
            model.ir.update_hz,
            camera_hz,
            config.latency_s,
        )
        .map_err(|e| SetupError(e.to_string()))?;
        Range::POSITIVE
            .check(config.duration_s)
            .map_err(|e| SetupError(format!("duration_s: {e}")))?;
        Range::POSITIVE
            .at_most(config.substep_hz)
            .check(config.record_hz)
            .map_err(|e| SetupError(format!("record_hz (at most the substep rate): {e}")))?;
        let ratio = config.record_hz / config.status_hz;
        if !(config.status_hz > 0.0 && ratio >= 1.0 && (ratio - ratio.round()).abs() < 1e-9) {
            return Err(SetupError(format!(
                "status rate {} Hz: must divide the record rate {} Hz into a whole number",
                config.status_hz, config.record_hz
            )));
        }
        config
            .faults
            .validate()
            .map_err(|e| SetupError(format!("faults.{e}")))?;
        if let Some(ideal) = &config.ideal_turning {
            ideal.validate().map_err(SetupError)?;
        }
        match (config.vision, &rig) {
            (VisionSource::Oracle, _) => {}
            (VisionSource::RenderGt, Some(_)) => {}
            (VisionSource::RenderDetector, Some(r)) if r.detector.is_some() => {}
            (source, _) => {
                return Err(SetupError(format!(
                    "vision source {source:?} needs a render rig{}",
                    if source == VisionSource::RenderDetector {
                        " with a detector"
                    } else {
                        ""
                    }
                )));
            }
        }

        let mut setup_rng = ChaCha8Rng::seed_from_u64(config.seed);
        setup_rng.set_stream(SETUP_STREAM);
        let poses = match given {
            Some(poses) => poses.to_vec(),
            None => place_robots(arena, model, config.robots, &config.start, &mut setup_rng)
                .map_err(SetupError)?,
        };

        let mut world = match &config.ideal_turning {
            Some(_) => World::new(arena, &IdealTurning::unsaturated(model), config.substep_hz),
            None => World::new(arena, model, config.substep_hz),
        };
        world.set_ir_sees_robots(config.ir_sees_robots);
        let mut oracle = Oracle::new(model);
        if let Some(path) = &model.detector.fitted {
            let fitted = vswarm_spec::load_fitted_perception(path)
                .map_err(|e| SetupError(format!("the perception: {e}")))?;
            oracle = oracle.with_fitted(std::sync::Arc::new(fitted));
        }
        let controller_config = onboard_config(&config.controller, model);
        let mut robots = Vec::with_capacity(poses.len());
        for (id, pose) in poses.iter().enumerate() {
            world.add_robot(*pose, motor_gain(model, &mut setup_rng));
            robots.push(Some(SimRobot::new(&controller_config, config.seed, id)));
        }
        let space = Space::Bounded {
            width: arena.floor.width_m,
            height: arena.floor.depth_m,
        };
        let r_max = arena.floor.width_m.hypot(arena.floor.depth_m);
        let metrics = SeriesOnThread::new(MetricSeries::new(
            space,
            model.bounding_radius(),
            ClusterConfig::robot(r_max),
            StandOffRule::ROBOTS,
        ));
        Ok(Self {
            end_substep: (config.duration_s * rates.substep_hz as f64).round() as u64,
            config: SimConfig {
                robots: poses.len(),
                ..config.clone()
            },
            arena: arena.clone(),
            model: model.clone(),
            rates,
            world,
            oracle,
            rig: if config.vision == VisionSource::Oracle {
                None
            } else {
                rig
            },
            failure: None,
            robots,
            substep: 0,
            control_tick: 0,
            next_record: 0,
            records_per_status: (config.record_hz / config.status_hz).round() as u64,
            metrics,
            wall_avoidance: Vec::new(),
            remote: None,
            events: VecDeque::new(),
            controller_config,
            faults: FaultMonitor::new(config.faults.clone()),
        })
    }

    /// Adds `scenario`'s events: robots put down or taken out at given times. Every removal must
    /// name a robot in the arena at that time (robots entering get the next ids in turn).
    pub fn with_scenario(mut self, scenario: &Scenario) -> Result<Self, SetupError> {
        let mut present: Vec<bool> = self.robots.iter().map(Option::is_some).collect();
        let (w, d) = (self.arena.floor.width_m, self.arena.floor.depth_m);
        let clearance = self.model.bounding_radius();
        for (k, e) in scenario.events.iter().enumerate() {
            if let Some(p) = &e.add {
                let inside = |v: f64, size: f64| v >= clearance && v <= size - clearance;
                if !(inside(p.x_m, w) && inside(p.y_m, d)) {
                    return Err(SetupError(format!(
                        "scenario event[{k}]: a robot at ({}, {}) does not fit on the {w} x {d} m floor",
                        p.x_m, p.y_m
                    )));
                }
                present.push(true);
            }
            if let Some(id) = e.remove {
                match present.get_mut(id) {
                    Some(alive) if *alive => *alive = false,
                    _ => {
                        return Err(SetupError(format!(
                            "scenario event[{k}]: remove = {id}: no robot {id} is in the arena at {} s",
                            e.time_s
                        )));
                    }
                }
            }
        }
        self.events = scenario.events.iter().cloned().collect();
        Ok(self)
    }

    /// Applies the scenario events due at the current time.
    fn apply_events(&mut self, observer: &mut dyn Observer) {
        let time = self.time();
        let mut changed = false;
        while self.events.front().is_some_and(|e| e.time_s <= time + 1e-9) {
            let e = self.events.pop_front().expect("an event is due");
            changed = true;
            if let Some(p) = e.add {
                let pose = Pose2::new(p.x_m, p.y_m, p.heading_deg.to_radians());
                let reach = 2.0 * self.model.bounding_radius();
                if let Some((other, _)) = self
                    .poses()
                    .into_iter()
                    .find(|(_, q)| (q.x - pose.x).hypot(q.y - pose.y) < reach)
                {
                    self.failure = Some(format!(
                        "scenario event at {} s: the robot put down at ({}, {}) would overlap robot {other}",
                        e.time_s, p.x_m, p.y_m
                    ));
                    return;
                }
                let id = self.robots.len();
                let mut setup = ChaCha8Rng::seed_from_u64(self.config.seed);
                setup.set_stream(SETUP_STREAM - 1 - id as u64);
                self.world
                    .add_robot(pose, motor_gain(&self.model, &mut setup));
                self.robots.push(Some(SimRobot::new(
                    &self.controller_config,
                    self.config.seed,
                    id,
                )));
                if let Some(remote) = self.remote.as_mut()
                    && let Err(reason) = remote.add_robot(id)
                {
                    observer.fault(id, time, &reason);
                    self.world.set_motor_targets(id, 0, 0);
                    if let Some(r) = self.robots[id].as_mut() {
                        r.dead = Some(reason);
                        r.dead_at = time;
                    }
                }
            }
            if let Some(id) = e.remove {
                self.world.remove_robot(id);
                self.robots[id] = None;
                if let Some(remote) = self.remote.as_mut() {
                    remote.remove_robot(id);
                }
            }
        }
        if changed {
            let robots = self.poses();
            observer.robots_changed(&self.view(&robots));
        }
    }

    /// Runs the robots' controllers through `remote` (software in the loop) instead of in this
    /// process.
    pub fn with_remote_brains(mut self, remote: Box<dyn RemoteBrains>) -> Self {
        self.remote = Some(remote);
        self
    }

    /// The controller settings every robot runs with (the run's parameters with the robot
    /// model's calibration and detector settings).
    pub fn onboard_controller_config(&self) -> ControllerConfig {
        onboard_config(&self.config.controller, &self.model)
    }

    /// The first robot (by id) whose brain stopped answering, and why.
    pub fn first_dead(&self) -> Option<(usize, &str)> {
        self.robots
            .iter()
            .enumerate()
            .find_map(|(id, r)| Some((id, r.as_ref()?.dead.as_deref()?)))
    }

    /// Every robot in the arena whose brain stopped answering: id, when (simulated s) and why.
    pub fn dead_robots(&self) -> Vec<(usize, f64, &str)> {
        self.robots
            .iter()
            .enumerate()
            .filter_map(|(id, r)| {
                let r = r.as_ref()?;
                Some((id, r.dead_at, r.dead.as_deref()?))
            })
            .collect()
    }

    /// Why robot `id`'s brain stopped answering, if it did.
    pub fn dead_reason(&self, id: usize) -> Option<&str> {
        self.robots.get(id)?.as_ref()?.dead.as_deref()
    }

    /// What an observer is shown of the run now, `robots` being [`poses`](Self::poses).
    fn view<'a>(&'a self, robots: &'a [(usize, Pose2)]) -> RunView<'a> {
        RunView {
            config: &self.config,
            arena: &self.arena,
            model: &self.model,
            robots,
            time: self.time(),
        }
    }

    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    pub fn arena(&self) -> &Arena {
        &self.arena
    }

    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    pub fn rates(&self) -> &Rates {
        &self.rates
    }

    /// The simulated time, s.
    pub fn time(&self) -> f64 {
        self.rates.time_of(self.substep)
    }

    /// Whether the run has reached its duration.
    /// Why the run stopped early, if rendering or detection failed.
    pub fn failure(&self) -> Option<&str> {
        self.failure.as_deref()
    }

    pub fn finished(&self) -> bool {
        self.substep >= self.end_substep
    }

    /// Fraction of the duration simulated, 0 to 1.
    pub fn progress(&self) -> f64 {
        self.substep as f64 / self.end_substep.max(1) as f64
    }

    /// (id, pose) of every robot present.
    pub fn poses(&self) -> Vec<(usize, Pose2)> {
        self.world
            .robot_ids()
            .map(|id| (id, self.world.pose(id)))
            .collect()
    }

    /// The physics world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Calls `read` with the metrics recorded so far. Some samples' pairwise metrics (mean
    /// distance, circularity, largest cluster) may wait, NaN in the series, for a summary that
    /// covers them: those before [`expect_summary_after`](Self::expect_summary_after)'s time and
    /// those the metrics thread had not reached when first read.
    pub fn with_metrics<R>(&self, read: impl FnOnce(&mut MetricSeries) -> R) -> R {
        self.metrics.with_series(read)
    }

    /// Tells the run that its summary is expected over the samples after `transient_s`: the
    /// samples before it leave their costly pairwise metrics (mean distance, circularity,
    /// largest cluster) until a summary asks for them, which then works them out. Every summary
    /// comes out the same, asked for or not; a run that summarises from `transient_s` saves that
    /// work.
    pub fn expect_summary_after(&mut self, transient_s: f64) {
        self.metrics.leave_pairs_before(transient_s);
    }

    /// The behavioural faults found so far in the robots' status samples (over the whole run).
    pub fn faults(&self) -> FaultReport {
        self.faults.report()
    }

    /// Runs to the end (or until `stop` answers true, checked every controller tick).
    pub fn run(&mut self, observer: &mut dyn Observer, mut stop: impl FnMut(&Self) -> bool) {
        if self.substep == 0 {
            let robots = self.poses();
            observer.start(&self.view(&robots));
        }
        while !self.finished() && self.failure.is_none() && !stop(self) {
            self.control_step(observer);
        }
    }

    /// Advances by one controller tick: sensing, vision, controllers, then the physics substeps.
    pub fn control_step(&mut self, observer: &mut dyn Observer) {
        self.apply_events(observer);
        if self.failure.is_some() {
            return;
        }
        let tick = self.control_tick;
        let time = self.time();
        if tick.is_multiple_of(self.rates.controls_per_ir as u64) {
            self.sense_ir();
        }
        if tick.is_multiple_of(self.rates.controls_per_frame as u64) {
            self.capture_frames(tick, time, observer);
        }
        self.run_controllers(tick, time, observer);
        for _ in 0..self.rates.substeps_per_control {
            if self.finished() {
                break;
            }
            if self.time() * self.config.record_hz >= self.next_record as f64 - 1e-9 {
                self.record(observer);
                self.next_record += 1;
            }
            self.world.step();
            self.substep += 1;
        }
        self.control_tick += 1;
    }

    fn sense_ir(&mut self) {
        let all = self.world.ir_readings_all();
        let model = self.world.ir_model();
        for (robot, readings) in self.robots.iter_mut().zip(all) {
            let Some(robot) = robot.as_mut() else {
                continue;
            };
            if readings.is_empty() {
                continue;
            }
            for (k, reading) in readings.iter().enumerate() {
                let noise: f64 = robot.rng.sample(StandardNormal);
                robot.prox[k] = model.measured(reading.value, noise);
            }
            robot.readings = readings;
        }
    }

    fn capture_frames(&mut self, tick: u64, time: f64, observer: &mut dyn Observer) {
        let poses = self.poses();
        let deliver_tick = tick + self.rates.latency_controls as u64;
        if let Some(rig) = &self.rig {
            let frames = match rig.capture(&poses, self.config.seed, tick) {
                Ok(frames) => frames,
                Err(e) => {
                    self.failure = Some(e);
                    return;
                }
            };
            for (&(id, _), frame) in poses.iter().zip(&frames) {
                observer.frame(&FrameSample {
                    robot: id,
                    time,
                    frame,
                });
            }
            let wants_frames = self.remote.as_ref().is_some_and(|r| r.wants_frames());
            for (&(id, _), frame) in poses.iter().zip(frames) {
                let Some(robot) = self.robots[id].as_mut() else {
                    continue;
                };
                robot.pending.push_back(Pending {
                    deliver_tick,
                    capture_time: time,
                    raw: wants_frames.then_some(frame.raw),
                    detections: frame.detections,
                    truth: frame
                        .truth
                        .iter()
                        .filter(|b| matches!(b.instance, vswarm_render::Instance::Robot(_)))
                        .map(|b| [b.xmin, b.ymin, b.xmax, b.ymax])
                        .collect(),
                });
            }
            return;
        }
        let scene = self.oracle.scene(&poses);
        let oracle = &self.oracle;
        let mut present: Vec<(usize, &mut SimRobot)> = self
            .robots
            .iter_mut()
            .enumerate()
            .filter_map(|(id, robot)| Some((id, robot.as_mut()?)))
            .collect();
        // Each robot looks with its own random stream: the same draws whatever the thread count.
        let look = |(id, robot): &mut (usize, &mut SimRobot)| {
            let Ok(k) = poses.binary_search_by_key(id, |&(id, _)| id) else {
                return;
            };
            let truth = oracle.perceived_truth(&scene, k);
            let detections = oracle.detections(&truth, &mut robot.rng);
            robot.pending.push_back(Pending {
                deliver_tick,
                capture_time: time,
                raw: None,
                detections,
                truth: truth
                    .iter()
                    .map(|b| [b.xmin, b.ymin, b.xmax, b.ymax])
                    .collect(),
            });
        };
        if present.len() < vswarm_physics::PARALLEL_FROM {
            present.iter_mut().for_each(look);
        } else {
            present.par_iter_mut().for_each(look);
        }
    }

    fn run_controllers(&mut self, tick: u64, time: f64, observer: &mut dyn Observer) {
        let threshold = self.config.controller.sentinel.threshold;
        // The deliveries due now, per live robot.
        let mut due: Vec<(usize, Option<Pending>)> = Vec::new();
        for id in 0..self.robots.len() {
            let Some(robot) = self.robots[id].as_mut() else {
                continue;
            };
            let mut ready = None;
            while robot
                .pending
                .front()
                .is_some_and(|p| p.deliver_tick <= tick)
            {
                ready = robot.pending.pop_front();
            }
            if robot.dead.is_none() {
                due.push((id, ready));
            }
        }
        let outputs = self.step_brains(time, &due);
        for ((id, ready), output) in due.into_iter().zip(outputs) {
            let robot = self.robots[id].as_mut().expect("due robots are present");
            let output = match output {
                Ok(output) => output,
                Err(reason) => {
                    observer.fault(id, time, &reason);
                    robot.dead = Some(reason);
                    robot.dead_at = time;
                    robot.last = None;
                    robot.cause = None;
                    self.world.set_motor_targets(id, 0, 0);
                    continue;
                }
            };
            for line in &output.log {
                observer.log(id, time, line);
            }
            let out = output.step;
            let was_avoiding = matches!(robot.last.map(|o| o.mode), Some(Mode::Avoiding(_)));
            robot.cause = match out.mode {
                Mode::Vision | Mode::Holding(_) => None,
                Mode::Avoiding(_) if !was_avoiding || out.diagnostics.started.is_some() => Some(
                    cause_of(&robot.prox, &robot.readings, threshold)
                        .unwrap_or(robot.cause.unwrap_or(AvoidanceCause::Wall)),
                ),
                Mode::Avoiding(_) => robot.cause,
            };
            robot.last = Some(out);
            let vision = out.diagnostics.vision;
            let targets = match &self.config.ideal_turning {
                Some(ideal)
                    if out.mode == Mode::Vision
                        && out.command == Some([vision.left, vision.right]) =>
                {
                    let onboard = &self.config.controller.vision;
                    let cruise = onboard.kap * onboard.v0;
                    ideal.targets(
                        [vision.left, vision.right],
                        vision.dpsi,
                        cruise,
                        &self.model,
                    )
                }
                _ => out.targets,
            };
            self.world
                .set_motor_targets(id, targets.left, targets.right);
            if let (Some(p), true) = (&ready, out.diagnostics.vision_cycle) {
                observer.vision(&VisionSample {
                    robot: id,
                    capture_time: p.capture_time,
                    time,
                    detections: output.detections.as_deref().unwrap_or(&p.detections),
                    truth: &p.truth,
                    field: &output.field,
                    dv: out.diagnostics.vision.dv,
                    dpsi: out.diagnostics.vision.dpsi,
                });
            }
        }
    }

    /// Steps the controllers of the `due` robots, in this process or through the remote brains.
    fn step_brains(
        &mut self,
        time: f64,
        due: &[(usize, Option<Pending>)],
    ) -> Vec<Result<BrainOutput, String>> {
        if let Some(remote) = self.remote.as_mut() {
            let inputs: Vec<BrainInput> = due
                .iter()
                .map(|(id, ready)| BrainInput {
                    robot: *id,
                    time,
                    prox: &self.robots[*id].as_ref().expect("present").prox,
                    camera: ready.as_ref().map(|p| match &p.raw {
                        Some(raw) => Delivery::Frame(raw),
                        None => Delivery::Detections(&p.detections),
                    }),
                })
                .collect();
            return remote.step_all(&inputs);
        }
        // The due robots (ids ascending), each with its delivery, to step side by side: each
        // controller's step depends on its own state only.
        let mut robots = self.robots.iter_mut().enumerate();
        let mut paired: Vec<(&mut SimRobot, Option<&[Detection]>)> = Vec::with_capacity(due.len());
        for (id, ready) in due {
            let robot = robots
                .find_map(|(k, robot)| (k == *id).then_some(robot))
                .and_then(|robot| robot.as_mut())
                .expect("due robots are present, in id order");
            paired.push((robot, ready.as_ref().map(|p| p.detections.as_slice())));
        }
        let step = |(robot, detections): &mut (&mut SimRobot, Option<&[Detection]>)| {
            let step = robot.controller.step(time, &robot.prox, *detections);
            let field = if step.diagnostics.vision_cycle {
                robot.controller.field().to_vec()
            } else {
                Vec::new()
            };
            Ok(BrainOutput {
                step,
                detections: None,
                field,
                log: Vec::new(),
            })
        };
        // A tick without deliveries steps only timers and avoidance, a fraction of a microsecond
        // per robot: waking the thread pool for it would cost more than the steps.
        let deliveries = paired.iter().filter(|(_, d)| d.is_some()).count();
        if deliveries < vswarm_physics::PARALLEL_FROM {
            paired.iter_mut().map(step).collect()
        } else {
            paired.par_iter_mut().map(step).collect()
        }
    }

    fn record(&mut self, observer: &mut dyn Observer) {
        let time = self.time();
        let with_status = self.next_record.is_multiple_of(self.records_per_status);
        let poses = self.poses();
        let causes: Vec<Option<AvoidanceCause>> = poses
            .iter()
            .map(|(id, _)| self.robots[*id].as_ref().and_then(|r| r.cause))
            .collect();
        observer.poses(&PoseSample {
            time,
            robots: &poses,
            avoidance: &causes,
        });
        let mut positions = Vec::with_capacity(poses.len());
        let mut headings = Vec::with_capacity(poses.len());
        let mut robot_avoiding = Vec::with_capacity(poses.len());
        let mut any_avoiding = Vec::with_capacity(poses.len());
        let mut wall_avoiding = false;
        for &(id, pose) in &poses {
            positions.push([pose.x, pose.y]);
            headings.push(pose.theta);
            let Some(robot) = self.robots[id].as_ref() else {
                continue;
            };
            robot_avoiding.push(robot.cause == Some(AvoidanceCause::Robot));
            any_avoiding.push(robot.cause.is_some());
            wall_avoiding |= robot.cause == Some(AvoidanceCause::Wall);
            if !with_status {
                continue;
            }
            let out = robot.last;
            let diag = out.map(|o| o.diagnostics.vision).unwrap_or_default();
            let status = RobotStatus {
                robot: id,
                time,
                pose,
                prox: robot.prox,
                targets: out.map(|o| o.targets).unwrap_or_default(),
                wheels: self.world.wheels(id),
                mode: out.map_or(Mode::Vision, |o| o.mode),
                avoidance_cause: robot.cause,
                v: diag.v,
                dv: diag.dv,
                dpsi: diag.dpsi,
                touching: self.world.touching(id),
            };
            observer.status(&status);
            for event in self.faults.observe(&status.sample()) {
                observer.behaviour_fault(&event);
            }
        }
        let sample = StandOffSample {
            time,
            positions: &positions,
            headings: &headings,
            avoiding: &any_avoiding,
        };
        self.metrics.record_robots(&sample, &robot_avoiding);
        self.wall_avoidance.push(wall_avoiding);
    }

    /// The metrics over the samples after `transient_s` seconds.
    pub fn summary(&self, transient_s: f64) -> RunSummary {
        self.summary_window(transient_s, None)
    }

    /// The metrics over the samples of the `window_s` seconds after `transient_s` (to the end of
    /// the run if `None`).
    pub fn summary_window(&self, transient_s: f64, window_s: Option<f64>) -> RunSummary {
        self.metrics
            .with_series(|series| self.summary_of(series, transient_s, window_s))
    }

    fn summary_of(
        &self,
        metrics: &mut MetricSeries,
        transient_s: f64,
        window_s: Option<f64>,
    ) -> RunSummary {
        let len = metrics.len();
        let first = ((transient_s * self.config.record_hz).ceil() as usize).min(len);
        let end = window_s.map_or(len, |w| {
            (first + (w * self.config.record_hz).round() as usize).min(len)
        });
        let kept: Vec<usize> = (first..end).filter(|&i| !self.wall_avoidance[i]).collect();
        RunSummary {
            all: metrics.summary_of(first..end),
            without_wall_avoidance: (!kept.is_empty())
                .then(|| metrics.summary_of(kept.iter().copied())),
            samples: end - first,
            samples_without_wall_avoidance: kept.len(),
        }
    }
}

/// The controller settings a robot of `model` runs with: `base`, with the robot's measured motor
/// calibration and detector settings.
fn onboard_config(base: &ControllerConfig, model: &RobotModel) -> ControllerConfig {
    let mut c = base.clone();
    c.motors.forward_mm_s_per_unit = model.motors.forward_mm_s_per_unit;
    c.motors.backward_mm_s_per_unit = model.motors.backward_mm_s_per_unit;
    c.motors.spin_deg_s_per_unit = model.motors.spin_deg_s_per_unit;
    c.detection.score_threshold = model.detector.score_threshold;
    c.detection.max_detections = model.detector.max_detections;
    c.detection.frame_width = model.camera.width_px as f64;
    c.detection.frame_height = model.camera.height_px as f64;
    c.vpf.image_width = model.camera.width_px as usize;
    c.vpf.image_height = model.camera.height_px as usize;
    c
}

/// What the sensors over the sentinel's threshold see: a robot if any of them sees one nearest.
fn cause_of(prox: &Prox, readings: &[IrReading], threshold: i32) -> Option<AvoidanceCause> {
    let mut cause = None;
    for (k, reading) in readings.iter().enumerate() {
        if prox.get(k).is_some_and(|&p| p > threshold) {
            match reading.nearest_target() {
                Some(IrTarget::Robot(_)) => return Some(AvoidanceCause::Robot),
                Some(IrTarget::Wall) => cause = Some(AvoidanceCause::Wall),
                None => {}
            }
        }
    }
    cause
}

#[cfg(test)]
mod tests {
    use super::*;
    use vswarm_physics::IrHit;

    fn reading(target: Option<IrTarget>, distance_m: f64) -> IrReading {
        let hit = target.map(|target| IrHit {
            distance_m,
            target,
            reflectivity: 1.0,
        });
        IrReading {
            value: 0.0,
            rays: [None, hit, None],
        }
    }

    #[test]
    fn avoidance_is_caused_by_what_the_triggering_sensors_see() {
        let mut readings = vec![reading(None, 0.0); 7];
        let mut prox = [0; 7];
        assert_eq!(cause_of(&prox, &readings, 2000), None);
        // The centre sensor over the threshold sees a wall.
        prox[2] = 2500;
        readings[2] = reading(Some(IrTarget::Wall), 0.03);
        assert_eq!(cause_of(&prox, &readings, 2000), Some(AvoidanceCause::Wall));
        // Another triggering sensor sees a robot: a robot wins.
        prox[4] = 2100;
        readings[4] = reading(Some(IrTarget::Robot(3)), 0.04);
        assert_eq!(
            cause_of(&prox, &readings, 2000),
            Some(AvoidanceCause::Robot)
        );
        // A robot seen by a sensor below the threshold does not count.
        prox[4] = 1500;
        assert_eq!(cause_of(&prox, &readings, 2000), Some(AvoidanceCause::Wall));
    }
}
