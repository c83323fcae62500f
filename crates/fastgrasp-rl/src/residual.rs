//! Residual action heads: an action dimension whose command is an absolute target of a
//! measured quantity (a joint position target, with the joint position in the observation)
//! gets a fixed affine pass-through of that observation added to the actor's output, so the
//! network learns the *difference* from "hold where you are" instead of reproducing the
//! identity map (docs/decisions.md "Residual action heads").
//!
//! In raw units the term is `mean[action] += gain · obs_raw[obs] + bias`; with the
//! observation normaliser `x = (obs_raw − μ) / (σ + ε)` this is `w · x + b` with
//! `w = gain · (σ + ε)` and `b = gain · μ + bias` ([`residual_affine`]). The runner fixes
//! (w, b) at the start of every PPO iteration and after the warm start's normaliser fit,
//! so a rollout and the update that reuses its stored normalised observations see one map.
//! The normaliser never clips the pass-through features (`RunningNormalizer::unclipped`):
//! clipped at ±`obs_clip` normalised units, a demonstrator's hand action whose running mean is
//! −0.67 with σ ≈ 0.1 could not pass more than −0.1 through. (Measured on the reach follower's
//! residual at iteration 20, 96 test objects × 5: 140 successes with and without the clip, so
//! the follower's actions stayed inside it there; the map is exact now in any case.)

use crate::normalizer::RunningNormalizer;
use burn::tensor::{Tensor, TensorData};
use fastgrasp_core::{Error, Result};
use serde::{Deserialize, Serialize};

/// One pass-through in raw units: `mean[action] += gain · obs[obs] + bias`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResidualTerm {
    /// Index into the policy observation.
    pub obs: usize,
    /// Index into the action.
    pub action: usize,
    /// Action units per observation unit.
    pub gain: f64,
    /// Action units.
    pub bias: f64,
}

/// The same term in the normalised observation space the actor reads: `mean[action] +=
/// w · x[obs] + b`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ResidualAffine {
    pub obs: usize,
    pub action: usize,
    pub w: f32,
    pub b: f32,
}

/// Check the terms against the network's sizes; the error names `policy.residual`.
pub fn validate_terms(terms: &[ResidualTerm], obs_dim: usize, act_dim: usize) -> Result<()> {
    let mut seen = vec![false; act_dim];
    for t in terms {
        if t.obs >= obs_dim || t.action >= act_dim {
            return Err(Error::config(
                "policy.residual",
                format!(
                    "term obs {} → action {} is outside the env's {obs_dim} → {act_dim}",
                    t.obs, t.action
                ),
            ));
        }
        if !(t.gain.is_finite() && t.bias.is_finite()) {
            return Err(Error::config(
                "policy.residual",
                "gain and bias must be finite",
            ));
        }
        if std::mem::replace(&mut seen[t.action], true) {
            return Err(Error::config(
                "policy.residual",
                format!("action {} has two terms", t.action),
            ));
        }
    }
    Ok(())
}

/// The terms in normalised space for the normaliser `norm` (`None`: the actor reads raw
/// observations, so w = gain and b = bias).
pub fn residual_affine(
    terms: &[ResidualTerm],
    norm: Option<&RunningNormalizer>,
) -> Vec<ResidualAffine> {
    terms
        .iter()
        .map(|t| {
            let (scale, shift) = match norm {
                Some(n) => (n.var[t.obs].max(0.0).sqrt() + n.eps, n.mean[t.obs]),
                None => (1.0, 0.0),
            };
            ResidualAffine {
                obs: t.obs,
                action: t.action,
                w: (t.gain * scale) as f32,
                b: (t.gain * shift + t.bias) as f32,
            }
        })
        .collect()
}

/// `x · W + b` for the terms: the offset added to the actor's output.
/// # Shapes: `x` [B, obs_dim] → [B, act_dim].
pub fn residual_offset(x: Tensor<2>, affine: &[ResidualAffine], act_dim: usize) -> Tensor<2> {
    let [_, d] = x.dims();
    let device = x.device();
    let mut w = vec![0.0f32; d * act_dim];
    let mut b = vec![0.0f32; act_dim];
    for t in affine {
        w[t.obs * act_dim + t.action] = t.w;
        b[t.action] = t.b;
    }
    let w = Tensor::<2>::from_data(TensorData::new(w, [d, act_dim]), &device);
    let b = Tensor::<2>::from_data(TensorData::new(b, [1, act_dim]), &device);
    x.matmul(w) + b
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::Device;

    #[test]
    fn the_affine_reproduces_the_raw_term_through_the_normaliser() {
        // A joint at 0.7 rad, normaliser μ = 0.2 rad, σ = 0.5 rad: action = 0.7/1.5 − 0.1.
        let mut n = RunningNormalizer::new(2);
        n.mean = vec![0.0, 0.2];
        n.var = vec![1.0, 0.25];
        let terms = [ResidualTerm {
            obs: 1,
            action: 0,
            gain: 1.0 / 1.5,
            bias: -0.1,
        }];
        let a = residual_affine(&terms, Some(&n));
        let raw = [3.0f32, 0.7];
        let x = n.normalize(&raw);
        let dev = Device::flex();
        let off = residual_offset(
            Tensor::<2>::from_data(TensorData::new(x, [1, 2]), &dev),
            &a,
            2,
        )
        .into_data()
        .try_to_vec::<f32>()
        .unwrap();
        let want = 0.7 / 1.5 - 0.1;
        assert!((off[0] as f64 - want).abs() < 1e-6, "{off:?} vs {want}");
        assert_eq!(off[1], 0.0, "an action without a term gets no offset");
    }

    #[test]
    fn bad_terms_name_the_key() {
        let t = |obs, action| ResidualTerm {
            obs,
            action,
            gain: 1.0,
            bias: 0.0,
        };
        for bad in [vec![t(5, 0)], vec![t(0, 3)], vec![t(0, 1), t(1, 1)]] {
            let e = validate_terms(&bad, 5, 3).unwrap_err().to_string();
            assert!(e.contains("policy.residual"), "{e}");
        }
        assert!(validate_terms(&[t(4, 2)], 5, 3).is_ok());
    }
}
