//! 95 % intervals: Wilson score interval for success rates, percentile bootstrap over objects
//! for object-weighted means (S.R. and HO.D.), deterministic by seed.

use fastgrasp_core::{SeedStream, seeded_rng};
use rand::RngExt;

/// Two-sided 95 % standard normal quantile z_{0.975}.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Wilson score interval (no continuity correction) of `k` successes in `n` trials at normal
/// quantile `z`; `[0, 1]` when `n = 0`. Newcombe (1998), method 3.
pub fn wilson(k: u64, n: u64, z: f64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let n_f = n as f64;
    let p = k as f64 / n_f;
    let z2 = z * z;
    let denom = 1.0 + z2 / n_f;
    let centre = (p + z2 / (2.0 * n_f)) / denom;
    let half = z / denom * (p * (1.0 - p) / n_f + z2 / (4.0 * n_f * n_f)).sqrt();
    // Exact bounds at the ends (the formula gives 0 and 1 only up to rounding).
    let lo = if k == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k >= n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    [lo, hi]
}

/// Bootstrap parameters (resampling the objects with replacement).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BootstrapConfig {
    /// Number of bootstrap resamples.
    pub resamples: u32,
    /// Two-sided coverage (0.95 = the 2.5 % and 97.5 % percentiles).
    pub coverage: f64,
}

impl Default for BootstrapConfig {
    fn default() -> Self {
        BootstrapConfig {
            resamples: 2000,
            coverage: 0.95,
        }
    }
}

/// Percentile bootstrap interval of the mean of `values` (one value per object), resampling
/// objects with replacement from `seeded_rng(seed, Misc, stream)`. `None` for no values.
/// The same inputs give the same interval bit for bit.
pub fn bootstrap_mean(
    values: &[f64],
    cfg: &BootstrapConfig,
    seed: u64,
    stream: u64,
) -> Option<[f64; 2]> {
    if values.is_empty() {
        return None;
    }
    let n = values.len();
    let mut rng = seeded_rng(seed, SeedStream::Misc, stream);
    let b = cfg.resamples.max(1) as usize;
    let mut means = Vec::with_capacity(b);
    for _ in 0..b {
        let mut s = 0.0;
        for _ in 0..n {
            s += values[rng.random_range(0..n)];
        }
        means.push(s / n as f64);
    }
    means.sort_by(|a, b| a.total_cmp(b));
    let alpha = 0.5 * (1.0 - cfg.coverage);
    Some([
        quantile_sorted(&means, alpha),
        quantile_sorted(&means, 1.0 - alpha),
    ])
}

/// Linear-interpolated quantile `q ∈ [0, 1]` of sorted, non-empty `v`.
pub fn quantile_sorted(v: &[f64], q: f64) -> f64 {
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    v[lo] + (pos - lo as f64) * (v[hi] - v[lo])
}

/// Mean of a slice; `None` when empty.
pub fn mean(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        None
    } else {
        Some(v.iter().sum::<f64>() / v.len() as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Newcombe (1998) Table I, method 3 (Wilson score, no continuity correction).
    #[test]
    fn wilson_matches_newcombe_1998() {
        let cases = [
            (81, 263, [0.2553, 0.3662]),
            (15, 148, [0.0624, 0.1605]),
            (0, 20, [0.0, 0.1611]),
            (1, 29, [0.0061, 0.1718]),
        ];
        for (k, n, want) in cases {
            let got = wilson(k, n, Z95);
            for i in 0..2 {
                assert!(
                    (got[i] - want[i]).abs() < 5e-5,
                    "{k}/{n}: Wilson {got:?}, Newcombe {want:?}"
                );
            }
        }
        // 0/10: upper bound 0.2775 (the rule-of-three neighbourhood), 10/10 symmetric to it.
        assert!((wilson(0, 10, Z95)[1] - 0.277_532_8).abs() < 1e-6);
        assert!((wilson(10, 10, Z95)[0] - 0.722_467_2).abs() < 1e-6);
    }

    #[test]
    fn bootstrap_of_constant_values_is_that_constant_and_is_deterministic() {
        let v = [2.5; 7];
        assert_eq!(
            bootstrap_mean(&v, &BootstrapConfig::default(), 1, 0),
            Some([2.5, 2.5])
        );
        let w = [1.0, 2.0, 3.0, 4.0, 10.0];
        let a = bootstrap_mean(&w, &BootstrapConfig::default(), 3, 1).unwrap();
        let b = bootstrap_mean(&w, &BootstrapConfig::default(), 3, 1).unwrap();
        assert_eq!(a, b);
        // The interval brackets the sample mean 4.0 and lies within [min, max].
        assert!(
            a[0] < 4.0 && a[1] > 4.0 && a[0] >= 1.0 && a[1] <= 10.0,
            "{a:?}"
        );
    }

    proptest! {
        /// The Wilson interval lies in [0, 1] and contains the point estimate k/n.
        #[test]
        fn wilson_contains_the_estimate(n in 1u64..5000, f in 0.0f64..=1.0) {
            let k = ((n as f64) * f).round() as u64;
            let [lo, hi] = wilson(k, n, Z95);
            let p = k as f64 / n as f64;
            prop_assert!(0.0 <= lo && lo <= p + 1e-12 && p <= hi + 1e-12 && hi <= 1.0);
        }
    }
}
