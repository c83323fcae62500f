//! FastGrasp grasp generator (paper §IV-B, eq. 1): a conditional VAE on PointNet features of the
//! object cloud, trained on the synthesized grasp dataset, sampling 150 candidates per cloud for
//! the guidance selection (§IV-C). burn 0.22 (`flex` CPU backend), burn-store checkpoints.
//!
//! ```no_run
//! # fn main() -> Result<(), fastgrasp_cvae::CvaeError> {
//! use fastgrasp_cvae::CvaeSampler;
//! use fastgrasp_grasp::ObjectFrame;
//! let sampler = CvaeSampler::load(std::path::Path::new("models/cvae-default"))?;
//! let cloud = vec![[0.0, 0.0, 0.05]; 1024];
//! let grasps = sampler.sample::<ObjectFrame>(&cloud, 150, 0)?;
//! # Ok(()) }
//! ```

pub mod augment;
pub mod batch;
pub mod checkpoint;
pub mod cloud;
pub mod config;
pub mod dataset;
pub mod diversity;
pub mod error;
pub mod eval;
pub mod eval_bins;
pub mod eval_reach;
pub mod fixture;
pub mod grad_clip;
pub mod grasp_vec;
pub mod loss;
pub mod mlp;
pub mod model;
pub mod plot;
pub mod pointnet;
pub mod refine;
pub mod sampler;
pub mod split;
pub mod standoff;
pub mod stats;
pub mod train;

pub use config::{
    AugmentConfig, BetaSchedule, CloudKind, CvaeConfig, LossConfig, ModelConfig, PointNetConfig,
    SamplingConfig, TrainConfig,
};
pub use dataset::{GraspDataset, ObjectGrasps};
pub use error::{CvaeError, Result};
pub use grasp_vec::GRASP_DIM;
pub use model::Cvae;
pub use refine::{RefineConfig, RefinedChoice, Refiner, keep_reachable, lowest_energy};
pub use sampler::CvaeSampler;
pub use split::ObjectSplit;
pub use stats::GraspStats;
pub use train::{TrainOptions, TrainSummary, train};
