//! Every CVAE setting (§IV-B) as documented structs with units and `Default`; the shipped
//! `configs/cvae.toml` equals `CvaeConfig::default()` (test-checked).

use crate::error::{CvaeError, Result};
pub use crate::refine::RefineConfig;
pub use fastgrasp_core::CloudKind;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// PointNet encoder of the object cloud (Qi et al. 2017): a shared per-point MLP, a max-pool
/// over points and one fully connected layer to the feature F.
///
/// Input normalisation: the cloud is resampled to `points` points (farthest-point sampling, or
/// cyclic repetition when it has fewer), centred on its centroid and divided by
/// `input_scale_m`; no rotation or size normalisation (object size is what the grasp depends on;
/// orientation about z is covered by training augmentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PointNetConfig {
    /// Points per cloud N the network sees.
    pub points: usize,
    /// Widths of the shared per-point layers (ReLU after each); the last is pooled.
    pub point_hidden: Vec<usize>,
    /// Size of the feature F after the fully connected layer (ReLU).
    pub feature_dim: usize,
    /// Coordinates are divided by this length before the network (m).
    pub input_scale_m: f64,
}

impl Default for PointNetConfig {
    fn default() -> Self {
        PointNetConfig {
            points: 1024,
            point_hidden: vec![64, 128],
            feature_dim: 128,
            input_scale_m: 0.1,
        }
    }
}

/// Encoder q_φ(z | g, F) and decoder p_θ(g | z, F) (eq. 1): MLPs with ReLU hidden layers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelConfig {
    pub pointnet: PointNetConfig,
    /// Latent size of z.
    pub latent_dim: usize,
    /// Hidden widths of the encoder MLP on [F, g] → (μ, log σ²).
    pub encoder_hidden: Vec<usize>,
    /// Hidden widths of the decoder MLP on [F, z] → g.
    pub decoder_hidden: Vec<usize>,
}

impl Default for ModelConfig {
    fn default() -> Self {
        ModelConfig {
            pointnet: PointNetConfig::default(),
            latent_dim: 8,
            encoder_hidden: vec![256, 256],
            decoder_hidden: vec![256, 256],
        }
    }
}

/// β of the KL term over training: linear warm-up from `beta_start` to `beta_max` during
/// `warmup_epochs`, then constant (Bowman et al. 2016 KL annealing).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BetaSchedule {
    pub beta_start: f64,
    pub beta_max: f64,
    /// Epochs of the linear ramp (0: `beta_max` from the start).
    pub warmup_epochs: usize,
}

impl Default for BetaSchedule {
    fn default() -> Self {
        BetaSchedule {
            beta_start: 0.0,
            beta_max: 0.3,
            warmup_epochs: 50,
        }
    }
}

impl BetaSchedule {
    /// β for 0-based `epoch`.
    pub fn beta(&self, epoch: usize) -> f64 {
        if self.warmup_epochs == 0 || epoch >= self.warmup_epochs {
            return self.beta_max;
        }
        let t = epoch as f64 / self.warmup_epochs as f64;
        self.beta_start + t * (self.beta_max - self.beta_start)
    }
}

/// Loss weights (eq. 1's reconstruction term split per part, see `loss.rs`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LossConfig {
    /// Weight of the position term (squared error of the normalised position, summed over xyz).
    pub w_pos: f64,
    /// Weight of the rotation term (squared 6-D L2 in un-normalised units, summed over 6).
    pub w_rot: f64,
    /// Weight of the joint term (squared error of the normalised joints, summed over 16).
    pub w_joint: f64,
    pub beta: BetaSchedule,
}

impl Default for LossConfig {
    fn default() -> Self {
        LossConfig {
            w_pos: 1.0,
            w_rot: 1.0,
            w_joint: 0.25,
            beta: BetaSchedule::default(),
        }
    }
}

/// Training-time augmentation of the cloud and the grasp (see `augment.rs`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AugmentConfig {
    /// Rotate cloud and grasps together by a uniform yaw about the vertical axis.
    pub random_yaw: bool,
    /// Standard deviation of the Gaussian point jitter (m), per coordinate.
    pub jitter_std_m: f64,
    pub cloud: CloudKind,
    /// Partial clouds: visibility grid cell (m); one visible point per cell and depth layer.
    pub partial_cell_m: f64,
    /// Partial clouds: camera elevation range above the horizontal (deg).
    pub partial_elevation_deg: [f64; 2],
    /// Partial clouds: points within this depth behind the nearest one in a cell are kept (m).
    pub partial_depth_tol_m: f64,
}

impl Default for AugmentConfig {
    fn default() -> Self {
        AugmentConfig {
            random_yaw: true,
            jitter_std_m: 0.001,
            cloud: CloudKind::Full,
            partial_cell_m: 0.004,
            partial_elevation_deg: [10.0, 60.0],
            partial_depth_tol_m: 0.003,
        }
    }
}

/// The optimisation loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Seed of the split, initialisation, batches and augmentation.
    pub seed: u64,
    /// Adam learning rate.
    pub learning_rate: f64,
    /// Learning rate at the last epoch, reached by cosine decay (same as `learning_rate`: constant).
    pub final_learning_rate: f64,
    /// Default number of epochs (`--epochs` overrides).
    pub epochs: usize,
    /// Objects per batch (one augmented cloud each, one PointNet pass each).
    pub objects_per_batch: usize,
    /// Grasps per object in a batch (drawn with replacement when an object has fewer).
    pub grasps_per_object: usize,
    /// Fraction of the dataset's objects held out for validation (split by object).
    pub val_fraction: f64,
    /// Global L2 gradient-norm clip (0: off).
    pub max_grad_norm: f64,
    /// Write a checkpoint every this many epochs (and always after the last).
    pub save_every: usize,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            seed: 0,
            learning_rate: 1e-3,
            final_learning_rate: 1e-4,
            epochs: 400,
            objects_per_batch: 16,
            grasps_per_object: 16,
            val_fraction: 0.2,
            max_grad_norm: 10.0,
            save_every: 10,
        }
    }
}

