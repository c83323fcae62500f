//! Running observation normaliser (rsl_rl `EmpiricalNormalization`): per-feature mean and
//! variance over every observation seen, merged batch by batch (Chan et al.), in f64.

use serde::{Deserialize, Serialize};

/// Running statistics of `dim` features; normalises as `(x − mean) / (std + eps)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunningNormalizer {
    /// Per-feature mean.
    pub mean: Vec<f64>,
    /// Per-feature population variance.
    pub var: Vec<f64>,
    /// Number of samples folded in.
    pub count: u64,
    /// Added to the std before dividing (rsl_rl: 1e-2).
    pub eps: f64,
    /// Normalised values are clipped to ±clip (infinite: no clip; checkpoints written before
    /// the field existed load without a clip).
    #[serde(default = "no_clip", with = "clip_serde")]
    pub clip: f64,
    /// Features never clipped (sorted indices): the observations a residual action head passes
    /// through (`crate::residual`), whose affine map must reproduce the raw value whatever its
    /// distance from the mean. Empty in checkpoints written before the field existed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unclipped: Vec<usize>,
}

fn no_clip() -> f64 {
    f64::INFINITY
}

/// JSON has no infinity: an unclipped normaliser stores `null`.
mod clip_serde {
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_some(v)
        } else {
            s.serialize_none()
        }
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

impl RunningNormalizer {
    /// Identity statistics (mean 0, var 1) for `dim` features, no clip.
    pub fn new(dim: usize) -> Self {
        RunningNormalizer {
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
            count: 0,
            eps: 1e-2,
            clip: f64::INFINITY,
            unclipped: Vec::new(),
        }
    }

    /// The same with the features `idx` exempt from the clip.
    pub fn with_unclipped(mut self, idx: impl IntoIterator<Item = usize>) -> Self {
        self.unclipped = idx.into_iter().collect();
        self.unclipped.sort_unstable();
        self.unclipped.dedup();
        self
    }

    /// The same with normalised values clipped to ±`clip` (`clip <= 0`: no clip).
    pub fn with_clip(mut self, clip: f64) -> Self {
        self.clip = if clip > 0.0 { clip } else { f64::INFINITY };
        self
    }

