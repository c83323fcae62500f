//! The CVAE objective (eq. 1, §IV-B): the negative ELBO as a weighted reconstruction term plus
//! β·KL(q_φ(z | g, F) ‖ N(0, I)).
//!
//! Reconstruction, per grasp, summed over the part's components (then averaged over the batch):
//! - position: squared error of the normalised position (i.e. per-axis error / dataset std),
//! - rotation: squared 6-D L2 distance between the un-normalised first two rotation columns
//!   (Zhou et al. 2019; the decoder's raw 6-D output before Gram–Schmidt),
//! - joints: squared error of the normalised joints.
//!
//! KL: `−½ Σ_l (1 + log σ²_l − μ_l² − σ²_l)`, summed over the latent, averaged over the batch.

use crate::config::LossConfig;
use crate::grasp_vec::{GRASP_DIM, JOINTS, POS, ROT};
use burn::tensor::{Device, Tensor, TensorData};

/// The loss and its separately logged terms (scalars, shape [1]).
pub struct LossTerms {
    pub total: Tensor<1>,
    pub pos: Tensor<1>,
    pub rot: Tensor<1>,
    pub joint: Tensor<1>,
    pub kl: Tensor<1>,
}

/// The terms pulled to the host.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LossValues {
    pub total: f64,
    pub pos: f64,
    pub rot: f64,
    pub joint: f64,
    pub kl: f64,
}

impl LossValues {
    /// `self + w·other` (running means).
    pub fn add_scaled(&mut self, o: &LossValues, w: f64) {
        self.total += w * o.total;
        self.pos += w * o.pos;
        self.rot += w * o.rot;
        self.joint += w * o.joint;
        self.kl += w * o.kl;
    }
}

impl LossTerms {
    /// Pull the five scalars (one transfer each; called once per batch).
    pub fn values(&self) -> LossValues {
        let s = |t: &Tensor<1>| t.clone().into_scalar::<f32>() as f64;
        LossValues {
            total: s(&self.total),
            pos: s(&self.pos),
            rot: s(&self.rot),
            joint: s(&self.joint),
            kl: s(&self.kl),
        }
    }
}

/// The rotation std of the stats as a [1, 6] tensor (to un-normalise the 6-D part).
pub fn rot_std_tensor(std: &[f64], device: &Device) -> Tensor<2> {
    let v: Vec<f32> = std[ROT].iter().map(|&s| s as f32).collect();
    Tensor::from_data(TensorData::new(v, [1, 6]), device)
}

/// Eq. 1 as a loss to minimise.
///
/// # Shapes: `recon`, `target` [M, 25] normalised; `mu`, `logvar` [M, L]; `rot_std` [1, 6].
pub fn cvae_loss(
    recon: Tensor<2>,
    target: Tensor<2>,
    mu: Tensor<2>,
    logvar: Tensor<2>,
    rot_std: Tensor<2>,
    cfg: &LossConfig,
    beta: f64,
) -> LossTerms {
    let [m, _] = recon.dims();
    let diff = recon - target; // [M, 25]
    let part = |r: std::ops::Range<usize>| diff.clone().slice([0..m, r]);
    let pos = part(POS).square().sum_dim(1).mean();
    // Mean shift cancels in a difference: un-normalised 6-D error = normalised error · std.
    let rot = (part(ROT) * rot_std).square().sum_dim(1).mean();
    let joint = part(JOINTS).square().sum_dim(1).mean();
    let kl = (logvar.clone().exp() + mu.square() - logvar - 1.0)
        .sum_dim(1)
        .mean()
        .mul_scalar(0.5);
    debug_assert_eq!(JOINTS.end, GRASP_DIM);
    let total = pos.clone().mul_scalar(cfg.w_pos)
        + rot.clone().mul_scalar(cfg.w_rot)
        + joint.clone().mul_scalar(cfg.w_joint)
        + kl.clone().mul_scalar(beta);
    LossTerms {
        total,
        pos,
        rot,
        joint,
        kl,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loss_terms_match_hand_computation() {
        let dev = Device::flex();
        let t2 = |v: Vec<f32>, s: [usize; 2]| Tensor::<2>::from_data(TensorData::new(v, s), &dev);
        let mut r = vec![0.0f32; 25];
        r[0] = 1.0; // pos error 1 → 1
        r[3] = 2.0; // rot error 2 · std 0.5 → 1
        r[9] = 3.0; // joint error 3 → 9
        let recon = t2(r, [1, 25]);
        let target = t2(vec![0.0; 25], [1, 25]);
        let mu = t2(vec![1.0, 0.0], [1, 2]);
        let logvar = t2(vec![0.0, 0.0], [1, 2]);
        let std = vec![0.5; 25];
        let cfg = LossConfig {
            w_pos: 1.0,
            w_rot: 1.0,
            w_joint: 1.0,
            ..Default::default()
        };
        let l = cvae_loss(
            recon,
            target,
            mu,
            logvar,
            rot_std_tensor(&std, &dev),
            &cfg,
            2.0,
        )
        .values();
        assert!((l.pos - 1.0).abs() < 1e-6 && (l.rot - 1.0).abs() < 1e-6);
        assert!((l.joint - 9.0).abs() < 1e-6 && (l.kl - 0.5).abs() < 1e-6);
        assert!((l.total - (1.0 + 1.0 + 9.0 + 2.0 * 0.5)).abs() < 1e-5);
    }
}
