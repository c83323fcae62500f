//! The deployment configuration (TOML, `configs/deploy.toml`): loop rate, eq. 6 low-pass,
//! command limits, watchdog, tactile adaptation, ROS 2 topic names, simulator settings.
//!
//! Every field has a unit and a default; a test keeps `configs/deploy.toml` equal to
//! [`DeployConfig::default()`].

use serde::{Deserialize, Serialize};

use crate::error::{DeployError, Result};

/// The whole deployment configuration.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DeployConfig {
    #[serde(rename = "loop")]
    pub control: LoopConfig,
    pub low_pass: LowPassConfig,
    pub limits: LimitsConfig,
    pub watchdog: WatchdogConfig,
    pub tactile: TactileConfig,
    pub topics: TopicsConfig,
    pub sim: SimConfig,
}

/// The control loop (paper §III Real-world Setup: 15 Hz on the Jetson).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoopConfig {
    /// Control rate (Hz).
    pub rate_hz: f64,
    /// Episodes to run before the loop returns.
    pub episodes: u32,
    /// Unit vector (odometry frame) from the object towards the robot's driving line, given to
    /// the guidance (the table is on the robot's left: −y).
    pub toward_robot: [f64; 3],
    /// Give up when no episode starts within this time (s, loop clock).
    pub start_timeout_s: f64,
    /// Give up on an episode that has not ended after this long (s, loop clock).
    pub episode_timeout_s: f64,
    /// Table-top height in the odometry frame (m), for controllers that read the robot's
    /// state (the reach follower's table checks). Absent: the lowest point of each episode's
    /// object cloud (the object rests on the table; docs/deploy.md measures the error).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub table_top_m: Option<f64>,
}

impl Default for LoopConfig {
    fn default() -> Self {
        LoopConfig {
            rate_hz: 15.0,
            episodes: 1,
            toward_robot: [0.0, -1.0, 0.0],
            start_timeout_s: 30.0,
            episode_timeout_s: 20.0,
            table_top_m: None,
        }
    }
}

impl LoopConfig {
    /// Control period (s).
    pub fn period(&self) -> f64 {
        1.0 / self.rate_hz
    }
}

/// The first-order low-pass filter of paper §V-D eq. (6) on every base, arm and hand command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LowPassConfig {
    /// Off = the Table III "w/o LPF" ablation (α = 0).
    pub enabled: bool,
    /// Smoothing coefficient α of eq. (6) (paper: 0.3), in [0, 1).
    pub alpha: f64,
}

impl Default for LowPassConfig {
    fn default() -> Self {
        LowPassConfig {
            enabled: true,
            alpha: 0.3,
        }
    }
}

/// Command limits (paper §III Robot Setup). Joint position limits are the robot model's joint
/// ranges (the same numbers the policy's action mapping uses).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LimitsConfig {
    /// Forward velocity range v_f (m/s): forward only, 1.3 m/s.
    pub v_f: [f64; 2],
    /// Yaw rate range v_y (rad/s).
    pub v_y: [f64; 2],
    /// Time from standstill to the speed limit (s): the base acceleration limit is
    /// max|v|/t for both channels (0 → 1.3 m/s in 0.7 s).
    pub time_to_max_speed_s: f64,
    /// Max arm joint target rate (deg/s).
    pub arm_max_deg_s: f64,
    /// Max hand joint target rate (deg/s).
    pub hand_max_deg_s: f64,
}

impl Default for LimitsConfig {
    fn default() -> Self {
        LimitsConfig {
            v_f: [0.0, 1.3],
            v_y: [-1.0, 1.0],
            time_to_max_speed_s: 0.7,
            arm_max_deg_s: 100.0,
            hand_max_deg_s: 90.0,
        }
    }
}

/// The watchdog: a sensor stream older than `deadline_s` → the base is commanded zero velocity
/// at the next tick (within one period of the deadline), arm and hand hold their last targets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WatchdogConfig {
    /// Max age (s) of the oldest required stream (joints, base velocity, tactile, object,
    /// odometry). 0.1 s = 1.5 periods at 15 Hz, room for one late sample.
    pub deadline_s: f64,
}

impl Default for WatchdogConfig {
    fn default() -> Self {
        WatchdogConfig { deadline_s: 0.1 }
    }
}

/// Tactile adaptation (paper §V-D iv): when a finger's touch sensors fire, its flexion joint
/// targets are tightened to increase the contact area.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TactileConfig {
    /// Off = the Table III "w/o tactile adaptation" ablation.
    pub enabled: bool,
    /// Added to each flexion joint target of a touching finger (rad).
    pub tighten_rad: f64,
}

impl Default for TactileConfig {
    fn default() -> Self {
        TactileConfig {
            enabled: true,
            tighten_rad: 0.1,
        }
    }
}

