//! The crate's error type: every variant names the input (preset key, file, object set,
//! checkpoint) and the fix; the grasp pipeline's own errors pass through unchanged
//! ([`TrainError::Pipeline`]).

use std::fmt::Display;
use std::path::PathBuf;

use fastgrasp_pipeline::PipelineError;

/// What can go wrong loading a preset, starting a training run, collecting the warm start's
/// demonstrations or loading a policy.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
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
    /// The warm start's demonstrator could not start an episode or act.
    #[error("warm start demonstrator: {0}")]
    Control(#[from] fastgrasp_env::ControlError),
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
        source: Box<TrainError>,
    },
    /// A preset file's contents are invalid (the wrapped error names the key).
    #[error("{}: {source}", path.display())]
    PresetFile {
        /// The preset file.
        path: PathBuf,
        /// What is wrong with its contents.
        source: Box<TrainError>,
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
    /// The grasp pipeline of the preset failed (building it, or choosing an episode's
    /// guidance); its message as it is.
    #[error(transparent)]
    Pipeline(#[from] PipelineError),
}

impl TrainError {
    /// A value out of range: `key msg` (`msg` says what the value must be).
    pub fn config(key: impl Into<String>, msg: impl Into<String>) -> Self {
        TrainError::Config {
            key: key.into(),
            msg: msg.into(),
        }
    }

    /// A value not accepted: `key = value: msg`.
    pub fn value(key: impl Into<String>, value: impl Display, msg: impl Into<String>) -> Self {
        TrainError::Value {
            key: key.into(),
            value: value.to_string(),
            msg: msg.into(),
        }
    }

    /// A bad caller input refused by `what`.
    pub fn input(what: impl Into<String>, msg: impl Into<String>) -> Self {
        TrainError::Input {
            what: what.into(),
            msg: msg.into(),
        }
    }

    /// A missing or invalid command-line argument.
    pub fn arg(arg: impl Into<String>, msg: impl Display) -> Self {
        TrainError::Arg {
            arg: arg.into(),
            msg: msg.to_string(),
        }
    }

    /// A failure from outside the crate (its message names the input).
    pub fn other(e: impl Display) -> Self {
        TrainError::Other(e.to_string())
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, TrainError>;
