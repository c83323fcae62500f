//! The PPO update (rsl_rl `PPO.update`), reading top to bottom: for each epoch and minibatch,
//! evaluate the policy, adapt the learning rate from the KL, form the clipped surrogate
//! (paper eq. 5), the clipped value loss and the entropy bonus, back-propagate, clip the
//! global gradient norm, and take an Adam step. Logged with CleanRL's keys.

use crate::actor_critic::ActorCritic;
use crate::bc_anchor::BcBatches;
use crate::config::{LrSchedule, PpoConfig};
use crate::flat_mlp::{ActorCriticGrads, FlatActorCritic, Tape};
use crate::gaussian::DiagGaussian;
use crate::storage::{RolloutStorage, explained_variance};
use burn::optim::ModuleOptimizer;
use burn::tensor::Device;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Negative clipped surrogate objective of PPO — paper eq. 5 (§IV-D, Policy Optimization):
/// `L^CLIP(θ) = E_t[min(r_t(θ)·Â_t, clip(r_t(θ), 1−ε, 1+ε)·Â_t)]`, with the probability
/// ratio `r_t = π_θ(a_t|s_t) / π_θold(a_t|s_t)` and GAE advantages `Â_t`. Returns
/// `−L^CLIP` (the quantity minimised) and writes its gradient ∂(−L^CLIP)/∂r_t into
/// `d_ratio`: `−Â_t/B` where the unclipped term is the minimum (ties included), 0 where the
/// clipped one is (the ratio is then outside the trust region, where clip has no slope).
/// # Shapes: `ratio`, `advantages`, `d_ratio` [B].
pub fn clipped_surrogate_loss(
    ratio: &[f32],
    advantages: &[f32],
    clip_eps: f64,
    d_ratio: &mut [f32],
) -> f64 {
    let b = ratio.len();
    assert!(
        advantages.len() == b && d_ratio.len() == b,
        "surrogate sizes"
    );
    let (lo, hi) = ((1.0 - clip_eps) as f32, (1.0 + clip_eps) as f32);
    let inv_b = 1.0 / b.max(1) as f32;
    let mut sum = 0.0f64;
    for ((&r, &adv), d) in ratio.iter().zip(advantages).zip(d_ratio.iter_mut()) {
        // min(a, b) = −max(−a, −b): rsl_rl's form, which is also the loss.
        let unclipped = -(r * adv);
        let clipped = -(r.clamp(lo, hi) * adv);
        if unclipped >= clipped {
            sum += unclipped as f64;
            *d = -adv * inv_b;
        } else {
            sum += clipped as f64;
            *d = 0.0;
        }
    }
    sum / b.max(1) as f64
}

