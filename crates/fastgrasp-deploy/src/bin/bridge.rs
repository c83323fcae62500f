//! Placeholder: the ROS 2 simulator bridge is added below.
fn main() {}
