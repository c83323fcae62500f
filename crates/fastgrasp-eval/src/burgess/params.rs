//! Parameters of the Burgess et al. baseline (documented units, TOML-loadable, `Default`).

use fastgrasp_core::{Error, HAND_DOF};
use serde::{Deserialize, Serialize};

/// The reactive whole-body controller's gains, weights, limits and grasp trigger.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BurgessParams {
    /// Position gain of the end-effector task ν_p = k_p·e_p (1/s).
    pub k_pos: f64,
    /// Orientation gain ν_ω = k_r·e_r (1/s); e_r is the axis-angle error to the level side grasp.
    pub k_rot: f64,
    /// Largest commanded lateral/vertical ee speed (m/s).
    pub max_ee_speed: f64,
    /// Largest commanded ee angular speed (rad/s).
    pub max_ee_rot_speed: f64,
    /// Nominal base forward speed as a fraction of `robot.max_forward_speed`.
    pub base_speed_fraction: f64,
    /// Lowest base forward speed as a fraction of `robot.max_forward_speed` (the base keeps moving).
    pub base_min_fraction: f64,
    /// Weight of (v_f − v_nominal)² (s²/m²).
    pub w_base_speed: f64,
    /// Weight of ω² (s²/rad²).
    pub w_yaw: f64,
    /// Weight of each q̇² (s²/rad²).
    pub w_joint: f64,
    /// Slack weights of the linear (x, y, z) and angular task rows.
    pub w_slack_pos: f64,
    pub w_slack_rot: f64,
    /// Manipulability gain λ_m: linear cost −λ_m ∇m (NEO's manipulability term).
    pub manipulability_gain: f64,
    /// Arm joint speed limit as a fraction of `robot.arm_max_deg_s`.
    pub joint_speed_fraction: f64,
    /// Joint-limit damper: influence distance ρ_i and stop distance ρ_s (rad), gain ξ (1/s).
    pub damper_influence: f64,
    pub damper_stop: f64,
    pub damper_gain: f64,
    /// Lowest allowed grasp-point height above the table top (m; the ring fingertip hangs
    /// ≈ 6 cm below it in the level side grasp) and its damper gain (1/s).
    pub palm_table_clearance: f64,
    pub table_damper_gain: f64,
    /// Lowest allowed middle/ring fingertip-site height above the table top (m).
    pub tip_table_clearance: f64,
    /// Largest upward speed a violated table damper may demand (m/s; keeps the QP feasible).
    pub max_recovery_speed: f64,
    /// Pre-grasp stand-off: grasp point this far on the robot side (−y) of the object point (m).
    pub pregrasp_standoff: f64,
    /// Grasp offset: final grasp-point distance on the robot side of the object point (m).
    pub grasp_offset: f64,
    /// Switch from pre-grasp to grasp target when the grasp point is within this distance of the
    /// pre-grasp point in the x–z plane (m).
    pub pregrasp_switch: f64,
    /// Close the hand when the grasp point is within this distance of the object point (m),
    /// or when any touch sensor fires.
    pub close_distance: f64,
    /// After the close trigger, keep tracking the object this long before lifting (s).
    pub close_track_s: f64,
    /// Lift height of the palm above its height at the trigger (m).
    pub lift_height: f64,
    /// Closing posture (rad, LEAP order); default `fastgrasp_env::hand_posture::POWER_GRASP`.
    pub close_posture: [f64; HAND_DOF],
    /// Open pre-shape (rad, LEAP order).
    pub preshape: [f64; HAND_DOF],
    /// Follow the episode's guidance g instead of the object point (off = the paper's
    /// baseline, which sees the object as a point). On: the grasp point is driven to where it
    /// sits at g (pre-grasp `pregrasp_standoff` back along g's palm normal first), the palm
    /// orientation to g's, and the hand closes to g's joints plus `guided_squeeze`. The
    /// demonstrator of the policy's warm start (docs/decisions.md "guided demonstrator").
    pub follow_guidance: bool,
    /// Guided mode: lowest grasp-point height above the table top (m; g itself was filtered
    /// to keep the hand clear of the table, so only a small margin is needed).
    pub guided_palm_table_clearance: f64,
    /// Guided mode: lowest middle/ring fingertip-site height above the table top (m).
    pub guided_tip_table_clearance: f64,
    /// Guided mode: added to g's flexion joints (every joint but the three finger
    /// abductions and the thumb's axial one) when closing (rad): g's fingers touch the
    /// surface, the PD needs targets inside it to press.
    pub guided_squeeze: f64,
    /// DAgger labelling only ([`crate::Controller::executed`], when another driver's action
    /// was executed): a closed hand (closing or lifting) that touches nothing while its grasp
    /// point is farther than this from the close target reopens and approaches again, so a
    /// label depends on the state reached and not on a closing the executed actions never
    /// followed (m; `None` = stay closed, as when the controller drives itself).
    pub relabel_reopen_distance: Option<f64>,
}