/// Value loss (rsl_rl): `mean(max((V − R)², (V_clip − R)²))` with
/// `V_clip = V_old + clamp(V − V_old, −ε, ε)`, or `mean((V − R)²)` unclipped; writes
/// ∂loss/∂V into `d_values`. # Shapes: all [B].
pub fn value_loss(
    values: &[f32],
    old_values: &[f32],
    returns: &[f32],
    clip_eps: f64,
    clipped: bool,
    d_values: &mut [f32],
) -> f64 {
    let b = values.len();
    assert!(
        old_values.len() == b && returns.len() == b && d_values.len() == b,
        "value loss sizes"
    );
    let eps = clip_eps as f32;
    let two_over_b = 2.0 / b.max(1) as f32;
    let mut sum = 0.0f64;
    for i in 0..b {
        let (v, ret) = (values[i], returns[i]);
        let plain = (v - ret) * (v - ret);
        if !clipped {
            sum += plain as f64;
            d_values[i] = two_over_b * (v - ret);
            continue;
        }
        let dv = v - old_values[i];
        let v_clip = old_values[i] + dv.clamp(-eps, eps);
        let clip_sq = (v_clip - ret) * (v_clip - ret);
        if plain >= clip_sq {
            sum += plain as f64;
            d_values[i] = two_over_b * (v - ret);
        } else {
            sum += clip_sq as f64;
            let slope = if (-eps..=eps).contains(&dv) { 1.0 } else { 0.0 };
            d_values[i] = two_over_b * (v_clip - ret) * slope;
        }
    }
    sum / b.max(1) as f64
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

/// One minibatch's rows of the rollout storage, as flat buffers (reused across minibatches).
#[derive(Debug, Clone, Default)]
pub struct Minibatch {
    pub rows: usize,
    /// # Shapes: [rows, obs_dim].
    pub obs: Vec<f32>,
    /// Empty when the critic reads `obs`. # Shapes: [rows, critic_obs_dim].
    pub critic_obs: Vec<f32>,
    /// # Shapes: [rows, act_dim] (also `old_means`).
    pub actions: Vec<f32>,
    pub old_means: Vec<f32>,
    /// # Shapes: [rows] (also `advantages`, `returns`, `old_values`).
    pub old_log_probs: Vec<f32>,
    pub advantages: Vec<f32>,
    pub returns: Vec<f32>,
    pub old_values: Vec<f32>,
}

impl Minibatch {
    /// Copy rows `idx` of `storage`.
    pub fn fill(&mut self, storage: &RolloutStorage, idx: &[usize]) {
        fn rows(dst: &mut Vec<f32>, src: &[f32], w: usize, idx: &[usize]) {
            dst.clear();
            for &i in idx {
                dst.extend_from_slice(&src[i * w..(i + 1) * w]);
            }
        }
        self.rows = idx.len();
        rows(&mut self.obs, &storage.obs, storage.obs_dim, idx);
        if storage.critic_obs.is_empty() {
            self.critic_obs.clear();
        } else {
            rows(
                &mut self.critic_obs,
                &storage.critic_obs,
                storage.critic_obs_dim,
                idx,
            );
        }
        rows(&mut self.actions, &storage.actions, storage.act_dim, idx);
        rows(&mut self.old_means, &storage.means, storage.act_dim, idx);
        rows(&mut self.old_log_probs, &storage.log_probs, 1, idx);
        rows(&mut self.advantages, &storage.advantages, 1, idx);
        rows(&mut self.returns, &storage.returns, 1, idx);
        rows(&mut self.old_values, &storage.values, 1, idx);
    }
}

/// BC-regulariser rows for one minibatch (`crate::bc_anchor`), weighted by `weight` (λ).
#[derive(Debug, Clone, Copy)]
pub struct BcRows<'a> {
    /// Normalised observations. # Shapes: [rows, obs_dim].
    pub obs: &'a [f32],
    /// Demonstrated actions. # Shapes: [rows, act_dim].
    pub actions: &'a [f32],
    pub rows: usize,
    pub weight: f64,
}

/// The figures of one minibatch's loss (unweighted terms; means over its rows).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MinibatchLoss {
    /// Closed-form KL(old ‖ new), summed over action dims.
    pub kl: f64,
    pub approx_kl: f64,
    pub clipfrac: f64,
    pub policy_loss: f64,
    pub value_loss: f64,
    pub entropy: f64,
    /// The BC term before λ, and the MSE of the actor mean on the anchor rows (0 without).
    pub bc_loss: f64,
    pub bc_mse: f64,
}

