//! The agents and their Euler update.

use std::collections::VecDeque;
use std::f64::consts::TAU;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use vswarm_controller::vision::VisualTerms;

use crate::agent::Agent;
use crate::config::{AbmConfig, UpdateOrder};
use crate::embodiment::{Motion, RobotTiming};
use crate::error::ConfigError;
use crate::field::BitField;
use crate::retina::Retina;
use crate::sight::Sight;

/// Swarms from this size on have their agents' views worked out in parallel.
const PARALLEL_FROM: usize = 64;

/// A run of the idealised model.
///
/// Each step every agent perceives the others on its retina and takes one Euler step with dt = 1:
/// `psi += dpsi`, then `v += dv`, then `x += v (cos psi, sin psi)`, then the boundary applies.
/// With the robots' kinematics the heading and position change by the wheels' motion instead;
/// with their timing the agents decide at camera frames instead of steps (see [`crate::embodiment`]).
#[derive(Clone, Debug)]
pub struct Abm {
    config: AbmConfig,
    sight: Sight,
    agents: Vec<Agent>,
    bits: BitField,
    field: Vec<bool>,
    decisions: Vec<(f64, f64)>,
    steps_done: u64,
    clock: Option<RobotClock>,
}

/// The onboard loop's state under the robots' timing.
#[derive(Clone, Debug)]
struct RobotClock {
    timing: RobotTiming,
    /// Frames captured so far (frame k at `k * camera_period_s`).
    frames: u64,
    /// Captured fields' terms waiting for their latency to pass: (due time, terms by agent).
    pending: VecDeque<(f64, Vec<VisualTerms>)>,
    /// Cycles run so far: the first frame only sizes the axis, the second sends a standstill.
    cycles: u64,
    /// Time of the last cycle, s.
    last_cycle_s: f64,
    /// Each agent's motion under its latest command.
    motion: Vec<Motion>,
}

impl Abm {
    /// Validates `config` and places the agents: uniformly in a disc of `init_radius` around the
    /// arena centre, headings uniform, speed 0, all from `seed`.
    pub fn new(config: AbmConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let centre = config.arena_size / 2.0;
        let agents = (0..config.agents)
            .map(|_| {
                let r = config.init_radius * rng.random::<f64>().sqrt();
                let angle = TAU * rng.random::<f64>();
                Agent {
                    x: centre + r * angle.cos(),
                    y: centre + r * angle.sin(),
                    heading: TAU * rng.random::<f64>(),
                    speed: 0.0,
                }
            })
            .collect();
        Ok(Self::with_agents(config, agents))
    }

    /// A run starting from the given agents instead of the seeded placement.
    pub fn with_agents(config: AbmConfig, agents: Vec<Agent>) -> Self {
        let sight = Sight::new(Retina::new(config.fov, config.visible_px), config.radius);
        let clock = config.embodiment.timing.clone().map(|timing| RobotClock {
            timing,
            frames: 0,
            pending: VecDeque::new(),
            cycles: 0,
            last_cycle_s: 0.0,
            motion: vec![
                Motion {
                    speed: 0.0,
                    turn: 0.0
                };
                agents.len()
            ],
        });
        Self {
            bits: BitField::new(sight.retina().len()),
            field: Vec::new(),
            decisions: vec![(0.0, 0.0); agents.len()],
            sight,
            agents,
            config,
            steps_done: 0,
            clock,
        }
    }

    /// The run's settings.
    pub fn config(&self) -> &AbmConfig {
        &self.config
    }

    /// The agents' current state.
    pub fn agents(&self) -> &[Agent] {
        &self.agents
    }

    /// Number of steps taken so far.
    pub fn steps_done(&self) -> u64 {
        self.steps_done
    }

    /// The retina the agents see with.
    pub fn retina(&self) -> &Retina {
        self.sight.retina()
    }

    /// Advances every agent by one step.
    pub fn step(&mut self) {
        if self.clock.is_some() {
            self.step_on_the_robots_clock();
            self.steps_done += 1;
            return;
        }
        match self.config.update_order {
            UpdateOrder::Simultaneous => {
                let terms = self.everyones_terms();
                let p = &self.config.params;
                for (decision, (agent, terms)) in self
                    .decisions
                    .iter_mut()
                    .zip(self.agents.iter().zip(&terms))
                {
                    *decision = (p.dv(agent.speed, terms), p.dpsi(terms));
                }
                for i in 0..self.agents.len() {
                    let (dv, dpsi) = self.decisions[i];
                    self.move_agent(i, dv, dpsi);
                }
            }
            UpdateOrder::Sequential => {
                for i in 0..self.agents.len() {
                    let (dv, dpsi) = self.decide(i);
                    self.move_agent(i, dv, dpsi);
                }
            }
        }
        self.steps_done += 1;
    }

