//! Rollout storage (rsl_rl `RolloutStorage`) and the advantage estimator: GAE(γ, λ) with
//! time-outs bootstrapped from the value of the terminal observation (time-outs are not
//! failures; only terminations cut the return to zero).
//!
//! Buffers are time-major: entry `t·N + i` is step `t` of env `i`.

/// One iteration's transitions of N envs × T steps.
#[derive(Debug, Clone)]
pub struct RolloutStorage {
    pub num_envs: usize,
    pub num_steps: usize,
    pub obs_dim: usize,
    /// Critic observation size (equal to `obs_dim` when the critic sees `obs`).
    pub critic_obs_dim: usize,
    pub act_dim: usize,
    /// Normalised policy observations. # Shapes: [T·N·obs_dim].
    pub obs: Vec<f32>,
    /// Normalised critic observations (empty when the critic sees `obs`). [T·N·critic_obs_dim].
    pub critic_obs: Vec<f32>,
    /// Sampled (unclipped) actions. [T·N·act_dim].
    pub actions: Vec<f32>,
    /// Rewards, time-out bootstrap included. [T·N].
    pub rewards: Vec<f32>,
    /// 1 where the episode ended (terminated or truncated) at this step. [T·N].
    pub dones: Vec<f32>,
    /// V(s_t) at collection time. [T·N].
    pub values: Vec<f32>,
    /// log π_old(a_t | s_t). [T·N].
    pub log_probs: Vec<f32>,
    /// Action means at collection time. [T·N·act_dim].
    pub means: Vec<f32>,
    /// Log-std at collection time (state-independent). [act_dim].
    pub log_std: Vec<f32>,
    /// GAE advantages (normalised when asked). [T·N].
    pub advantages: Vec<f32>,
    /// Value targets = advantage + value (before normalisation). [T·N].
    pub returns: Vec<f32>,
    /// Steps added so far this iteration.
    pub step: usize,
}

impl RolloutStorage {
    /// Empty buffers; `separate_critic_obs` keeps a critic observation of `critic_obs_dim`.
    pub fn new(
        num_envs: usize,
        num_steps: usize,
        obs_dim: usize,
        critic_obs_dim: usize,
        separate_critic_obs: bool,
        act_dim: usize,
    ) -> Self {
        let m = num_envs * num_steps;
        RolloutStorage {
            num_envs,
            num_steps,
            obs_dim,
            critic_obs_dim,
            act_dim,
            obs: vec![0.0; m * obs_dim],
            critic_obs: if separate_critic_obs {
                vec![0.0; m * critic_obs_dim]
            } else {
                Vec::new()
            },
            actions: vec![0.0; m * act_dim],
            rewards: vec![0.0; m],
            dones: vec![0.0; m],
            values: vec![0.0; m],
            log_probs: vec![0.0; m],
            means: vec![0.0; m * act_dim],
            log_std: vec![0.0; act_dim],
            advantages: vec![0.0; m],
            returns: vec![0.0; m],
            step: 0,
        }
    }

    /// Transitions held (T·N).
    pub fn len(&self) -> usize {
        self.num_envs * self.num_steps
    }

    /// Whether the storage holds no transition slots.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Record step `self.step` for all envs. Shapes as the fields, one step (N rows).
    pub fn add(
        &mut self,
        obs: &[f32],
        critic_obs: &[f32],
        actions: &[f32],
        rewards: &[f32],
        dones: &[bool],
        values: &[f32],
        log_probs: &[f32],
        means: &[f32],
    ) {
        assert!(self.step < self.num_steps, "rollout storage is full");
        let (n, t) = (self.num_envs, self.step);
        let put = |dst: &mut Vec<f32>, src: &[f32], width: usize| {
            dst[t * n * width..(t + 1) * n * width].copy_from_slice(src);
        };
        put(&mut self.obs, obs, self.obs_dim);
        if !self.critic_obs.is_empty() {
            put(&mut self.critic_obs, critic_obs, self.critic_obs_dim);
        }
        put(&mut self.actions, actions, self.act_dim);
        put(&mut self.rewards, rewards, 1);
        let d: Vec<f32> = dones.iter().map(|&b| b as u8 as f32).collect();
        put(&mut self.dones, &d, 1);
        put(&mut self.values, values, 1);
        put(&mut self.log_probs, log_probs, 1);
        put(&mut self.means, means, self.act_dim);
        self.step += 1;
    }

