//! FastGrasp training on top of the grasp pipeline (`fastgrasp-pipeline`, §IV-B/C): the
//! training presets (every variant of Tables I–II is a config), the training run (§IV-D,
//! §V-B), the behaviour-cloning and DAgger warm start, and a checkpoint as a controller of the
//! evaluation harness (`learned::{preset_of, learned_setup}`: its preset, guidance and
//! evaluation env).

pub mod budget;
pub mod error;
pub mod learned;
pub mod policy_controller;
pub mod preset;
pub mod train;
pub mod warm_start;

pub use error::{Result, TrainError};
pub use learned::{LearnedSetup, learned_setup, preset_of};
pub use policy_controller::{DeployedPolicy, PolicyFactory, deployed_controller};
pub use preset::{GuidanceSource, PipelineConfig, TrainPreset};
