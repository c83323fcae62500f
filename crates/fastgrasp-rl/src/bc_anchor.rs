//! Behaviour-cloning regularisation of PPO (docs/decisions.md "BC-regularised PPO"): the
//! warm start's demonstrations stay with the run as an *anchor*, and every PPO minibatch adds
//! `λ_k · mean_d Σ_j (μ_θ(s_d)_j − a_d,j)² / (2σ_j²)` over a minibatch of anchor transitions
//! (s_d, a_d) to the loss — the Gaussian policy's negative log-likelihood of the demonstrated
//! action with σ held fixed (detached), so the term is on the scale of the surrogate's
//! log-probabilities whatever σ is — with `λ_k = bc_coef · bc_coef_decay^k` after k
//! actor-training iterations (Rajeswaran et al. 2018, DAPG; Nair et al. 2018).
//! `bc_coef = 0` is the paper's plain PPO.
//!
//! The anchor is written to the run folder (`bc_anchor.bin`) when the warm start ends, so a
//! resumed run regularises toward the same data. Format (little-endian): the 8 bytes
//! `FGDEMO1\n`, then u64 obs_dim, act_dim, N, then N·obs_dim f32 observations (raw, not
//! normalised), N·act_dim f32 actions and N f32 returns.

use crate::behaviour_cloning::Demonstrations;
use crate::normalizer::RunningNormalizer;
use burn::tensor::Tensor;
use fastgrasp_core::{Error, Result};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use std::io::Write;
use std::path::Path;

const MAGIC: &[u8; 8] = b"FGDEMO1\n";

/// File name of the anchor inside a run folder.
pub const ANCHOR_FILE: &str = "bc_anchor.bin";

/// The BC term of one minibatch: `mean over rows of Σ_j (μ_j − a_demo,j)² / (2σ_j²)`, σ =
/// exp(`log_std`) detached (the NLL of the demonstrated action without its σ terms), and the
/// plain MSE over rows and dims (action units², for the log).
/// # Shapes: `mean`, `demo_actions` [B, act_dim], `log_std` [act_dim] → ([1], [1]).
pub fn bc_regularizer_loss(
    mean: Tensor<2>,
    demo_actions: Tensor<2>,
    log_std: Tensor<1>,
) -> (Tensor<1>, Tensor<1>) {
    let sq = (mean - demo_actions).powf_scalar(2.0);
    let mse = sq.clone().detach().mean();
    let inv_two_var = (log_std.detach().mul_scalar(-2.0).exp().mul_scalar(0.5)).unsqueeze::<2>();
    ((sq * inv_two_var).sum_dim(1).mean(), mse)
}

/// λ after `k` actor-training iterations: `coef · decay^k`.
pub fn bc_weight(coef: f64, decay: f64, k: usize) -> f64 {
    coef * decay.powi(k.min(i32::MAX as usize) as i32)
}

/// Anchor rows drawn for one PPO update: `batches` consecutive blocks of `rows` transitions,
/// observations normalised with the policy normaliser of the update. # Shapes: `obs`
/// (batches·rows·obs_dim), `actions` (batches·rows·act_dim).
#[derive(Debug, Clone)]
pub struct BcBatches {
    pub obs: Vec<f32>,
    pub actions: Vec<f32>,
    pub rows: usize,
    pub obs_dim: usize,
    pub act_dim: usize,
    /// λ of this update.
    pub weight: f64,
}

impl BcBatches {
    /// Draw `batches × rows` anchor transitions uniformly with replacement.
    pub fn draw(
        anchor: &Demonstrations,
        norm: Option<&RunningNormalizer>,
        batches: usize,
        rows: usize,
        weight: f64,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        let (d, a, n) = (anchor.obs_dim, anchor.act_dim, anchor.len());
        let mut obs = Vec::with_capacity(batches * rows * d);
        let mut actions = Vec::with_capacity(batches * rows * a);
        for _ in 0..batches * rows {
            let i = rng.random_range(0..n);
            obs.extend_from_slice(&anchor.obs[i * d..(i + 1) * d]);
            actions.extend_from_slice(&anchor.actions[i * a..(i + 1) * a]);
        }
        if let Some(nm) = norm {
            obs = nm.normalize(&obs);
        }
        BcBatches {
            obs,
            actions,
            rows,
            obs_dim: d,
            act_dim: a,
            weight,
        }
    }

    /// Block `k` as (observations, actions) slices.
    pub fn block(&self, k: usize) -> (&[f32], &[f32]) {
        let (r, d, a) = (self.rows, self.obs_dim, self.act_dim);
        (
            &self.obs[k * r * d..(k + 1) * r * d],
            &self.actions[k * r * a..(k + 1) * r * a],
        )
    }
}

/// Write `demos` to `path` atomically (a temporary file renamed over it).
pub fn save_anchor(demos: &Demonstrations, path: &Path) -> Result<()> {
    fastgrasp_core::write_atomic_with(path, |f| {
        f.write_all(MAGIC)?;
        for v in [demos.obs_dim, demos.act_dim, demos.len()] {
            f.write_all(&(v as u64).to_le_bytes())?;
        }
        for x in demos.obs.iter().chain(&demos.actions).chain(&demos.returns) {
            f.write_all(&x.to_le_bytes())?;
        }
        Ok(())
    })
}

