//! The conditional VAE of §IV-B (eq. 1; Sohn et al. 2015, as in FFHNet): PointNet feature F,
//! encoder q_φ(z | g, F) → (μ, log σ²), decoder p_θ(g | z, F) → g (normalised, 25 numbers:
//! position 3, 6-D rotation 6, joints 16; see `grasp_vec.rs` and `stats.rs`).
//!
//! burn 0.22 tensors carry their device instead of a `B: Backend` type parameter, so this module
//! is backend-generic through the [`Device`] it is built on (flex CPU by default, its autodiff
//! twin for training, wgpu/cuda behind the crate features).

use crate::config::ModelConfig;
use crate::grasp_vec::GRASP_DIM;
use crate::mlp::Mlp;
use crate::pointnet::PointNet;
use burn::module::Module;
use burn::tensor::{Device, Int, Tensor};
use rand_chacha::ChaCha8Rng;

/// log σ² is clamped to this range (numerical safety of `exp`).
pub const LOGVAR_RANGE: (f64, f64) = (-12.0, 6.0);

/// PointNet + encoder + decoder.
#[derive(Module, Debug)]
pub struct Cvae {
    pub pointnet: PointNet,
    /// [F, g] → [μ, log σ²].
    pub encoder: Mlp,
    /// [F, z] → g (normalised).
    pub decoder: Mlp,
    #[module(skip)]
    pub latent_dim: usize,
}

impl Cvae {
    /// A seeded model of `cfg`'s sizes on `device`.
    pub fn new(cfg: &ModelConfig, rng: &mut ChaCha8Rng, device: &Device) -> Self {
        let f = cfg.pointnet.feature_dim;
        let l = cfg.latent_dim;
        let pointnet = PointNet::new(&cfg.pointnet, rng, device);
        let encoder = Mlp::new(
            f + GRASP_DIM,
            &cfg.encoder_hidden,
            2 * l,
            false,
            rng,
            device,
        );
        let decoder = Mlp::new(f + l, &cfg.decoder_hidden, GRASP_DIM, false, rng, device);
        Cvae {
            pointnet,
            encoder,
            decoder,
            latent_dim: l,
        }
    }

    /// Feature F. # Shapes: `points` [B, N, 3] (centred, scaled) → [B, F].
    pub fn feature(&self, points: Tensor<3>) -> Tensor<2> {
        self.pointnet.forward(points)
    }

    /// q_φ(z | g, F): mean and log-variance.
    /// # Shapes: `feature` [M, F], `g` [M, 25] (normalised) → ([M, L], [M, L]).
    pub fn encode(&self, feature: Tensor<2>, g: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let h = self.encoder.forward(Tensor::cat(vec![feature, g], 1));
        let [m, _] = h.dims();
        let l = self.latent_dim;
        let mu = h.clone().slice([0..m, 0..l]);
        let logvar = h
            .slice([0..m, l..2 * l])
            .clamp(LOGVAR_RANGE.0, LOGVAR_RANGE.1);
        (mu, logvar)
    }

    /// p_θ(g | z, F): the decoded (normalised) grasp.
    /// # Shapes: `feature` [M, F], `z` [M, L] → [M, 25].
    pub fn decode(&self, feature: Tensor<2>, z: Tensor<2>) -> Tensor<2> {
        self.decoder.forward(Tensor::cat(vec![feature, z], 1))
    }

    /// Training pass with the reparameterisation z = μ + exp(½ log σ²)·ε.
    ///
    /// # Shapes
    /// `points` [O, N, 3] (one cloud per object in the batch), `object` [M] (row of each grasp's
    /// cloud), `g` [M, 25] normalised, `eps` [M, L] ~ N(0, I) → (reconstruction [M, 25], μ, log σ²).
    pub fn forward_train(
        &self,
        points: Tensor<3>,
        object: Tensor<1, Int>,
        g: Tensor<2>,
        eps: Tensor<2>,
    ) -> (Tensor<2>, Tensor<2>, Tensor<2>) {
        let f = self.feature(points).select(0, object); // [M, F]
        let (mu, logvar) = self.encode(f.clone(), g);
        let z = mu.clone() + logvar.clone().mul_scalar(0.5).exp() * eps;
        (self.decode(f, z), mu, logvar)
    }
}
