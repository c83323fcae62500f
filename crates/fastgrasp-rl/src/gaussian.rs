//! Diagonal Gaussian with a state-independent std: log-probabilities, entropy, KL, sampling.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// ½·ln(2π).
pub const HALF_LN_2PI: f64 = 0.918_938_533_204_672_8;

/// The policy's diagonal Gaussian for one update: log σ per action dimension and what the
/// per-state terms reuse (σ, 1/(2σ²)). # Shapes: all [A].
#[derive(Debug, Clone, PartialEq)]
pub struct DiagGaussian {
    pub log_std: Vec<f32>,
    pub sigma: Vec<f32>,
    inv_two_var: Vec<f32>,
}

impl DiagGaussian {
    pub fn new(log_std: Vec<f32>) -> Self {
        let sigma = log_std.iter().map(|l| l.exp()).collect();
        let inv_two_var = log_std
            .iter()
            .map(|l| 1.0 / (2.0 * (2.0 * l).exp()))
            .collect();
        DiagGaussian {
            log_std,
            sigma,
            inv_two_var,
        }
    }

    /// Log-density of `action` under N(mean, σ²), summed over action dimensions; writes the
    /// standardised residuals `z = (a − μ)/σ` (the backward pass reuses them).
    /// # Shapes: `mean`, `action`, `z` [A].
    pub fn log_prob(&self, mean: &[f32], action: &[f32], z: &mut [f32]) -> f32 {
        let half_ln_2pi = HALF_LN_2PI as f32;
        let mut logp = 0.0f32;
        for j in 0..self.log_std.len() {
            let zj = (action[j] - mean[j]) / self.sigma[j];
            z[j] = zj;
            logp += -0.5 * zj * zj - self.log_std[j] - half_ln_2pi;
        }
        logp
    }

    /// KL(old ‖ this) of one state, summed over action dimensions (rsl_rl's adaptive
    /// schedule averages it over the batch). # Shapes: all [A].
    pub fn kl_from(&self, old_mean: &[f32], old_log_std: &[f32], mean: &[f32]) -> f32 {
        let mut kl = 0.0f32;
        for j in 0..self.log_std.len() {
            let dm = old_mean[j] - mean[j];
            kl += self.log_std[j] - old_log_std[j]
                + ((2.0 * old_log_std[j]).exp() + dm * dm) * self.inv_two_var[j]
                - 0.5;
        }
        kl
    }

    /// Entropy (the same for every state): `Σ_j (log σ_j + ½ + ½ln 2π)`.
    pub fn entropy(&self) -> f64 {
        let half_ln_2pi = HALF_LN_2PI as f32;
        self.log_std
            .iter()
            .map(|&l| (l + 0.5 + half_ln_2pi) as f64)
            .sum()
    }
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

    #[test]
    fn log_prob_entropy_and_kl_match_closed_forms() {
        let g = DiagGaussian::new(vec![0.0, 2f32.ln()]);
        let mut z = [0.0f32; 2];
        let lp = g.log_prob(&[0.0, 1.0], &[1.0, 1.0], &mut z) as f64;
        // dim 0: N(1; 0, 1) → −½ − ½ln2π ; dim 1: N(1; 1, 2²) → −ln2 − ½ln2π.
        let want = -0.5 - HALF_LN_2PI - 2f64.ln() - HALF_LN_2PI;
        assert!((lp - want).abs() < 1e-5, "{lp} vs {want}");
        assert_eq!(z, [1.0, 0.0], "standardised residuals");
        let h = g.entropy();
        assert!((h - (2.0 * (0.5 + HALF_LN_2PI) + 2f64.ln())).abs() < 1e-5);
        let ls = g.log_std.clone();
        assert!(g.kl_from(&[0.0, 1.0], &ls, &[0.0, 1.0]).abs() < 1e-6);
        // KL(N(0,1) ‖ N(1,1)) = ½ on dim 0, 0 on dim 1.
        assert!((g.kl_from(&[0.0, 1.0], &ls, &[1.0, 1.0]) - 0.5).abs() < 1e-5);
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
