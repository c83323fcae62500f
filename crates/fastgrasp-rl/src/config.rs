//! The trainer's TOML configuration: every hyperparameter documented and defaulted.
//!
//! Defaults follow rsl_rl's `PPO` / `OnPolicyRunner` as Isaac Lab configures them for its
//! manipulation tasks (DexSuite-style: 512-256-128 ELU networks, adaptive LR, 5 epochs × 4
//! minibatches, γ = 0.99, λ = 0.95). Unknown keys are rejected so that typos fail loudly.

use fastgrasp_core::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Largest `runner.num_envs` (envs are built only after validation; the paper uses 48).
pub const MAX_NUM_ENVS: usize = 4096;
/// Largest `runner.num_steps_per_env`.
pub const MAX_STEPS_PER_ENV: usize = 100_000;
/// Largest rollout per iteration, `num_envs·num_steps_per_env` (transitions).
pub const MAX_BATCH: usize = 1_000_000;

/// Everything the runner needs; sections map to `[runner]`, `[algorithm]`, `[policy]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    pub runner: RunnerConfig,
    pub algorithm: PpoConfig,
    pub policy: PolicyConfig,
}

/// Rollout, logging and checkpoint settings (rsl_rl `OnPolicyRunner`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunnerConfig {
    /// Number of parallel envs the task is built with (the paper: 48).
    pub num_envs: usize,
    /// Policy steps collected per env per iteration (rsl_rl `num_steps_per_env`).
    pub num_steps_per_env: usize,
    /// Iterations `fastgrasp ppo train` runs.
    pub max_iterations: usize,
    /// Write a checkpoint every this many iterations (0: only after the last one).
    pub save_interval: usize,
    /// Normalise observations with running mean/variance (rsl_rl `empirical_normalization`).
    pub empirical_normalization: bool,
    /// Clip normalised observations to ±this (0: no clip). A feature that is almost always
    /// constant (a touch bit) has std ≈ 0, so its rare non-zero value normalises to
    /// 1/eps = 100; clipping (Isaac Gym's `clip_observations`) bounds it.
    pub obs_clip: f64,
    /// Seed of env resets, weight init, action noise and minibatch shuffles.
    pub seed: u64,
    /// Number of most recent finished episodes averaged for the logged return (rsl_rl: 100).
    pub stats_window: usize,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Redraw `reward_curve.png` every this many iterations (0: only at the end).
    pub plot_interval: usize,
}

impl Default for RunnerConfig {
    fn default() -> Self {
        RunnerConfig {
            num_envs: 48,
            num_steps_per_env: 24,
            max_iterations: 1500,
            save_interval: 50,
            empirical_normalization: true,
            obs_clip: 0.0,
            seed: 1,
            stats_window: 100,
            progress: true,
            plot_interval: 50,
        }
    }
}

/// How the learning rate evolves (rsl_rl `schedule`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LrSchedule {
    /// Keep `learning_rate`.
    Fixed,
    /// Divide by 1.5 when KL > 2·desired_kl, multiply by 1.5 when KL < desired_kl/2.
    Adaptive,
}

