//! FastGrasp grasp synthesis (paper §V-A "Dataset": grasps synthesised "with a methodology
//! similar to BODex"): DexGraspNet/BODex-style energy optimisation of LEAP-hand grasps, MuJoCo
//! squeeze validation along six directions, a diversity filter, and the sharded, resumable
//! `fastgrasp-grasps/1` dataset (docs/synth.md).

pub mod close;
pub mod config;
pub mod dataset;
pub mod diversity;
pub mod energy;
pub mod error;
pub mod hand;
pub mod init;
pub mod optimize;
pub mod render;
pub mod resolve;
pub mod shard;
pub mod squeeze;
pub mod surface;
pub mod synth_object;
pub mod validation;

pub use config::SynthConfig;
pub use energy::{ENERGY_TERMS, EnergyTerms};
pub use error::SynthError;
pub use validation::{FailReason, ValidationParams, ValidationResult, Validator};
