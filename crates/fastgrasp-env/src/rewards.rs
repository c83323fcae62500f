//! The ten reward terms of paper §IV-D "Reward Design" as pure functions, one table with
//! weights and gates (config), and the manager that evaluates and logs them per term.
//!
//! Per-step values are *not* multiplied by dt; weights carry the scale (docs/decisions.md).

use fastgrasp_core::HAND_DOF;
use serde::{Deserialize, Serialize};

/// Everything a reward term may read, computed once per policy step (world frame, m, rad, s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RewardInputs {
    /// End-effector (palm frame origin) position.
    pub pos_ee: [f64; 3],
    /// End-effector orientation as fixed-axis XYZ Euler angles (fastgrasp_core::rotation).
    pub rot_ee: [f64; 3],
    /// End-effector linear speed (m/s).
    pub v_ee: f64,
    /// Closing speed of the end-effector toward the guidance position over the last policy
    /// step, −d‖pos_g − pos_ee‖/dt (m/s; negative when moving away).
    pub v_close: f64,
    /// Arm operation radius: distance from the arm base (shoulder) to the end-effector (m).
    pub r_arm: f64,
    /// Measured base forward velocity (m/s) and yaw rate (rad/s).
    pub v_f: f64,
    pub v_y: f64,
    /// Base planar position and planar velocity (world).
    pub base_xy: [f64; 2],
    pub base_vel_xy: [f64; 2],
    /// Base heading (rad).
    pub base_yaw: f64,
    /// The robot's initial horizontal heading (unit, world xy).
    pub heading0: [f64; 2],
    /// Object position (centre of mass).
    pub pos_obj: [f64; 3],
    /// Hand joint positions (rad, 16).
    pub q_hand: [f64; HAND_DOF],
    /// Guidance: palm position, Euler rotation, hand joints.
    pub pos_g: [f64; 3],
    pub rot_g: [f64; 3],
    pub q_g: [f64; HAND_DOF],
    /// Binary contacts: palm and the 8 finger segments.
    pub c_palm: bool,
    pub c_fingers: [bool; 8],
    /// Continuous time the object has been held in the hand (s).
    pub hold_time: f64,
    /// Squared norm of the policy action ‖a‖² (actions in [-1, 1]).
    pub action_sq: f64,
}

impl RewardInputs {
    /// ‖pos_g − pos_ee‖₂ (m), the distance every gate reads.
    pub fn guidance_distance(&self) -> f64 {
        norm3(sub3(self.pos_g, self.pos_ee))
    }
}

fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn norm3(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
fn wrap_angle(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut x = (a + std::f64::consts::PI) % t;
    if x < 0.0 {
        x += t;
    }
    x - std::f64::consts::PI
}

/// Gate distances and term constants (paper §IV-D values as defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardParams {
    /// R_height is active when ‖pos_g − pos_ee‖ > this (m). Paper: 0.5.
    pub height_gate: f64,
    /// R_pre-grasp is active when ‖pos_g − pos_ee‖ ≤ this (m). Paper: 0.1.
    pub pregrasp_gate: f64,
    /// R_hand switches from "open" to "match guidance" at this distance (m). Paper: 0.2.
    pub hand_gate: f64,
    /// R_reach is active when ‖pos_g − pos_ee‖ ≤ this (m). Paper: 0.25.
    pub reach_gate: f64,
    /// α_rot and α_pos of R_pre-grasp (paper: "> 0", values not given; docs/decisions.md
    /// "pre-grasp weights": the term is ≤ 0 and only active inside the 0.1 m gate, so large
    /// values make the gate a barrier the palm learns not to cross).
    pub alpha_rot: f64,
    pub alpha_pos: f64,
    /// Cap on v_ee inside exp(v_ee) (m/s), so a diverging step cannot blow up the reward.
    pub reach_speed_cap: f64,
    /// Which velocity R_reach exponentiates: the palm's speed (literal) or its closing speed
    /// toward the guidance (docs/decisions.md "R_reach velocity").
    pub reach_velocity: ReachVelocity,
    /// Which height R_height pulls the palm origin to while far from g (docs/decisions.md
    /// "R_height target").
    pub height_target: HeightTarget,
    /// R_pre-grasp shifted up by α_pos·pregrasp_gate + α_rot·`pregrasp_rot_allowance` so it is
    /// ≥ 0 at the gate for an orientation error ≤ the allowance and grows toward g (false =
    /// the paper's ≤ 0 term; docs/decisions.md "R_pre-grasp baseline").
    pub pregrasp_shift: bool,
    /// Orientation error (rad, norm of the wrapped Euler differences) at which the shifted
    /// R_pre-grasp is 0 at the gate.
    pub pregrasp_rot_allowance: f64,
}