/// The PPO loss of one minibatch and the gradient of every parameter, by hand-derived
/// backward passes (no autodiff graph): with `train_actor`,
/// `L = −L^CLIP (eq. 5) + c_v·L_V − c_e·H + λ·L_BC`, else `c_v·L_V` (the actor and θ then
/// get no gradient). The Gaussian terms, per row i and action dim j, with `z = (a − μ)/σ`:
/// `log π = Σ_j (−z²/2 − log σ_j − ½ln 2π)`, `∂log π/∂μ_j = z_j/σ_j`,
/// `∂log π/∂log σ_j = z_j² − 1`, `∂r/∂log π = r`; `∂H/∂log σ_j = 1`; the BC term
/// `mean_i Σ_j (μ_ij − a*_ij)²/(2σ_j²)` (σ detached) gives `(μ − a*)/σ²/B_bc`.
/// `old_log_std` is the rollout's log σ (for the KL).
#[allow(clippy::needless_range_loop)] // index arithmetic over rows × action dims reads as the formulas
pub fn minibatch_grads(
    net: &FlatActorCritic,
    mb: &Minibatch,
    old_log_std: &[f32],
    cfg: &PpoConfig,
    train_actor: bool,
    bc: Option<BcRows<'_>>,
) -> (ActorCriticGrads, MinibatchLoss) {
    let rows = mb.rows;
    let a = old_log_std.len();
    let pi = DiagGaussian::new(net.log_std());
    let (ls, sigma) = (&pi.log_std, &pi.sigma);

    // The critic and the actor are independent networks: their passes run side by side
    // (rayon::join; the same arithmetic whatever the thread count).
    let critic_pass = || {
        let mut tape_c = Tape::default();
        let cobs = if mb.critic_obs.is_empty() {
            &mb.obs
        } else {
            &mb.critic_obs
        };
        net.critic.forward(cobs, rows, &mut tape_c);
        let mut d_values = vec![0.0f32; rows];
        let v_loss = value_loss(
            &tape_c.out,
            &mb.old_values,
            &mb.returns,
            cfg.clip_param,
            cfg.use_clipped_value_loss,
            &mut d_values,
        );
        let vc = cfg.value_loss_coef as f32;
        d_values.iter_mut().for_each(|d| *d *= vc);
        let mut critic = net.critic.zero_grads();
        net.critic.backward(&tape_c, &mut d_values, &mut critic);
        (critic, v_loss)
    };
    // Actor: log-probabilities, ratio, diagnostics, then its backward pass.
    let actor_pass = || {
        let mut out = MinibatchLoss::default();
        let mut tape_a = Tape::default();
        let mean = net.action_mean(&mb.obs, rows, &mut tape_a);
        let mut z = vec![0.0f32; rows * a];
        let mut ratio = vec![0.0f32; rows];
        let (mut kl, mut approx_kl, mut clipped_n) = (0.0f64, 0.0f64, 0usize);
        for i in 0..rows {
            let row = i * a..(i + 1) * a;
            let logp = pi.log_prob(
                &mean[row.clone()],
                &mb.actions[row.clone()],
                &mut z[row.clone()],
            );
            let kl_i = pi.kl_from(&mb.old_means[row.clone()], old_log_std, &mean[row]);
            let log_ratio = logp - mb.old_log_probs[i];
            let r = log_ratio.exp();
            ratio[i] = r;
            kl += kl_i as f64;
            approx_kl += (r - 1.0 - log_ratio) as f64;
            clipped_n += ((r - 1.0).abs() > cfg.clip_param as f32) as usize;
        }
        let inv_rows = 1.0 / rows.max(1) as f64;
        out.kl = kl * inv_rows;
        out.approx_kl = approx_kl * inv_rows;
        out.clipfrac = clipped_n as f64 * inv_rows;
        let mut d_ratio = vec![0.0f32; rows];
        out.policy_loss =
            clipped_surrogate_loss(&ratio, &mb.advantages, cfg.clip_param, &mut d_ratio);
        out.entropy = pi.entropy();
        if !train_actor {
            return (None, None, out);
        }

        // Actor backward: surrogate through log π, entropy, BC.
        let mut d_mean = vec![0.0f32; rows * a];
        let mut d_ls = vec![-(cfg.entropy_coef as f32); a];
        for i in 0..rows {
            let d_logp = d_ratio[i] * ratio[i];
            if d_logp == 0.0 {
                continue;
            }
            for j in 0..a {
                let k = i * a + j;
                d_mean[k] = d_logp * z[k] / sigma[j];
                d_ls[j] += d_logp * (z[k] * z[k] - 1.0);
            }
        }
        let mut actor = net.actor.zero_grads();
        net.actor.backward(&tape_a, &mut d_mean, &mut actor);
        if let Some(b) = bc {
            let mut tape_b = Tape::default();
            let mean_b = net.action_mean(b.obs, b.rows, &mut tape_b);
            let inv_var: Vec<f32> = ls.iter().map(|l| (-2.0 * l).exp()).collect();
            let scale = (b.weight / b.rows.max(1) as f64) as f32;
            let mut d_b = vec![0.0f32; b.rows * a];
            let (mut loss, mut sq_sum) = (0.0f64, 0.0f64);
            for i in 0..b.rows {
                let mut row = 0.0f32;
                for j in 0..a {
                    let k = i * a + j;
                    let e = mean_b[k] - b.actions[k];
                    row += 0.5 * e * e * inv_var[j];
                    sq_sum += (e * e) as f64;
                    d_b[k] = scale * e * inv_var[j];
                }
                loss += row as f64;
            }
            out.bc_loss = loss / b.rows.max(1) as f64;
            out.bc_mse = sq_sum / (b.rows * a).max(1) as f64;
            net.actor.backward(&tape_b, &mut d_b, &mut actor);
        }
        let scale = net.log_std_scale;
        let d_theta: Vec<f32> = d_ls.iter().map(|g| g * scale).collect();
        (Some(actor), Some(d_theta), out)
    };
    let ((critic, v_loss), (actor, log_std, mut out)) = rayon::join(critic_pass, actor_pass);
    out.value_loss = v_loss;
    let grads = ActorCriticGrads {
        actor,
        critic: Some(critic),
        log_std,
    };
    (grads, out)
}

