//! The batched-environment contract between simulations and learners (rsl_rl's `VecEnv`).
//!
//! Environments auto-reset: after `step`, an env whose episode ended (`terminated` or
//! `truncated`) has already been reset and `obs` holds its new first observation, while
//! `terminal_obs` holds the last observation of the finished episode (PPO bootstraps
//! time-outs from it; time-outs are not failures).

/// [`EpisodeInfo::reason`] of an episode ended because the simulation diverged (NaN or
/// infinite state, MuJoCo instability): every env and task uses this one string, so learners
/// and reports can count such episodes ([`EpisodeInfo::diverged`]).
pub const DIVERGED: &str = "diverged";

/// Per-episode summary reported when an episode ends.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeInfo {
    /// Index of the env in the batch.
    pub env: usize,
    /// Policy steps in the episode.
    pub length: u32,
    /// Undiscounted sum of rewards.
    pub ret: f64,
    /// Task success (tasks without a notion of success report `false`).
    pub success: bool,
    /// Why it ended (`"time_limit"`, `"drop"`, ...); free text, stable per task.
    pub reason: String,
    /// Sum over the episode of each weighted reward term, aligned with
    /// [`VecEnv::reward_term_names`].
    pub term_sums: Vec<f64>,
    /// Object id of the episode (empty for tasks without objects).
    pub object: String,
    /// Hand–object offset distance HO.D. (cm) when the task measures it.
    pub hod_cm: Option<f64>,
}

impl EpisodeInfo {
    /// Whether the episode ended because the simulation diverged ([`DIVERGED`]).
    pub fn diverged(&self) -> bool {
        self.reason == DIVERGED
    }
}

/// Output buffers of one batched step. Shapes: `obs`/`terminal_obs` (N·obs_dim),
/// `critic_obs` (N·critic_obs_dim, empty when the critic sees `obs`), the rest (N).
#[derive(Debug, Clone, Default)]
pub struct StepOut {
    pub obs: Vec<f32>,
    pub critic_obs: Vec<f32>,
    pub reward: Vec<f32>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    pub terminal_obs: Vec<f32>,
    /// Episodes that ended during this step.
    pub episodes: Vec<EpisodeInfo>,
}

impl StepOut {
    /// Buffers sized for `n` envs.
    pub fn new(n: usize, obs_dim: usize, critic_obs_dim: usize) -> Self {
        StepOut {
            obs: vec![0.0; n * obs_dim],
            critic_obs: vec![0.0; n * critic_obs_dim],
            reward: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            terminal_obs: vec![0.0; n * obs_dim],
            episodes: Vec::new(),
        }
    }
}

/// N environments stepped together; actions in [-1, 1] (N·act_dim, row-major per env).
pub trait VecEnv: Send {
    fn num_envs(&self) -> usize;
    fn obs_dim(&self) -> usize;
    fn act_dim(&self) -> usize;
    /// Size of the privileged critic observation; 0 means the critic sees `obs`.
    fn critic_obs_dim(&self) -> usize {
        0
    }
    /// Control period (s) of one `step`.
    fn dt(&self) -> f64;
    /// Reset every env from `seed`; writes the first observations (N·obs_dim) and, when
    /// `critic_obs_dim() > 0`, the critic observations.
    fn reset(&mut self, seed: u64, obs: &mut [f32], critic_obs: &mut [f32]);
    /// Step every env with `actions`; auto-resets finished envs (see module docs).
    fn step(&mut self, actions: &[f32], out: &mut StepOut);
    /// Names of the reward terms reported in [`EpisodeInfo::term_sums`].
    fn reward_term_names(&self) -> Vec<String> {
        Vec::new()
    }
    /// Serialised state of every env (physics, RNG streams, episode counters) so that a run
    /// resumed from a checkpoint continues bit for bit; `None` when the env cannot do it.
    fn save_state(&self) -> Option<Vec<u8>> {
        None
    }
    /// Current curriculum difficulty in [0, 1] (1 = the task's full setting), or `None` when
    /// the env has no curriculum. The runner logs it (`charts/curriculum`) and checkpoints it.
    fn curriculum(&self) -> Option<f64> {
        None
    }
    /// Restore a difficulty reported by [`VecEnv::curriculum`] (resume); ignored without one.
    fn set_curriculum(&mut self, _difficulty: f64) {}
    /// Restore a state written by [`VecEnv::save_state`] of an env built the same way.
    fn load_state(&mut self, _state: &[u8]) -> crate::Result<()> {
        Err(crate::Error::Other(
            "this VecEnv does not support load_state".into(),
        ))
    }
}
