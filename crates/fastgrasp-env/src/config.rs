//! The FastGrasp env configuration (TOML): control rates, robot limits, scene, episode,
//! success detection, tactile threshold. Rewards and randomization have their own structs.
//!
//! Every field has a unit and a default; `configs/env.toml` lists them all.

use serde::{Deserialize, Serialize};

use crate::curriculum::CurriculumConfig;
use crate::randomization::RandomizationConfig;
use crate::rewards::RewardConfig;

/// Documented range of `control.physics_hz` (Hz): beyond it an episode is millions of
/// MuJoCo steps (a hang, not a run).
pub const MIN_PHYSICS_HZ: f64 = 1.0;
/// Upper end of the `control.physics_hz` range (Hz).
pub const MAX_PHYSICS_HZ: f64 = 1000.0;
/// Largest `control.decimation` (physics steps per policy step).
pub const MAX_DECIMATION: u32 = 100;
/// Largest `control.substeps` (MuJoCo steps per physics step).
pub const MAX_SUBSTEPS: u32 = 100;
/// Largest `control.noslip_iterations` (each is a pass of MuJoCo's noslip solver over every
/// contact, per MuJoCo step).
pub const MAX_NOSLIP_ITERATIONS: u32 = 100;
/// Largest `episode.time_limit_s` (s).
pub const MAX_TIME_LIMIT_S: f64 = 600.0;

/// Control timing (paper §V-A Training and Experimental Setup: physics 60 Hz, policy every
/// 4 physics steps = 15 Hz). MuJoCo integrates each 60 Hz physics step in `substeps`
/// finer steps for contact stability (docs/decisions.md: substeps).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlConfig {
    /// Physics step rate (Hz).
    pub physics_hz: f64,
    /// Physics steps per policy step.
    pub decimation: u32,
    /// MuJoCo steps per physics step (the MJCF timestep must equal 1/(physics_hz·substeps)).
    pub substeps: u32,
    /// Iterations of MuJoCo's noslip solver after the main solver, every MuJoCo step (0 =
    /// off). MuJoCo's soft contacts let a held object creep out of the fingers (a closed
    /// hand around a 6 cm cylinder: 16–17 mm in the 1.75 s after settling without it,
    /// ≈ 3 mm with 10 iterations); docs/decisions.md "noslip".
    pub noslip_iterations: u32,
}

impl Default for ControlConfig {
    fn default() -> Self {
        ControlConfig {
            physics_hz: 60.0,
            decimation: 4,
            substeps: 8,
            noslip_iterations: 10,
        }
    }
}

impl ControlConfig {
    /// Policy period (s): 1/15 s by default.
    pub fn policy_dt(&self) -> f64 {
        self.decimation as f64 / self.physics_hz
    }
    /// MuJoCo timestep (s).
    pub fn mj_dt(&self) -> f64 {
        1.0 / (self.physics_hz * self.substeps as f64)
    }
}

/// The paper's evaluation speed (§V-A: the base drives past at up to 1.3 m/s and turns at up
/// to 1.0 rad/s): forward speed (m/s).
pub const PAPER_MAX_FORWARD_SPEED: f64 = 1.3;
/// The paper's evaluation yaw rate (rad/s), with [`PAPER_MAX_FORWARD_SPEED`].
pub const PAPER_MAX_YAW_RATE: f64 = 1.0;

