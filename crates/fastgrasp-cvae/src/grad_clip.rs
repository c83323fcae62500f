//! Global gradient-norm clipping of the CVAE's burn gradients (PyTorch `clip_grad_norm_`): one
//! L2 norm over every parameter's gradient, all scaled by `max_norm / (norm + 1e-6)` when that
//! is below 1. (The PPO update clips its flat gradients: `fastgrasp_rl::flat_mlp`.)

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::Tensor;

struct SquaredNorm<'a> {
    grads: &'a GradientsParams,
    total: Option<Tensor<1>>,
}

impl ModuleVisitor for SquaredNorm<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.get::<D>(param.id) {
            let s = g.square().sum();
            self.total = Some(match self.total.take() {
                Some(t) => t + s,
                None => s,
            });
        }
    }
}

struct Scale<'a> {
    grads: &'a mut GradientsParams,
    factor: f64,
}

impl ModuleVisitor for Scale<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.remove::<D>(param.id) {
            self.grads
                .register::<D>(param.id, g.mul_scalar(self.factor));
        }
    }
}

/// The global L2 norm of `grads` over `module`'s float parameters.
pub fn global_grad_norm<M: Module>(module: &M, grads: &GradientsParams) -> f64 {
    let mut v = SquaredNorm { grads, total: None };
    module.visit(&mut v);
    v.total
        .map(|t| (t.into_scalar::<f32>() as f64).sqrt())
        .unwrap_or(0.0)
}

/// Clip `grads` in place to a global norm of at most `max_norm`; returns the norm before
/// clipping. `max_norm ≤ 0` only measures.
pub fn clip_grad_norm<M: Module>(module: &M, grads: &mut GradientsParams, max_norm: f64) -> f64 {
    let norm = global_grad_norm(module, grads);
    let coef = max_norm / (norm + 1e-6);
    if max_norm > 0.0 && coef < 1.0 {
        module.visit(&mut Scale {
            grads,
            factor: coef,
        });
    }
    norm
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mlp::Mlp;
    use burn::tensor::{Device, TensorData};
    use fastgrasp_core::{SeedStream, seeded_rng};

    #[test]
    fn clipping_scales_the_global_norm_to_the_limit() {
        let dev = Device::flex().autodiff();
        let mlp = Mlp::new(
            3,
            &[4],
            2,
            false,
            &mut seeded_rng(1, SeedStream::Misc, 0),
            &dev,
        );
        let x = Tensor::<2>::from_data(
            TensorData::new(vec![1.0f32, 2.0, 3.0, -1.0, 0.5, 2.0], [2, 3]),
            &dev,
        );
        let loss = mlp.forward(x).square().sum().mul_scalar(100.0);
        let mut grads = GradientsParams::from_grads(loss.backward(), &mlp);
        let before = clip_grad_norm(&mlp, &mut grads, 0.5);
        assert!(
            before > 0.5,
            "the test loss has a large gradient ({before})"
        );
        let after = global_grad_norm(&mlp, &grads);
        assert!((after - 0.5).abs() < 1e-4, "clipped norm {after}");
        let unchanged = clip_grad_norm(&mlp, &mut grads, 10.0);
        assert!(
            (unchanged - after).abs() < 1e-6
                && (global_grad_norm(&mlp, &grads) - after).abs() < 1e-6
        );
    }
}