/// ROS 2 topic names (feature `ros2`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TopicsConfig {
    /// DDS domain id (ROS_DOMAIN_ID).
    pub domain_id: u16,
    /// Base velocity command, geometry_msgs/Twist (linear.x = v_f, angular.z = v_y).
    pub base_cmd: String,
    /// Arm joint position command, sensor_msgs/JointState (position, 5).
    pub arm_cmd: String,
    /// Hand joint position command, sensor_msgs/JointState (position, 16).
    pub hand_cmd: String,
    /// Joint states, sensor_msgs/JointState (position: 5 arm then 16 hand).
    pub joint_states: String,
    /// Measured base velocity, geometry_msgs/Twist.
    pub base_velocity: String,
    /// Base odometry pose, geometry_msgs/Pose2D (x, y, theta).
    pub odometry: String,
    /// The 9 touch bits, fastgrasp_msgs/Tactile.
    pub tactile: String,
    /// The tracked object, fastgrasp_msgs/ObjectEstimate.
    pub object: String,
    /// Wrist depth cloud of the object, sensor_msgs/PointCloud2 (x, y, z float32).
    pub cloud: String,
    /// Episode signal, fastgrasp_msgs/EpisodeStatus.
    pub episode: String,
    /// E-stop, std_msgs/Bool (true = stop).
    pub estop: String,
}

impl Default for TopicsConfig {
    fn default() -> Self {
        TopicsConfig {
            domain_id: 0,
            base_cmd: "/cmd_vel".into(),
            arm_cmd: "/arm/joint_command".into(),
            hand_cmd: "/hand/joint_command".into(),
            joint_states: "/joint_states".into(),
            base_velocity: "/base/velocity".into(),
            odometry: "/base/pose2d".into(),
            tactile: "/hand/tactile".into(),
            object: "/perception/object".into(),
            cloud: "/wrist_camera/object_cloud".into(),
            episode: "/fastgrasp/episode".into(),
            estop: "/fastgrasp/estop".into(),
        }
    }
}

/// The simulator standing in for the robot (in process or behind the bridge).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Env config file (TOML, `configs/env.toml` format); empty = `EnvConfig::default()`.
    pub env_config: String,
    /// Object: index into the default primitives (`fastgrasp_sim::primitives`).
    pub object: usize,
    /// Seed of the env's reset/noise streams.
    pub seed: u64,
    /// The bridge keeps an ended episode's status up this long before the next reset (s).
    pub end_pause_s: f64,
    /// Start-of-episode cloud when the wrist camera cannot see the object: where the
    /// stand-in depth camera looks from (`"wrist_line"`: on the line from the object to the
    /// wrist camera, the line of sight the env's perception uses; `"robot_side"`: the
    /// robot side, `cloud_view_elevation_deg` up) ...
    pub cloud_view: CloudView,
    /// ... this far from the object (m) ...
    pub cloud_view_distance_m: f64,
    /// ... and, for `"robot_side"`, this far above the horizontal (deg), looking at it.
    pub cloud_view_elevation_deg: f64,
}

/// Where the simulator's stand-in depth camera looks from ([`SimConfig::cloud_view`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CloudView {
    /// On the line from the object to the wrist camera at the episode's start: the side of
    /// the object the env's perception (and so the policy's training) sees, close enough for
    /// the ray model's resolution (docs/deploy.md measures both).
    #[default]
    WristLine,
    /// The robot side (−y), `cloud_view_elevation_deg` above the horizontal.
    RobotSide,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            env_config: String::new(),
            object: 0,
            seed: 0,
            end_pause_s: 0.5,
            cloud_view: CloudView::WristLine,
            cloud_view_distance_m: 0.6,
            cloud_view_elevation_deg: 40.0,
        }
    }
}

impl DeployConfig {
    /// Parse and validate a TOML text; errors name the key and the fix.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let cfg: DeployConfig =
            toml::from_str(text).map_err(|e| DeployError::ConfigSyntax(e.message().to_string()))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Read a TOML file; errors name the file.
    pub fn from_toml_file(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| DeployError::Io {
            what: "deploy config",
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text).map_err(|e| DeployError::ConfigFile {
            path: path.to_path_buf(),
            source: Box::new(e),
        })
    }

