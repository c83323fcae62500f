//! FastGrasp core: rotation conventions, poses, seeded RNG streams, the shared error type and the
//! plotting plumbing of the PNG pictures (`plot`).

pub mod atomic_file;
pub mod checkpoint_dir;
pub mod cloud_kind;
pub mod error;
pub mod npy_guard;
pub mod object_model;
pub mod plot;
pub mod rng;
pub mod rotation;
pub mod vec_env;

/// Number of LEAP hand joints (qpos order: if(mcp,rot,pip,dip), mf(..), rf(..), th(cmc,axl,mcp,ipl)):
/// the one source of the 16 for every crate (`fastgrasp_grasp::HAND_DOF` re-exports it).
pub const HAND_DOF: usize = 16;

pub use atomic_file::{write_atomic, write_atomic_with};
pub use checkpoint_dir::{DirWrite, resolve_checkpoint};
pub use cloud_kind::CloudKind;
pub use error::{Error, Result};
pub use object_model::{Difficulty, OBJECT_GEOM_ATTRS, ObjectModel, Split};
pub use rng::{SeedStream, seeded_rng};
pub use rotation::{euler_from_matrix, matrix_from_euler, matrix_from_rot6d, rot6d_from_matrix};
pub use vec_env::{DIVERGED, EpisodeInfo, StepOut, VecEnv};