/// PPO update hyperparameters (rsl_rl `PPO`; paper §IV-D, eq. 5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoConfig {
    /// Surrogate clip range ε of eq. 5 (ratio kept in [1−ε, 1+ε]).
    pub clip_param: f64,
    /// Discount factor γ per policy step.
    pub gamma: f64,
    /// GAE λ.
    pub lam: f64,
    /// Weight of the value loss.
    pub value_loss_coef: f64,
    /// Clip the value prediction around the rollout value by ±clip_param (rsl_rl).
    pub use_clipped_value_loss: bool,
    /// Weight of the entropy bonus.
    pub entropy_coef: f64,
    /// Initial Adam learning rate.
    pub learning_rate: f64,
    /// Learning-rate schedule.
    pub schedule: LrSchedule,
    /// Target KL(old‖new) per minibatch for the adaptive schedule.
    pub desired_kl: f64,
    /// Bounds of the adaptive learning rate.
    pub min_lr: f64,
    pub max_lr: f64,
    /// Passes over the rollout per iteration.
    pub num_learning_epochs: usize,
    /// Minibatches per pass (minibatch size = num_envs·num_steps_per_env / this).
    pub num_mini_batches: usize,
    /// Clip the global L2 norm of all gradients to this (≤ 0 disables).
    pub max_grad_norm: f64,
    /// Normalise advantages to zero mean, unit std over the whole rollout.
    pub normalize_advantage: bool,
    /// Adam ε.
    pub adam_eps: f64,
    /// First iterations that update only the critic (actor and σ frozen, learning rate not
    /// adapted): a warm-started actor keeps its behaviour until V(s) has learnt its returns
    /// (docs/decisions.md "warm start"). 0: none (rsl_rl).
    pub critic_warmup_iterations: usize,
    /// λ of the behaviour-cloning regulariser (`crate::bc_anchor`): every minibatch adds
    /// λ·mean‖μ(s_d) − a_d‖² over as many warm-start demonstration transitions. 0: plain PPO
    /// (the paper); > 0 needs a warm start (its demonstrations are the anchor).
    pub bc_coef: f64,
    /// λ is multiplied by this after every actor-training iteration (1: constant).
    pub bc_coef_decay: f64,
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig {
            clip_param: 0.2,
            gamma: 0.99,
            lam: 0.95,
            value_loss_coef: 1.0,
            use_clipped_value_loss: true,
            entropy_coef: 0.005,
            learning_rate: 1e-3,
            schedule: LrSchedule::Adaptive,
            desired_kl: 0.01,
            min_lr: 1e-5,
            max_lr: 1e-2,
            num_learning_epochs: 5,
            num_mini_batches: 4,
            max_grad_norm: 1.0,
            normalize_advantage: true,
            adam_eps: 1e-8,
            critic_warmup_iterations: 0,
            bc_coef: 0.0,
            bc_coef_decay: 1.0,
        }
    }
}

/// Hidden-layer activation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    Elu,
    Relu,
    Tanh,
}

/// Actor-critic network shape (rsl_rl `ActorCritic`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PolicyConfig {
    /// Hidden widths of the actor MLP.
    pub actor_hidden_dims: Vec<usize>,
    /// Hidden widths of the critic MLP.
    pub critic_hidden_dims: Vec<usize>,
    /// Activation between hidden layers.
    pub activation: Activation,
    /// Initial action standard deviation (actions are in [-1, 1] units).
    pub init_noise_std: f64,
    /// The log-std parameter is stored as θ = log σ / scale, so Adam (whose steps are ≈ lr per
    /// parameter whatever the gradient) moves log σ `scale` times faster than the network
    /// weights. 1 = rsl_rl. Raise it when the adaptive learning rate settles so low that σ
    /// cannot shrink (docs/decisions.md, "Policy training").
    pub log_std_scale: f64,
    /// Residual action heads (`crate::residual`): fixed pass-throughs of observations into
    /// action dimensions, in raw units. Empty = the plain rsl_rl actor. Envs fill these from
    /// their action decoding (the pipeline's `pipeline.residual_actions`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub residual: Vec<crate::residual::ResidualTerm>,
    /// Start every actor output at 0 whatever the input (the last layer's weights and biases
    /// zeroed), as the residual heads' outputs do: for actions that are corrections of
    /// something else (the FastGrasp env's demonstrator modifiers), so that the untrained
    /// policy corrects nothing. Default false (rsl_rl's initialisation).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub zero_init_actions: bool,
}

impl Default for PolicyConfig {
    fn default() -> Self {
        PolicyConfig {
            actor_hidden_dims: vec![512, 256, 128],
            critic_hidden_dims: vec![512, 256, 128],
            activation: Activation::Elu,
            init_noise_std: 1.0,
            log_std_scale: 1.0,
            residual: Vec::new(),
            zero_init_actions: false,
        }
    }
}