/// Robot command limits (paper §III Robot Setup) and the action mapping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// Max forward speed |v_f| (m/s).
    pub max_forward_speed: f64,
    /// Max yaw rate |v_y| (rad/s).
    pub max_yaw_rate: f64,
    /// Time to go from standstill to max forward speed (s); sets the forward acceleration limit.
    pub time_to_max_speed: f64,
    /// Max arm joint target rate (deg/s).
    pub arm_max_deg_s: f64,
    /// Max hand joint target rate (deg/s).
    pub hand_max_deg_s: f64,
    /// Arm home posture (rad), joints j1, j2, j3, j5, j6 (docs/robot.md).
    pub arm_home: [f64; 5],
    /// How CR5 joint 4 is locked: `"link4_horizontal"` (default: q4 = −π/2 − (q2 + q3) at
    /// `arm_home`, so j5 pitches the palm toward the table) or `"legacy_tilted"` (q4 = −π/2, the
    /// lock of the policies trained before the reach fix). docs/robot.md "joint 4".
    pub joint4_lock: fastgrasp_sim::Joint4Lock,
    /// Arm action half-range around home (rad): target = home + a·half_range, clipped to limits.
    pub arm_action_half_range: [f64; 5],
    /// Allow reverse driving (negative v_f); the paper's base drives forward.
    pub allow_reverse: bool,
}

impl RobotConfig {
    /// These limits with the paper's evaluation speed ([`PAPER_MAX_FORWARD_SPEED`],
    /// [`PAPER_MAX_YAW_RATE`]), whatever a training curriculum ran at.
    pub fn at_paper_speed(mut self) -> Self {
        self.max_forward_speed = PAPER_MAX_FORWARD_SPEED;
        self.max_yaw_rate = PAPER_MAX_YAW_RATE;
        self
    }
}

impl Default for RobotConfig {
    fn default() -> Self {
        RobotConfig {
            max_forward_speed: PAPER_MAX_FORWARD_SPEED,
            max_yaw_rate: PAPER_MAX_YAW_RATE,
            time_to_max_speed: 0.7,
            arm_max_deg_s: 100.0,
            hand_max_deg_s: 90.0,
            arm_home: fastgrasp_sim::DEFAULT_ARM_HOME,
            joint4_lock: fastgrasp_sim::Joint4Lock::default(),
            arm_action_half_range: fastgrasp_sim::DEFAULT_ARM_HALF_RANGE,
            allow_reverse: false,
        }
    }
}

impl RobotConfig {
    /// The locked joint-4 angle (rad) the robot model is compiled with.
    pub fn q4(&self) -> f64 {
        self.joint4_lock.q4(&self.arm_home)
    }
}

/// Scene layout (paper §III Simulation Setup): the robot starts at the origin facing +x; the
/// table stands ahead on the robot's left; the object is ≥ 2.0 m in front.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SceneConfig {
    /// Object x range (m) in front of the robot's start (paper: at least 2.0 m).
    pub object_x: [f64; 2],
    /// Object y range (m), left of the robot's driving line.
    pub object_y: [f64; 2],
    /// Table-top height range (m).
    pub table_height: [f64; 2],
    /// y of the table's near (robot-side) edge (m); the base's left side is at y = 0.292.
    pub table_near_edge_y: f64,
    /// Random object yaw on the table (rad, uniform in ±value).
    pub object_yaw: f64,
}

impl Default for SceneConfig {
    fn default() -> Self {
        SceneConfig {
            object_x: [2.0, 2.4],
            object_y: [0.56, 0.68],
            table_height: [0.55, 0.70],
            table_near_edge_y: 0.45,
            object_yaw: std::f64::consts::PI,
        }
    }
}

