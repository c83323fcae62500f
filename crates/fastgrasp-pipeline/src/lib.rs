//! FastGrasp's two stages joined for training, evaluation and deployment (§IV-B/C): the
//! episode point cloud (full or partial) → K grasp candidates (the CVAE, §IV-B) → filters and
//! selection (ES, FS, GDC/GWC only or random, §IV-C) → the guidance g of the policy (§IV-D).
//! The training presets, runs and the learned-policy controller are `fastgrasp-train`'s.

pub mod cloud;
pub mod cvae_sampler;
pub mod error;
pub mod pipeline;
pub mod refine;
pub mod sampler;

pub use cloud::{CloudConfig, CloudKind};
pub use error::{PipelineError, Result};
pub use pipeline::{GraspPipeline, PipelineStats};
pub use sampler::{CandidateSampler, SampleRequest};
