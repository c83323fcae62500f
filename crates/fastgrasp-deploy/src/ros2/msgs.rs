//! ROS 2 message types as serde structs in `.msg` field order (CDR encodes fields in order):
//! `std_msgs/Header`, `geometry_msgs/Twist` and `Pose2D`, `sensor_msgs/JointState`,
//! `PointCloud2`, `std_msgs/Bool`, and the project's `fastgrasp_msgs`:
//!
//! ```text
//! # fastgrasp_msgs/Tactile: the 9 binary touch sensors (paper §III), order:
//! # palm, index middle/distal, middle middle/distal, ring middle/distal, thumb proximal/distal
//! std_msgs/Header header
//! bool[9] contact
//!
//! # fastgrasp_msgs/ObjectEstimate: the tracked object as the policy observes it (§IV-D o_t)
//! std_msgs/Header header        # frame_id = wrist camera
//! geometry_msgs/Point position  # object centre in the wrist-camera frame (m)
//! float64 palm_distance         # object centre – palm centre (m)
//!
//! # fastgrasp_msgs/EpisodeStatus: the robot side's episode signal
//! uint64 id       # changes when a new episode starts
//! bool done
//! bool success
//! string reason   # success, drop, collision, diverged, time_limit; empty while running
//! ```

use serde::{Deserialize, Serialize};

use crate::error::{DeployError, Result};

fn cloud_err(msg: impl Into<String>) -> DeployError {
    DeployError::Message {
        ty: "PointCloud2",
        msg: msg.into(),
    }
}

/// builtin_interfaces/Time.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    /// From seconds (≥ 0).
    pub fn from_secs(t: f64) -> Self {
        let t = t.max(0.0);
        Time {
            sec: t.floor() as i32,
            nanosec: ((t - t.floor()) * 1e9) as u32,
        }
    }
}

/// std_msgs/Header.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}

/// geometry_msgs/Vector3 (also the layout of geometry_msgs/Point).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// geometry_msgs/Point.
pub type Point = Vector3;

/// geometry_msgs/Twist: base command and measured base velocity (linear.x = v_f m/s,
/// angular.z = v_y rad/s).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    pub linear: Vector3,
    pub angular: Vector3,
}

/// geometry_msgs/Pose2D: base odometry (x, y m; theta rad).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose2D {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

/// sensor_msgs/JointState.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    pub header: Header,
    pub name: Vec<String>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub effort: Vec<f64>,
}

/// sensor_msgs/PointField.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PointField {
    pub name: String,
    pub offset: u32,
    /// 7 = FLOAT32.
    pub datatype: u8,
    pub count: u32,
}

/// sensor_msgs/PointCloud2.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PointCloud2 {
    pub header: Header,
    pub height: u32,
    pub width: u32,
    pub fields: Vec<PointField>,
    pub is_bigendian: bool,
    pub point_step: u32,
    pub row_step: u32,
    pub data: Vec<u8>,
    pub is_dense: bool,
}

impl PointCloud2 {
    /// An unorganized x, y, z float32 cloud (little endian), 12 bytes per point.
    pub fn from_points(header: Header, pts: &[[f64; 3]]) -> Self {
        let field = |name: &str, offset| PointField {
            name: name.into(),
            offset,
            datatype: 7,
            count: 1,
        };
        let mut data = Vec::with_capacity(pts.len() * 12);
        for p in pts {
            for v in p {
                data.extend_from_slice(&(*v as f32).to_le_bytes());
            }
        }
        PointCloud2 {
            header,
            height: 1,
            width: pts.len() as u32,
            fields: vec![field("x", 0), field("y", 4), field("z", 8)],
            is_bigendian: false,
            point_step: 12,
            row_step: 12 * pts.len() as u32,
            data,
            is_dense: true,
        }
    }

    /// The x, y, z points of a float32 little-endian cloud; errors name what is unsupported.
    pub fn to_points(&self) -> Result<Vec<[f64; 3]>> {
        if self.is_bigendian {
            return Err(cloud_err("big-endian clouds are not supported"));
        }
        let off = |n: &str| {
            self.fields
                .iter()
                .find(|f| f.name == n && f.datatype == 7)
                .map(|f| f.offset as usize)
                .ok_or_else(|| cloud_err(format!("no float32 field `{n}`")))
        };
        let (ox, oy, oz) = (off("x")?, off("y")?, off("z")?);
        let step = self.point_step as usize;
        let n = (self.width * self.height) as usize;
        if step < 12 || self.data.len() < n * step {
            return Err(cloud_err(format!(
                "{} bytes for {n} points of {step} bytes",
                self.data.len()
            )));
        }
        let f = |i: usize| {
            f32::from_le_bytes([
                self.data[i],
                self.data[i + 1],
                self.data[i + 2],
                self.data[i + 3],
            ]) as f64
        };
        Ok((0..n)
            .map(|k| [f(k * step + ox), f(k * step + oy), f(k * step + oz)])
            .collect())
    }
}

/// std_msgs/Bool.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Bool {
    pub data: bool,
}

/// fastgrasp_msgs/Tactile (see the module doc).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Tactile {
    pub header: Header,
    pub contact: [bool; 9],
}

/// fastgrasp_msgs/ObjectEstimate (see the module doc).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ObjectEstimate {
    pub header: Header,
    pub position: Point,
    pub palm_distance: f64,
}

/// fastgrasp_msgs/EpisodeStatus (see the module doc).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeStatus {
    pub id: u64,
    pub done: bool,
    pub success: bool,
    pub reason: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cloud_round_trips_through_float32() {
        let pts = vec![[0.1, -0.2, 0.75], [2.0, 0.6, 0.7]];
        let c = PointCloud2::from_points(Header::default(), &pts);
        let back = c.to_points().unwrap();
        for (a, b) in pts.iter().zip(&back) {
            for k in 0..3 {
                assert!((a[k] - b[k]).abs() < 1e-6);
            }
        }
    }
}