impl TrainConfig {
    /// Parse TOML text (missing keys take their defaults) and validate.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let cfg: TrainConfig =
            toml::from_str(text).map_err(|e| Error::config("toml", e.to_string()))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Read and validate a TOML file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_toml_str(&text).map_err(|e| Error::Input {
            path: path.into(),
            msg: e.to_string(),
        })
    }

    /// The config as TOML text.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("config serialises")
    }

    /// Check ranges and consistency; errors name the key.
    pub fn validate(&self) -> Result<()> {
        let (r, a, p) = (&self.runner, &self.algorithm, &self.policy);
        let check = |ok: bool, key: &str, msg: &str| {
            if ok {
                Ok(())
            } else {
                Err(Error::config(key, msg))
            }
        };
        let num_envs_msg = format!("must be in [1, {MAX_NUM_ENVS}], got {}", r.num_envs);
        check(
            (1..=MAX_NUM_ENVS).contains(&r.num_envs),
            "runner.num_envs",
            &num_envs_msg,
        )?;
        let steps_msg = format!(
            "must be in [1, {MAX_STEPS_PER_ENV}], got {}",
            r.num_steps_per_env
        );
        check(
            (1..=MAX_STEPS_PER_ENV).contains(&r.num_steps_per_env),
            "runner.num_steps_per_env",
            &steps_msg,
        )?;
        check(
            r.obs_clip.is_finite() && r.obs_clip >= 0.0,
            "runner.obs_clip",
            "must be a finite number ≥ 0 (0 = no clip)",
        )?;
        check(r.stats_window >= 1, "runner.stats_window", "must be ≥ 1")?;
        check(
            a.clip_param > 0.0 && a.clip_param < 1.0,
            "algorithm.clip_param",
            "must be in (0, 1)",
        )?;
        check(
            (0.0..=1.0).contains(&a.gamma),
            "algorithm.gamma",
            "must be in [0, 1]",
        )?;
        check(
            (0.0..=1.0).contains(&a.lam),
            "algorithm.lam",
            "must be in [0, 1]",
        )?;
        let fin = |v: f64| v.is_finite();
        check(
            fin(a.learning_rate) && a.learning_rate > 0.0 && a.learning_rate <= 1.0,
            "algorithm.learning_rate",
            "must be a finite number in (0, 1] (rsl_rl: 1e-3)",
        )?;
        check(
            fin(a.min_lr) && fin(a.max_lr) && a.min_lr > 0.0 && a.min_lr <= a.max_lr,
            "algorithm.min_lr",
            "need finite 0 < min_lr ≤ max_lr",
        )?;
        check(
            a.schedule != LrSchedule::Adaptive || (a.min_lr..=a.max_lr).contains(&a.learning_rate),
            "algorithm.learning_rate",
            "must lie in [min_lr, max_lr] with schedule = \"adaptive\" (the schedule only \
             clamps when it moves the rate, so a start above max_lr would stay above it)",
        )?;
        check(
            fin(a.desired_kl) && a.desired_kl > 0.0,
            "algorithm.desired_kl",
            "must be a finite number > 0",
        )?;
        check(
            fin(a.entropy_coef) && a.entropy_coef >= 0.0,
            "algorithm.entropy_coef",
            "must be a finite number ≥ 0 (rsl_rl: 0.005)",
        )?;
        check(
            fin(a.value_loss_coef) && a.value_loss_coef >= 0.0,
            "algorithm.value_loss_coef",
            "must be a finite number ≥ 0 (rsl_rl: 1)",
        )?;
        check(
            fin(a.max_grad_norm),
            "algorithm.max_grad_norm",
            "must be a finite number (≤ 0 disables the clip; rsl_rl: 1)",
        )?;
        check(
            p.log_std_scale.is_finite() && p.log_std_scale > 0.0,
            "policy.log_std_scale",
            "must be a finite number > 0 (1 = rsl_rl)",
        )?;
        check(
            a.num_learning_epochs >= 1,
            "algorithm.num_learning_epochs",
            "must be ≥ 1",
        )?;
        let batch = r.num_envs * r.num_steps_per_env;
        let batch_msg = format!(
            "num_envs·num_steps_per_env = {batch} transitions per iteration; at most {MAX_BATCH}"
        );
        check(batch <= MAX_BATCH, "runner.num_steps_per_env", &batch_msg)?;
        check(
            a.num_mini_batches >= 1 && a.num_mini_batches <= batch,
            "algorithm.num_mini_batches",
            "must be in [1, num_envs·num_steps_per_env]",
        )?;
        check(
            fin(a.adam_eps) && a.adam_eps > 0.0,
            "algorithm.adam_eps",
            "must be a finite number > 0",
        )?;
        check(
            a.bc_coef.is_finite() && a.bc_coef >= 0.0,
            "algorithm.bc_coef",
            "must be a finite number ≥ 0 (0 = plain PPO)",
        )?;
        check(
            a.bc_coef_decay.is_finite() && (0.0..=1.0).contains(&a.bc_coef_decay),
            "algorithm.bc_coef_decay",
            "must be in [0, 1] (1 = constant λ)",
        )?;
        check(
            !p.actor_hidden_dims.contains(&0),
            "policy.actor_hidden_dims",
            "widths must be ≥ 1",
        )?;
        check(
            !p.critic_hidden_dims.contains(&0),
            "policy.critic_hidden_dims",
            "widths must be ≥ 1",
        )?;
        check(
            fin(p.init_noise_std) && p.init_noise_std > 0.0,
            "policy.init_noise_std",
            "must be a finite number > 0",
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_toml_keeps_defaults_and_typos_fail() {
        let cfg = TrainConfig::from_toml_str(
            "[algorithm]\ngamma = 0.98\n[policy]\nactivation = \"tanh\"\n",
        )
        .unwrap();
        assert_eq!(cfg.algorithm.gamma, 0.98);
        assert_eq!(cfg.policy.activation, Activation::Tanh);
        assert_eq!(cfg.runner, RunnerConfig::default());
        assert!(TrainConfig::from_toml_str("[algorithm]\ngama = 0.98\n").is_err());
        assert!(TrainConfig::from_toml_str("[algorithm]\nclip_param = 2.0\n").is_err());
        let round = TrainConfig::from_toml_str(&TrainConfig::default().to_toml_string()).unwrap();
        assert_eq!(round, TrainConfig::default());
    }

    #[test]
    fn non_finite_and_oversized_values_name_their_key() {
        for (toml, key) in [
            (
                "[runner]
num_envs = 1000000000
",
                "runner.num_envs",
            ),
            (
                "[runner]
num_steps_per_env = 1000000
",
                "runner.num_steps_per_env",
            ),
            (
                "[runner]
num_envs = 4096
num_steps_per_env = 1000
",
                "runner.num_steps_per_env",
            ),
            (
                "[runner]
obs_clip = nan
",
                "runner.obs_clip",
            ),
            (
                "[algorithm]
learning_rate = inf
",
                "algorithm.learning_rate",
            ),
            (
                "[algorithm]
learning_rate = 1e-3
max_lr = 3e-4
",
                "algorithm.learning_rate",
            ),
            (
                "[algorithm]
entropy_coef = inf
",
                "algorithm.entropy_coef",
            ),
            (
                "[algorithm]
max_grad_norm = nan
",
                "algorithm.max_grad_norm",
            ),
            (
                "[algorithm]
value_loss_coef = nan
",
                "algorithm.value_loss_coef",
            ),
            (
                "[algorithm]
adam_eps = inf
",
                "algorithm.adam_eps",
            ),
            (
                "[policy]
init_noise_std = nan
",
                "policy.init_noise_std",
            ),
        ] {
            let e = TrainConfig::from_toml_str(toml).unwrap_err().to_string();
            assert!(e.contains(key), "{toml}: {e}");
        }
        // A fixed schedule ignores the adaptive range.
        TrainConfig::from_toml_str(
            "[algorithm]
schedule = \"fixed\"
learning_rate = 1e-3
max_lr = 3e-4
",
        )
        .unwrap();
        // max_grad_norm ≤ 0 still disables the clip.
        TrainConfig::from_toml_str(
            "[algorithm]
max_grad_norm = 0.0
",
        )
        .unwrap();
    }
}
