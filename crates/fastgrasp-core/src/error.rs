//! The error type every FastGrasp crate returns: each variant names the input and the fix.

use std::path::PathBuf;

/// Errors with enough context for a person to fix the input.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration value is out of range or inconsistent.
    #[error("invalid config `{key}`: {msg}")]
    Config { key: String, msg: String },
    /// A file was unusable: it could not be parsed, or a value in it is invalid (`msg` says
    /// which and how to fix it; a failed read is [`Error::Io`]).
    #[error("{path}: {msg}")]
    Input { path: PathBuf, msg: String },
    /// An output file could not be written (`msg` says why).
    #[error("could not write {path}: {msg}")]
    Output { path: PathBuf, msg: String },
    /// A point cloud is unusable (empty, a non-finite point); `0` says which and where to look.
    #[error("{0}")]
    Cloud(String),
    /// A MuJoCo model failed to compile.
    #[error("MuJoCo model `{name}` failed to compile: {msg}")]
    Model { name: String, msg: String },
    /// A numeric input was NaN or infinite.
    #[error("non-finite value in {what}: {msg}")]
    NonFinite { what: String, msg: String },
    /// Any other failure, with its context.
    #[error("{0}")]
    Other(String),
    /// An I/O error with the path involved.
    #[error("I/O error on {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl Error {
    /// Shorthand for [`Error::Config`].
    pub fn config(key: impl Into<String>, msg: impl Into<String>) -> Self {
        Error::Config {
            key: key.into(),
            msg: msg.into(),
        }
    }
    /// Shorthand for [`Error::Input`].
    pub fn input(path: impl Into<PathBuf>, msg: impl Into<String>) -> Self {
        Error::Input {
            path: path.into(),
            msg: msg.into(),
        }
    }
    /// The message without the path for [`Error::Input`] and [`Error::Output`] (for a caller
    /// that names the file itself), else the whole message.
    pub fn detail(&self) -> String {
        match self {
            Error::Input { msg, .. } | Error::Output { msg, .. } => msg.clone(),
            other => other.to_string(),
        }
    }
    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result alias over [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
