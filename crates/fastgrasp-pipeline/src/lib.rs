//! FastGrasp's stages joined for training, evaluation and deployment: the episode point cloud
//! (full or partial) → K grasp candidates (the CVAE, §IV-B) → filters and selection (ES, FS,
//! GDC/GWC only or random, §IV-C) → the guidance g of the policy (§IV-D); the training presets
//! (every variant of Tables I–II is a config), the training run, and the learned-policy
//! controller of the evaluation harness.

pub mod cloud;
pub mod cvae_sampler;
pub mod error;
pub mod learned;
pub mod pipeline;
pub mod policy_controller;
pub mod preset;
pub mod refine;
pub mod sampler;
pub mod train;
pub mod warm_start;

pub use cloud::{CloudConfig, CloudKind};
pub use error::{PipelineError, Result};
pub use learned::{LearnedSetup, learned_setup, preset_of};
pub use pipeline::{GraspPipeline, PipelineStats};
pub use policy_controller::PolicyFactory;
pub use preset::{GuidanceSource, PipelineConfig, TrainPreset};
pub use sampler::{CandidateSampler, SampleRequest};
