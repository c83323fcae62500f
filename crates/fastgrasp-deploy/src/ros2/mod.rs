//! ROS 2 transport (feature `ros2`): the robot I/O traits over DDS with ros2-client (pure Rust,
//! RustDDS; no ROS install), standard messages for the base, joints and cloud, small
//! documented `fastgrasp_msgs` for the tactile bits, the tracked object and the episode signal.

pub mod bridge;
pub mod msgs;
pub mod node;
pub mod robot;

pub use bridge::{BridgeOptions, BridgeReport, run_bridge};
pub use node::{loopback_node, topic};
pub use robot::Ros2Robot;