    /// Check ranges; the message names the key.
    pub fn validate(&self) -> Result<()> {
        let pos = |k: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(DeployError::config(k, v, "must be a positive number"))
            }
        };
        pos("loop.rate_hz", self.control.rate_hz)?;
        pos("loop.start_timeout_s", self.control.start_timeout_s)?;
        pos("loop.episode_timeout_s", self.control.episode_timeout_s)?;
        pos("watchdog.deadline_s", self.watchdog.deadline_s)?;
        pos(
            "limits.time_to_max_speed_s",
            self.limits.time_to_max_speed_s,
        )?;
        pos("limits.arm_max_deg_s", self.limits.arm_max_deg_s)?;
        pos("limits.hand_max_deg_s", self.limits.hand_max_deg_s)?;
        if let Some(z) = self.control.table_top_m.filter(|z| !z.is_finite()) {
            return Err(DeployError::config(
                "loop.table_top_m",
                z,
                "must be a finite height (m, odometry frame), or absent to take the lowest point of the object cloud",
            ));
        }
        if self.control.episodes == 0 {
            return Err(DeployError::config(
                "loop.episodes",
                0,
                "run at least one episode",
            ));
        }
        let a = self.low_pass.alpha;
        if !(a.is_finite() && (0.0..1.0).contains(&a)) {
            return Err(DeployError::config(
                "low_pass.alpha",
                a,
                "must be in [0, 1) (paper: 0.3)",
            ));
        }
        for (k, r) in [
            ("limits.v_f", self.limits.v_f),
            ("limits.v_y", self.limits.v_y),
        ] {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] <= 0.0 && r[1] >= 0.0) {
                return Err(DeployError::config(
                    k,
                    format!("{r:?}"),
                    "must be [lo, hi] with lo ≤ 0 ≤ hi (zero must be allowed)",
                ));
            }
        }
        let t = self.tactile.tighten_rad;
        if !(t.is_finite() && (0.0..=0.5).contains(&t)) {
            return Err(DeployError::config(
                "tactile.tighten_rad",
                t,
                "must be in [0, 0.5] rad",
            ));
        }
        let n = self.control.toward_robot;
        let norm = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if !(norm.is_finite() && norm > 1e-9) {
            return Err(DeployError::config(
                "loop.toward_robot",
                format!("{n:?}"),
                "must be a non-zero direction",
            ));
        }
        if self.topics.domain_id > 232 {
            return Err(DeployError::config(
                "topics.domain_id",
                self.topics.domain_id,
                "DDS domain ids are 0..=232",
            ));
        }
        if self.sim.end_pause_s < 0.0 || !self.sim.end_pause_s.is_finite() {
            return Err(DeployError::config(
                "sim.end_pause_s",
                self.sim.end_pause_s,
                "must be ≥ 0 s",
            ));
        }
        Ok(())
    }

    /// The env configuration of the simulator (file or default).
    /// The loop must run at the control rate the controller was trained or tuned at
    /// (`env`'s 1 / policy_dt, 15 Hz by default; paper §III): a policy run at another rate
    /// sees other dynamics per step (its rate limits and low-pass filter are per step).
    pub fn check_rate(&self, env: &fastgrasp_env::EnvConfig) -> Result<()> {
        let hz = 1.0 / env.control.policy_dt();
        if (self.control.rate_hz - hz).abs() > 1e-6 * hz {
            return Err(DeployError::config(
                "loop.rate_hz",
                self.control.rate_hz,
                format!(
                    "the controller acts at {hz} Hz (its env's physics_hz / decimation): set loop.rate_hz = {hz}"
                ),
            ));
        }
        Ok(())
    }

    pub fn env_config(&self) -> Result<fastgrasp_env::EnvConfig> {
        if self.sim.env_config.is_empty() {
            Ok(fastgrasp_env::EnvConfig::default())
        } else {
            fastgrasp_env::EnvConfig::from_toml_file(std::path::Path::new(&self.sim.env_config))
                .map_err(|source| DeployError::EnvConfig {
                    path: self.sim.env_config.clone(),
                    source,
                })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_loop_rate_must_be_the_controllers_15_hz() {
        let env = fastgrasp_env::EnvConfig::default();
        let mut c = DeployConfig::default();
        c.check_rate(&env).unwrap();
        c.control.rate_hz = 30.0;
        let e = c.check_rate(&env).unwrap_err().to_string();
        assert!(e.contains("loop.rate_hz") && e.contains("15"), "{e}");
    }

    #[test]
    fn bad_values_name_the_key() {
        let e = DeployConfig::from_toml_str("[low_pass]\nalpha = 1.5\n").unwrap_err();
        assert!(e.to_string().contains("low_pass.alpha"), "{e}");
        let e = DeployConfig::from_toml_str("[watchdog]\ndeadline = 1.0\n").unwrap_err();
        assert!(e.to_string().contains("deadline"), "{e}");
        let e = DeployConfig::from_toml_str("[limits]\nv_f = [0.5, 1.3]\n").unwrap_err();
        assert!(e.to_string().contains("limits.v_f"), "{e}");
    }
}
