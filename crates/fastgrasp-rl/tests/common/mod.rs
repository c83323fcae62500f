//! Shared fixture of the RL crate's tests: a small runner config (8 envs × 16 steps, no plots
//! or progress bar) that the task tests specialise.

use fastgrasp_rl::TrainConfig;

/// 8 envs × 16 steps, seed `seed`, a checkpoint every `save_interval` iterations (0: none),
/// actor and critic with the hidden widths `hidden`.
pub fn small_config(seed: u64, save_interval: usize, hidden: &[usize]) -> TrainConfig {
    let mut cfg = TrainConfig::default();
    cfg.runner.num_envs = 8;
    cfg.runner.num_steps_per_env = 16;
    cfg.runner.save_interval = save_interval;
    cfg.runner.plot_interval = 0;
    cfg.runner.progress = false;
    cfg.runner.seed = seed;
    cfg.policy.actor_hidden_dims = hidden.to_vec();
    cfg.policy.critic_hidden_dims = hidden.to_vec();
    cfg
}
