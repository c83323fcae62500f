//! Diagonal Gaussian with a state-independent std: log-probabilities, entropy, KL, sampling.

use burn::tensor::Tensor;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// ½·ln(2π).
pub const HALF_LN_2PI: f64 = 0.918_938_533_204_672_8;

/// Log-density of `actions` under N(mean, exp(log_std)²), summed over action dimensions.
/// # Shapes: `mean`, `actions` [B, A]; `log_std` [A] → [B].
pub fn log_prob(mean: Tensor<2>, log_std: Tensor<1>, actions: Tensor<2>) -> Tensor<1> {
    let [b, a] = mean.dims();
    let ls = log_std.reshape([1, a]);
    let z = (actions - mean) / ls.clone().exp();
    let per_dim = z.square().mul_scalar(-0.5) - ls - HALF_LN_2PI;
    per_dim.sum_dim(1).reshape([b])
}

/// Entropy of the Gaussian (the same for every state). # Shapes: `log_std` [A] → [1].
pub fn entropy(log_std: Tensor<1>) -> Tensor<1> {
    (log_std + 0.5 + HALF_LN_2PI).sum()
}

/// Mean over the batch of KL(old ‖ new), summed over action dimensions (rsl_rl's adaptive
/// schedule). # Shapes: `old_mean`, `mean` [B, A]; `old_log_std`, `log_std` [A] → [1].
pub fn kl_mean(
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

/// Standard normal sample (Box–Muller; uses two uniforms per call).
pub fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Sample actions and their log-probabilities on the CPU.
/// # Shapes: `mean` [N·A], `log_std` [A] → (actions [N·A], log_probs [N]).
pub fn sample(mean: &[f32], log_std: &[f32], rng: &mut ChaCha8Rng) -> (Vec<f32>, Vec<f32>) {
    let a = log_std.len();
    let mut actions = vec![0.0f32; mean.len()];
    let mut logp = vec![0.0f32; mean.len() / a];
    for (i, (m, out)) in mean
        .chunks_exact(a)
        .zip(actions.chunks_exact_mut(a))
        .enumerate()
    {
        let mut lp = 0.0f64;
        for j in 0..a {
            let eps = standard_normal(rng);
            let std = (log_std[j] as f64).exp();
            out[j] = (m[j] as f64 + std * eps) as f32;
            lp += -0.5 * eps * eps - log_std[j] as f64 - HALF_LN_2PI;
        }
        logp[i] = lp as f32;
    }
    (actions, logp)
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::{Device, TensorData};

    #[test]
    fn log_prob_entropy_and_kl_match_closed_forms() {
        let dev = Device::flex();
        let mean = Tensor::<2>::from_data(TensorData::new(vec![0.0f32, 1.0], [1, 2]), &dev);
        let ls = Tensor::<1>::from_data(TensorData::new(vec![0.0f32, (2.0f32).ln()], [2]), &dev);
        let act = Tensor::<2>::from_data(TensorData::new(vec![1.0f32, 1.0], [1, 2]), &dev);
        let lp = log_prob(mean.clone(), ls.clone(), act).into_scalar::<f32>() as f64;
        // dim 0: N(1; 0, 1) → −½ − ½ln2π ; dim 1: N(1; 1, 2²) → −ln2 − ½ln2π.
        let want = -0.5 - HALF_LN_2PI - 2f64.ln() - HALF_LN_2PI;
        assert!((lp - want).abs() < 1e-5, "{lp} vs {want}");
        let h = entropy(ls.clone()).into_scalar::<f32>() as f64;
        assert!((h - (2.0 * (0.5 + HALF_LN_2PI) + 2f64.ln())).abs() < 1e-5);
        assert!(
            kl_mean(mean.clone(), ls.clone(), mean.clone(), ls.clone())
                .into_scalar::<f32>()
                .abs()
                < 1e-6
        );
        // KL(N(0,1) ‖ N(1,1)) = ½ on dim 0, 0 on dim 1.
        let shifted = Tensor::<2>::from_data(TensorData::new(vec![1.0f32, 1.0], [1, 2]), &dev);
        let kl = kl_mean(mean, ls.clone(), shifted, ls).into_scalar::<f32>();
        assert!((kl - 0.5).abs() < 1e-5);
    }

    #[test]
    fn samples_have_the_requested_moments() {
        let mut rng = fastgrasp_core::seeded_rng(1, fastgrasp_core::SeedStream::Misc, 0);
        let mean = vec![0.5f32; 20_000];
        let (a, lp) = sample(&mean, &[(0.3f32).ln()], &mut rng);
        let m = a.iter().map(|&x| x as f64).sum::<f64>() / a.len() as f64;
        let v = a.iter().map(|&x| (x as f64 - m).powi(2)).sum::<f64>() / a.len() as f64;
        assert!(
            (m - 0.5).abs() < 0.01 && (v.sqrt() - 0.3).abs() < 0.01,
            "mean {m}, std {}",
            v.sqrt()
        );
        let z = (a[0] as f64 - 0.5) / 0.3;
        assert!((lp[0] as f64 - (-0.5 * z * z - 0.3f64.ln() - HALF_LN_2PI)).abs() < 1e-4);
    }
}