    /// The visual field agent `i` sees now.
    pub fn field_of(&mut self, i: usize) -> &[bool] {
        self.perceive(i);
        self.bits.to_bools(&mut self.field);
        &self.field
    }

    fn perceive(&mut self, i: usize) {
        let (boundary, size) = (self.config.boundary, self.config.arena_size);
        self.sight
            .look(i, &self.agents, boundary, size, &mut self.bits);
    }

    fn terms(&mut self, i: usize) -> VisualTerms {
        self.perceive(i);
        self.bits.terms(self.sight.retina().axis())
    }

    /// Every agent's terms at the current positions, in parallel for large swarms (each agent's
    /// the same whatever the thread count).
    fn everyones_terms(&mut self) -> Vec<VisualTerms> {
        let n = self.agents.len();
        if n < PARALLEL_FROM {
            return (0..n).map(|i| self.terms(i)).collect();
        }
        let (sight, agents) = (&self.sight, &self.agents);
        let (boundary, size) = (self.config.boundary, self.config.arena_size);
        let len = sight.retina().len();
        (0..n)
            .into_par_iter()
            .map_init(
                || BitField::new(len),
                |bits, i| {
                    sight.look(i, agents, boundary, size, bits);
                    bits.terms(sight.retina().axis())
                },
            )
            .collect()
    }

    fn decide(&mut self, i: usize) -> (f64, f64) {
        let terms = self.terms(i);
        let p = &self.config.params;
        (p.dv(self.agents[i].speed, &terms), p.dpsi(&terms))
    }

    /// One step of the paper's update; the agent's speed is its commanded speed, the motion the
    /// embodiment's (the command itself without kinematics).
    fn move_agent(&mut self, i: usize, dv: f64, dpsi: f64) {
        self.agents[i].speed += dv;
        let motion = self.config.embodiment.motion(self.agents[i].speed, dpsi);
        self.travel(i, motion, 1.0);
    }

    /// Moves agent `i` for `steps` (a fraction under the robots' timing) at `motion`.
    fn travel(&mut self, i: usize, motion: Motion, steps: f64) {
        let cfg = &self.config;
        let a = &mut self.agents[i];
        a.heading = (a.heading + motion.turn * steps).rem_euclid(TAU);
        let reach = motion.speed * steps;
        let mut position = [a.x + reach * a.heading.cos(), a.y + reach * a.heading.sin()];
        cfg.boundary.confine(
            cfg.arena_size,
            cfg.radius,
            &mut position,
            &mut a.heading,
            a.speed,
        );
        [a.x, a.y] = position;
    }

    /// One step under the robots' timing: the agents move at their latest commands between the
    /// step's events (frame captures, then the commands they give once their latency has passed).
    fn step_on_the_robots_clock(&mut self) {
        let step_s = self.config.embodiment.step_s;
        let end = (self.steps_done + 1) as f64 * step_s;
        let mut now = self.steps_done as f64 * step_s;
        loop {
            let clock = self.clock.as_ref().expect("timed");
            let capture = clock.frames as f64 * clock.timing.camera_period_s;
            let due = clock.pending.front().map_or(f64::INFINITY, |p| p.0);
            let next = capture.min(due);
            if next >= end {
                break;
            }
            self.advance((next - now) / step_s);
            now = next;
            if capture <= next {
                let terms = self.everyones_terms();
                let clock = self.clock.as_mut().expect("timed");
                clock.frames += 1;
                clock
                    .pending
                    .push_back((now + clock.timing.latency_s, terms));
            }
            while self
                .clock
                .as_ref()
                .and_then(|c| c.pending.front())
                .is_some_and(|p| p.0 <= now)
            {
                self.run_cycle(now);
            }
        }
        self.advance((end - now) / step_s);
    }

    fn advance(&mut self, steps: f64) {
        if steps <= 0.0 {
            return;
        }
        for i in 0..self.agents.len() {
            let motion = self.clock.as_ref().expect("timed").motion[i];
            self.travel(i, motion, steps);
        }
    }