/// Read an anchor written by [`save_anchor`]; a wrong header, a truncated file or
/// non-finite values are errors naming the file.
pub fn load_anchor(path: &Path) -> Result<Demonstrations> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let bad = |msg: String| Error::Input {
        path: path.into(),
        msg: format!("{msg}; delete it and rerun the warm start (start the run again)"),
    };
    if bytes.len() < 32 || &bytes[..8] != MAGIC {
        return Err(bad(
            "not a FastGrasp demonstration anchor (bad header)".into()
        ));
    }
    let u = |k: usize| u64::from_le_bytes(bytes[8 + 8 * k..16 + 8 * k].try_into().unwrap());
    let (d, a, n) = (u(0) as usize, u(1) as usize, u(2) as usize);
    let floats = n
        .checked_mul(d + a + 1)
        .ok_or_else(|| bad("sizes overflow".into()))?;
    if bytes.len() != 32 + 4 * floats {
        return Err(bad(format!(
            "{} bytes, expected {} for {n} transitions of {d}→{a} (truncated?)",
            bytes.len(),
            32 + 4 * floats
        )));
    }
    let vals: Vec<f32> = bytes[32..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    if vals.iter().any(|v| !v.is_finite()) {
        return Err(bad("holds non-finite values".into()));
    }
    let mut demos = Demonstrations::new(d, a);
    demos.obs = vals[..n * d].to_vec();
    demos.actions = vals[n * d..n * (d + a)].to_vec();
    demos.returns = vals[n * (d + a)..].to_vec();
    Ok(demos)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fastgrasp_core::{SeedStream, seeded_rng};

    fn demos() -> Demonstrations {
        let mut d = Demonstrations::new(2, 1);
        d.push_episode(&[0.0, 1.0, 2.0, 3.0], &[0.5, -0.5], &[1.0, 1.0], 0.9);
        d
    }

    #[test]
    fn anchor_round_trips_and_bad_files_name_themselves() {
        let dir = std::env::temp_dir().join(format!("fg-anchor-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(ANCHOR_FILE);
        let d = demos();
        save_anchor(&d, &p).unwrap();
        let back = load_anchor(&p).unwrap();
        assert_eq!(
            (back.obs, back.actions, back.returns),
            (d.obs, d.actions, d.returns)
        );
        let bytes = std::fs::read(&p).unwrap();
        std::fs::write(&p, &bytes[..bytes.len() - 3]).unwrap();
        let e = load_anchor(&p).unwrap_err().to_string();
        assert!(e.contains(ANCHOR_FILE) && e.contains("truncated"), "{e}");
        std::fs::write(&p, b"hello").unwrap();
        assert!(
            load_anchor(&p)
                .unwrap_err()
                .to_string()
                .contains("bad header")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Mean 0.1 off the demonstration in both of 2 dims, σ = 0.1: Σ_j 0.01/(2·0.01) = 1 per
    /// row; the MSE is 0.01 action units².
    #[test]
    fn nll_form_is_scaled_by_sigma() {
        use burn::tensor::{Device, TensorData};
        let dev = Device::flex();
        let m = Tensor::<2>::from_data(TensorData::new(vec![0.1f32; 4], [2, 2]), &dev);
        let a = Tensor::<2>::from_data(TensorData::new(vec![0.0f32; 4], [2, 2]), &dev);
        let ls = Tensor::<1>::from_data(TensorData::new(vec![0.1f32.ln(); 2], [2]), &dev);
        let (l, mse) = bc_regularizer_loss(m, a, ls);
        assert!((l.into_scalar::<f32>() - 1.0).abs() < 1e-5);
        assert!((mse.into_scalar::<f32>() - 0.01).abs() < 1e-7);
    }

    /// λ_k = 2·0.5^k: 2, 1, 0.25 at k = 0, 1, 3.
    #[test]
    fn weight_decays_geometrically() {
        assert_eq!(bc_weight(2.0, 0.5, 0), 2.0);
        assert_eq!(bc_weight(2.0, 0.5, 1), 1.0);
        assert_eq!(bc_weight(2.0, 0.5, 3), 0.25);
    }

    /// Drawn rows are anchor rows (obs and action of the same transition).
    #[test]
    fn draws_keep_transitions_together() {
        let d = demos();
        let mut rng = seeded_rng(0, SeedStream::Policy, 3);
        let b = BcBatches::draw(&d, None, 3, 4, 1.0, &mut rng);
        assert_eq!((b.obs.len(), b.actions.len()), (24, 12));
        for k in 0..3 {
            let (o, a) = b.block(k);
            for (row, act) in o.chunks(2).zip(a) {
                let expect = if row[0] == 0.0 { 0.5 } else { -0.5 };
                assert_eq!(*act, expect);
            }
        }
    }
}
