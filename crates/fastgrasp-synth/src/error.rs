//! The synthesis error type: every variant names the input and how to fix it.

use std::path::PathBuf;

/// Errors of grasp synthesis, validation and the dataset writer.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// A configuration value is out of range or inconsistent.
    #[error("invalid synth config `{key}`: {msg}")]
    Config {
        /// The offending key (TOML path).
        key: String,
        /// What is wrong and how to fix it.
        msg: String,
    },
    /// An object cannot be synthesised for (empty mesh, NaN vertices, bad MJCF pieces).
    #[error("object `{id}`: {msg}")]
    Object {
        /// Object id.
        id: String,
        /// What is wrong and how to fix it.
        msg: String,
    },
    /// A MuJoCo model failed to compile.
    #[error("MuJoCo model for `{name}` failed to compile: {msg}")]
    Model {
        /// Which model.
        name: String,
        /// MuJoCo's message.
        msg: String,
    },
    /// A file could not be read, written or parsed.
    #[error("{path}: {msg}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong and how to fix it.
        msg: String,
    },
    /// The output folder holds finished work of a different run.
    #[error("{path}: {msg}")]
    Refused {
        /// The output folder.
        path: PathBuf,
        /// Why and what to do.
        msg: String,
    },
}

impl SynthError {
    /// Shorthand for [`SynthError::Config`].
    pub fn config(key: impl Into<String>, msg: impl Into<String>) -> Self {
        SynthError::Config {
            key: key.into(),
            msg: msg.into(),
        }
    }
    /// Shorthand for [`SynthError::Io`].
    pub fn io(path: impl Into<PathBuf>, msg: impl std::fmt::Display) -> Self {
        SynthError::Io {
            path: path.into(),
            msg: msg.to_string(),
        }
    }
    /// Shorthand for [`SynthError::Object`].
    pub fn object(id: impl Into<String>, msg: impl Into<String>) -> Self {
        SynthError::Object {
            id: id.into(),
            msg: msg.into(),
        }
    }
}

impl From<fastgrasp_core::Error> for SynthError {
    fn from(e: fastgrasp_core::Error) -> Self {
        match e {
            fastgrasp_core::Error::Config { key, msg } => SynthError::Config { key, msg },
            other => SynthError::Object {
                id: "?".into(),
                msg: other.to_string(),
            },
        }
    }
}
