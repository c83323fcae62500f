//! FastGrasp simulation layer over MuJoCo (mujoco-rs 7 / MuJoCo 3.17): robot/scene MJCF
//! assembly, the robot layout (ids), and low-level helpers. Task logic lives in fastgrasp-env.

pub mod joint4;
pub mod layout;
pub mod mj_log;
pub mod primitives;
pub mod robot_mjcf;
#[cfg(feature = "render")]
pub mod snapshot;

pub use joint4::{
    DEFAULT_ARM_HALF_RANGE, DEFAULT_ARM_HOME, Joint4Lock, Q4_LEGACY_TILTED, q4_link4_horizontal,
};
pub use layout::{Part, RobotLayout};
pub use mujoco_rs;
pub use robot_mjcf::{TableGeometry, robot_xml, robot_xml_with_q4, scene_xml, scene_xml_with_q4};
