//! FastGrasp grasp layer: LEAP hand keypoints by MuJoCo FK and grasp guidance selection (§IV-C:
//! executability and collision filters, GWC/GDC envelopment quality, FS force-closure baseline).

pub mod candidates;
pub mod filters;
pub mod force_closure;
pub mod grasp;
pub mod hand_kinematics;
pub mod point_cloud;
pub mod quality;
pub mod selection;
pub mod wrench_hull;

pub use candidates::{
    CandidateIoError, read_candidates, read_points, write_candidates, write_points,
};
pub use filters::{CollisionParams, ExecutabilityParams, FilterParams};
pub use force_closure::{ForceClosure, ForceClosureParams, FsScore};
pub use grasp::{
    Frame, FrameTransform, Grasp, GraspError, HAND_DOF, HAND_JOINT_NAMES, ObjectFrame, PalmFrame,
    RobotFrame, WorldFrame,
};
pub use hand_kinematics::{HandKeypoints, HandKinematics, KinematicsError};
pub use point_cloud::{CloudError, PointCloud};
pub use quality::{EnvelopmentScores, envelopment, envelopment_from_parts};
pub use selection::{
    CandidateResult, SelectError, Selection, SelectionMode, SelectionParams, Selector,
};
