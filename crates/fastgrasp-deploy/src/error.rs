//! The crate's error type: every variant names the input (config key, file, sensor stream,
//! topic, argument) and the fix.

use std::fmt::Display;
use std::path::PathBuf;

/// What can go wrong configuring, connecting and running the deployment loop.
#[derive(Debug, thiserror::Error)]
pub enum DeployError {
    /// A deployment config value is out of range (`loop.rate_hz = 0: must be a positive number`).
    #[error("{key} = {value}: {msg}")]
    Config {
        /// The TOML key (`low_pass.alpha`, ...).
        key: String,
        /// The value given.
        value: String,
        /// What is wrong and how to fix it.
        msg: String,
    },
    /// The deployment config text is not valid TOML or has an unknown key (the TOML
    /// parser's message names the key).
    #[error("deploy config: {0}")]
    ConfigSyntax(String),
    /// A deployment config file is unusable (the wrapped error says why).
    #[error("{}: {source}", path.display())]
    ConfigFile {
        /// The config file.
        path: PathBuf,
        /// What is wrong with its contents.
        source: Box<DeployError>,
    },
    /// A file could not be read.
    #[error("cannot read {what} {}: {source}", path.display())]
    Io {
        /// What the file is (`deploy config`, ...).
        what: &'static str,
        /// The path.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The env config file named by `sim.env_config` is unusable.
    #[error("sim.env_config {path}: {source}")]
    EnvConfig {
        /// The file, as given in the deploy config.
        path: String,
        /// Why it could not be used.
        source: fastgrasp_core::Error,
    },
    /// A MuJoCo model (the robot, the simulator's scene) failed to build.
    #[error("{what}: {source}")]
    Model {
        /// Which model (`robot model`, `simulator model`).
        what: &'static str,
        /// Why it failed.
        source: fastgrasp_core::Error,
    },
    /// The simulator standing in for the robot failed (a reset that did not settle, ...).
    #[error("{what}: {source}")]
    Sim {
        /// What the simulator was doing (`simulator reset`).
        what: &'static str,
        /// Why it failed.
        source: fastgrasp_core::Error,
    },
    /// The simulated wrist camera's settings are invalid.
    #[error("wrist camera config: {0}")]
    CameraConfig(#[source] fastgrasp_objects::ObjectError),
    /// The simulated wrist camera captured no usable cloud (the message says how to fix it).
    #[error("wrist camera: {0}")]
    Camera(#[source] fastgrasp_objects::CloudError),
    /// A sensor stream has no usable data (`wrist camera: no point cloud received ...`).
    #[error("{stream}: {msg}")]
    Sensor {
        /// The stream.
        stream: String,
        /// What is missing and where to look.
        msg: String,
    },
    /// A received ROS 2 message cannot be decoded (`PointCloud2: big-endian clouds are not
    /// supported`).
    #[error("{ty}: {msg}")]
    Message {
        /// The message type.
        ty: &'static str,
        /// What is unsupported or inconsistent.
        msg: String,
    },
    /// The ROS 2 transport failed: a DDS participant, node, topic, publisher or subscription
    /// could not be created (feature `ros2`).
    #[error("{what}: {msg}")]
    Ros2 {
        /// What was being created (`DDS participant on domain 0`, a topic, ...).
        what: String,
        /// The transport's error and, where known, the fix.
        msg: String,
    },
    /// A caller-supplied value is unusable (an observation or action of the wrong length).
    #[error("{what}: {msg}")]
    Input {
        /// Who refused it (`scripted baseline`, ...).
        what: String,
        /// What is wrong and what was expected.
        msg: String,
    },
    /// The controller failed during an episode (the error names it: `scripted`,
    /// `policy:<dir>`).
    #[error("{0}")]
    Controller(#[from] fastgrasp_env::ControlError),
    /// The guidance could not be computed from the episode's cloud.
    #[error("guidance ({name}): {msg}")]
    Guidance {
        /// The guidance's name (`heuristic`, `pipeline`, ...).
        name: String,
        /// Its error (names the input: empty cloud, non-finite point, ...).
        msg: String,
    },
    /// No episode started within `loop.start_timeout_s`.
    #[error("no episode started within loop.start_timeout_s = {timeout_s} s: {why}")]
    NoEpisode {
        /// The timeout (s).
        timeout_s: f64,
        /// The likely cause (no episode signal, the last cloud capture's error).
        why: String,
    },
    /// A command-line argument of `fastgrasp-bridge` is missing or invalid.
    #[error("{arg}: {msg}")]
    Arg {
        /// The argument (`--max-s`, `--episodes x`, ...).
        arg: String,
        /// What is wrong and what is expected.
        msg: String,
    },
    /// A failure from outside the crate with its context (a closure controller's policy, ...).
    #[error("{0}")]
    Other(String),
}

impl DeployError {
    /// A config value out of range: `key = value: msg`.
    pub fn config(key: impl Into<String>, value: impl Display, msg: impl Into<String>) -> Self {
        DeployError::Config {
            key: key.into(),
            value: value.to_string(),
            msg: msg.into(),
        }
    }

    /// A ROS 2 transport failure while creating `what`.
    pub fn ros2(what: impl Into<String>, msg: impl Into<String>) -> Self {
        DeployError::Ros2 {
            what: what.into(),
            msg: msg.into(),
        }
    }

    /// A bad caller input refused by `what`.
    pub fn input(what: impl Into<String>, msg: impl Into<String>) -> Self {
        DeployError::Input {
            what: what.into(),
            msg: msg.into(),
        }
    }

    /// A missing or invalid command-line argument.
    pub fn arg(arg: impl Into<String>, msg: impl Into<String>) -> Self {
        DeployError::Arg {
            arg: arg.into(),
            msg: msg.into(),
        }
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, DeployError>;