/// The height R_height = −|z_ee − z*| pulls the palm frame origin to (paper §IV-D (iv)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum HeightTarget {
    /// z* = the object's centre height (the literal formula; for an object on the table the
    /// palm origin, ~9.6 cm above the hand's lowest edge, at the object's centre puts the hand
    /// into the table for any object under ~19 cm).
    #[default]
    Object,
    /// z* = the guidance palm height z_g: the height the palm origin will have at the grasp,
    /// which the grasp pipeline keeps above the table.
    Guidance,
}

/// The v_ee of R_reach = e^{v_ee} (paper §IV-D (vii), "move rapidly toward the target").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ReachVelocity {
    /// ‖v_ee‖: the palm's speed in any direction (the literal formula; also pays driving
    /// past or waving the hand inside the gate).
    #[default]
    Speed,
    /// −d‖pos_g − pos_ee‖/dt: the speed toward the guidance (e^0 = 1 when hovering, < 1 when
    /// moving away).
    Closing,
}

impl Default for RewardParams {
    fn default() -> Self {
        RewardParams {
            height_gate: 0.5,
            pregrasp_gate: 0.1,
            hand_gate: 0.2,
            reach_gate: 0.25,
            alpha_rot: 0.1,
            alpha_pos: 1.0,
            reach_speed_cap: 3.0,
            reach_velocity: ReachVelocity::Speed,
            height_target: HeightTarget::Object,
            pregrasp_shift: false,
            pregrasp_rot_allowance: 0.5,
        }
    }
}

/// (i) Arm operation radius reward R_radius = ‖r_arm‖₂ (paper §IV-D (i)).
pub fn r_radius(x: &RewardInputs, _p: &RewardParams) -> f64 {
    x.r_arm.abs()
}

/// (ii) Base movement velocity reward R_move = ‖v_f‖ + ‖v_y‖ (paper §IV-D (ii)).
pub fn r_move(x: &RewardInputs, _p: &RewardParams) -> f64 {
    x.v_f.abs() + x.v_y.abs()
}

/// (iii) Base movement orientation reward R_ori = −‖ω‖ (paper §IV-D (iii)): ω is the angle
/// between the target direction — robot → the point offset from pos_g by r_arm along the
/// robot's initial horizontal heading, p* = pos_g + r_arm·h₀ (literal reading, docs/decisions.md)
/// — and the base velocity direction (the heading when the base is nearly still).
pub fn r_ori(x: &RewardInputs, _p: &RewardParams) -> f64 {
    let target = [
        x.pos_g[0] + x.r_arm * x.heading0[0],
        x.pos_g[1] + x.r_arm * x.heading0[1],
    ];
    let d = [target[0] - x.base_xy[0], target[1] - x.base_xy[1]];
    let speed = (x.base_vel_xy[0].powi(2) + x.base_vel_xy[1].powi(2)).sqrt();
    let vel_dir = if speed > 0.05 {
        x.base_vel_xy[1].atan2(x.base_vel_xy[0])
    } else {
        x.base_yaw
    };
    if d[0].hypot(d[1]) < 1e-9 {
        return 0.0;
    }
    -wrap_angle(d[1].atan2(d[0]) - vel_dir).abs()
}

/// (iv) Height reward R_height = −‖pos_ee-h − pos_obj-h‖ when ‖pos_g − pos_ee‖ > 0.5, else 0
/// (paper §IV-D (iv)); with [`HeightTarget::Guidance`] the target height is g's palm height.
pub fn r_height(x: &RewardInputs, p: &RewardParams) -> f64 {
    if x.guidance_distance() > p.height_gate {
        let z = match p.height_target {
            HeightTarget::Object => x.pos_obj[2],
            HeightTarget::Guidance => x.pos_g[2],
        };
        -(x.pos_ee[2] - z).abs()
    } else {
        0.0
    }
}

