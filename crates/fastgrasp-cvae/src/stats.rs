//! Normalisation statistics of g (mean, std per component), computed on the training grasps and
//! stored with the checkpoint (`stats.json`); the network sees `(g − mean) / std`.
//!
//! Training rotates every grasp by a uniform yaw, so the statistics are those of the
//! yaw-symmetrised distribution: for each xy pair (position, first and second rotation column)
//! mean 0 and one shared std `sqrt(mean(x² + y²) / 2)`; z components and joints use their plain
//! mean and std. Every std is floored at `STD_FLOOR` so constant components do not blow up.

use crate::grasp_vec::GRASP_DIM;
use serde::{Deserialize, Serialize};

/// Smallest std used (units of the component: m or rad or 6-D units).
pub const STD_FLOOR: f64 = 1e-3;

/// Per-component mean and std of g.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspStats {
    pub mean: Vec<f64>,
    pub std: Vec<f64>,
    /// Number of grasps they were computed on.
    pub count: usize,
    /// Whether xy pairs were yaw-symmetrised.
    pub yaw_symmetric: bool,
    /// Median standoff of the training grasps on their clouds (m, `standoff.rs`).
    #[serde(default)]
    pub standoff_m: Option<f64>,
}

impl GraspStats {
    /// Statistics of `grasps` (centred g vectors); `yaw_symmetric` as documented above.
    pub fn compute(grasps: &[[f64; GRASP_DIM]], yaw_symmetric: bool) -> GraspStats {
        let n = grasps.len().max(1) as f64;
        let mut mean = vec![0.0; GRASP_DIM];
        let mut sq = [0.0; GRASP_DIM];
        for g in grasps {
            for k in 0..GRASP_DIM {
                mean[k] += g[k] / n;
                sq[k] += g[k] * g[k] / n;
            }
        }
        let mut std: Vec<f64> = (0..GRASP_DIM)
            .map(|k| (sq[k] - mean[k] * mean[k]).max(0.0).sqrt())
            .collect();
        if yaw_symmetric {
            for base in [0, 3, 6] {
                let s = ((sq[base] + sq[base + 1]) / 2.0).sqrt();
                mean[base] = 0.0;
                mean[base + 1] = 0.0;
                std[base] = s;
                std[base + 1] = s;
            }
        }
        for s in &mut std {
            *s = s.max(STD_FLOOR);
        }
        GraspStats {
            mean,
            std,
            count: grasps.len(),
            yaw_symmetric,
            standoff_m: None,
        }
    }

    /// `(g − mean) / std` as f32.
    pub fn normalise(&self, g: &[f64; GRASP_DIM]) -> [f32; GRASP_DIM] {
        std::array::from_fn(|k| ((g[k] - self.mean[k]) / self.std[k]) as f32)
    }

    /// `x · std + mean` in place.
    pub fn denormalise(&self, x: &mut [f64]) {
        for (k, v) in x.iter_mut().enumerate() {
            *v = *v * self.std[k] + self.mean[k];
        }
    }

    /// Check sizes and finiteness (a loaded stats.json).
    pub fn is_valid(&self) -> bool {
        self.mean.len() == GRASP_DIM
            && self.std.len() == GRASP_DIM
            && self.mean.iter().all(|v| v.is_finite())
            && self.std.iter().all(|v| v.is_finite() && *v > 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalise_denormalise_round_trip_and_symmetric_xy() {
        let gs: Vec<[f64; GRASP_DIM]> = (0..10)
            .map(|i| std::array::from_fn(|k| (i * (k + 1)) as f64 * 0.01 + 0.5))
            .collect();
        let s = GraspStats::compute(&gs, true);
        assert_eq!(s.mean[0], 0.0);
        assert_eq!(s.std[0], s.std[1]);
        assert!(s.std[2] > 0.0 && s.is_valid());
        let x = s.normalise(&gs[3]);
        let mut back: Vec<f64> = x.iter().map(|&v| v as f64).collect();
        s.denormalise(&mut back);
        for k in 0..GRASP_DIM {
            assert!((back[k] - gs[3][k]).abs() < 1e-5);
        }
    }
}
