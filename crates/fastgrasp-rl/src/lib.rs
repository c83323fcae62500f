//! PPO for FastGrasp with burn 0.22 (paper §IV-D): actor-critic, rollout storage + GAE,
//! running observation normaliser, the PPO update, a runner over any
//! `fastgrasp_core::VecEnv`, atomic checkpoints with exact resume, CSV + PNG logs, and a
//! deterministic inference handle.
//!
//! ```no_run
//! # fn main() -> fastgrasp_core::Result<()> {
//! use fastgrasp_rl::{Policy, Runner, TrainConfig};
//! let env = fastgrasp_tasks::make("pendulum", 48)?;
//! let mut runner = Runner::new(env, TrainConfig::default(), "runs/pendulum")?;
//! let summary = runner.train(100)?;
//! let policy = Policy::load(std::path::Path::new("runs/pendulum"))?; // latest checkpoint
//! let action = policy.act(&[0.0, 0.05, 0.0, 0.0])?;
//! # Ok(()) }
//! ```

pub mod actor_critic;
pub mod bc_anchor;
pub mod behaviour_cloning;
pub mod checkpoint;
pub mod config;
pub mod csv_log;
pub mod evaluate;
pub mod flat_mlp;
pub mod gaussian;
pub mod normalizer;
pub mod plot;
pub mod policy;
pub mod ppo;
pub mod residual;
pub mod runner;
pub mod storage;

pub use actor_critic::ActorCritic;
pub use bc_anchor::{ANCHOR_FILE, BcBatches, load_anchor, save_anchor};
pub use behaviour_cloning::{BcConfig, BcStats, Demonstrations};
pub use config::{
    Activation, LrSchedule, MAX_BATCH, MAX_NUM_ENVS, MAX_STEPS_PER_ENV, PolicyConfig, PpoConfig,
    RunnerConfig, TrainConfig,
};
pub use evaluate::{EvalResult, evaluate};
pub use normalizer::RunningNormalizer;
pub use policy::Policy;
pub use ppo::{UpdateStats, clipped_surrogate_loss};
pub use residual::{ResidualAffine, ResidualTerm};
pub use runner::{IterationLog, Runner, TrainSummary, default_device};
pub use storage::{RolloutStorage, gae};
