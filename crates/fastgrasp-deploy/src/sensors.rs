//! The robot's sensor streams as small traits, one concept each (paper §III Real-world Setup):
//! joint states, measured base velocity, the 9 tactile bits, the wrist depth point cloud, the
//! tracked object, base odometry, the episode signal and the e-stop input. Every sample carries
//! the time (s, the loop's [`crate::Clock`]) it arrived, which the watchdog checks.

use fastgrasp_core::HAND_DOF;
/// A sample and the time it arrived (s, on the loop's clock).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stamped<T> {
    pub t: f64,
    pub value: T,
}

/// Arm and hand joint positions.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointPositions {
    /// Arm joints j1 j2 j3 j5 j6 (rad).
    pub arm: [f64; 5],
    /// Hand joints, LEAP order (rad).
    pub hand: [f64; HAND_DOF],
}

/// The tracked object, as the policy sees it (paper §IV-D Observation o_t).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObjectEstimate {
    /// Object centre in the wrist-camera frame (m).
    pub in_camera: [f64; 3],
    /// Distance object centre – palm centre (m).
    pub palm_distance: f64,
}

/// State of the current episode as the robot side reports it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EpisodeStatus {
    /// Episode number (changes when a new episode starts).
    pub id: u64,
    /// The episode has ended.
    pub done: bool,
    /// It ended in a success (held 2 s, paper §V-A).
    pub success: bool,
    /// Why it ended (`success`, `drop`, `collision`, `time_limit`, ...), empty while running.
    pub reason: String,
}

/// Joint state stream (sensor_msgs/JointState over ROS 2).
pub trait JointStateSource {
    /// The newest joint positions.
    fn joint_positions(&mut self) -> Option<Stamped<JointPositions>>;
}

/// Measured base velocity stream: v_f (m/s, along the heading), v_y (yaw rate, rad/s).
pub trait BaseVelocitySource {
    fn base_velocity(&mut self) -> Option<Stamped<[f64; 2]>>;
}

/// The 9 binary touch sensors: palm, index md/ds, middle md/ds, ring md/ds, thumb px/ds.
pub trait TactileSource {
    fn tactile(&mut self) -> Option<Stamped<[bool; 9]>>;
}

/// The wrist depth camera: a segmented object point cloud (N×3, m, world/odometry frame).
pub trait DepthCloudSource {
    /// Capture one cloud now. Errors name what is missing (object not in view, too few points).
    fn capture_cloud(&mut self) -> crate::Result<Vec<[f64; 3]>>;
}

/// The tracked object (wrist-camera frame).
pub trait ObjectSource {
    fn object(&mut self) -> Option<Stamped<ObjectEstimate>>;
}

/// Base pose in the odometry frame (the frame the guidance is expressed in): x, y (m), yaw (rad).
pub trait OdometrySource {
    fn base_pose(&mut self) -> Option<Stamped<[f64; 3]>>;
}

/// The episode signal.
pub trait EpisodeSource {
    fn episode(&mut self) -> Option<EpisodeStatus>;
}

/// The safety officer's e-stop input.
pub trait EStopSource {
    /// `true` while the e-stop is pressed.
    fn estop(&mut self) -> bool;
}

/// Every sensor stream of the robot plus its clock: what the loop reads.
pub trait Sensors:
    JointStateSource
    + BaseVelocitySource
    + TactileSource
    + DepthCloudSource
    + ObjectSource
    + OdometrySource
    + EpisodeSource
    + EStopSource
    + crate::clock::Clock
{
}

impl<T> Sensors for T where
    T: JointStateSource
        + BaseVelocitySource
        + TactileSource
        + DepthCloudSource
        + ObjectSource
        + OdometrySource
        + EpisodeSource
        + EStopSource
        + crate::clock::Clock
{
}
