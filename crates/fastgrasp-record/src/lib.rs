//! Recordings of one evaluation episode (issue 8 item 5): the trial is replayed exactly as the
//! evaluation harness scores it while every policy step's state is gathered into an
//! [`Episode`] — the robot's bodies, the object, the point cloud the grasp pipeline saw, its
//! candidates and the chosen guidance, the tactile bits and the reward terms — and, with the
//! cargo feature `rerun`, written as a rerun `.rrd` file ([`write_rrd`]).
//!
//! The gathering part builds and is tested without the feature, so the default test suite
//! exercises it; only the file writer needs the rerun SDK.

pub mod bodies;
pub mod candidates;
pub mod episode;
pub mod out_path;
pub mod replay;
pub mod tap;

#[cfg(feature = "rerun")]
pub mod inspect;
#[cfg(feature = "rerun")]
pub mod rrd;

pub use bodies::{BodyGroup, BodyInfo, GeomInfo, Pose, SceneBodies, Shape};
pub use candidates::{CANDIDATES, EpisodeCandidates, episode_candidates, episode_seed};
pub use episode::{Episode, Frame, TACTILE_NAMES};
pub use out_path::check_out;
pub use replay::record_trial;
pub use tap::{CapturedRequest, RequestTap};

#[cfg(feature = "rerun")]
pub use inspect::{RRD_MAGIC, RrdSummary, inspect_rrd};
#[cfg(feature = "rerun")]
pub use rrd::{RrdInfo, write_rrd};

/// Whether this build can write `.rrd` files (the `rerun` feature).
pub const RERUN_ENABLED: bool = cfg!(feature = "rerun");

/// The rerun SDK version the files are written with; the viewer must match
/// (`pip install rerun-sdk==0.36.3`).
pub const RERUN_VERSION: &str = "0.36.3";
