//! Deterministic evaluation: run a [`Policy`] on a `VecEnv` until a number of episodes end.

use crate::policy::Policy;
use fastgrasp_core::{Result, StepOut, VecEnv};
use serde::Serialize;

/// Returns of finished evaluation episodes.
#[derive(Debug, Clone, Serialize)]
pub struct EvalResult {
    pub episodes: usize,
    pub mean_return: f64,
    pub min_return: f64,
    pub mean_length: f64,
    /// Of the counted episodes, those that ended because the simulation diverged.
    pub diverged: usize,
}

/// Reset `env` with `seed` and act with the policy's mean until `episodes` episodes end
/// (at most `max_steps` batched steps). Episodes are counted in env order per step.
pub fn evaluate(
    policy: &Policy,
    env: &mut dyn VecEnv,
    seed: u64,
    episodes: usize,
    max_steps: usize,
) -> Result<EvalResult> {
    let (n, d, dc) = (env.num_envs(), env.obs_dim(), env.critic_obs_dim());
    let mut obs = vec![0.0; n * d];
    let mut cobs = vec![0.0; n * dc];
    env.reset(seed, &mut obs, &mut cobs);
    let mut out = StepOut::new(n, d, dc);
    let (mut rets, mut lens, mut div) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..max_steps {
        let act = policy.act(&obs)?;
        env.step(&act, &mut out);
        for e in &out.episodes {
            rets.push(e.ret);
            lens.push(e.length as f64);
            div.push(e.diverged());
        }
        obs.copy_from_slice(&out.obs);
        if rets.len() >= episodes {
            break;
        }
    }
    rets.truncate(episodes.max(1).min(rets.len()));
    lens.truncate(rets.len());
    div.truncate(rets.len());
    let k = rets.len().max(1) as f64;
    Ok(EvalResult {
        episodes: rets.len(),
        mean_return: rets.iter().sum::<f64>() / k,
        min_return: rets.iter().copied().fold(f64::INFINITY, f64::min),
        mean_length: lens.iter().sum::<f64>() / k,
        diverged: div.iter().filter(|&&d| d).count(),
    })
}
