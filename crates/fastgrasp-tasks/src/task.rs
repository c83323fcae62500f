//! The per-env description of a known-answer task: model, reset, action, observation, reward.

use mujoco_rs::prelude::*;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// One env's simulation state (one `MjData` per env, one shared `MjModel`).
pub type Data = MjData<Arc<MjModel>>;

/// A task that [`crate::TaskVecEnv`] vectorises. Implementations are pure functions of the
/// simulation state and the env's own RNG, so batched results never depend on thread count.
pub trait Task: Send + Sync + 'static {
    /// Registry name (`"pendulum"`, ...).
    fn name(&self) -> &'static str;
    /// MJCF text of the model.
    fn xml(&self) -> &'static str;
    /// Observation size.
    fn obs_dim(&self) -> usize;
    /// Action size (one per actuator; actions in [-1, 1] map to the actuator ctrlrange).
    fn act_dim(&self) -> usize;
    /// Physics steps per policy step.
    fn frame_skip(&self) -> usize;
    /// Policy steps after which an episode is truncated (a time-out, not a failure).
    fn max_steps(&self) -> u32;
    /// Names of the weighted reward terms written by [`Task::reward`], in order.
    fn reward_term_names(&self) -> &'static [&'static str];
    /// Mean episode return at and above which the task counts as solved.
    fn solved_return(&self) -> f64;
    /// Put a freshly `reset()` data into a random initial state drawn from `rng`.
    fn reset(&self, data: &mut Data, rng: &mut ChaCha8Rng);
    /// Write the observation of `data` into `obs` (`obs_dim` values).
    fn observe(&self, data: &Data, obs: &mut [f32]);
    /// Weighted reward terms after a policy step with (clamped) `action`; `terms` has one
    /// slot per [`Task::reward_term_names`] entry; the step reward is their sum.
    fn reward(&self, data: &Data, action: &[f32], terms: &mut [f64]);
    /// `Some(reason)` when the state is a failure that ends the episode.
    fn failure(&self, data: &Data) -> Option<&'static str>;
}
