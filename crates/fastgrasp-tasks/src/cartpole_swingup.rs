//! Cart-pole swing-up (DeepMind Control-like): swing a hanging pole up and balance it.
//!
//! Observation (5): `[cart x (m), cos θ, sin θ, cart ẋ (m/s), pole θ̇ (rad/s)]`, θ = 0 upright.
//! Action (1): cart force in [-1, 1] × 10 N. Reward terms (summed): `upright` = (1 + cos θ)/2,
//! `centered` = −w_x·x², `ang_vel` = −w_ω·θ̇², `action` = −w_a·a². Episodes only time out
//! (`max_steps` = 500 steps = 10 s). Balancing upright earns ≈ 1 per step; swinging up takes
//! ≈ 1.5–3 s. Solved: mean return ≥ 350 (70 % of the per-step maximum), which needs the pole
//! balanced for most of the episode — a spinning pole earns ≈ 0.5 per step minus the velocity
//! penalty, a hanging one ≈ 0.

use crate::task::{Data, Task};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Parameters of the cart-pole swing-up task.
#[derive(Debug, Clone, PartialEq)]
pub struct CartpoleSwingupParams {
    /// Policy steps per episode (1 step = 0.02 s).
    pub max_steps: u32,
    /// Half-width of the uniform initial noise on cart x (m), pole angle (rad) and both velocities.
    pub init_noise: f64,
    /// Weight of the squared cart-position penalty (1/m²).
    pub centered_weight: f64,
    /// Weight of the squared pole-velocity penalty (s²/rad²).
    pub ang_vel_weight: f64,
    /// Weight of the squared-action penalty.
    pub action_weight: f64,
    /// Mean return counted as solved.
    pub solved_return: f64,
}

impl Default for CartpoleSwingupParams {
    fn default() -> Self {
        CartpoleSwingupParams {
            max_steps: 500,
            init_noise: 0.05,
            centered_weight: 0.05,
            ang_vel_weight: 0.005,
            action_weight: 0.01,
            solved_return: 350.0,
        }
    }
}

/// The cart-pole swing-up task.
#[derive(Debug, Clone, Default)]
pub struct CartpoleSwingup {
    pub params: CartpoleSwingupParams,
}

impl Task for CartpoleSwingup {
    fn name(&self) -> &'static str {
        "cartpole-swingup"
    }
    fn xml(&self) -> &'static str {
        include_str!("../../../assets/tasks/cartpole_swingup.xml")
    }
    fn obs_dim(&self) -> usize {
        5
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
        &["upright", "centered", "ang_vel", "action"]
    }
    fn solved_return(&self) -> f64 {
        self.params.solved_return
    }
    fn reset(&self, data: &mut Data, rng: &mut ChaCha8Rng) {
        let n = self.params.init_noise;
        let q = data.qpos_mut();
        q[0] = rng.random_range(-n..=n);
        q[1] = std::f64::consts::PI + rng.random_range(-n..=n);
        for v in data.qvel_mut().iter_mut() {
            *v = rng.random_range(-n..=n);
        }
    }
    fn observe(&self, data: &Data, obs: &mut [f32]) {
        let (q, v) = (data.qpos(), data.qvel());
        obs[0] = q[0] as f32; // cart x (m)
        obs[1] = q[1].cos() as f32; // cos θ
        obs[2] = q[1].sin() as f32; // sin θ
        obs[3] = v[0] as f32; // cart velocity (m/s)
        obs[4] = v[1] as f32; // pole angular velocity (rad/s)
    }
    fn reward(&self, data: &Data, action: &[f32], terms: &mut [f64]) {
        let (q, v) = (data.qpos(), data.qvel());
        let p = &self.params;
        terms[0] = 0.5 * (1.0 + q[1].cos());
        terms[1] = -p.centered_weight * q[0] * q[0];
        terms[2] = -p.ang_vel_weight * v[1] * v[1];
        terms[3] = -p.action_weight * (action[0] as f64).powi(2);
    }
    fn failure(&self, _data: &Data) -> Option<&'static str> {
        None
    }
}