/// Episode limits and the success / hold / drop detectors (paper §V-A Evaluation Metric).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EpisodeConfig {
    /// Time limit (s); reaching it is a time-out (truncation), not a failure.
    pub time_limit_s: f64,
    /// Hold duration that completes a success (s): the paper's 2 s.
    pub hold_s: f64,
    /// Object lift above its resting height that counts as lifted (m).
    pub lift_height: f64,
    /// Object below `table_top - drop_margin` counts as dropped (m).
    pub drop_margin: f64,
    /// An object faster than this (m/s) was ejected by a contact instability: the episode
    /// ends as `diverged` (counted), never as a silent time-out.
    pub max_object_speed: f64,
    /// Touch-sensor normal-force threshold for a binary contact (N).
    pub touch_threshold_n: f64,
    /// Minimum number of active touch sensors for "held in the hand".
    pub min_hold_contacts: u32,
    /// End the episode on success once the hold completes (else run to the time limit).
    pub end_on_success: bool,
    /// A hand–table contact is an unintended collision that ends the episode (true, the
    /// default), or is allowed like hand–object contact (false; arm–table and base contacts
    /// still end it). docs/decisions.md "hand–table contact".
    pub hand_table_terminates: bool,
    /// With `hand_table_terminates`: finger–table contacts are allowed (fingertips brushing the
    /// table under a top-down grasp of a thin object), palm–table contacts still end the
    /// episode (default false). docs/decisions.md "hand–table contact".
    pub finger_table_allowed: bool,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        EpisodeConfig {
            time_limit_s: 8.0,
            hold_s: 2.0,
            lift_height: 0.03,
            drop_margin: 0.05,
            max_object_speed: 20.0,
            touch_threshold_n: 0.2,
            min_hold_contacts: 2,
            end_on_success: true,
            hand_table_terminates: true,
            finger_table_allowed: false,
        }
    }
}

/// Observation switches (Table II ablations are config).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObservationConfig {
    /// Include the 9 tactile bits (false = the "w/o Tactile_obs" ablation: zeros).
    pub tactile: bool,
    /// Include the guidance g (false = zeros, e.g. the one-stage baseline).
    pub guidance: bool,
    /// Append g's whole-body reach solution, solved once at reset
    /// ([`crate::observation::PLAN_DIM`] entries: pre-grasp and grasp arm joints, the base's
    /// distance to their base x, a reachable flag; docs/decisions.md "reach plan
    /// observation"). A deviation from the paper's O_t, off by default; policies trained with
    /// it have a longer observation.
    pub reach_plan: bool,
    /// Append the action of this scripted demonstrator, run inside the env beside the policy
    /// ([`crate::actions::ACT_DIM`] entries after the reach plan, in action units; a name
    /// registered in [`crate::prior`], e.g. `"reach-follower"`). With `[pipeline]
    /// residual_actions = "demonstrator"` the policy is a residual on it (docs/decisions.md
    /// "residual on the demonstrator"). A deviation from the paper's O_t; None by default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub demonstrator: Option<String>,
    /// The demonstrator's parameters (a TOML table its registered factory parses; for
    /// `"reach-follower"` the keys of `fastgrasp_eval::reach_follower::ReachFollowerParams`,
    /// every one optional, defaults where absent). Empty by default.
    #[serde(skip_serializing_if = "toml::Table::is_empty")]
    pub demonstrator_params: toml::Table,
}

impl Default for ObservationConfig {
    fn default() -> Self {
        ObservationConfig {
            tactile: true,
            guidance: true,
            reach_plan: false,
            demonstrator: None,
            demonstrator_params: toml::Table::new(),
        }
    }
}

impl ObservationConfig {
    /// Length of the observation vector these switches give.
    pub fn obs_dim(&self) -> usize {
        self.demonstrator_offset()
            + if self.demonstrator.is_some() {
                crate::actions::ACT_DIM
            } else {
                0
            }
    }

    /// Where the demonstrator's action block starts in the observation (after O_t and the
    /// reach plan).
    pub fn demonstrator_offset(&self) -> usize {
        crate::observation::OBS_DIM
            + if self.reach_plan {
                crate::observation::PLAN_DIM
            } else {
                0
            }
    }
}

/// Everything the FastGrasp env reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct EnvConfig {
    pub control: ControlConfig,
    pub robot: RobotConfig,
    pub scene: SceneConfig,
    pub episode: EpisodeConfig,
    pub observation: ObservationConfig,
    /// What the action means (the paper's joint targets by default).
    pub actions: crate::modifiers::ActionConfig,
    pub rewards: RewardConfig,
    pub randomization: RandomizationConfig,
    /// Training curriculum (off by default; evaluation always runs the paper's settings).
    pub curriculum: CurriculumConfig,
}

