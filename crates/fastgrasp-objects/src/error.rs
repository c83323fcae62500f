//! Errors of the object library: each names the input (file, object, key) and the fix.

use std::path::PathBuf;

use crate::mesh::MeshIssue;
use crate::partial_cloud::CloudError;

/// Everything that can go wrong building, importing, saving or observing objects.
#[derive(Debug, thiserror::Error)]
pub enum ObjectError {
    /// A configuration value is out of range.
    #[error("invalid config `{key}`: {msg}")]
    Config { key: String, msg: String },
    /// A mesh (procedural or imported) is unusable.
    #[error("{what}: {issue}")]
    Mesh { what: String, issue: MeshIssue },
    /// A mesh file is broken, truncated, empty or unsupported; `msg` says how to fix it.
    #[error("cannot import {path}: {msg}")]
    Import { path: PathBuf, msg: String },
    /// Mesh bytes that do not parse; the message says what is wrong and how to fix it (the
    /// file reader turns it into [`ObjectError::Import`] naming the file).
    #[error("{0}")]
    Parse(String),
    /// The convex decomposition failed; the message says how to get one.
    #[error("convex decomposition: {0}")]
    Decomposition(String),
    /// A file could not be read or written.
    #[error("I/O error on {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A saved object set is inconsistent.
    #[error("object set {path}: {msg}")]
    Set { path: PathBuf, msg: String },
    /// MuJoCo rejected a model this crate built.
    #[error("MuJoCo model `{name}` failed to compile: {msg}")]
    Model { name: String, msg: String },
    /// A point cloud came out empty or too small.
    #[error(transparent)]
    Cloud(#[from] CloudError),
    #[error("{0}")]
    Other(String),
}

impl ObjectError {
    /// Shorthand for [`ObjectError::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ObjectError::Io {
            path: path.into(),
            source,
        }
    }
    /// Shorthand for [`ObjectError::Import`].
    pub fn import(path: impl Into<PathBuf>, msg: impl Into<String>) -> Self {
        ObjectError::Import {
            path: path.into(),
            msg: msg.into(),
        }
    }
}

impl From<ObjectError> for fastgrasp_core::Error {
    fn from(e: ObjectError) -> Self {
        match e {
            ObjectError::Config { key, msg } => fastgrasp_core::Error::Config { key, msg },
            ObjectError::Import { path, msg } => fastgrasp_core::Error::Input { path, msg },
            ObjectError::Io { path, source } => fastgrasp_core::Error::Io { path, source },
            ObjectError::Model { name, msg } => fastgrasp_core::Error::Model { name, msg },
            other => fastgrasp_core::Error::Other(other.to_string()),
        }
    }
}