impl Default for BurgessParams {
    fn default() -> Self {
        BurgessParams {
            k_pos: 4.0,
            k_rot: 2.0,
            max_ee_speed: 0.8,
            max_ee_rot_speed: 1.0,
            base_speed_fraction: 1.0,
            base_min_fraction: 0.1,
            w_base_speed: 10.0,
            w_yaw: 10.0,
            w_joint: 0.05,
            w_slack_pos: 200.0,
            w_slack_rot: 5.0,
            manipulability_gain: 0.01,
            joint_speed_fraction: 0.95,
            damper_influence: 0.3,
            damper_stop: 0.05,
            damper_gain: 1.0,
            palm_table_clearance: 0.115,
            table_damper_gain: 6.0,
            tip_table_clearance: 0.03,
            max_recovery_speed: 0.3,
            pregrasp_standoff: 0.12,
            grasp_offset: 0.045,
            pregrasp_switch: 0.25,
            close_distance: 0.08,
            close_track_s: 0.7,
            lift_height: 0.15,
            close_posture: fastgrasp_env::hand_posture::POWER_GRASP,
            preshape: [0.0; HAND_DOF],
            follow_guidance: false,
            guided_palm_table_clearance: 0.01,
            guided_tip_table_clearance: 0.008,
            guided_squeeze: 0.35,
            relabel_reopen_distance: None,
        }
    }
}

impl BurgessParams {
    /// Parse TOML (every key optional; unknown keys are errors).
    pub fn from_toml_str(s: &str) -> fastgrasp_core::Result<Self> {
        toml::from_str(s).map_err(|e| Error::Other(format!("invalid Burgess parameters: {e}")))
    }
}

impl BurgessParams {
    /// Check every value before a controller is built: all finite; gains, speeds and weights
    /// in their ranges. The error names the key, the allowed range and the value.
    pub fn validate(&self) -> fastgrasp_core::Result<()> {
        let positive = [
            ("k_pos", self.k_pos),
            ("k_rot", self.k_rot),
            ("max_ee_speed", self.max_ee_speed),
            ("max_ee_rot_speed", self.max_ee_rot_speed),
            ("joint_speed_fraction", self.joint_speed_fraction),
            ("max_recovery_speed", self.max_recovery_speed),
        ];
        for (k, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::config(
                    format!("burgess.{k}"),
                    format!("must be a finite number > 0, got {v}"),
                ));
            }
        }
        let non_negative = [
            ("base_speed_fraction", self.base_speed_fraction),
            ("base_min_fraction", self.base_min_fraction),
            ("w_base_speed", self.w_base_speed),
            ("w_yaw", self.w_yaw),
            ("w_joint", self.w_joint),
            ("w_slack_pos", self.w_slack_pos),
            ("w_slack_rot", self.w_slack_rot),
            ("manipulability_gain", self.manipulability_gain),
            ("damper_influence", self.damper_influence),
            ("damper_stop", self.damper_stop),
            ("damper_gain", self.damper_gain),
            ("table_damper_gain", self.table_damper_gain),
            ("pregrasp_switch", self.pregrasp_switch),
            ("close_distance", self.close_distance),
            ("close_track_s", self.close_track_s),
        ];
        for (k, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::config(
                    format!("burgess.{k}"),
                    format!("must be a finite number >= 0, got {v}"),
                ));
            }
        }
        let finite = [
            ("palm_table_clearance", self.palm_table_clearance),
            ("tip_table_clearance", self.tip_table_clearance),
            ("pregrasp_standoff", self.pregrasp_standoff),
            ("grasp_offset", self.grasp_offset),
            ("lift_height", self.lift_height),
            (
                "guided_palm_table_clearance",
                self.guided_palm_table_clearance,
            ),
            (
                "guided_tip_table_clearance",
                self.guided_tip_table_clearance,
            ),
            ("guided_squeeze", self.guided_squeeze),
            (
                "relabel_reopen_distance",
                self.relabel_reopen_distance.unwrap_or(0.0),
            ),
        ];
        for (k, v) in finite {
            if !v.is_finite() {
                return Err(Error::config(
                    format!("burgess.{k}"),
                    format!("must be a finite number, got {v}"),
                ));
            }
        }
        for (k, a) in [
            ("close_posture", &self.close_posture),
            ("preshape", &self.preshape),
        ] {
            if let Some((i, v)) = a.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(Error::config(
                    format!("burgess.{k}"),
                    format!("entry {i} = {v}: every joint angle must be finite (rad)"),
                ));
            }
        }
        if self.damper_stop >= self.damper_influence && self.damper_gain > 0.0 {
            return Err(Error::config(
                "burgess.damper_stop",
                format!(
                    "{} must be below `damper_influence` = {}",
                    self.damper_stop, self.damper_influence
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod validate_tests {
    use super::*;

    #[test]
    fn defaults_pass_and_nan_or_negative_gains_are_named() {
        BurgessParams::default().validate().unwrap();
        let bad = BurgessParams::from_toml_str("k_pos = nan").unwrap();
        assert!(bad.validate().unwrap_err().to_string().contains("k_pos"));
        let bad = BurgessParams::from_toml_str("w_yaw = -1.0").unwrap();
        assert!(bad.validate().unwrap_err().to_string().contains("w_yaw"));
        let mut p = BurgessParams::default();
        p.preshape[3] = f64::INFINITY;
        assert!(p.validate().unwrap_err().to_string().contains("preshape"));
    }
}
