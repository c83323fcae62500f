//! Behaviour-cloning warm start of the actor-critic before PPO (docs/decisions.md "warm
//! start"): the actor's mean is regressed onto demonstrated actions (MSE), the critic onto the
//! demonstrations' discounted returns, the observation normaliser is fitted to the
//! demonstrations, and the policy σ is reset. PPO then starts from a policy that already
//! reaches the states its sparse terms pay for.

use crate::flat_mlp::{ActorCriticGrads, FlatActorCritic, Tape};
use crate::runner::Runner;
use burn::module::Param;
use burn::optim::AdamConfig;
use burn::tensor::TensorData;
use fastgrasp_core::{Error, Result, SeedStream, seeded_rng};
use rand::seq::SliceRandom;
use serde::{Deserialize, Serialize};

/// Demonstrated transitions. # Shapes: `obs` (N·obs_dim), `actions` (N·act_dim), `returns` (N).
#[derive(Debug, Clone, Default)]
pub struct Demonstrations {
    pub obs_dim: usize,
    pub act_dim: usize,
    pub obs: Vec<f32>,
    pub actions: Vec<f32>,
    /// Discounted return from each state to the end of its episode (no bootstrap).
    pub returns: Vec<f32>,
}

impl Demonstrations {
    /// Empty set for the given dimensions.
    pub fn new(obs_dim: usize, act_dim: usize) -> Self {
        Demonstrations {
            obs_dim,
            act_dim,
            ..Default::default()
        }
    }

    /// Number of transitions.
    pub fn len(&self) -> usize {
        self.returns.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.returns.is_empty()
    }

    /// Append one episode: `obs` (T·obs_dim), `actions` (T·act_dim), `rewards` (T);
    /// returns G_t = r_t + γ·G_{t+1}, G_T = 0.
    pub fn push_episode(&mut self, obs: &[f32], actions: &[f32], rewards: &[f32], gamma: f64) {
        let t = rewards.len();
        assert_eq!(obs.len(), t * self.obs_dim, "obs length");
        assert_eq!(actions.len(), t * self.act_dim, "actions length");
        let mut g = vec![0f32; t];
        let mut acc = 0.0f64;
        for i in (0..t).rev() {
            acc = rewards[i] as f64 + gamma * acc;
            g[i] = acc as f32;
        }
        self.obs.extend_from_slice(obs);
        self.actions.extend_from_slice(actions);
        self.returns.extend_from_slice(&g);
    }

    /// Append another set of the same dimensions.
    pub fn extend(&mut self, other: &Demonstrations) {
        assert_eq!((self.obs_dim, self.act_dim), (other.obs_dim, other.act_dim));
        self.obs.extend_from_slice(&other.obs);
        self.actions.extend_from_slice(&other.actions);
        self.returns.extend_from_slice(&other.returns);
    }
}

/// Settings of the warm start's supervised fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BcConfig {
    /// Passes over the demonstrations.
    pub epochs: usize,
    /// Transitions per gradient step.
    pub batch_size: usize,
    /// Adam step size (a fresh optimiser; PPO's Adam state is untouched).
    pub learning_rate: f64,
    /// Fit the critic to the discounted returns as well (needs the critic to read the policy
    /// observation).
    pub fit_value: bool,
    /// Policy σ after the fit (per action dimension, in action units [-1, 1]).
    pub init_noise_std: f64,
}

impl Default for BcConfig {
    fn default() -> Self {
        BcConfig {
            epochs: 30,
            batch_size: 512,
            learning_rate: 1e-3,
            fit_value: true,
            init_noise_std: 0.3,
        }
    }
}

impl BcConfig {
    /// Errors name the key.
    pub fn validate(&self) -> Result<()> {
        if self.epochs == 0 {
            return Err(Error::config("bc.epochs", "must be ≥ 1"));
        }
        if self.batch_size == 0 {
            return Err(Error::config("bc.batch_size", "must be ≥ 1"));
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return Err(Error::config("bc.learning_rate", "must be > 0"));
        }
        if !(self.init_noise_std.is_finite() && self.init_noise_std > 0.0) {
            return Err(Error::config("bc.init_noise_std", "must be > 0"));
        }
        Ok(())
    }
}

/// What the fit did: mean losses of the first and last epoch.
#[derive(Debug, Clone, Serialize)]
pub struct BcStats {
    pub transitions: usize,
    pub epochs: usize,
    /// Actor MSE (action units²), first and last epoch.
    pub action_mse_first: f64,
    pub action_mse_last: f64,
    /// Actor MSE per action dimension over the last epoch (action units²). # Shapes: [act_dim].
    pub action_mse_per_dim_last: Vec<f64>,
    /// Critic MSE against the returns, first and last epoch (0 when not fitted).
    pub value_mse_first: f64,
    pub value_mse_last: f64,
}

