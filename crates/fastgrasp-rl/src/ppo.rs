//! The PPO update (rsl_rl `PPO.update`), reading top to bottom: for each epoch and minibatch,
//! evaluate the policy, adapt the learning rate from the KL, form the clipped surrogate
//! (paper eq. 5), the clipped value loss and the entropy bonus, back-propagate, clip the
//! global gradient norm, and take an Adam step. Logged with CleanRL's keys.

use crate::actor_critic::ActorCritic;
use crate::bc_anchor::{BcBatches, bc_regularizer_loss};
use crate::config::{LrSchedule, PpoConfig};
use crate::gaussian::{entropy, kl_mean, log_prob};
use crate::grad_clip::clip_grad_norm;
use crate::storage::{RolloutStorage, explained_variance};
use burn::optim::{GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor, TensorData};
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Negative clipped surrogate objective of PPO — paper eq. 5 (§IV-D, Policy Optimization):
/// `L^CLIP(θ) = E_t[min(r_t(θ)·Â_t, clip(r_t(θ), 1−ε, 1+ε)·Â_t)]`, with the probability
/// ratio `r_t = π_θ(a_t|s_t) / π_θold(a_t|s_t)` and GAE advantages `Â_t`. Returns
/// `−L^CLIP` (the quantity minimised). # Shapes: `ratio`, `advantages` [B] → [1].
pub fn clipped_surrogate_loss(ratio: Tensor<1>, advantages: Tensor<1>, clip_eps: f64) -> Tensor<1> {
    let unclipped = ratio.clone() * advantages.clone();
    let clipped = ratio.clamp(1.0 - clip_eps, 1.0 + clip_eps) * advantages;
    // min(a, b) = −max(−a, −b): rsl_rl's form, which is also the loss.
    unclipped.neg().max_pair(clipped.neg()).mean()
}

/// Value loss (rsl_rl): `mean(max((V − R)², (V_clip − R)²))` with
/// `V_clip = V_old + clamp(V − V_old, −ε, ε)`, or `mean((V − R)²)` unclipped.
/// # Shapes: all [B] → [1].
pub fn value_loss(
    values: Tensor<1>,
    old_values: Tensor<1>,
    returns: Tensor<1>,
    clip_eps: f64,
    clipped: bool,
) -> Tensor<1> {
    let plain = (values.clone() - returns.clone()).square();
    if !clipped {
        return plain.mean();
    }
    let v_clip = old_values.clone() + (values - old_values).clamp(-clip_eps, clip_eps);
    plain.max_pair((v_clip - returns).square()).mean()
}

/// rsl_rl's adaptive learning rate: ÷1.5 when `kl > 2·desired`, ×1.5 when `kl < desired/2`
/// (and `kl > 0`), kept in `[min_lr, max_lr]`.
pub fn adapt_learning_rate(lr: f64, kl: f64, cfg: &PpoConfig) -> f64 {
    if kl > 2.0 * cfg.desired_kl {
        (lr / 1.5).max(cfg.min_lr)
    } else if kl < cfg.desired_kl / 2.0 && kl > 0.0 {
        (lr * 1.5).min(cfg.max_lr)
    } else {
        lr
    }
}

/// Means over the iteration's minibatches (CleanRL keys in [`UpdateStats::pairs`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct UpdateStats {
    pub value_loss: f64,
    pub policy_loss: f64,
    pub entropy: f64,
    /// CleanRL's estimator `mean((r − 1) − ln r)`.
    pub approx_kl: f64,
    /// Closed-form Gaussian KL(old ‖ new) driving the adaptive schedule.
    pub kl: f64,
    /// Fraction of samples whose ratio left [1−ε, 1+ε].
    pub clipfrac: f64,
    pub explained_variance: f64,
    /// Global gradient norm before clipping.
    pub grad_norm: f64,
    /// Learning rate after the update.
    pub learning_rate: f64,
    /// Mean action std after the update.
    pub action_std: f64,
    /// Gradient steps taken.
    pub steps: usize,
    /// Mean BC-regulariser term over the minibatches (before λ; 0 without an anchor).
    pub bc_loss: f64,
    /// Mean squared error of the actor mean on the anchor rows (action units²).
    pub bc_mse: f64,
    /// λ of the BC regulariser in this update (0 without one).
    pub bc_weight: f64,
}

