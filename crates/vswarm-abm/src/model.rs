//! The agents and their Euler update.

use std::f64::consts::TAU;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use vswarm_controller::vision::{EdgeRule, VisualTerms};

use crate::config::{AbmConfig, ConfigError, UpdateOrder};
use crate::retina::Retina;

/// One disc agent: position (px), heading (rad, counter-clockwise from +x, in [0, 2 pi)) and speed
/// (px/step, may be negative).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Agent {
    pub x: f64,
    pub y: f64,
    pub heading: f64,
    pub speed: f64,
}

impl Agent {
    /// The position as an array.
    pub fn position(&self) -> [f64; 2] {
        [self.x, self.y]
    }
}

/// A run of the idealised model.
///
/// Each step every agent perceives the others on its retina and takes one Euler step with dt = 1:
/// `psi += dpsi`, then `v += dv`, then `x += v (cos psi, sin psi)`, then the boundary applies.
#[derive(Clone, Debug)]
pub struct Abm {
    config: AbmConfig,
    retina: Retina,
    agents: Vec<Agent>,
    field: Vec<bool>,
    decisions: Vec<(f64, f64)>,
    steps_done: u64,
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
        let retina = Retina::new(config.fov, config.visible_px);
        Self {
            field: vec![false; retina.len()],
            decisions: vec![(0.0, 0.0); agents.len()],
            retina,
            agents,
            config,
            steps_done: 0,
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
        &self.retina
    }

    /// Advances every agent by one step.
    pub fn step(&mut self) {
        match self.config.update_order {
            UpdateOrder::Simultaneous => {
                for i in 0..self.agents.len() {
                    self.decisions[i] = self.decide(i);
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
        &self.field
    }

    fn perceive(&mut self, i: usize) {
        let me = self.agents[i];
        let range = self.retina.vision_range(self.config.radius);
        self.field.fill(false);
        for (j, other) in self.agents.iter().enumerate() {
            if j == i {
                continue;
            }
            let [dx, dy] = self.config.boundary.displacement(
                self.config.arena_size,
                me.position(),
                other.position(),
            );
            let distance = dx.hypot(dy);
            if distance > range {
                continue;
            }
            let bearing = dy.atan2(dx) - me.heading;
            self.retina
                .draw_blob(&mut self.field, bearing, distance, self.config.radius);
        }
    }

    fn decide(&mut self, i: usize) -> (f64, f64) {
        self.perceive(i);
        let terms = VisualTerms::of(self.retina.axis(), &self.field, EdgeRule::Forward);
        let p = &self.config.params;
        (p.dv(self.agents[i].speed, &terms), p.dpsi(&terms))
    }

    fn move_agent(&mut self, i: usize, dv: f64, dpsi: f64) {
        let cfg = &self.config;
        let a = &mut self.agents[i];
        a.heading = (a.heading + dpsi).rem_euclid(TAU);
        a.speed += dv;
        let mut position = [
            a.x + a.speed * a.heading.cos(),
            a.y + a.speed * a.heading.sin(),
        ];
        cfg.boundary.confine(
            cfg.arena_size,
            cfg.radius,
            &mut position,
            &mut a.heading,
            a.speed,
        );
        [a.x, a.y] = position;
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
}