/// Run `num_learning_epochs × num_mini_batches` gradient steps on `storage` (advantages and
/// returns already computed). `device` is the autodiff training device; `lr` is updated in
/// place by the adaptive schedule; `rng` shuffles the minibatches (reshuffled every epoch).
/// With `train_actor` false only the value loss is minimised and `lr` stays as it is
/// (critic warm-up). With `bc` (one block of anchor rows per minibatch, in order) the
/// actor loss adds `bc.weight · bc_regularizer_loss` (`crate::bc_anchor`). Each step:
/// [`minibatch_grads`], the adaptive rate from its KL, global gradient-norm clipping, and
/// burn's Adam step on the model.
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
    let mb_rows = m / cfg.num_mini_batches;
    let grad_device = device.clone().inner();
    let mut sums = UpdateStats::default();
    let mut indices: Vec<usize> = (0..m).collect();
    let mut block = 0usize;
    let (mut bc_sum, mut bc_mse) = (0.0f64, 0.0f64);
    let mut mb = Minibatch::default();
    for _epoch in 0..cfg.num_learning_epochs {
        indices.shuffle(rng);
        for batch in indices.chunks_exact(mb_rows) {
            mb.fill(storage, batch);
            let net = FlatActorCritic::from_model(&model);
            let bc_rows = match (train_actor, bc) {
                (true, Some(b)) => {
                    let (o, act) = b.block(block);
                    block += 1;
                    Some(BcRows {
                        obs: o,
                        actions: act,
                        rows: b.rows,
                        weight: b.weight,
                    })
                }
                _ => None,
            };
            let (grads, loss) =
                minibatch_grads(&net, &mb, &storage.log_std, cfg, train_actor, bc_rows);
            if bc_rows.is_some() {
                bc_sum += loss.bc_loss;
                bc_mse += loss.bc_mse;
            }
            if train_actor && cfg.schedule == LrSchedule::Adaptive {
                *lr = adapt_learning_rate(*lr, loss.kl, cfg);
            }
            let (next, norm) = grads.step(model, optim, *lr, cfg.max_grad_norm, &grad_device);
            model = next;

            sums.kl += loss.kl;
            sums.approx_kl += loss.approx_kl;
            sums.clipfrac += loss.clipfrac;
            sums.policy_loss += loss.policy_loss;
            sums.value_loss += loss.value_loss;
            sums.entropy += loss.entropy;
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
    use crate::actor_critic::ActorCritic;
    use crate::bc_anchor::bc_regularizer_loss;
    use crate::config::{Activation, PolicyConfig};
    use crate::gaussian::HALF_LN_2PI;
    use crate::residual::ResidualAffine;
    use burn::module::{Module, ModuleVisitor, Param};
    use burn::optim::GradientsParams;
    use burn::tensor::{Tensor, TensorData};
    use fastgrasp_core::{SeedStream, seeded_rng};
    use rand::RngExt;

    /// ε = 0.2. Per sample (r, Â) → min(r·Â, clip(r)·Â):
    ///   (1.5,  2) → min(3.0, 2.4)   = 2.4   (clipped: no credit beyond 1+ε)
    ///   (0.5,  2) → min(1.0, 1.6)   = 1.0   (unclipped: the pessimistic term)
    ///   (1.5, −1) → min(−1.5, −1.2) = −1.5
    ///   (0.5, −1) → min(−0.5, −0.8) = −0.8  (clipped)
    ///   (1.1,  3) → min(3.3, 3.3)   = 3.3   (inside the trust region)
    /// L^CLIP = (2.4 + 1.0 − 1.5 − 0.8 + 3.3)/5 = 0.88 → loss −0.88; ∂(−L)/∂r = −Â/5 where
    /// the unclipped term is the minimum (rows 2, 3, 5), 0 where the clipped one is.
    #[test]
    fn clipped_surrogate_matches_hand_computed_values() {
        let ratio = [1.5, 0.5, 1.5, 0.5, 1.1];
        let adv = [2.0, 2.0, -1.0, -1.0, 3.0];
        let mut d = [0.0f32; 5];
        let loss = clipped_surrogate_loss(&ratio, &adv, 0.2, &mut d);
        assert!((loss - (-0.88)).abs() < 1e-6, "loss {loss}");
        let want = [0.0, -0.4, 0.2, 0.0, -0.6];
        assert!(
            d.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-7),
            "{d:?}"
        );
    }

    /// ε = 0.2, V_old = 1, so V_clip = 1 + clamp(V − 1, ±0.2):
    ///   V = 2,   R = 0 → V_clip = 1.2: max(4, 1.44)    = 4
    ///   V = 1.1, R = 3 → V_clip = 1.1: max(3.61, 3.61) = 3.61
    ///   V = 0,   R = 1 → V_clip = 0.8: max(1, 0.04)    = 1
    /// mean = 8.61 / 3.
    #[test]
    fn value_loss_matches_hand_computed_values() {
        let mut d = [0.0f32; 3];
        let v = value_loss(
            &[2.0, 1.1, 0.0],
            &[1.0, 1.0, 1.0],
            &[0.0, 3.0, 1.0],
            0.2,
            true,
            &mut d,
        );
        assert!((v - 8.61 / 3.0).abs() < 1e-5);
        // ∂/∂V = 2(V − R)/3 on the plain branch (all three here).
        let want = [4.0 / 3.0, 2.0 * (1.1 - 3.0) / 3.0, -2.0 / 3.0];
        assert!(
            d.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-6),
            "{d:?}"
        );
        // Clipping makes the loss larger when the clipped prediction is further from R:
        // V = 1.0, V_old = 2.0, R = 1.0 → plain 0, V_clip = 1.8 → 0.64, and V_clip does not
        // move with V (outside ±ε), so the gradient is 0.
        let mut d = [0.0f32; 1];
        let c = value_loss(&[1.0], &[2.0], &[1.0], 0.2, true, &mut d);
        assert!((c - 0.64).abs() < 1e-5 && d[0] == 0.0);
        let u = value_loss(&[1.0], &[2.0], &[1.0], 0.2, false, &mut d);
        assert!(u.abs() < 1e-7);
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

    fn rand_vec(rng: &mut ChaCha8Rng, n: usize, lo: f32, hi: f32) -> Vec<f32> {
        (0..n).map(|_| rng.random_range(lo..hi)).collect()
    }

    fn t2(v: &[f32], rows: usize, dev: &Device) -> Tensor<2> {
        Tensor::from_data(TensorData::new(v.to_vec(), [rows, v.len() / rows]), dev)
    }

    fn t1(v: &[f32], dev: &Device) -> Tensor<1> {
        Tensor::from_data(TensorData::new(v.to_vec(), [v.len()]), dev)
    }

    /// Every parameter's gradient, flattened in visit order.
    struct Collect<'a>(&'a GradientsParams, Vec<Option<Vec<f32>>>);

    impl ModuleVisitor for Collect<'_> {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.1.push(
                self.0
                    .get::<D>(param.id)
                    .map(|g| g.into_data().try_to_vec::<f32>().unwrap()),
            );
        }
    }

    /// Reference Gaussian terms as burn tensors (for autodiff). # Shapes: `mean`, `actions`
    /// [B, A]; `log_std` [A] → [B].
    fn log_prob(mean: Tensor<2>, log_std: Tensor<1>, actions: Tensor<2>) -> Tensor<1> {
        let [b, a] = mean.dims();
        let ls = log_std.reshape([1, a]);
        let z = (actions - mean) / ls.clone().exp();
        let per_dim = z.square().mul_scalar(-0.5) - ls - HALF_LN_2PI;
        per_dim.sum_dim(1).reshape([b])
    }

    fn entropy(log_std: Tensor<1>) -> Tensor<1> {
        (log_std + 0.5 + HALF_LN_2PI).sum()
    }

    fn kl_mean(
        old_mean: Tensor<2>,
        old_log_std: Tensor<1>,
        mean: Tensor<2>,
        log_std: Tensor<1>,
    ) -> Tensor<1> {
        let [_, a] = mean.dims();
        let (ols, ls) = (old_log_std.reshape([1, a]), log_std.reshape([1, a]));
        let kl = ls.clone() - ols.clone()
            + ((ols.mul_scalar(2.0)).exp() + (old_mean - mean).square())
                / (ls.mul_scalar(2.0).exp().mul_scalar(2.0))
            - 0.5;
        kl.sum_dim(1).mean()
    }

    /// The PPO loss written with burn tensors and differentiated by burn's autodiff: the
    /// reference the hand-derived gradients are checked against.
    fn reference_grads(
        model: &ActorCritic,
        mb: &Minibatch,
        old_log_std: &[f32],
        cfg: &PpoConfig,
        train_actor: bool,
        bc: Option<BcRows<'_>>,
        dev: &Device,
    ) -> (Vec<Option<Vec<f32>>>, [f32; 6]) {
        let rows = mb.rows;
        let obs = t2(&mb.obs, rows, dev);
        let mean = model.action_mean(obs.clone());
        let ls = model.log_std();
        let values = model.value(obs);
        let logp = log_prob(mean.clone(), ls.clone(), t2(&mb.actions, rows, dev));
        let ratio = (logp - t1(&mb.old_log_probs, dev)).exp();
        let adv = t1(&mb.advantages, dev);
        let eps = cfg.clip_param;
        let surrogate = (ratio.clone() * adv.clone())
            .neg()
            .max_pair((ratio.clamp(1.0 - eps, 1.0 + eps) * adv).neg())
            .mean();
        let (ret, old_v) = (t1(&mb.returns, dev), t1(&mb.old_values, dev));
        let plain = (values.clone() - ret.clone()).square();
        let v_loss = if cfg.use_clipped_value_loss {
            let v_clip = old_v.clone() + (values - old_v).clamp(-eps, eps);
            plain.max_pair((v_clip - ret).square()).mean()
        } else {
            plain.mean()
        };
        let ent = entropy(ls.clone());
        let kl = kl_mean(
            t2(&mb.old_means, rows, dev),
            t1(old_log_std, dev),
            mean.detach(),
            ls.detach(),
        );
        let mut loss = v_loss.clone().mul_scalar(cfg.value_loss_coef);
        if train_actor {
            loss = loss + surrogate.clone() - ent.clone().mul_scalar(cfg.entropy_coef);
            if let Some(b) = bc {
                let m = model.action_mean(t2(b.obs, b.rows, dev));
                let (l, _) = bc_regularizer_loss(m, t2(b.actions, b.rows, dev), model.log_std());
                loss = loss + l.mul_scalar(b.weight);
            }
        }
        let figures = [
            loss.clone().into_scalar::<f32>(),
            surrogate.into_scalar::<f32>(),
            v_loss.into_scalar::<f32>(),
            ent.into_scalar::<f32>(),
            kl.into_scalar::<f32>(),
            0.0,
        ];
        let grads = GradientsParams::from_grads(loss.backward(), model);
        let mut c = Collect(&grads, Vec::new());
        model.visit(&mut c);
        (c.1, figures)
    }

    /// The hand-derived gradients in the same visit order as [`reference_grads`].
    fn flat_in_visit_order(model: &ActorCritic, g: ActorCriticGrads) -> Vec<Option<Vec<f32>>> {
        let dev = Device::flex();
        let params = g.into_params(model, &dev);
        let mut c = Collect(&params, Vec::new());
        model.visit(&mut c);
        c.1
    }

    /// The hand-derived backward pass of the whole PPO loss (surrogate through the Gaussian
    /// log-density with a scaled log-std, clipped or plain value loss, entropy, BC term,
    /// residual pass-through) gives burn autodiff's gradients for every parameter, to 1e-4
    /// of the largest gradient of that parameter, for ELU, ReLU and tanh networks, with and
    /// without the actor trained; the loss figures agree to 1e-5.
    #[test]
    fn hand_derived_gradients_match_autodiff() {
        let dev = Device::flex().autodiff();
        let (d, a, rows, bc_rows) = (5, 3, 40, 12);
        let mut case = 0u64;
        for act in [Activation::Elu, Activation::Relu, Activation::Tanh] {
            for (clipped, train_actor, with_bc, scale) in [
                (true, true, false, 1.0),
                (false, true, true, 20.0),
                (true, false, false, 1.0),
            ] {
                case += 1;
                let mut rng = seeded_rng(case, SeedStream::Policy, 3);
                let pcfg = PolicyConfig {
                    actor_hidden_dims: vec![16, 8],
                    critic_hidden_dims: vec![12],
                    activation: act,
                    init_noise_std: 0.6,
                    log_std_scale: scale,
                    ..Default::default()
                };
                let mut model = ActorCritic::new(d, d, a, &pcfg, &mut rng, &dev);
                model.residual = vec![ResidualAffine {
                    obs: 2,
                    action: 1,
                    w: 0.7,
                    b: -0.1,
                }];
                let net = FlatActorCritic::from_model(&model);
                let ls = net.log_std();
                // Rollout-time data: old means near the current ones so ratios straddle the
                // clip range; old values spread so both value-loss branches occur.
                let obs = rand_vec(&mut rng, rows * d, -2.0, 2.0);
                let mean = net.action_mean(&obs, rows, &mut Tape::default());
                let old_means: Vec<f32> = mean
                    .iter()
                    .map(|m| m + rng.random_range(-0.3f32..0.3))
                    .collect();
                let actions = rand_vec(&mut rng, rows * a, -1.5, 1.5);
                let old_log_std: Vec<f32> = ls.iter().map(|l| l + 0.1).collect();
                let old_log_probs: Vec<f32> = (0..rows)
                    .map(|i| {
                        (0..a)
                            .map(|j| {
                                let z = (actions[i * a + j] - old_means[i * a + j])
                                    / old_log_std[j].exp();
                                -0.5 * z * z - old_log_std[j] - HALF_LN_2PI as f32
                            })
                            .sum()
                    })
                    .collect();
                let mb = Minibatch {
                    rows,
                    obs,
                    critic_obs: Vec::new(),
                    actions,
                    old_means,
                    old_log_probs,
                    advantages: rand_vec(&mut rng, rows, -2.0, 2.0),
                    returns: rand_vec(&mut rng, rows, -1.0, 1.0),
                    old_values: rand_vec(&mut rng, rows, -1.0, 1.0),
                };
                let bc_obs = rand_vec(&mut rng, bc_rows * d, -2.0, 2.0);
                let bc_act = rand_vec(&mut rng, bc_rows * a, -1.0, 1.0);
                let bc = with_bc.then_some(BcRows {
                    obs: &bc_obs,
                    actions: &bc_act,
                    rows: bc_rows,
                    weight: 0.5,
                });
                let cfg = PpoConfig {
                    use_clipped_value_loss: clipped,
                    entropy_coef: 0.01,
                    ..Default::default()
                };
                let (want, fig) =
                    reference_grads(&model, &mb, &old_log_std, &cfg, train_actor, bc, &dev);
                let (grads, loss) = minibatch_grads(&net, &mb, &old_log_std, &cfg, train_actor, bc);
                let got = flat_in_visit_order(&model, grads);
                assert_eq!(got.len(), want.len());
                for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                    match (g, w) {
                        (None, None) => {}
                        (Some(g), Some(w)) => {
                            let big = w.iter().fold(1e-6f32, |m, v| m.max(v.abs()));
                            let err = g
                                .iter()
                                .zip(w)
                                .fold(0.0f32, |m, (x, y)| m.max((x - y).abs()));
                            assert!(
                                err <= 1e-4 * big,
                                "case {case} ({act:?}) param {k}: error {err} vs largest {big}"
                            );
                        }
                        _ => panic!("case {case} param {k}: gradient present in only one"),
                    }
                }
                assert!(
                    (loss.policy_loss - fig[1] as f64).abs() < 1e-5,
                    "case {case}"
                );
                assert!(
                    (loss.value_loss - fig[2] as f64).abs() < 1e-5,
                    "case {case}"
                );
                assert!((loss.entropy - fig[3] as f64).abs() < 1e-5, "case {case}");
                assert!((loss.kl - fig[4] as f64).abs() < 1e-5, "case {case}");
                assert_eq!(with_bc && train_actor, loss.bc_loss > 0.0, "case {case}");
            }
        }
    }
}