impl UpdateStats {
    /// `(key, value)` pairs as logged.
    pub fn pairs(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("losses/value_loss", self.value_loss),
            ("losses/policy_loss", self.policy_loss),
            ("losses/entropy", self.entropy),
            ("losses/approx_kl", self.approx_kl),
            ("losses/kl", self.kl),
            ("losses/clipfrac", self.clipfrac),
            ("losses/explained_variance", self.explained_variance),
            ("losses/grad_norm", self.grad_norm),
            ("charts/learning_rate", self.learning_rate),
            ("charts/action_std", self.action_std),
        ]
    }
}

/// Rows `idx` of a row-major [M, w] buffer as a [B, w] tensor.
fn gather(src: &[f32], w: usize, idx: &[usize], device: &Device) -> Tensor<2> {
    let mut v = Vec::with_capacity(idx.len() * w);
    for &i in idx {
        v.extend_from_slice(&src[i * w..(i + 1) * w]);
    }
    Tensor::from_data(TensorData::new(v, [idx.len(), w]), device)
}

fn gather1(src: &[f32], idx: &[usize], device: &Device) -> Tensor<1> {
    let v: Vec<f32> = idx.iter().map(|&i| src[i]).collect();
    Tensor::from_data(TensorData::new(v, [idx.len()]), device)
}

