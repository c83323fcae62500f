//! The rollout phase of a PPO iteration: `num_steps_per_env` steps of the vec env with the
//! sampled Gaussian actions, time-limit bootstrapping of the truncated episodes, the episode
//! statistics window, and the returns and advantages (GAE) of the collected rollout.

use super::{Runner, push_window};
use crate::flat_mlp::{FlatActorCritic, Tape};
use crate::gaussian;
use crate::storage::bootstrap_timeouts;
use std::time::Instant;

impl Runner {
    /// Fill the rollout storage from the env with the current policy and compute its returns;
    /// returns the seconds spent in `VecEnv::step`.
    pub(super) fn collect_rollout(&mut self) -> f64 {
        let (n, d, dc) = (
            self.env.num_envs(),
            self.state.obs_dim,
            self.state.critic_obs_dim,
        );
        let separate = dc > 0;
        self.sync_residual();
        // Rollout inference on the same flat kernels as the update (`crate::flat_mlp`).
        let inference = FlatActorCritic::from_model(self.model());
        let log_std = inference.log_std();
        self.storage.log_std = log_std.clone();
        let mut env_s = 0.0;
        // One tape each for the actor and the critic, reused by every step of the rollout.
        let (mut tape_a, mut tape_c) = (Tape::default(), Tape::default());
        for _ in 0..self.cfg.runner.num_steps_per_env {
            let obs_n = self.norm_obs(true);
            let cobs_n = if separate {
                self.norm_critic_obs(true)
            } else {
                Vec::new()
            };
            let mean = inference.action_mean(&obs_n, n, &mut tape_a);
            let values = if separate {
                values_of(&inference, &cobs_n, dc, &mut tape_c)
            } else {
                values_of(&inference, &obs_n, d, &mut tape_c)
            };
            let (actions, log_probs) = gaussian::sample(&mean, &log_std, &mut self.state.rng);
            let clipped: Vec<f32> = actions.iter().map(|x| x.clamp(-1.0, 1.0)).collect();
            let te = Instant::now();
            self.env.step(&clipped, &mut self.step_out);
            env_s += te.elapsed().as_secs_f64();
            let mut rewards = self.step_out.reward.clone();
            self.bootstrap_truncated(&inference, &mut tape_c, &mut rewards);
            let out = &self.step_out;
            let dones: Vec<bool> = out
                .terminated
                .iter()
                .zip(&out.truncated)
                .map(|(&a, &b)| a || b)
                .collect();
            self.storage.add(
                &obs_n, &cobs_n, &actions, &rewards, &dones, &values, &log_probs, &mean,
            );
            self.record_episodes();
            let out = &self.step_out;
            self.state.obs.copy_from_slice(&out.obs);
            if separate {
                self.state.critic_obs.copy_from_slice(&out.critic_obs);
            }
        }
        self.compute_returns(&inference, &mut tape_c);
        env_s
    }

    /// Add γ·V(terminal obs) to the rewards of the envs the last step truncated (time limit)
    /// without terminating them; a no-op when no env was truncated so.
    fn bootstrap_truncated(
        &self,
        inference: &FlatActorCritic,
        tape_c: &mut Tape,
        rewards: &mut [f32],
    ) {
        let (d, dc) = (self.state.obs_dim, self.state.critic_obs_dim);
        let out = &self.step_out;
        if out
            .truncated
            .iter()
            .zip(&out.terminated)
            .any(|(&tr, &te)| tr && !te)
        {
            // V(terminal obs) with the current statistics (critic obs: the env reports no
            // terminal critic obs, so the reset one stands in, as in rsl_rl).
            let term_v = if dc > 0 {
                let c = self
                    .state
                    .critic_norm
                    .as_ref()
                    .map(|nm| nm.normalize(&out.critic_obs))
                    .unwrap_or_else(|| out.critic_obs.clone());
                values_of(inference, &c, dc, tape_c)
            } else {
                let o = self
                    .state
                    .obs_norm
                    .as_ref()
                    .map(|nm| nm.normalize(&out.terminal_obs))
                    .unwrap_or_else(|| out.terminal_obs.clone());
                values_of(inference, &o, d, tape_c)
            };
            bootstrap_timeouts(
                rewards,
                &out.terminated,
                &out.truncated,
                &term_v,
                self.cfg.algorithm.gamma,
            );
        }
    }

    /// Fold the episodes the last step finished into the totals and the `stats_window`
    /// windows of returns, lengths, successes and reward-term sums.
    fn record_episodes(&mut self) {
        let w = self.cfg.runner.stats_window;
        for e in &self.step_out.episodes {
            self.state.episodes_total += 1;
            self.state.diverged_total += e.diverged() as u64;
            push_window(&mut self.state.ep_returns, e.ret, w);
            push_window(&mut self.state.ep_lengths, e.length as f64, w);
            push_window(&mut self.state.ep_success, e.success as u8 as f64, w);
            self.state.ep_terms.push_back(e.term_sums.clone());
            while self.state.ep_terms.len() > w {
                self.state.ep_terms.pop_front();
            }
        }
    }

    /// Bootstrap the rollout with V(current obs), compute the returns and advantages (GAE)
    /// in the storage, and count the rollout's env steps.
    fn compute_returns(&mut self, inference: &FlatActorCritic, tape_c: &mut Tape) {
        let (d, dc) = (self.state.obs_dim, self.state.critic_obs_dim);
        let last_values = if dc > 0 {
            let c = self.norm_critic_obs(false);
            values_of(inference, &c, dc, tape_c)
        } else {
            let o = self.norm_obs(false);
            values_of(inference, &o, d, tape_c)
        };
        let alg = &self.cfg.algorithm;
        self.storage
            .compute_returns(&last_values, alg.gamma, alg.lam, alg.normalize_advantage);
        self.state.env_steps += (self.env.num_envs() * self.cfg.runner.num_steps_per_env) as u64;
    }
}

/// The critic's values of the rows of `x` (`w` features each).
fn values_of(m: &FlatActorCritic, x: &[f32], w: usize, tape: &mut Tape) -> Vec<f32> {
    m.value(x, x.len() / w, tape)
}