    /// The onboard control cycle at time `now` on the oldest pending frame: the first frame only
    /// sizes the axis, the second sends a standstill, later ones integrate the speed over the
    /// seconds since the last cycle.
    fn run_cycle(&mut self, now: f64) {
        let (params, embodiment) = (&self.config.params, &self.config.embodiment);
        let clock = self.clock.as_mut().expect("timed");
        let (_, terms) = clock.pending.pop_front().expect("checked");
        clock.cycles += 1;
        let dt = now - clock.last_cycle_s;
        clock.last_cycle_s = now;
        if clock.cycles <= 2 {
            return;
        }
        for (i, terms) in terms.iter().enumerate() {
            let a = &mut self.agents[i];
            let dv = params.dv(a.speed, terms);
            let limit = clock.timing.max_speed;
            a.speed = a.speed.clamp(-limit, limit) + dv * dt;
            clock.motion[i] = embodiment.motion(a.speed, params.dpsi(terms));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Boundary;

    /// Agent 0 at the centre heading +x, agent 1 offset by (dx, dy), both at the preferred speed.
    fn pair_offset(dx: f64, dy: f64) -> Abm {
        let config = AbmConfig {
            agents: 2,
            ..AbmConfig::default()
        }
        .with_gains(1.0, 0.5);
        let agent = |x, y| Agent {
            x,
            y,
            heading: 0.0,
            speed: 1.0,
        };
        Abm::with_agents(
            config,
            vec![agent(450.0, 450.0), agent(450.0 + dx, 450.0 + dy)],
        )
    }

    fn pair(distance: f64) -> Abm {
        pair_offset(distance, 0.0)
    }

    #[test]
    fn same_seed_same_start_different_seed_different_start() {
        let a = Abm::new(AbmConfig::default()).unwrap();
        let b = Abm::new(AbmConfig::default()).unwrap();
        let c = Abm::new(AbmConfig {
            seed: 1,
            ..AbmConfig::default()
        })
        .unwrap();
        assert_eq!(a.agents(), b.agents());
        assert_ne!(a.agents(), c.agents());
        for agent in a.agents() {
            assert!((agent.x - 450.0).hypot(agent.y - 450.0) <= 100.0);
        }
    }

    #[test]
    fn a_follower_closes_in_from_afar_and_backs_off_when_close() {
        // The follower (agent 0) sees the leader dead ahead.
        let mut far = pair(150.0);
        let (dv_far, dpsi_far) = far.decide(0);
        let mut near = pair(15.0);
        let (dv_near, dpsi_near) = near.decide(0);
        // Speed 1 = V0, so dv is the vision term alone: attraction far, repulsion near.
        assert!(dv_far > 0.0, "{dv_far}");
        assert!(dv_near < 0.0, "{dv_near}");
        assert!(dpsi_far.abs() < 1e-2 && dpsi_near.abs() < 1e-2);
    }

    #[test]
    fn equilibrium_distance_is_near_r_over_alpha1() {
        // dv changes sign between 40 and 90 px (d* ~ 5.5 / 0.09 = 61 px).
        let mut sign_change = None;
        let mut last = pair(30.0).decide(0).0;
        for d in 31..120 {
            let dv = pair(d as f64).decide(0).0;
            if last < 0.0 && dv >= 0.0 {
                sign_change = Some(d);
                break;
            }
            last = dv;
        }
        let d = sign_change.expect("no equilibrium");
        assert!((40..90).contains(&d), "equilibrium at {d} px");
    }

    #[test]
    fn a_neighbour_on_the_left_far_away_attracts_a_left_turn() {
        let (_, dpsi) = pair_offset(100.0, 100.0).decide(0);
        assert!(dpsi > 0.0, "{dpsi}");
    }

    #[test]
    fn torus_neighbours_are_seen_through_the_closest_copy() {
        let config = AbmConfig {
            agents: 2,
            ..AbmConfig::default()
        };
        let agents = vec![
            Agent {
                x: 890.0,
                y: 450.0,
                heading: 0.0,
                speed: 0.0,
            },
            Agent {
                x: 20.0,
                y: 450.0,
                heading: 0.0,
                speed: 0.0,
            },
        ];
        let mut torus = Abm::with_agents(config.clone(), agents.clone());
        let seen: usize = torus.field_of(0).iter().filter(|&&s| s).count();
        // 30 px ahead through the seam: w = 320 atan(5.5/30)/pi = 18.4 -> 18 samples.
        assert_eq!(seen, 18);
        let walls = AbmConfig {
            boundary: Boundary::Walls,
            ..config
        };
        let mut bounded = Abm::with_agents(walls, agents);
        assert_eq!(bounded.field_of(0).iter().filter(|&&s| s).count(), 0);
    }

    #[test]
    fn update_order_matters_only_when_asked() {
        let base = AbmConfig::default().with_gains(1.0, 0.5);
        let mut simultaneous = Abm::new(base.clone()).unwrap();
        let mut sequential = Abm::new(AbmConfig {
            update_order: UpdateOrder::Sequential,
            ..base
        })
        .unwrap();
        for _ in 0..50 {
            simultaneous.step();
            sequential.step();
        }
        assert_ne!(simultaneous.agents(), sequential.agents());
        assert_eq!(simultaneous.steps_done(), 50);
    }

    fn embodied(embodiment: crate::Embodiment) -> AbmConfig {
        AbmConfig {
            embodiment,
            ..AbmConfig::default().with_gains(1.0, 0.5)
        }
    }

    #[test]
    fn one_frame_per_one_second_step_is_the_paper_model_two_frames_late() {
        let timing = crate::RobotTiming {
            camera_period_s: 1.0,
            latency_s: 0.0,
            max_speed: 1e9,
        };
        let config = embodied(crate::Embodiment {
            step_s: 1.0,
            timing: Some(timing),
            kinematics: None,
            turn_scale: 1.0,
        });
        let start = Abm::new(config.clone()).unwrap().agents().to_vec();
        let mut timed = Abm::with_agents(config.clone(), start.clone());
        let mut ideal = Abm::with_agents(
            AbmConfig {
                embodiment: crate::Embodiment::default(),
                ..config
            },
            start.clone(),
        );
        // The first frame sizes the axis, the second sends a standstill: nothing moves.
        timed.step();
        timed.step();
        assert_eq!(timed.agents(), &start[..]);
        for _ in 0..200 {
            timed.step();
            ideal.step();
        }
        assert_eq!(timed.agents(), ideal.agents());
    }

    #[test]
    fn the_robots_clock_decides_at_frames_and_waits_for_the_latency() {
        let run = |latency_s: f64, steps: usize| {
            let config = embodied(crate::Embodiment {
                timing: Some(crate::RobotTiming {
                    latency_s,
                    ..crate::RobotTiming::default()
                }),
                ..crate::Embodiment::default()
            });
            let mut abm = Abm::new(config).unwrap();
            let start = abm.agents().to_vec();
            for _ in 0..steps {
                abm.step();
            }
            (start, abm.agents().to_vec())
        };
        // Frames at 0, 0.2 and 0.4 s: the third is the first to move the agents (from 0.4 s),
        // within the second step (0.309-0.617 s) without latency; with 0.3 s it is due at 0.7 s.
        let (start, moved) = run(0.0, 2);
        assert_ne!(start, moved);
        let (start, still) = run(0.3, 2);
        assert_eq!(start, still);
        let (start, later) = run(0.3, 3);
        assert_ne!(start, later);
        // The speed integrates over seconds: after 1 s of commands at 5 Hz the speed is about
        // 1 s of the relaxation gamma (V0 - v), not 1 / 0.3086 steps of it.
        let config = embodied(crate::Embodiment {
            timing: Some(crate::RobotTiming::default()),
            ..crate::Embodiment::default()
        });
        let mut lone = Abm::with_agents(
            AbmConfig {
                agents: 1,
                ..config
            },
            vec![Agent {
                x: 450.0,
                y: 450.0,
                heading: 0.0,
                speed: 0.0,
            }],
        );
        // Cycles at 0.4, 0.6, ..., 1.4 s integrate 0.2 s each (dv = 0.1 (1 - v)).
        let steps = (1.5 / crate::ROBOT_STEP_S).ceil() as usize;
        for _ in 0..steps {
            lone.step();
        }
        let mut v: f64 = 0.0;
        for _ in 0..6 {
            v += 0.1 * (1.0 - v) * 0.2;
        }
        assert!(
            (lone.agents()[0].speed - v).abs() < 1e-9,
            "{} {v}",
            lone.agents()[0].speed
        );
    }

    #[test]
    fn with_the_robots_kinematics_turning_needs_speed() {
        let kinematic = |speed: f64| {
            let mut abm = pair_offset(100.0, 100.0);
            abm.config.embodiment.kinematics = Some(crate::RobotKinematics::default());
            abm.agents[0].speed = speed;
            let heading = abm.agents[0].heading;
            let (dv, dpsi) = abm.decide(0);
            abm.step();
            (abm.agents[0].heading - heading, dv, dpsi)
        };
        let (turned, dv, dpsi) = kinematic(1.0);
        let expected = crate::RobotKinematics::default()
            .motion(1.0 + dv, dpsi, crate::ROBOT_STEP_S)
            .turn;
        assert!(
            dpsi > 0.0 && (turned - expected).abs() < 1e-12,
            "{turned} {expected}"
        );
        // About 0.06 of the idealised turn at cruising speed (0.193 rad/s per rad, 0.31 s steps).
        assert!((turned / dpsi - 0.0596).abs() < 0.01, "{}", turned / dpsi);
        // Starting at a tenth of the speed (0.1 + dv after the step), well under half of that.
        let (slow, _, slow_dpsi) = kinematic(0.1);
        assert!(
            slow > 0.0 && slow / slow_dpsi < 0.5 * turned / dpsi,
            "{}",
            slow / slow_dpsi
        );
    }
}
