//! PointNet feature encoder (Qi et al. 2017; paper §IV-B "point cloud feature F encoded by
//! PointNet"): a shared per-point MLP, a max-pool over the points, one fully connected layer.

use crate::config::PointNetConfig;
use crate::mlp::{Mlp, linear};
use burn::module::Module;
use burn::nn::Linear;
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};
use rand_chacha::ChaCha8Rng;

/// The point-cloud encoder.
#[derive(Module, Debug)]
pub struct PointNet {
    /// Shared per-point layers 3 → point_hidden… (ReLU after each).
    pub point_mlp: Mlp,
    /// Pooled width → feature_dim (ReLU).
    pub head: Linear,
}

impl PointNet {
    /// A seeded PointNet of `cfg`'s sizes.
    pub fn new(cfg: &PointNetConfig, rng: &mut ChaCha8Rng, device: &Device) -> Self {
        let (last, hidden) = cfg
            .point_hidden
            .split_last()
            .expect("validated: at least one layer");
        let point_mlp = Mlp::new(3, hidden, *last, true, rng, device);
        let head = linear(*last, cfg.feature_dim, rng, device);
        PointNet { point_mlp, head }
    }

    /// Feature F of centred, scaled clouds.
    ///
    /// # Shapes: `points` [B, N, 3] → [B, feature_dim].
    pub fn forward(&self, points: Tensor<3>) -> Tensor<2> {
        let h = self.point_mlp.forward(points); // [B, N, C]
        let [b, _, c] = h.dims();
        let pooled = h.max_dim(1).reshape([b, c]); // [B, C]
        relu(self.head.forward(pooled))
    }
}