impl EnvConfig {
    /// Parse a TOML file; errors name the file and the offending key.
    pub fn from_toml_file(path: &std::path::Path) -> fastgrasp_core::Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| fastgrasp_core::Error::io(path, e))?;
        Self::from_toml_str(&text).map_err(|e| match e {
            fastgrasp_core::Error::Config { key, msg } => fastgrasp_core::Error::Input {
                path: path.into(),
                msg: format!("{key}: {msg}"),
            },
            other => other,
        })
    }

    /// Parse TOML text and validate.
    pub fn from_toml_str(text: &str) -> fastgrasp_core::Result<Self> {
        let cfg: EnvConfig = toml::from_str(text)
            .map_err(|e| fastgrasp_core::Error::config("toml", e.to_string()))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Check ranges; the error names the key and the valid range.
    pub fn validate(&self) -> fastgrasp_core::Result<()> {
        use fastgrasp_core::Error;
        let pos = |k: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::config(k, format!("must be finite and > 0, got {v}")))
            }
        };
        let (hz, dec, sub) = (
            self.control.physics_hz,
            self.control.decimation,
            self.control.substeps,
        );
        if !(hz.is_finite() && (MIN_PHYSICS_HZ..=MAX_PHYSICS_HZ).contains(&hz)) {
            return Err(Error::config(
                "control.physics_hz",
                format!(
                    "must be in [{MIN_PHYSICS_HZ}, {MAX_PHYSICS_HZ}] Hz (default 60), got {hz}"
                ),
            ));
        }
        if !(1..=MAX_DECIMATION).contains(&dec) {
            return Err(Error::config(
                "control.decimation",
                format!("must be in [1, {MAX_DECIMATION}] (default 4), got {dec}"),
            ));
        }
        if !(1..=MAX_SUBSTEPS).contains(&sub) {
            return Err(Error::config(
                "control.substeps",
                format!("must be in [1, {MAX_SUBSTEPS}] (default 8), got {sub}"),
            ));
        }
        let ns = self.control.noslip_iterations;
        if ns > MAX_NOSLIP_ITERATIONS {
            return Err(Error::config(
                "control.noslip_iterations",
                format!("must be in [0, {MAX_NOSLIP_ITERATIONS}] (default 10, 0 = off), got {ns}"),
            ));
        }
        self.actions.validate()?;
        if self.actions.mode == crate::modifiers::ActionMode::DemonstratorModifiers
            && self.observation.demonstrator.is_none()
        {
            return Err(Error::config(
                "actions.mode",
                "\"demonstrator_modifiers\" modifies the demonstrator's action: set \
                 observation.demonstrator (e.g. \"reach-follower\")",
            ));
        }
        pos("robot.max_forward_speed", self.robot.max_forward_speed)?;
        pos("robot.max_yaw_rate", self.robot.max_yaw_rate)?;
        pos("robot.time_to_max_speed", self.robot.time_to_max_speed)?;
        pos("robot.arm_max_deg_s", self.robot.arm_max_deg_s)?;
        pos("robot.hand_max_deg_s", self.robot.hand_max_deg_s)?;
        for (i, (h, r)) in self
            .robot
            .arm_home
            .iter()
            .zip(self.robot.arm_action_half_range.iter())
            .enumerate()
        {
            if !h.is_finite() {
                return Err(Error::config(
                    "robot.arm_home",
                    format!("entry {i} must be finite (rad), got {h}"),
                ));
            }
            if !(r.is_finite() && *r > 0.0) {
                return Err(Error::config(
                    "robot.arm_action_half_range",
                    format!("entry {i} must be finite and > 0 (rad), got {r}"),
                ));
            }
        }
        pos("episode.time_limit_s", self.episode.time_limit_s)?;
        if self.episode.time_limit_s > MAX_TIME_LIMIT_S {
            return Err(Error::config(
                "episode.time_limit_s",
                format!(
                    "must be at most {MAX_TIME_LIMIT_S} s (default 8), got {}",
                    self.episode.time_limit_s
                ),
            ));
        }
        pos("episode.hold_s", self.episode.hold_s)?;
        pos("episode.lift_height", self.episode.lift_height)?;
        pos("episode.drop_margin", self.episode.drop_margin)?;
        pos("episode.touch_threshold_n", self.episode.touch_threshold_n)?;
        pos("episode.max_object_speed", self.episode.max_object_speed)?;
        for (k, r) in [
            ("scene.object_x", self.scene.object_x),
            ("scene.object_y", self.scene.object_y),
            ("scene.table_height", self.scene.table_height),
        ] {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1]) {
                return Err(Error::config(
                    k,
                    format!("must be [lo, hi] with lo <= hi, got {r:?}"),
                ));
            }
        }
        for (k, v) in [
            ("scene.table_near_edge_y", self.scene.table_near_edge_y),
            ("scene.object_yaw", self.scene.object_yaw),
        ] {
            if !v.is_finite() {
                return Err(Error::config(
                    k,
                    format!("must be a finite number (m or rad), got {v}"),
                ));
            }
        }
        if self.scene.object_yaw < 0.0 {
            return Err(Error::config(
                "scene.object_yaw",
                format!(
                    "must be >= 0 rad (uniform in ±value; default π), got {}",
                    self.scene.object_yaw
                ),
            ));
        }
        if self.scene.table_height[0] <= 0.0 {
            return Err(Error::config(
                "scene.table_height",
                format!(
                    "must be > 0 m (default [0.55, 0.70]), got {:?}",
                    self.scene.table_height
                ),
            ));
        }
        if self.scene.object_x[0] < 2.0 {
            return Err(Error::config(
                "scene.object_x",
                "paper §III: the object starts at least 2.0 m in front of the robot",
            ));
        }
        if self.scene.object_y[0] <= self.scene.table_near_edge_y {
            return Err(Error::config(
                "scene.object_y",
                "objects must lie on the table (y > table_near_edge_y)",
            ));
        }
        self.rewards.validate()?;
        self.randomization.validate()?;
        self.curriculum.validate()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(toml: &str) -> String {
        EnvConfig::from_toml_str(toml).unwrap_err().to_string()
    }

    #[test]
    fn defaults_pass_and_each_bad_value_names_its_key() {
        EnvConfig::default().validate().unwrap();
        for (toml, key) in [
            ("[control]\nphysics_hz = 1e12\n", "control.physics_hz"),
            ("[control]\nphysics_hz = nan\n", "control.physics_hz"),
            ("[control]\nsubsteps = 0\n", "control.substeps"),
            ("[control]\ndecimation = 1000\n", "control.decimation"),
            (
                "[scene]\ntable_near_edge_y = nan\n",
                "scene.table_near_edge_y",
            ),
            ("[scene]\nobject_yaw = -0.5\n", "scene.object_yaw"),
            (
                "[scene]\ntable_height = [-1.0, 0.7]\n",
                "scene.table_height",
            ),
            ("[episode]\nlift_height = nan\n", "episode.lift_height"),
            ("[episode]\ndrop_margin = nan\n", "episode.drop_margin"),
            ("[episode]\ntime_limit_s = 1e9\n", "episode.time_limit_s"),
            (
                "[rewards.params]\nalpha_rot = nan\n",
                "rewards.params.alpha_rot",
            ),
            (
                "[rewards.params]\nalpha_pos = inf\n",
                "rewards.params.alpha_pos",
            ),
        ] {
            let e = err(toml);
            assert!(e.contains(key), "{toml}: {e}");
        }
        // The range is in the message.
        assert!(err("[control]\nphysics_hz = 1e12\n").contains("1000"));
    }
}