/// Inference-time settings of [`crate::CvaeSampler`] (see `standoff.rs`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SamplingConfig {
    /// Translate each decoded grasp along its palm normal to the dataset's median standoff.
    pub standoff_correction: bool,
    /// Radius of the tube around the palm-normal line that finds the surface (m).
    pub standoff_radius_m: f64,
    /// Added to the dataset's median standoff (m; > 0 backs the hand off further).
    pub standoff_offset_m: f64,
}

impl Default for SamplingConfig {
    fn default() -> Self {
        SamplingConfig {
            standoff_correction: true,
            standoff_radius_m: 0.015,
            standoff_offset_m: 0.0,
        }
    }
}

/// Everything: model, loss, augmentation, training, sampling and the test-time refinement.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CvaeConfig {
    pub model: ModelConfig,
    pub loss: LossConfig,
    pub augment: AugmentConfig,
    pub train: TrainConfig,
    pub sampling: SamplingConfig,
    /// Test-time refinement of samples against the object (`refine.rs`); not used in training.
    pub refine: RefineConfig,
}

impl CvaeConfig {
    /// Parse TOML text (missing keys take their defaults); validated.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let cfg: CvaeConfig = toml::from_str(text)
            .map_err(|e| CvaeError::config(origin, format!("not a valid CVAE config: {e}")))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Read a TOML file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| CvaeError::io(path, e))?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// TOML text of this config.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("config serialises")
    }

    /// Check ranges; the error names the key.
    pub fn validate(&self) -> Result<()> {
        let m = &self.model;
        let pos = |k: &str, v: usize| {
            if v == 0 {
                Err(CvaeError::config(k, "must be at least 1"))
            } else {
                Ok(())
            }
        };
        pos("model.pointnet.points", m.pointnet.points)?;
        pos("model.pointnet.feature_dim", m.pointnet.feature_dim)?;
        pos("model.latent_dim", m.latent_dim)?;
        if m.pointnet.point_hidden.is_empty() || m.pointnet.point_hidden.contains(&0) {
            return Err(CvaeError::config(
                "model.pointnet.point_hidden",
                "needs at least one layer, all widths >= 1",
            ));
        }
        for (k, v) in [
            ("model.encoder_hidden", &m.encoder_hidden),
            ("model.decoder_hidden", &m.decoder_hidden),
        ] {
            if v.contains(&0) {
                return Err(CvaeError::config(k, "widths must be >= 1"));
            }
        }
        if !(m.pointnet.input_scale_m.is_finite() && m.pointnet.input_scale_m > 0.0) {
            return Err(CvaeError::config(
                "model.pointnet.input_scale_m",
                "must be a positive length in m",
            ));
        }
        let t = &self.train;
        pos("train.objects_per_batch", t.objects_per_batch)?;
        pos("train.grasps_per_object", t.grasps_per_object)?;
        pos("train.save_every", t.save_every)?;
        if !(t.learning_rate > 0.0 && t.final_learning_rate > 0.0) {
            return Err(CvaeError::config(
                "train.learning_rate",
                "learning rates must be > 0",
            ));
        }
        if !(0.0..1.0).contains(&t.val_fraction) {
            return Err(CvaeError::config("train.val_fraction", "must be in [0, 1)"));
        }
        let l = &self.loss;
        for (k, v) in [
            ("loss.w_pos", l.w_pos),
            ("loss.w_rot", l.w_rot),
            ("loss.w_joint", l.w_joint),
            ("loss.beta.beta_max", l.beta.beta_max),
            ("loss.beta.beta_start", l.beta.beta_start),
            ("augment.jitter_std_m", self.augment.jitter_std_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(CvaeError::config(k, "must be a finite number >= 0"));
            }
        }
        let r = self.sampling.standoff_radius_m;
        if r.is_nan() || r <= 0.0 {
            return Err(CvaeError::config(
                "sampling.standoff_radius_m",
                "must be > 0 m",
            ));
        }
        if self.augment.partial_cell_m.is_nan() || self.augment.partial_cell_m <= 0.0 {
            return Err(CvaeError::config("augment.partial_cell_m", "must be > 0 m"));
        }
        self.refine.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_config_equals_default() {
        let text = include_str!("../../../configs/cvae.toml");
        let cfg = CvaeConfig::from_toml_str(text, "configs/cvae.toml").unwrap();
        assert_eq!(cfg, CvaeConfig::default());
    }

    #[test]
    fn beta_ramps_linearly_then_holds() {
        let b = BetaSchedule {
            beta_start: 0.0,
            beta_max: 1.0,
            warmup_epochs: 4,
        };
        assert_eq!(b.beta(0), 0.0);
        assert_eq!(b.beta(2), 0.5);
        assert_eq!(b.beta(4), 1.0);
        assert_eq!(b.beta(100), 1.0);
    }

    #[test]
    fn bad_values_name_their_key() {
        let e = CvaeConfig::from_toml_str("[model]\nlatent_dim = 0\n", "x").unwrap_err();
        assert!(e.to_string().contains("model.latent_dim"), "{e}");
        let e = CvaeConfig::from_toml_str("[model]\nlatnt = 3\n", "x").unwrap_err();
        assert!(e.to_string().contains("latnt"), "{e}");
    }
}