/// Run `num_learning_epochs × num_mini_batches` gradient steps on `storage` (advantages and
/// returns already computed). `device` is the autodiff training device; `lr` is updated in
/// place by the adaptive schedule; `rng` shuffles the minibatches (reshuffled every epoch).
/// With `train_actor` false only the value loss is minimised and `lr` stays as it is
/// (critic warm-up). With `bc` (one block of anchor rows per minibatch, in order) the
/// actor loss adds `bc.weight · bc_regularizer_loss` (`crate::bc_anchor`).
#[allow(clippy::too_many_arguments)]
pub fn ppo_update(
    mut model: ActorCritic,
    optim: &mut ModuleOptimizer,
    lr: &mut f64,
    storage: &RolloutStorage,
    cfg: &PpoConfig,
    rng: &mut ChaCha8Rng,
    device: &Device,
    train_actor: bool,
    bc: Option<&BcBatches>,
) -> (ActorCritic, UpdateStats) {
    let m = storage.len();
    let mb = m / cfg.num_mini_batches;
    let (d, a) = (storage.obs_dim, storage.act_dim);
    let separate_critic = !storage.critic_obs.is_empty();
    let old_log_std = Tensor::<1>::from_data(TensorData::new(storage.log_std.clone(), [a]), device);
    let mut sums = UpdateStats::default();
    let mut indices: Vec<usize> = (0..m).collect();
    let mut block = 0usize;
    let (mut bc_sum, mut bc_mse) = (0.0f64, 0.0f64);
    for _epoch in 0..cfg.num_learning_epochs {
        indices.shuffle(rng);
        for batch in indices.chunks_exact(mb) {
            // 1. Evaluate the current policy on the minibatch.
            let obs = gather(&storage.obs, d, batch, device);
            let critic_obs = if separate_critic {
                gather(&storage.critic_obs, storage.critic_obs_dim, batch, device)
            } else {
                obs.clone()
            };
            let actions = gather(&storage.actions, a, batch, device);
            let old_means = gather(&storage.means, a, batch, device);
            let old_logp = gather1(&storage.log_probs, batch, device);
            let advantages = gather1(&storage.advantages, batch, device);
            let returns = gather1(&storage.returns, batch, device);
            let old_values = gather1(&storage.values, batch, device);
            let mean = model.action_mean(obs);
            let log_std = model.log_std();
            let values = model.value(critic_obs);
            let logp = log_prob(mean.clone(), log_std.clone(), actions);
            let log_ratio = logp - old_logp;
            let ratio = log_ratio.clone().exp();

            // 2. Diagnostics (no gradient), pulled in one transfer; the KL adapts the LR.
            let (lr_d, r_d) = (log_ratio.detach(), ratio.clone().detach());
            let kl = kl_mean(
                old_means,
                old_log_std.clone(),
                mean.clone().detach(),
                log_std.clone().detach(),
            );
            let approx_kl = (r_d.clone() - 1.0 - lr_d).mean();
            let clipfrac = (r_d - 1.0)
                .abs()
                .greater_elem(cfg.clip_param)
                .float()
                .mean();

            // 3. Losses: clipped surrogate (eq. 5), clipped value loss, entropy bonus.
            let policy_loss = clipped_surrogate_loss(ratio, advantages, cfg.clip_param);
            let v_loss = value_loss(
                values,
                old_values,
                returns,
                cfg.clip_param,
                cfg.use_clipped_value_loss,
            );
            let ent = entropy(log_std);
            let mut loss = if train_actor {
                policy_loss.clone() + v_loss.clone().mul_scalar(cfg.value_loss_coef)
                    - ent.clone().mul_scalar(cfg.entropy_coef)
            } else {
                v_loss.clone().mul_scalar(cfg.value_loss_coef)
            };
            let mut parts = vec![
                kl,
                approx_kl,
                clipfrac,
                policy_loss.detach(),
                v_loss.detach(),
                ent.detach(),
            ];
            if let (true, Some(b)) = (train_actor, bc) {
                let (o, act) = b.block(block);
                block += 1;
                let ot = Tensor::from_data(TensorData::new(o.to_vec(), [b.rows, d]), device);
                let at = Tensor::from_data(TensorData::new(act.to_vec(), [b.rows, a]), device);
                let (l, mse) = bc_regularizer_loss(model.action_mean(ot), at, model.log_std());
                // The BC figures ride along in the diagnostics' one transfer (entries 6, 7).
                parts.extend([l.clone().detach(), mse]);
                loss = loss + l.mul_scalar(b.weight);
            }
            let diag = Tensor::cat(parts, 0)
                .into_data()
                .try_to_vec::<f32>()
                .expect("f32 diagnostics");
            if diag.len() == 8 {
                bc_sum += diag[6] as f64;
                bc_mse += diag[7] as f64;
            }
            if train_actor && cfg.schedule == LrSchedule::Adaptive {
                *lr = adapt_learning_rate(*lr, diag[0] as f64, cfg);
            }

            // 4. Backward, global gradient-norm clipping, Adam step.
            let mut grads = GradientsParams::from_grads(loss.backward(), &model);
            let norm = clip_grad_norm(&model, &mut grads, cfg.max_grad_norm);
            model = optim.step(*lr, model, grads);

            sums.kl += diag[0] as f64;
            sums.approx_kl += diag[1] as f64;
            sums.clipfrac += diag[2] as f64;
            sums.policy_loss += diag[3] as f64;
            sums.value_loss += diag[4] as f64;
            sums.entropy += diag[5] as f64;
            sums.grad_norm += norm;
            sums.steps += 1;
        }
    }
    let k = sums.steps.max(1) as f64;
    let std = model
        .log_std()
        .exp()
        .into_data()
        .try_to_vec::<f32>()
        .expect("f32 log-std");
    let stats = UpdateStats {
        value_loss: sums.value_loss / k,
        policy_loss: sums.policy_loss / k,
        entropy: sums.entropy / k,
        approx_kl: sums.approx_kl / k,
        kl: sums.kl / k,
        clipfrac: sums.clipfrac / k,
        explained_variance: explained_variance(&storage.values, &storage.returns),
        grad_norm: sums.grad_norm / k,
        learning_rate: *lr,
        action_std: std.iter().map(|&s| s as f64).sum::<f64>() / std.len().max(1) as f64,
        steps: sums.steps,
        bc_loss: if block > 0 {
            bc_sum / block as f64
        } else {
            0.0
        },
        bc_mse: if block > 0 {
            bc_mse / block as f64
        } else {
            0.0
        },
        bc_weight: if block > 0 {
            bc.map_or(0.0, |b| b.weight)
        } else {
            0.0
        },
    };
    (model, stats)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t1(v: &[f32]) -> Tensor<1> {
        Tensor::from_data(TensorData::new(v.to_vec(), [v.len()]), &Device::flex())
    }

    /// ε = 0.2. Per sample (r, Â) → min(r·Â, clip(r)·Â):
    ///   (1.5,  2) → min(3.0, 2.4)   = 2.4   (clipped: no credit beyond 1+ε)
    ///   (0.5,  2) → min(1.0, 1.6)   = 1.0   (unclipped: the pessimistic term)
    ///   (1.5, −1) → min(−1.5, −1.2) = −1.5
    ///   (0.5, −1) → min(−0.5, −0.8) = −0.8  (clipped)
    ///   (1.1,  3) → min(3.3, 3.3)   = 3.3   (inside the trust region)
    /// L^CLIP = (2.4 + 1.0 − 1.5 − 0.8 + 3.3)/5 = 0.88 → loss −0.88.
    #[test]
    fn clipped_surrogate_matches_hand_computed_values() {
        let ratio = t1(&[1.5, 0.5, 1.5, 0.5, 1.1]);
        let adv = t1(&[2.0, 2.0, -1.0, -1.0, 3.0]);
        let loss = clipped_surrogate_loss(ratio, adv, 0.2).into_scalar::<f32>();
        assert!((loss - (-0.88)).abs() < 1e-6, "loss {loss}");
    }

    /// ε = 0.2, V_old = 1, so V_clip = 1 + clamp(V − 1, ±0.2):
    ///   V = 2,   R = 0 → V_clip = 1.2: max(4, 1.44)    = 4
    ///   V = 1.1, R = 3 → V_clip = 1.1: max(3.61, 3.61) = 3.61
    ///   V = 0,   R = 1 → V_clip = 0.8: max(1, 0.04)    = 1
    /// mean = 8.61 / 3.
    #[test]
    fn value_loss_matches_hand_computed_values() {
        let v = value_loss(
            t1(&[2.0, 1.1, 0.0]),
            t1(&[1.0, 1.0, 1.0]),
            t1(&[0.0, 3.0, 1.0]),
            0.2,
            true,
        )
        .into_scalar::<f32>();
        assert!((v - 8.61 / 3.0).abs() < 1e-5);
        // Clipping makes the loss larger when the clipped prediction is further from R:
        // V = 1.0, V_old = 2.0, R = 1.0 → plain 0, V_clip = 1.8 → 0.64.
        let c = value_loss(t1(&[1.0]), t1(&[2.0]), t1(&[1.0]), 0.2, true).into_scalar::<f32>();
        let u = value_loss(t1(&[1.0]), t1(&[2.0]), t1(&[1.0]), 0.2, false).into_scalar::<f32>();
        assert!((c - 0.64).abs() < 1e-5 && u.abs() < 1e-7);
    }

    #[test]
    fn adaptive_lr_follows_rsl_rl() {
        let cfg = PpoConfig::default();
        assert!((adapt_learning_rate(1e-3, 0.05, &cfg) - 1e-3 / 1.5).abs() < 1e-12);
        assert!((adapt_learning_rate(1e-3, 0.001, &cfg) - 1.5e-3).abs() < 1e-12);
        assert_eq!(adapt_learning_rate(1e-3, 0.01, &cfg), 1e-3);
        assert_eq!(adapt_learning_rate(1e-5, 1.0, &cfg), 1e-5);
        assert_eq!(adapt_learning_rate(1e-2, 0.0001, &cfg), 1e-2);
    }
}