    /// Check statistics read from a file against the `dim` features they normalise: mean and
    /// var of length `dim`, finite, var ≥ 0, eps finite > 0, clip > 0 (or none). The message
    /// names the field, the allowed range and what was found.
    pub fn validate(&self, dim: usize) -> fastgrasp_core::Result<()> {
        use fastgrasp_core::Error;
        for (k, v) in [("mean", &self.mean), ("var", &self.var)] {
            if v.len() != dim {
                return Err(Error::config(
                    k,
                    format!("has {} entries, the observation has {dim}", v.len()),
                ));
            }
            if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(Error::config(
                    format!("{k}[{i}]"),
                    format!("{x}: must be finite"),
                ));
            }
        }
        if let Some((i, x)) = self.var.iter().enumerate().find(|(_, x)| **x < 0.0) {
            return Err(Error::config(
                format!("var[{i}]"),
                format!("{x}: a variance must be >= 0"),
            ));
        }
        if !(self.eps.is_finite() && self.eps > 0.0) {
            return Err(Error::config(
                "eps",
                format!("{}: must be a finite number > 0 (rsl_rl: 0.01)", self.eps),
            ));
        }
        if self.clip.is_nan() || self.clip <= 0.0 {
            return Err(Error::config(
                "clip",
                format!("{}: must be > 0 (or null: no clip)", self.clip),
            ));
        }
        Ok(())
    }

    /// Feature count.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Fold in a batch. # Shapes: `batch` (B·dim), row-major.
    pub fn update(&mut self, batch: &[f32]) {
        let d = self.dim();
        if d == 0 || batch.is_empty() {
            return;
        }
        let b = batch.len() / d;
        let mut bmean = vec![0.0f64; d];
        for row in batch.chunks_exact(d) {
            for (m, &x) in bmean.iter_mut().zip(row) {
                *m += x as f64;
            }
        }
        bmean.iter_mut().for_each(|m| *m /= b as f64);
        let mut bvar = vec![0.0f64; d];
        for row in batch.chunks_exact(d) {
            for ((v, &x), m) in bvar.iter_mut().zip(row).zip(&bmean) {
                *v += (x as f64 - m).powi(2);
            }
        }
        bvar.iter_mut().for_each(|v| *v /= b as f64);
        if self.count == 0 {
            self.mean = bmean;
            self.var = bvar;
        } else {
            let (na, nb) = (self.count as f64, b as f64);
            let n = na + nb;
            for i in 0..d {
                let delta = bmean[i] - self.mean[i];
                self.mean[i] += delta * nb / n;
                self.var[i] = (self.var[i] * na + bvar[i] * nb + delta * delta * na * nb / n) / n;
            }
        }
        self.count += b as u64;
    }

    /// Normalise `x` (B·dim) into `out`.
    pub fn normalize_into(&self, x: &[f32], out: &mut [f32]) {
        let d = self.dim().min(self.var.len());
        if d == 0 {
            out.iter_mut().zip(x).for_each(|(o, &v)| *o = v);
            return;
        }
        // A clip that is not > 0 (only possible in a hand-edited struct: `with_clip` and
        // `validate` refuse it) means no clip rather than a panic in `f64::clamp`.
        let clip = if self.clip > 0.0 {
            self.clip
        } else {
            f64::INFINITY
        };
        for (row, orow) in x.chunks_exact(d).zip(out.chunks_exact_mut(d)) {
            for i in 0..d {
                let z = (row[i] as f64 - self.mean[i]) / (self.var[i].sqrt() + self.eps);
                orow[i] = z.clamp(-clip, clip) as f32;
            }
            for &i in self.unclipped.iter().filter(|&&i| i < d) {
                orow[i] = ((row[i] as f64 - self.mean[i]) / (self.var[i].sqrt() + self.eps)) as f32;
            }
        }
    }

    /// Normalised copy of `x` (B·dim).
    pub fn normalize(&self, x: &[f32]) -> Vec<f32> {
        let mut out = vec![0.0; x.len()];
        self.normalize_into(x, &mut out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A residual head's observation 3 σ... 40 σ from its mean keeps its value through the
    /// normaliser while the clip (±5) holds every other feature.
    #[test]
    fn unclipped_features_pass_any_distance_from_the_mean() {
        let mut n = RunningNormalizer::new(2).with_clip(5.0).with_unclipped([1]);
        n.mean = vec![0.0, -0.6];
        n.var = vec![0.01, 0.01];
        // (raw − μ) / (σ + ε) with σ = 0.1, ε = 0.01: feature 0 at 1.0 → 9.09 → clipped to 5;
        // feature 1 (a demonstrator's hand action, closing to +0.5) → 10.0, kept.
        let out = n.normalize(&[1.0, 0.5]);
        assert_eq!(out[0], 5.0);
        assert!((out[1] - 10.0).abs() < 1e-5, "{}", out[1]);
        let back = out[1] as f64 * (0.1 + 0.01) + -0.6;
        assert!((back - 0.5).abs() < 1e-6, "raw value recovered: {back}");
    }

    #[test]
    fn batched_statistics_equal_the_whole_sample_statistics() {
        // 2 features; feature 0 = 1..=10, feature 1 = 2·i² ; fed in uneven batches.
        let xs: Vec<f32> = (1..=10)
            .flat_map(|i| [i as f32, 2.0 * (i * i) as f32])
            .collect();
        let mut n = RunningNormalizer::new(2);
        n.update(&xs[..6]);
        n.update(&xs[6..8]);
        n.update(&xs[8..]);
        assert_eq!(n.count, 10);
        for f in 0..2 {
            let col: Vec<f64> = xs.iter().skip(f).step_by(2).map(|&x| x as f64).collect();
            let mean = col.iter().sum::<f64>() / 10.0;
            let var = col.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 10.0;
            assert!((n.mean[f] - mean).abs() < 1e-9, "mean of feature {f}");
            assert!(
                (n.var[f] - var).abs() < 1e-7 * var,
                "variance of feature {f}"
            );
        }
        // 1..=10: mean 5.5, population variance 8.25.
        assert!((n.mean[0] - 5.5).abs() < 1e-12 && (n.var[0] - 8.25).abs() < 1e-9);
        let z = n.normalize(&[5.5, n.mean[1] as f32]);
        assert!(z[0].abs() < 1e-6 && z[1].abs() < 1e-4);
        let one = n.normalize(&[5.5 + 8.25f64.sqrt() as f32 + 0.01, 0.0]);
        assert!(
            (one[0] - 1.0).abs() < 1e-5,
            "x = mean + std + eps maps to 1"
        );
    }

    #[test]
    fn bad_statistics_are_refused_and_never_panic() {
        let good = RunningNormalizer::new(3).with_clip(5.0);
        good.validate(3).unwrap();
        let e = good.validate(4).unwrap_err().to_string();
        assert!(e.contains("mean") && e.contains('4'), "{e}");
        let mut n = good.clone();
        n.clip = -1.0;
        assert!(n.validate(3).unwrap_err().to_string().contains("clip"));
        // normalize does not panic on it (clamp with min > max would).
        assert_eq!(n.normalize(&[0.0, 0.0, 0.0]).len(), 3);
        n.clip = f64::NAN;
        assert!(n.validate(3).unwrap_err().to_string().contains("clip"));
        let mut n = good.clone();
        n.var.pop();
        assert!(n.validate(3).unwrap_err().to_string().contains("var"));
        assert_eq!(n.normalize(&[1.0, 2.0]).len(), 2, "no index out of bounds");
        let mut n = good.clone();
        n.var[1] = -2.0;
        assert!(n.validate(3).unwrap_err().to_string().contains("var[1]"));
        let mut n = good;
        n.eps = 0.0;
        assert!(n.validate(3).unwrap_err().to_string().contains("eps"));
    }

    #[test]
    fn clip_bounds_a_rare_touch_bit() {
        // A bit that was 0 in 999 of 1000 samples: std ≈ 0.032, so a 1 normalises to
        // (1 − 0.001)/(0.032 + 0.01) ≈ 24; with clip 5 it is 5, and the 0s are untouched.
        let mut xs = vec![0f32; 1000];
        xs[0] = 1.0;
        let mut n = RunningNormalizer::new(1);
        n.update(&xs);
        let raw = n.normalize(&[1.0])[0];
        assert!(raw > 20.0, "unclipped {raw}");
        let c = n.clone().with_clip(5.0);
        assert_eq!(c.normalize(&[1.0])[0], 5.0);
        assert_eq!(c.normalize(&[0.0]), n.normalize(&[0.0]));
        // The clip survives a checkpoint round trip; an unclipped one stores null.
        let back: RunningNormalizer =
            serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
        assert_eq!(back.clip, 5.0);
        let j = serde_json::to_string(&n).unwrap();
        assert!(j.contains("\"clip\":null"));
        let back: RunningNormalizer = serde_json::from_str(&j).unwrap();
        assert!(back.clip.is_infinite());
    }
}