impl Runner {
    /// Warm-start the policy from `demos` (before the first PPO iteration only): fit the
    /// observation normaliser to them, regress the actor mean onto their actions and (when
    /// `cfg.fit_value`) the critic onto their returns, then set σ to `cfg.init_noise_std`.
    /// Deterministic for a run seed.
    pub fn behaviour_clone(&mut self, demos: &Demonstrations, cfg: &BcConfig) -> Result<BcStats> {
        cfg.validate()?;
        if self.iteration() != 0 {
            return Err(Error::config(
                "warm_start",
                "behaviour cloning only before the first PPO iteration (not on --resume)",
            ));
        }
        let (d, a) = (self.obs_dim(), self.act_dim());
        if demos.obs_dim != d || demos.act_dim != a {
            return Err(Error::config(
                "warm_start",
                format!(
                    "demonstrations are {}→{} but the env is {d}→{a}",
                    demos.obs_dim, demos.act_dim
                ),
            ));
        }
        if demos.is_empty() {
            return Err(Error::config(
                "warm_start",
                "no demonstrations to clone (raise warm_start.episodes or drop only_successful)",
            ));
        }
        if demos
            .obs
            .iter()
            .chain(&demos.actions)
            .chain(&demos.returns)
            .any(|v| !v.is_finite())
        {
            return Err(Error::config(
                "warm_start",
                "demonstrations hold non-finite values",
            ));
        }
        let fit_value = cfg.fit_value && self.critic_obs_dim() == 0;
        let obs = self.fit_normalizer(&demos.obs);
        self.sync_residual();
        let n = demos.len();
        let device = self.train_device().clone();
        let grad_device = device.clone().inner();
        let mut model = self.take_model();
        let mut optim = AdamConfig::new().init();
        let mut rng = seeded_rng(self.config().runner.seed, SeedStream::Policy, 7);
        let mut idx: Vec<usize> = (0..n).collect();
        let bs = cfg.batch_size.min(n);
        let (mut first, mut last) = ((0.0, 0.0), (0.0, 0.0));
        let mut per_dim = vec![0.0f64; a];
        for epoch in 0..cfg.epochs {
            idx.shuffle(&mut rng);
            let (mut sa, mut sv, mut k) = (0.0f64, 0.0f64, 0usize);
            let last_epoch = epoch + 1 == cfg.epochs;
            for batch in idx.chunks(bs) {
                let b = batch.len();
                let ob: Vec<f32> = batch
                    .iter()
                    .flat_map(|&i| obs[i * d..(i + 1) * d].iter().copied())
                    .collect();
                let ab: Vec<f32> = batch
                    .iter()
                    .flat_map(|&i| demos.actions[i * a..(i + 1) * a].iter().copied())
                    .collect();
                // Actor and critic step separately, each clipped on its own: a shared clip
                // let the critic's large return-regression gradients shrink the actor's step.
                // Hand-derived passes on flat copies of the weights (`crate::flat_mlp`).
                let max_norm = self.config().algorithm.max_grad_norm;
                let net = FlatActorCritic::from_model(&model);
                let mut tape = Tape::default();
                let mean = net.action_mean(&ob, b, &mut tape);
                // Loss mean over rows and dims of (μ − a)², gradient 2(μ − a)/(b·a).
                let inv = 1.0 / (b * a) as f32;
                let (mut loss, mut d_mean) = (0.0f64, vec![0.0f32; b * a]);
                for (k, (m, t)) in mean.iter().zip(&ab).enumerate() {
                    let e = m - t;
                    loss += (e * e) as f64;
                    d_mean[k] = 2.0 * e * inv;
                    if last_epoch {
                        per_dim[k % a] += (e * e) as f64;
                    }
                }
                sa += loss / (b * a) as f64;
                let mut actor = net.actor.zero_grads();
                net.actor.backward(&tape, &mut d_mean, &mut actor);
                let grads = ActorCriticGrads {
                    actor: Some(actor),
                    ..Default::default()
                };
                (model, _) =
                    grads.step(model, &mut optim, cfg.learning_rate, max_norm, &grad_device);
                if fit_value {
                    let net = FlatActorCritic::from_model(&model);
                    let v = net.value(&ob, b, &mut tape);
                    let inv = 1.0 / b as f32;
                    let (mut loss, mut d_v) = (0.0f64, vec![0.0f32; b]);
                    for (k, &i) in batch.iter().enumerate() {
                        let e = v[k] - demos.returns[i];
                        loss += (e * e) as f64;
                        d_v[k] = 2.0 * e * inv;
                    }
                    sv += loss / b as f64;
                    let mut critic = net.critic.zero_grads();
                    net.critic.backward(&tape, &mut d_v, &mut critic);
                    let grads = ActorCriticGrads {
                        critic: Some(critic),
                        ..Default::default()
                    };
                    (model, _) =
                        grads.step(model, &mut optim, cfg.learning_rate, max_norm, &grad_device);
                }
                k += 1;
            }
            let m = ((sa / k as f64), (sv / k as f64));
            if epoch == 0 {
                first = m;
            }
            last = m;
        }
        let scale = model.log_std_scale;
        let ls = vec![cfg.init_noise_std.ln() as f32 / scale; a];
        model.log_std = Param::from_data(TensorData::new(ls, [a]), &device);
        self.put_model(model);
        Ok(BcStats {
            transitions: n,
            epochs: cfg.epochs,
            action_mse_first: first.0,
            action_mse_last: last.0,
            action_mse_per_dim_last: per_dim.iter().map(|v| v / n as f64).collect(),
            value_mse_first: first.1,
            value_mse_last: last.1,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn returns_are_discounted_to_the_episode_end() {
        let mut d = Demonstrations::new(1, 1);
        d.push_episode(&[0.0, 1.0, 2.0], &[0.0; 3], &[1.0, 1.0, 1.0], 0.5);
        // G_2 = 1, G_1 = 1 + 0.5 = 1.5, G_0 = 1 + 0.75 = 1.75.
        assert_eq!(d.returns, vec![1.75, 1.5, 1.0]);
        assert_eq!(d.len(), 3);
    }

    #[test]
    fn bad_settings_name_the_key() {
        let c = BcConfig {
            epochs: 0,
            ..Default::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("bc.epochs"));
    }
}
