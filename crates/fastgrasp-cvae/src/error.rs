//! The crate's error type: every variant names the input (file, argument, config key) and the fix.

use std::path::{Path, PathBuf};

/// What can go wrong loading, training, sampling or evaluating the CVAE.
#[derive(Debug, thiserror::Error)]
pub enum CvaeError {
    /// A caller-supplied value is unusable (empty cloud, NaN, n = 0, ...).
    #[error("{what}: {msg}")]
    Input {
        /// The input's name (`cloud`, `n`, `--points`, ...).
        what: String,
        /// What is wrong and how to fix it.
        msg: String,
    },
    /// A file or directory could not be read / written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A dataset directory or shard is malformed.
    #[error("dataset {}: {msg}", path.display())]
    Dataset {
        /// The file or directory.
        path: PathBuf,
        /// What is wrong and how to fix it.
        msg: String,
    },
    /// A checkpoint directory is missing files or does not match this build.
    #[error("checkpoint {}: {msg}", path.display())]
    Checkpoint {
        /// The checkpoint directory or file.
        path: PathBuf,
        /// What is wrong and how to fix it.
        msg: String,
    },
    /// A configuration value is out of range.
    #[error("config `{key}`: {msg}")]
    Config {
        /// The TOML key (`model.latent_dim`, ...).
        key: String,
        /// What is wrong and how to fix it.
        msg: String,
    },
    /// Anything else (plotting, evaluation back ends).
    #[error("{0}")]
    Other(String),
}

/// A failure of the shared file plumbing (`fastgrasp_core::{write_atomic, DirWrite}`): its
/// I/O errors keep their path, anything else its message.
impl From<fastgrasp_core::Error> for CvaeError {
    fn from(e: fastgrasp_core::Error) -> Self {
        match e {
            fastgrasp_core::Error::Io { path, source } => CvaeError::io(&path, source),
            other => CvaeError::Other(other.to_string()),
        }
    }
}

impl CvaeError {
    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        CvaeError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// A bad caller input.
    pub fn input(what: impl Into<String>, msg: impl Into<String>) -> Self {
        CvaeError::Input {
            what: what.into(),
            msg: msg.into(),
        }
    }

    /// A malformed dataset file.
    pub fn dataset(path: &Path, msg: impl Into<String>) -> Self {
        CvaeError::Dataset {
            path: path.to_path_buf(),
            msg: msg.into(),
        }
    }

    /// A checkpoint problem.
    pub fn checkpoint(path: &Path, msg: impl Into<String>) -> Self {
        CvaeError::Checkpoint {
            path: path.to_path_buf(),
            msg: msg.into(),
        }
    }

    /// A config value out of range.
    pub fn config(key: impl Into<String>, msg: impl Into<String>) -> Self {
        CvaeError::Config {
            key: key.into(),
            msg: msg.into(),
        }
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, CvaeError>;