    /// Fill `advantages` and `returns` from `last_values` = V(s_T) [N], then normalise the
    /// advantages over the whole rollout when `normalize`.
    pub fn compute_returns(&mut self, last_values: &[f32], gamma: f64, lam: f64, normalize: bool) {
        let (adv, ret) = gae(
            &self.rewards,
            &self.values,
            &self.dones,
            last_values,
            self.num_envs,
            gamma,
            lam,
        );
        self.advantages = adv;
        self.returns = ret;
        if normalize {
            normalize_in_place(&mut self.advantages);
        }
        self.step = 0;
    }
}

/// Add γ·V(s_terminal) to the reward of envs that timed out without failing (rsl_rl's
/// time-out bootstrap; with the true terminal observation instead of the reset one).
/// # Shapes: all [N].
pub fn bootstrap_timeouts(
    rewards: &mut [f32],
    terminated: &[bool],
    truncated: &[bool],
    terminal_values: &[f32],
    gamma: f64,
) {
    for i in 0..rewards.len() {
        if truncated[i] && !terminated[i] {
            rewards[i] = (rewards[i] as f64 + gamma * terminal_values[i] as f64) as f32;
        }
    }
}

/// Generalised advantage estimation (Schulman et al. 2016), computed in f64:
/// `δ_t = r_t + γ·V(s_{t+1})·(1 − d_t) − V(s_t)`, `A_t = δ_t + γλ·(1 − d_t)·A_{t+1}`,
/// `R_t = A_t + V(s_t)`. `d_t` = 1 when the episode ended at step t (its time-out reward
/// already carries the bootstrap). # Shapes: `rewards`, `values`, `dones` [T·N] time-major,
/// `last_values` [N] → (advantages [T·N], returns [T·N]).
pub fn gae(
    rewards: &[f32],
    values: &[f32],
    dones: &[f32],
    last_values: &[f32],
    n: usize,
    gamma: f64,
    lam: f64,
) -> (Vec<f32>, Vec<f32>) {
    let m = rewards.len();
    let t_max = m / n;
    let mut adv = vec![0.0f32; m];
    let mut ret = vec![0.0f32; m];
    for (i, &last) in last_values.iter().enumerate().take(n) {
        let mut next_adv = 0.0f64;
        let mut next_value = last as f64;
        for t in (0..t_max).rev() {
            let k = t * n + i;
            let not_done = 1.0 - dones[k] as f64;
            let v = values[k] as f64;
            let delta = rewards[k] as f64 + gamma * next_value * not_done - v;
            next_adv = delta + gamma * lam * not_done * next_adv;
            adv[k] = next_adv as f32;
            ret[k] = (next_adv + v) as f32;
            next_value = v;
        }
    }
    (adv, ret)
}

/// Shift to zero mean and scale to unit (unbiased) std, with 1e-8 in the denominator.
pub fn normalize_in_place(x: &mut [f32]) {
    let n = x.len() as f64;
    if n < 2.0 {
        return;
    }
    let mean = x.iter().map(|&v| v as f64).sum::<f64>() / n;
    let var = x.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let s = var.sqrt() + 1e-8;
    x.iter_mut()
        .for_each(|v| *v = ((*v as f64 - mean) / s) as f32);
}