/// (v) Pre-grasp reward R_pre-grasp = −α_rot‖rot_ee − rot_g‖ − α_pos‖pos_ee − pos_g‖₂ when
/// ‖pos_g − pos_ee‖ ≤ 0.1, else 0 (paper §IV-D (v)); Euler differences are wrapped to (−π, π].
/// With `pregrasp_shift` the active term adds α_pos·gate + α_rot·`pregrasp_rot_allowance`.
pub fn r_pregrasp(x: &RewardInputs, p: &RewardParams) -> f64 {
    let d = x.guidance_distance();
    if d > p.pregrasp_gate {
        return 0.0;
    }
    let r = [
        wrap_angle(x.rot_ee[0] - x.rot_g[0]),
        wrap_angle(x.rot_ee[1] - x.rot_g[1]),
        wrap_angle(x.rot_ee[2] - x.rot_g[2]),
    ];
    let shift = if p.pregrasp_shift {
        p.alpha_pos * p.pregrasp_gate + p.alpha_rot * p.pregrasp_rot_allowance
    } else {
        0.0
    };
    shift - p.alpha_rot * norm3(r) - p.alpha_pos * d
}

/// (vi) Hand joint configuration alignment R_hand = 1/(1 + 2‖q_hand‖) when
/// ‖pos_g − pos_ee‖ > 0.2, otherwise 5/(1 + 2‖q_hand − q_g‖) (paper §IV-D (vi)).
pub fn r_hand(x: &RewardInputs, p: &RewardParams) -> f64 {
    if x.guidance_distance() > p.hand_gate {
        let n = x.q_hand.iter().map(|q| q * q).sum::<f64>().sqrt();
        1.0 / (1.0 + 2.0 * n)
    } else {
        let n = x
            .q_hand
            .iter()
            .zip(&x.q_g)
            .map(|(q, g)| (q - g) * (q - g))
            .sum::<f64>()
            .sqrt();
        5.0 / (1.0 + 2.0 * n)
    }
}

/// (vii) Rapid completion reward R_reach = e^{v_ee} when ‖pos_g − pos_ee‖ ≤ 0.25, else 0
/// (paper §IV-D (vii)); v_ee is the palm speed or its closing speed toward the guidance
/// ([`ReachVelocity`]), capped at `reach_speed_cap`.
pub fn r_reach(x: &RewardInputs, p: &RewardParams) -> f64 {
    if x.guidance_distance() <= p.reach_gate {
        let v = match p.reach_velocity {
            ReachVelocity::Speed => x.v_ee,
            ReachVelocity::Closing => x.v_close,
        };
        v.min(p.reach_speed_cap).exp()
    } else {
        0.0
    }
}

/// (viii) Stable grasping reward R_stable = 2·Δt_grasp, Δt_grasp the time the object has been
/// held (s) (paper §IV-D (viii)).
pub fn r_stable(x: &RewardInputs, _p: &RewardParams) -> f64 {
    2.0 * x.hold_time
}

/// (ix) Tactile reward R_tactile = f_touch = Σ c_i over finger segments when c_palm ≠ 0, else 0
/// (paper §IV-D (ix)).
pub fn r_tactile(x: &RewardInputs, _p: &RewardParams) -> f64 {
    if x.c_palm {
        x.c_fingers.iter().filter(|c| **c).count() as f64
    } else {
        0.0
    }
}

/// (x) Control penalty R_action = −‖a‖₂² (paper §IV-D (x)).
pub fn r_action(x: &RewardInputs, _p: &RewardParams) -> f64 {
    -x.action_sq
}

/// A reward term: a pure function of the step's inputs and the shared parameters.
pub type TermFn = fn(&RewardInputs, &RewardParams) -> f64;

/// The table: (name, function) in the paper's order (i)–(x). Weights come from config.
pub const REWARD_TERMS: [(&str, TermFn); 10] = [
    ("radius", r_radius),
    ("move", r_move),
    ("ori", r_ori),
    ("height", r_height),
    ("pregrasp", r_pregrasp),
    ("hand", r_hand),
    ("reach", r_reach),
    ("stable", r_stable),
    ("tactile", r_tactile),
    ("action", r_action),
];

/// Weights of the ten terms (0 disables a term: the Table II "w/o X" ablations).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardWeights {
    pub radius: f64,
    pub r#move: f64,
    pub ori: f64,
    pub height: f64,
    pub pregrasp: f64,
    pub hand: f64,
    pub reach: f64,
    pub stable: f64,
    pub tactile: f64,
    pub action: f64,
}

