//! How the evaluation makes its controllers: a [`ControllerFactory`] per method, shared by
//! the worker threads, makes one per-env [`Controller`] (the project's one controller trait,
//! `fastgrasp_env::controller`, re-exported here), deterministic given its episode seed.

pub use fastgrasp_env::controller::{
    ControlError, Controller, EpisodeContext, StateView, require_state,
};

/// Makes controllers; shared by every worker thread.
pub trait ControllerFactory: Sync {
    /// Short name for reports (`"burgess"`, `"zero"`, `"random"`, a checkpoint name).
    fn name(&self) -> String;
    /// Parameters that determine the controller's behaviour (recorded in shard headers, so
    /// shards of different settings never merge).
    fn params(&self) -> serde_json::Value;
    /// A fresh controller.
    fn make(&self) -> Box<dyn Controller>;
    /// The observation length a learned controller needs (None: any; scripted controllers
    /// read the state). Runs check it against the env config's before the first trial.
    fn obs_dim(&self) -> Option<usize> {
        None
    }
}