/// 1 − Var(returns − values) / Var(returns) (CleanRL's `explained_variance`; NaN when the
/// returns do not vary).
pub fn explained_variance(values: &[f32], returns: &[f32]) -> f64 {
    let n = returns.len() as f64;
    let var = |it: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = it.collect();
        let m = v.iter().sum::<f64>() / n;
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n
    };
    let vr = var(&mut returns.iter().map(|&r| r as f64));
    if vr == 0.0 {
        return f64::NAN;
    }
    let vd = var(&mut returns
        .iter()
        .zip(values)
        .map(|(&r, &v)| r as f64 - v as f64));
    1.0 - vd / vr
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One env, 4 steps: a termination at t = 1 and a time-out at t = 2; γ = 0.9, λ = 0.8.
    /// rewards r = [1, 2, 3, 4], values V = [0.5, 1.0, 1.5, 2.0], V(s_4) = 3, and
    /// V(terminal obs at t = 2) = 10 → bootstrapped r_2 = 3 + 0.9·10 = 12.
    /// By hand:
    ///   t=3: δ = 4 + 0.9·3 − 2 = 4.7              A = 4.7
    ///   t=2: (done) δ = 12 − 1.5 = 10.5           A = 10.5
    ///   t=1: (done) δ = 2 − 1 = 1                 A = 1
    ///   t=0: δ = 1 + 0.9·1.0 − 0.5 = 1.4          A = 1.4 + 0.72·1 = 2.12
    #[test]
    fn gae_matches_a_hand_computed_trajectory_with_timeout_and_termination() {
        let terminated = [false, true, false, false];
        let truncated = [false, false, true, false];
        let mut rewards = vec![1.0f32, 2.0, 3.0, 4.0];
        let terminal_values = [0.0f32, 99.0, 10.0, 0.0];
        // Per step (N = 1): bootstrap only the time-out, not the termination.
        for t in 0..4 {
            bootstrap_timeouts(
                &mut rewards[t..t + 1],
                &terminated[t..t + 1],
                &truncated[t..t + 1],
                &terminal_values[t..t + 1],
                0.9,
            );
        }
        assert_eq!(rewards, vec![1.0, 2.0, 12.0, 4.0]);
        let dones: Vec<f32> = (0..4)
            .map(|t| (terminated[t] || truncated[t]) as u8 as f32)
            .collect();
        let values = [0.5f32, 1.0, 1.5, 2.0];
        let (adv, ret) = gae(&rewards, &values, &dones, &[3.0], 1, 0.9, 0.8);
        let want_adv = [2.12f32, 1.0, 10.5, 4.7];
        for t in 0..4 {
            assert!(
                (adv[t] - want_adv[t]).abs() < 1e-5,
                "A_{t} = {} want {}",
                adv[t],
                want_adv[t]
            );
            assert!((ret[t] - (want_adv[t] + values[t])).abs() < 1e-5);
        }
    }

    #[test]
    fn gae_envs_are_independent_and_lambda_one_is_the_discounted_return() {
        // Two envs interleaved time-major; λ = 1, V = 0: A_t = Σ γ^k r_{t+k} + γ^(T−t)·V_T.
        let rewards = [1.0f32, 0.0, 1.0, 0.0, 1.0, 5.0];
        let (adv, _) = gae(&rewards, &[0.0; 6], &[0.0; 6], &[2.0, 0.0], 2, 0.5, 1.0);
        assert!((adv[0] - (1.0 + 0.5 + 0.25 + 0.125 * 2.0)).abs() < 1e-6);
        assert!((adv[1] - (0.25 * 5.0)).abs() < 1e-6);
        assert!((adv[5] - 5.0).abs() < 1e-6);
    }

    #[test]
    fn normalisation_and_explained_variance() {
        let mut x = vec![1.0f32, 2.0, 3.0, 4.0];
        normalize_in_place(&mut x);
        let m: f32 = x.iter().sum::<f32>() / 4.0;
        let s = (x.iter().map(|v| (v - m).powi(2)).sum::<f32>() / 3.0).sqrt();
        assert!(m.abs() < 1e-6 && (s - 1.0).abs() < 1e-5);
        let r = [1.0f32, 2.0, 3.0];
        assert!((explained_variance(&r, &r) - 1.0).abs() < 1e-12);
        assert!(
            explained_variance(&[2.0; 3], &r).abs() < 1e-12,
            "a constant prediction at the mean explains 0"
        );
    }
}