impl Default for RewardWeights {
    fn default() -> Self {
        RewardWeights {
            radius: 0.2,
            r#move: 0.5,
            ori: 0.3,
            height: 1.0,
            pregrasp: 1.0,
            hand: 0.3,
            reach: 0.3,
            stable: 1.0,
            tactile: 0.3,
            action: 0.01,
        }
    }
}

impl RewardWeights {
    /// Weights in [`REWARD_TERMS`] order.
    pub fn as_array(&self) -> [f64; 10] {
        [
            self.radius,
            self.r#move,
            self.ori,
            self.height,
            self.pregrasp,
            self.hand,
            self.reach,
            self.stable,
            self.tactile,
            self.action,
        ]
    }
}

/// Reward config: weights and parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct RewardConfig {
    pub weights: RewardWeights,
    pub params: RewardParams,
}

impl RewardConfig {
    /// Weights and gates must be finite; gates positive.
    pub fn validate(&self) -> fastgrasp_core::Result<()> {
        for (w, (n, _)) in self.weights.as_array().iter().zip(REWARD_TERMS.iter()) {
            if !w.is_finite() {
                return Err(fastgrasp_core::Error::config(
                    format!("rewards.weights.{n}"),
                    "must be finite",
                ));
            }
        }
        let p = &self.params;
        for (k, v) in [
            ("height_gate", p.height_gate),
            ("pregrasp_gate", p.pregrasp_gate),
            ("hand_gate", p.hand_gate),
            ("reach_gate", p.reach_gate),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(fastgrasp_core::Error::config(
                    format!("rewards.params.{k}"),
                    format!("must be finite and > 0 (m), got {v}"),
                ));
            }
        }
        for (k, v) in [
            ("alpha_rot", p.alpha_rot),
            ("alpha_pos", p.alpha_pos),
            ("reach_speed_cap", p.reach_speed_cap),
            ("pregrasp_rot_allowance", p.pregrasp_rot_allowance),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(fastgrasp_core::Error::config(
                    format!("rewards.params.{k}"),
                    format!("must be finite and >= 0, got {v}"),
                ));
            }
        }
        Ok(())
    }

    /// Evaluate every term with non-zero weight; writes weighted values into `out` (10) and
    /// returns their sum.
    pub fn evaluate(&self, x: &RewardInputs, out: &mut [f64; 10]) -> f64 {
        let w = self.weights.as_array();
        let mut total = 0.0;
        for (i, (_, f)) in REWARD_TERMS.iter().enumerate() {
            out[i] = if w[i] == 0.0 {
                0.0
            } else {
                w[i] * f(x, &self.params)
            };
            total += out[i];
        }
        total
    }
}

