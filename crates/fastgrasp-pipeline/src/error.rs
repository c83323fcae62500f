//! The crate's error type: every variant names the input (key, object, sampler, checkpoint)
//! and the fix.

use std::fmt::Display;
use std::path::PathBuf;

/// What can go wrong building the grasp pipeline or choosing an episode's guidance (the
/// episode cloud, the candidate sampler, the §IV-C filters and selection, the refinement).
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// A preset value is out of range or inconsistent
    /// (`pipeline.candidates must be ≥ 1 (paper: 150)`).
    #[error("{key} {msg}")]
    Config {
        /// The TOML key (`pipeline.select.refine.top_k`, ...).
        key: String,
        /// What the value must be.
        msg: String,
    },
    /// A preset key has a value it does not accept
    /// (``pipeline.selection = `best`: use es, fs, gdc, gwc or random``).
    #[error("{key} = {value}: {msg}")]
    Value {
        /// The TOML key.
        key: String,
        /// The value given, as written in the message (quoted).
        value: String,
        /// What is accepted instead.
        msg: String,
    },
    /// The refinement stages (`[pipeline.select.refine.stages]`) are invalid.
    #[error("pipeline.select.refine.stages: {0}")]
    RefineConfig(#[source] fastgrasp_cvae::CvaeError),
    /// The whole-body reach check is misconfigured or failed to build (its parameters, the
    /// filter for the preset's robot, the checker for an episode's object).
    #[error("{what}: {source}")]
    Reach {
        /// Where (`pipeline.select`, `pipeline.select.reach`, `reach filter`).
        what: &'static str,
        /// Why.
        source: fastgrasp_core::Error,
    },
    /// An object's mesh cannot give the pipeline a cloud.
    #[error("object `{id}`: {msg}")]
    Object {
        /// The object's id.
        id: String,
        /// What is wrong and how to fix it.
        msg: String,
    },
    /// An episode's point cloud is unusable (empty, non-finite point; the message says which
    /// and where to look).
    #[error("{0}")]
    Cloud(String),
    /// The partial cloud is empty: no object point faces the camera.
    #[error("no object point is visible from the camera at {eye:?}; check the camera pose")]
    NothingVisible {
        /// The camera position (world, m).
        eye: [f64; 3],
    },
    /// The CVAE checkpoint named by `pipeline.cvae` cannot be loaded.
    #[error(
        "pipeline.cvae = {}: cannot load the CVAE ({source}); train one with `fastgrasp cvae train` or use the shipped models/cvae-default",
        dir.display()
    )]
    CvaeLoad {
        /// The checkpoint folder.
        dir: PathBuf,
        /// Why it failed.
        source: fastgrasp_cvae::CvaeError,
    },
    /// A candidate sampler failed on an episode's cloud.
    #[error("{name}: {msg}")]
    Sampler {
        /// The sampler's name (`cvae:models/cvae-default`, ...).
        name: String,
        /// Its error.
        msg: String,
    },
    /// A candidate sampler returned no candidates.
    #[error("{sampler} returned no candidates")]
    NoCandidates {
        /// The sampler's name.
        sampler: String,
    },
    /// The grasp selector (its hand kinematics) could not be built.
    #[error("grasp selector: {0}")]
    Selector(#[source] fastgrasp_grasp::KinematicsError),
    /// The §IV-C selection failed on the candidates.
    #[error("{what}: {source}")]
    Selection {
        /// Which selection (`grasp selection`, `grasp selection (refined)`).
        what: &'static str,
        /// Why (bad cloud, invalid candidate, ...).
        source: fastgrasp_grasp::selection::SelectError,
    },
    /// The selection scored no candidate.
    #[error("no candidate could be scored")]
    Unscored,
    /// The refinement of an object's guidance could not be built.
    #[error("guidance refinement of `{object}`: {source}")]
    Refine {
        /// The object's id.
        object: String,
        /// Why.
        source: fastgrasp_cvae::CvaeError,
    },
    /// A shared cache or model was poisoned by a panic in another thread.
    #[error("{what}: {msg}")]
    Lock {
        /// Which lock (`selector lock`, `cvae lock`, ...).
        what: &'static str,
        /// The poison error.
        msg: String,
    },
}

impl PipelineError {
    /// A value out of range: `key msg` (`msg` says what the value must be).
    pub fn config(key: impl Into<String>, msg: impl Into<String>) -> Self {
        PipelineError::Config {
            key: key.into(),
            msg: msg.into(),
        }
    }

    /// A value not accepted: `key = value: msg`.
    pub fn value(key: impl Into<String>, value: impl Display, msg: impl Into<String>) -> Self {
        PipelineError::Value {
            key: key.into(),
            value: value.to_string(),
            msg: msg.into(),
        }
    }

    /// A poisoned lock.
    pub fn lock(what: &'static str, e: impl Display) -> Self {
        PipelineError::Lock {
            what,
            msg: e.to_string(),
        }
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, PipelineError>;

/// The pipeline behind [`fastgrasp_env::CloudGuidance`] (whose errors are
/// [`fastgrasp_core::Error`]s): an unusable cloud stays [`fastgrasp_core::Error::Cloud`], a
/// preset value [`fastgrasp_core::Error::Config`], anything else keeps its message.
impl From<PipelineError> for fastgrasp_core::Error {
    fn from(e: PipelineError) -> Self {
        match e {
            PipelineError::Cloud(msg) => fastgrasp_core::Error::Cloud(msg),
            PipelineError::Config { key, msg } => fastgrasp_core::Error::Config { key, msg },
            other => fastgrasp_core::Error::Other(other.to_string()),
        }
    }
}
