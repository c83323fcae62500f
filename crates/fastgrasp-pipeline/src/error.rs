//! The crate's error type: every variant names the input (preset key, file, object, sampler,
//! checkpoint) and the fix.

use std::fmt::Display;
use std::path::PathBuf;

/// What can go wrong loading a preset, building the grasp pipeline, choosing an episode's
/// guidance, collecting the warm start's demonstrations or loading a policy.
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
    /// The env part of a preset (`[env]`) is invalid.
    #[error("env: {0}")]
    EnvConfig(#[source] fastgrasp_core::Error),
    /// The PPO part of a preset (`[ppo]`) is invalid.
    #[error("ppo: {0}")]
    PpoConfig(#[source] fastgrasp_core::Error),
    /// The warm start's behaviour-cloning fit (`[warm_start.bc]`) is invalid.
    #[error("warm_start: {0}")]
    BcConfig(#[source] fastgrasp_core::Error),
    /// The warm start's demonstrator parameters (`[warm_start.burgess]`,
    /// `[warm_start.reach_follower]`) are invalid; the message names the key below
    /// `warm_start.`.
    #[error("warm_start.{0}")]
    Demonstrator(String),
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
    /// A preset file is unusable (its `extends` chain, ...).
    #[error("{}: {msg}", path.display())]
    Preset {
        /// The preset file.
        path: PathBuf,
        /// What is wrong and how to fix it.
        msg: String,
    },
    /// A preset file is not valid TOML.
    #[error("{}: not valid TOML: {source}", path.display())]
    PresetToml {
        /// The preset file.
        path: PathBuf,
        /// The TOML parser's error (names the line).
        source: toml::de::Error,
    },
    /// Preset text has an unknown key or a value of the wrong type (the TOML parser's message
    /// names the key).
    #[error("{0}")]
    PresetSyntax(#[source] toml::de::Error),
    /// A preset file's `extends` base is unusable.
    #[error("{} extends `{base}`: {source}", path.display())]
    Extends {
        /// The extending preset.
        path: PathBuf,
        /// The base, as written after `extends`.
        base: String,
        /// What is wrong with the base.
        source: Box<PipelineError>,
    },
    /// A preset file's contents are invalid (the wrapped error names the key).
    #[error("{}: {source}", path.display())]
    PresetFile {
        /// The preset file.
        path: PathBuf,
        /// What is wrong with its contents.
        source: Box<PipelineError>,
    },
    /// A file could not be read.
    #[error("cannot read {what} {}: {source}", path.display())]
    Io {
        /// What the file is (`preset`, ...).
        what: &'static str,
        /// The path.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The default object library named by `objects.source` could not be built.
    #[error("objects.source = `{name}`: {source}")]
    ObjectLibrary {
        /// `train` or `primitives`.
        name: String,
        /// Why it failed.
        source: fastgrasp_core::Error,
    },
    /// The object set folder named by `objects.source` could not be loaded.
    #[error("objects.source = `{dir}`: {source}")]
    ObjectSet {
        /// The folder, as given.
        dir: String,
        /// Why it failed (names the file).
        source: fastgrasp_objects::ObjectError,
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
    /// A policy checkpoint cannot be loaded.
    #[error(
        "cannot load a policy from {}: {source} (train one with `fastgrasp train`)",
        path.display()
    )]
    PolicyLoad {
        /// The checkpoint or run folder.
        path: PathBuf,
        /// Why it failed.
        source: fastgrasp_core::Error,
    },
    /// A policy checkpoint does not fit the FastGrasp env.
    #[error("{}: {msg}", path.display())]
    Checkpoint {
        /// The checkpoint or run folder.
        path: PathBuf,
        /// What does not match and what is expected.
        msg: String,
    },
    /// A policy could not act (an observation of the wrong size or non-finite).
    #[error("policy action: {0}")]
    PolicyAct(#[source] fastgrasp_core::Error),
    /// A demonstration episode failed in the simulator (a reset that did not settle, ...).
    #[error("{what}: {source}")]
    Sim {
        /// What was running (`demonstration episode reset`).
        what: &'static str,
        /// Why it failed.
        source: fastgrasp_core::Error,
    },
    /// The warm start's worker threads could not be started.
    #[error("warm-start thread pool: {0}")]
    ThreadPool(#[source] rayon::ThreadPoolBuildError),
    /// A caller-supplied value is unusable.
    #[error("{what}: {msg}")]
    Input {
        /// Who refused it (`imitation_block_mse`, ...).
        what: String,
        /// What is wrong and what was expected.
        msg: String,
    },
    /// A command-line argument of an example is missing or invalid.
    #[error("{arg}: {msg}")]
    Arg {
        /// The argument (`EPISODES`, ...).
        arg: String,
        /// What is wrong and what is expected.
        msg: String,
    },
    /// A failure from outside the crate with its context (an example's model bank, ...).
    #[error("{0}")]
    Other(String),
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

    /// A bad caller input refused by `what`.
    pub fn input(what: impl Into<String>, msg: impl Into<String>) -> Self {
        PipelineError::Input {
            what: what.into(),
            msg: msg.into(),
        }
    }

    /// A missing or invalid command-line argument.
    pub fn arg(arg: impl Into<String>, msg: impl Display) -> Self {
        PipelineError::Arg {
            arg: arg.into(),
            msg: msg.to_string(),
        }
    }

    /// A failure from outside the crate (its message names the input).
    pub fn other(e: impl Display) -> Self {
        PipelineError::Other(e.to_string())
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, PipelineError>;