/// Names of the terms, `reward/<name>` in logs.
pub fn term_names() -> Vec<String> {
    REWARD_TERMS.iter().map(|(n, _)| n.to_string()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> RewardInputs {
        RewardInputs {
            heading0: [1.0, 0.0],
            ..Default::default()
        }
    }

    #[test]
    fn hand_reward_switches_at_the_gate() {
        let p = RewardParams::default();
        let mut x = base();
        x.pos_g = [0.3, 0.0, 0.0]; // 0.3 m > 0.2 m: open-hand branch, q_hand = 0 → 1
        assert!((r_hand(&x, &p) - 1.0).abs() < 1e-12);
        x.pos_g = [0.1, 0.0, 0.0]; // inside: 5/(1+2‖0 − q_g‖), q_g = 0 → 5
        assert!((r_hand(&x, &p) - 5.0).abs() < 1e-12);
        x.q_g[0] = 1.0; // ‖q − q_g‖ = 1 → 5/3
        assert!((r_hand(&x, &p) - 5.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn gates_of_height_pregrasp_reach() {
        let p = RewardParams::default();
        let mut x = base();
        x.pos_obj = [0.0, 0.0, 0.7];
        x.pos_ee = [0.0, 0.0, 0.9];
        x.pos_g = [1.0, 0.0, 0.9]; // 1 m away
        assert!((r_height(&x, &p) + 0.2).abs() < 1e-12);
        assert_eq!(r_pregrasp(&x, &p), 0.0);
        assert_eq!(r_reach(&x, &p), 0.0);
        x.pos_g = [0.05, 0.0, 0.9]; // 5 cm away
        assert_eq!(r_height(&x, &p), 0.0);
        // Orientation matched: only −α_pos·d = −1.0 × 0.05.
        assert!((r_pregrasp(&x, &p) + p.alpha_pos * 0.05).abs() < 1e-12);
        x.v_ee = 1.0;
        assert!((r_reach(&x, &p) - 1.0f64.exp()).abs() < 1e-12);
    }

    /// Closing reading: moving toward the guidance at 0.5 m/s pays e^0.5 = 1.65, moving away
    /// at 0.5 m/s e^-0.5 = 0.61, whatever the palm's speed.
    #[test]
    fn closing_reach_pays_only_speed_toward_the_guidance() {
        let p = RewardParams {
            reach_velocity: ReachVelocity::Closing,
            ..Default::default()
        };
        let mut x = base();
        x.pos_g = [0.1, 0.0, 0.0];
        x.v_ee = 1.3; // driving past
        x.v_close = 0.5;
        assert!((r_reach(&x, &p) - 0.5f64.exp()).abs() < 1e-12);
        x.v_close = -0.5;
        assert!((r_reach(&x, &p) - (-0.5f64).exp()).abs() < 1e-12);
        x.pos_g = [0.3, 0.0, 0.0]; // outside the 0.25 m gate
        assert_eq!(r_reach(&x, &p), 0.0);
    }

    #[test]
    fn tactile_counts_fingers_only_with_palm_contact() {
        let p = RewardParams::default();
        let mut x = base();
        x.c_fingers = [true, true, false, true, false, false, false, true];
        assert_eq!(r_tactile(&x, &p), 0.0);
        x.c_palm = true;
        assert_eq!(r_tactile(&x, &p), 4.0);
    }

    #[test]
    fn orientation_is_zero_when_driving_at_the_target() {
        let p = RewardParams::default();
        let mut x = base();
        x.pos_g = [2.0, 0.0, 0.8];
        x.r_arm = 0.5;
        x.base_vel_xy = [1.0, 0.0];
        assert!(r_ori(&x, &p).abs() < 1e-12);
        x.base_vel_xy = [0.0, 1.0]; // 90° off
        assert!((r_ori(&x, &p) + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn zero_weight_disables_a_term() {
        let mut cfg = RewardConfig::default();
        cfg.weights.action = 0.0;
        let mut x = base();
        x.action_sq = 4.0;
        let mut out = [0.0; 10];
        cfg.evaluate(&x, &mut out);
        assert_eq!(out[9], 0.0);
    }

    #[test]
    fn height_target_guidance_reads_the_palm_height_of_g() {
        // Palm origin 0.30 m above a 5 cm object's centre, g's palm 0.10 m above it, far away.
        let mut x = base();
        x.pos_obj = [2.0, 0.6, 0.70];
        x.pos_g = [2.0, 0.6, 0.80];
        x.pos_ee = [0.5, 0.4, 1.00];
        let mut p = RewardParams::default();
        assert!((r_height(&x, &p) + 0.30).abs() < 1e-12, "literal: −0.30 m");
        p.height_target = HeightTarget::Guidance;
        assert!((r_height(&x, &p) + 0.20).abs() < 1e-12, "to g: −0.20 m");
        x.pos_ee[2] = 0.80;
        assert!(r_height(&x, &p).abs() < 1e-12, "level with g: 0");
    }

    #[test]
    fn shifted_pregrasp_is_zero_at_the_gate_and_positive_inside() {
        let mut x = base();
        x.pos_g = [2.0, 0.6, 0.8];
        x.rot_g = [0.0, 0.0, 0.0];
        x.rot_ee = [0.5, 0.0, 0.0]; // 0.5 rad orientation error = the default allowance
        x.pos_ee = [2.0 - 0.0999, 0.6, 0.8]; // just inside the 0.1 m gate
        let mut p = RewardParams::default();
        assert!(r_pregrasp(&x, &p) < -0.1, "literal: a barrier at the gate");
        p.pregrasp_shift = true;
        assert!(r_pregrasp(&x, &p).abs() < 1e-3, "shifted: 0 at the gate");
        x.pos_ee = [2.0 - 0.02, 0.6, 0.8];
        assert!(
            (r_pregrasp(&x, &p) - 0.08).abs() < 1e-9,
            "α_pos·(0.1 − 0.02 m) = 0.08"
        );
    }
}
