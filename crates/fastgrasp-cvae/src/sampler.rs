//! Inference handle (§IV-B "during inference"): a trained CVAE on the CPU (`flex`) device with
//! its normalisation statistics and config. `sample` decodes n latent draws z ~ N(0, I) with the
//! cloud's PointNet feature into grasps in the cloud's frame; deterministic for a seed.

use crate::augment::normal;
use crate::checkpoint::{self, TrainState};
use crate::cloud::{CloudScratch, centroid, push_network_input, resample_into, validate_cloud};
use crate::config::CvaeConfig;
use crate::error::{CvaeError, Result};
use crate::grasp_vec::{GRASP_DIM, decode};
use crate::model::Cvae;
use crate::stats::GraspStats;
use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_grasp::{Frame, Grasp};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Stream index of the latent draws (`seeded_rng(seed, Misc, LATENT_STREAM)`).
pub const LATENT_STREAM: u64 = 0xC7AE;

#[derive(Default)]
struct Scratch {
    cloud: CloudScratch,
    points: Vec<[f64; 3]>,
    input: Vec<f32>,
    z: Vec<f32>,
    g: Vec<f64>,
}

/// A trained CVAE ready to sample grasp candidates.
pub struct CvaeSampler {
    model: Cvae,
    stats: GraspStats,
    config: CvaeConfig,
    state: Option<TrainState>,
    dir: Option<PathBuf>,
    device: Device,
    /// Palm centre in the palm frame (m), for the standoff correction.
    palm_center: Option<Vector3<f64>>,
    scratch: Mutex<Scratch>,
}

impl CvaeSampler {
    /// Load a checkpoint directory, or a run directory (its `checkpoints/latest`), onto the
    /// `flex` CPU device.
    pub fn load(dir: &Path) -> Result<CvaeSampler> {
        Self::load_on(dir, Device::flex())
    }

    /// [`load`](Self::load) onto `device`, a plain (non-autodiff) burn device the caller
    /// chose (the binary's `--device`).
    pub fn load_on(dir: &Path, device: Device) -> Result<CvaeSampler> {
        let ck = checkpoint::resolve(dir)?;
        let meta = checkpoint::load_meta(&ck)?;
        let mut model = Cvae::new(
            &meta.config.model,
            &mut seeded_rng(0, SeedStream::Misc, 0),
            &device,
        );
        checkpoint::load_model(&ck, &mut model)?;
        let mut s = Self::from_parts(model, meta.stats, meta.config, device);
        s.state = Some(meta.state);
        s.dir = Some(ck);
        Ok(s)
    }

    /// Wrap a model already on a plain (non-autodiff) device.
    pub fn from_parts(model: Cvae, stats: GraspStats, config: CvaeConfig, device: Device) -> Self {
        CvaeSampler {
            model: model.valid(),
            stats,
            config,
            state: None,
            dir: None,
            device,
            palm_center: crate::standoff::palm_center_in_palm(),
            scratch: Mutex::new(Scratch::default()),
        }
    }

    /// N, the points per cloud the model expects; `sample` resamples any cloud to it
    /// (farthest-point sampling from point 0, or cyclic repetition), deterministically.
    pub fn points_per_cloud(&self) -> usize {
        self.config.model.pointnet.points
    }

    /// The config the model was trained with.
    pub fn config(&self) -> &CvaeConfig {
        &self.config
    }

    /// The normalisation statistics of g.
    pub fn stats(&self) -> &GraspStats {
        &self.stats
    }

    /// The training state of a loaded checkpoint (split, history).
    pub fn train_state(&self) -> Option<&TrainState> {
        self.state.as_ref()
    }

    /// Switch the standoff correction (`sampling.standoff_correction`, `standoff.rs`) on or off.
    pub fn set_standoff_correction(&mut self, on: bool) {
        self.config.sampling.standoff_correction = on;
    }

    /// Set `sampling.standoff_offset_m` (m).
    pub fn set_standoff_offset(&mut self, offset_m: f64) {
        self.config.sampling.standoff_offset_m = offset_m;
    }

    /// Whether samples are standoff-corrected (switched on and the checkpoint has a standoff).
    pub fn standoff_correction(&self) -> bool {
        self.config.sampling.standoff_correction
            && self.stats.standoff_m.is_some()
            && self.palm_center.is_some()
    }

    /// The checkpoint directory it was loaded from.
    pub fn checkpoint_dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    /// `n` grasp candidates for `cloud`.
    ///
    /// `cloud`: (P, 3) points in any frame with z up (m), P ≥ 1, all finite. Returns `n` grasps
    /// in the same frame (palm pose + joints); the same `(cloud, n, seed)` gives the same
    /// grasps bit for bit.
    pub fn sample<F: Frame>(
        &self,
        cloud: &[[f64; 3]],
        n: usize,
        seed: u64,
    ) -> Result<Vec<Grasp<F>>> {
        let mut out = Vec::with_capacity(n);
        self.sample_into(cloud, n, seed, &mut out)?;
        Ok(out)
    }

    /// As [`Self::sample`], refilling `out`.
    pub fn sample_into<F: Frame>(
        &self,
        cloud: &[[f64; 3]],
        n: usize,
        seed: u64,
        out: &mut Vec<Grasp<F>>,
    ) -> Result<()> {
        validate_cloud(cloud, "cloud")?;
        if n == 0 {
            return Err(CvaeError::input(
                "n",
                "number of samples must be at least 1",
            ));
        }
        let mut guard = self.scratch.lock().unwrap_or_else(|p| p.into_inner());
        let s = &mut *guard;
        let np = self.points_per_cloud();
        resample_into(cloud, np, 0, &mut s.cloud, &mut s.points);
        let c = centroid(&s.points);
        s.input.clear();
        push_network_input(
            &s.points,
            &c,
            self.config.model.pointnet.input_scale_m,
            &mut s.input,
        );
        let l = self.config.model.latent_dim;
        let mut rng = seeded_rng(seed, SeedStream::Misc, LATENT_STREAM);
        s.z.clear();
        s.z.extend((0..n * l).map(|_| normal(&mut rng) as f32));
        let pts =
            Tensor::<3>::from_data(TensorData::new(s.input.clone(), [1, np, 3]), &self.device);
        let f = self.model.feature(pts); // [1, F]
        let fdim = f.dims()[1];
        let z = Tensor::<2>::from_data(TensorData::new(s.z.clone(), [n, l]), &self.device);
        let g = self.model.decode(f.expand([n, fdim]), z); // [n, 25]
        let data = g.into_data();
        let vals = data
            .as_slice::<f32>()
            .map_err(|e| CvaeError::Other(format!("decoder output: {e:?}")))?;
        let cv = Vector3::from(c);
        out.clear();
        for row in vals.chunks_exact(GRASP_DIM) {
            s.g.clear();
            s.g.extend(row.iter().map(|&v| v as f64));
            self.stats.denormalise(&mut s.g);
            out.push(decode(&s.g, &cv));
        }
        if let (true, Some(target), Some(pc)) = (
            self.standoff_correction(),
            self.stats.standoff_m,
            self.palm_center,
        ) {
            let r = self.config.sampling.standoff_radius_m;
            let target = target + self.config.sampling.standoff_offset_m;
            for g in out.iter_mut() {
                crate::standoff::correct(g, &pc, &s.points, r, target);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampler_is_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<CvaeSampler>();
    }
}
