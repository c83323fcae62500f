//! FastGrasp evaluation (paper §V-A Evaluation Metric, Table I): the [`Controller`] interface,
//! the harness (trials × held-out objects → S.R. and HO.D. with 95 % intervals), shards and
//! their bit-identical merge, Table I reports, and the Burgess et al. reactive QP baseline.

pub mod burgess;
pub mod controller;
pub mod dataset_guidance;
pub mod harness;
pub mod keyframes;
pub mod objects;
pub mod paired;
pub mod priors;
pub mod reach_coverage;
pub mod reach_follower;
pub mod report;
pub mod scripted;
pub mod shard;
pub mod shard_file;
pub mod simple;
pub mod stats;
pub mod table_runner;
pub mod tables;
pub mod trial;

pub use controller::{
    ControlError, Controller, ControllerFactory, EpisodeContext, StateView, require_state,
};
pub use fastgrasp_core::CloudKind;
pub use harness::{EvalSpec, ShardRun, load_run, merge_dirs, report_of, run_header, run_shard};
pub use paired::{PairedComparison, PairedCounts, compare_dirs, sign_test};
pub use report::{GroupResult, ObjectInfo, ObjectResult, Report};
pub use shard::ShardSpec;
pub use shard_file::{RunHeader, ShardFile};
pub use stats::{BootstrapConfig, wilson};
pub use trial::TrialRecord;
