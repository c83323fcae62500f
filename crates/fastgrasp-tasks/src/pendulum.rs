//! Inverted pendulum balance (Gym InvertedPendulum-like): keep a pole upright on a cart.
//!
//! Observation (4): `[cart x (m), pole angle (rad), cart ẋ (m/s), pole θ̇ (rad/s)]`.
//! Action (1): cart force in [-1, 1] × 10 N. Reward terms: `alive` (+1 per step) and
//! `action` (−w·a²). Episodes fail when |angle| > `max_angle` or |x| > `max_cart`, and are
//! truncated after `max_steps`. The most a policy can collect is `max_steps`; the task is
//! solved at a mean return ≥ 95 % of that (Gym's 950 / 1000 threshold).

use crate::task::{Data, Task};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Parameters of the pendulum task.
#[derive(Debug, Clone, PartialEq)]
pub struct PendulumParams {
    /// Policy steps per episode (1 step = 0.04 s).
    pub max_steps: u32,
    /// Half-width of the uniform initial noise on qpos (m, rad) and qvel (m/s, rad/s).
    pub init_noise: f64,
    /// Pole angle beyond which the episode fails (rad).
    pub max_angle: f64,
    /// Cart position beyond which the episode fails (m).
    pub max_cart: f64,
    /// Weight of the squared-action penalty (per step, action in [-1, 1]).
    pub action_weight: f64,
}

impl Default for PendulumParams {
    fn default() -> Self {
        PendulumParams {
            max_steps: 200,
            init_noise: 0.05,
            max_angle: 0.2,
            max_cart: 0.95,
            action_weight: 0.01,
        }
    }
}

/// The pendulum task.
#[derive(Debug, Clone, Default)]
pub struct Pendulum {
    pub params: PendulumParams,
}

impl Task for Pendulum {
    fn name(&self) -> &'static str {
        "pendulum"
    }
    fn xml(&self) -> &'static str {
        include_str!("../../../assets/tasks/pendulum.xml")
    }
    fn obs_dim(&self) -> usize {
        4
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn frame_skip(&self) -> usize {
        2
    }
    fn max_steps(&self) -> u32 {
        self.params.max_steps
    }
    fn reward_term_names(&self) -> &'static [&'static str] {
        &["alive", "action"]
    }
    fn solved_return(&self) -> f64 {
        0.95 * self.params.max_steps as f64
    }
    fn reset(&self, data: &mut Data, rng: &mut ChaCha8Rng) {
        let n = self.params.init_noise;
        for q in data.qpos_mut().iter_mut() {
            *q = rng.random_range(-n..=n);
        }
        for v in data.qvel_mut().iter_mut() {
            *v = rng.random_range(-n..=n);
        }
    }
    fn observe(&self, data: &Data, obs: &mut [f32]) {
        let (q, v) = (data.qpos(), data.qvel());
        obs[0] = q[0] as f32; // cart x (m)
        obs[1] = q[1] as f32; // pole angle (rad)
        obs[2] = v[0] as f32; // cart velocity (m/s)
        obs[3] = v[1] as f32; // pole angular velocity (rad/s)
    }
    fn reward(&self, _data: &Data, action: &[f32], terms: &mut [f64]) {
        terms[0] = 1.0;
        terms[1] = -self.params.action_weight * (action[0] as f64).powi(2);
    }
    fn failure(&self, data: &Data) -> Option<&'static str> {
        let q = data.qpos();
        if q[1].abs() > self.params.max_angle {
            Some("fell")
        } else if q[0].abs() > self.params.max_cart {
            Some("off_rail")
        } else {
            None
        }
    }
}
