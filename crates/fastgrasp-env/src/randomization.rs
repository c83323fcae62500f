//! Domain randomization as config (paper §V-D (iii) and §III Simulation Setup): table height,
//! object pose, object mass, friction, joint damping / frictionloss perturbation, observation
//! noise and action noise; each term switches on and off on its own.
//!
//! Model parameters are per-env: every env owns a copy of its object's compiled model, and a
//! reset rewrites the randomized entries as `nominal × scale` from the shared template, so
//! randomization never accumulates.

use rand::RngExt;
use serde::{Deserialize, Serialize};

/// A multiplicative range `[lo, hi]` applied when `enabled`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScaleRange {
    pub enabled: bool,
    pub lo: f64,
    pub hi: f64,
}

impl ScaleRange {
    const fn on(lo: f64, hi: f64) -> Self {
        ScaleRange {
            enabled: true,
            lo,
            hi,
        }
    }
    /// A sampled scale (1 when disabled).
    pub fn sample(&self, rng: &mut impl rand::Rng) -> f64 {
        if self.enabled && self.hi > self.lo {
            rng.random_range(self.lo..=self.hi)
        } else {
            1.0
        }
    }
}

/// Default std of the arm joint-target noise (rad): 0.3°, about 4 mm at the hand at the
/// arm's reach (decisions.md "arm action noise" has the sweep that chose it).
pub const DEFAULT_ARM_ACTION_NOISE_RAD: f64 = 0.005;

/// Randomization terms; magnitudes are not given by the paper (docs/decisions.md lists ours).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RandomizationConfig {
    /// Random table height within `scene.table_height` (off: its midpoint).
    pub table_height: bool,
    /// Random object position within the scene region and random yaw (off: region centre, yaw 0).
    pub object_pose: bool,
    /// Object mass scale.
    pub object_mass: ScaleRange,
    /// Friction scale of object and fingertip geoms (sliding coefficient).
    pub friction: ScaleRange,
    /// Joint damping scale (arm and hand dofs).
    pub joint_damping: ScaleRange,
    /// Joint friction-loss scale (arm and hand dofs).
    pub joint_friction: ScaleRange,
    /// Hand actuator gain (kp) scale ("joint configuration parameters").
    pub hand_kp: ScaleRange,
    /// Gaussian observation noise (std, in each entry's unit) on joint positions (rad).
    pub obs_noise_joint: f64,
    /// Gaussian observation noise on the object position in the camera frame (m).
    pub obs_noise_object: f64,
    /// Gaussian action noise (std, in normalised action units [-1, 1]) on the base and hand
    /// commands, and on the arm's when `arm_noise_units = "normalized"`.
    pub action_noise: f64,
    /// How the arm's joint-target noise is sized (docs/decisions.md "arm action noise"):
    /// `rad` (default) draws it in radians, `arm_action_noise_rad` on every arm joint, the same
    /// whatever the action box; `normalized` is the pre-session-12 rule, `action_noise` in
    /// normalised units, i.e. `action_noise × arm_action_half_range` rad per joint (0.03 rad
    /// on j1 and 0.063 rad on j6 with today's box: 2–3 cm of hand jitter per control step).
    pub arm_noise_units: ArmNoiseUnits,
    /// Gaussian noise on the arm joint targets (std, rad) under `arm_noise_units = "rad"`.
    pub arm_action_noise_rad: f64,
}

/// Units of the arm's action noise ([`RandomizationConfig::arm_noise_units`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ArmNoiseUnits {
    /// `arm_action_noise_rad` radians on each joint target.
    #[default]
    Rad,
    /// `action_noise` normalised units (scaled by each joint's action half-range).
    Normalized,
}

impl Default for RandomizationConfig {
    fn default() -> Self {
        RandomizationConfig {
            table_height: true,
            object_pose: true,
            object_mass: ScaleRange::on(0.8, 1.2),
            friction: ScaleRange::on(0.8, 1.2),
            joint_damping: ScaleRange::on(0.8, 1.2),
            joint_friction: ScaleRange::on(0.5, 2.0),
            hand_kp: ScaleRange::on(0.8, 1.2),
            obs_noise_joint: 0.01,
            obs_noise_object: 0.005,
            action_noise: 0.02,
            arm_noise_units: ArmNoiseUnits::Rad,
            arm_action_noise_rad: DEFAULT_ARM_ACTION_NOISE_RAD,
        }
    }
}

impl RandomizationConfig {
    /// Everything off: the deterministic nominal scene.
    pub fn none() -> Self {
        let off = ScaleRange {
            enabled: false,
            lo: 1.0,
            hi: 1.0,
        };
        RandomizationConfig {
            table_height: false,
            object_pose: false,
            object_mass: off,
            friction: off,
            joint_damping: off,
            joint_friction: off,
            hand_kp: off,
            obs_noise_joint: 0.0,
            obs_noise_object: 0.0,
            action_noise: 0.0,
            arm_noise_units: ArmNoiseUnits::Rad,
            arm_action_noise_rad: 0.0,
        }
    }

    /// Ranges must be positive and ordered; noise non-negative.
    pub fn validate(&self) -> fastgrasp_core::Result<()> {
        for (k, r) in [
            ("object_mass", self.object_mass),
            ("friction", self.friction),
            ("joint_damping", self.joint_damping),
            ("joint_friction", self.joint_friction),
            ("hand_kp", self.hand_kp),
        ] {
            if !(r.lo.is_finite() && r.hi.is_finite() && r.lo > 0.0 && r.lo <= r.hi) {
                return Err(fastgrasp_core::Error::config(
                    format!("randomization.{k}"),
                    format!("need 0 < lo <= hi, got [{}, {}]", r.lo, r.hi),
                ));
            }
        }
        for (k, v) in [
            ("obs_noise_joint", self.obs_noise_joint),
            ("obs_noise_object", self.obs_noise_object),
            ("action_noise", self.action_noise),
            ("arm_action_noise_rad", self.arm_action_noise_rad),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(fastgrasp_core::Error::config(
                    format!("randomization.{k}"),
                    "must be >= 0",
                ));
            }
        }
        Ok(())
    }
}

/// One sample of the model-parameter scales for an episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelScales {
    pub object_mass: f64,
    pub friction: f64,
    pub joint_damping: f64,
    pub joint_friction: f64,
    pub hand_kp: f64,
}

impl ModelScales {
    /// Draw every scale (1 where disabled).
    pub fn sample(cfg: &RandomizationConfig, rng: &mut impl rand::Rng) -> Self {
        ModelScales {
            object_mass: cfg.object_mass.sample(rng),
            friction: cfg.friction.sample(rng),
            joint_damping: cfg.joint_damping.sample(rng),
            joint_friction: cfg.joint_friction.sample(rng),
            hand_kp: cfg.hand_kp.sample(rng),
        }
    }
}

/// A standard normal sample (Box–Muller), deterministic for the stream.
pub fn gaussian(rng: &mut impl rand::Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
