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

/// `n` demonstrated transitions (in episodes of 40, returns of reward 1 discounted by 0.9) of
/// the linear law a = clamp(0.6·o₀ − 0.4·o₁, ±1) on observations uniform in [−1, 1]^d, every
/// action dimension the same.
#[allow(dead_code)]
pub fn linear_law_demos(d: usize, a: usize, n: usize, seed: u64) -> fastgrasp_rl::Demonstrations {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut demo = fastgrasp_rl::Demonstrations::new(d, a);
    for _ in 0..n / 40 {
        let obs: Vec<f32> = (0..40 * d)
            .map(|_| rng.random_range(-1.0f32..1.0))
            .collect();
        let act: Vec<f32> = obs
            .chunks(d)
            .flat_map(|o| std::iter::repeat_n((0.6 * o[0] - 0.4 * o[1]).clamp(-1.0, 1.0), a))
            .collect();
        demo.push_episode(&obs, &act, &[1.0; 40], 0.9);
    }
    demo
}
