//! The policy's action as a few named corrections of the scripted demonstrator
//! (`[env.actions] mode = "demonstrator_modifiers"`; docs/decisions.md "modifiers of the
//! demonstrator"): instead of 23 joint-space entries the policy outputs [`MOD_DIM`] numbers in
//! [−1, 1] — an offset of the palm target (world x, y, z) and a squeeze of the closing
//! fingers — and the demonstrator (`observation.demonstrator`) turns them into the joint
//! action the env executes. A deviation from the paper's A_t: its purpose is exploration that
//! the demonstrator tolerates (a 1 cm palm offset moves every arm joint coherently through the
//! demonstrator's IK, where independent joint noise of 0.03 rad halves its success,
//! docs/train.md "Limits").

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Number of modifier entries: palm offset x, y, z and the finger squeeze.
pub const MOD_DIM: usize = 4;

/// What the env's action means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionMode {
    /// The paper's A_t: base velocities, arm and hand joint targets ([`crate::ACT_DIM`]).
    #[default]
    Joints,
    /// [`MOD_DIM`] modifiers of the demonstrator's action ([`Modifiers`]).
    DemonstratorModifiers,
}

/// `[env.actions]`: the action's meaning and the modifiers' scales.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ActionConfig {
    pub mode: ActionMode,
    /// Palm-target offset per unit of a position modifier (m). 0.03: a full-scale output moves
    /// g's palm position by 3 cm, about the follower's closing distance and a fingertip pad.
    pub modifier_palm_m: f64,
    /// Added to every finger flexion of the closing posture per unit of the squeeze modifier
    /// (rad; the abductions keep theirs). 0.3 rad ≈ the squeeze that the follower's fallback
    /// posture adds.
    pub modifier_flex_rad: f64,
}

impl Default for ActionConfig {
    fn default() -> Self {
        ActionConfig {
            mode: ActionMode::Joints,
            modifier_palm_m: 0.03,
            modifier_flex_rad: 0.3,
        }
    }
}

impl ActionConfig {
    /// Length of the env's action vector: [`crate::ACT_DIM`] or [`MOD_DIM`].
    pub fn act_dim(&self) -> usize {
        match self.mode {
            ActionMode::Joints => crate::ACT_DIM,
            ActionMode::DemonstratorModifiers => MOD_DIM,
        }
    }

    /// Check the scales; errors name the key.
    pub fn validate(&self) -> fastgrasp_core::Result<()> {
        for (k, v) in [
            ("actions.modifier_palm_m", self.modifier_palm_m),
            ("actions.modifier_flex_rad", self.modifier_flex_rad),
        ] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(fastgrasp_core::Error::config(
                    k,
                    format!("must be finite and in [0, 1], got {v}"),
                ));
            }
        }
        Ok(())
    }

    /// The modifiers of one action (`action[..MOD_DIM]`, each clamped to [−1, 1]; a
    /// non-finite entry counts as 0).
    pub fn modifiers(&self, action: &[f32]) -> Modifiers {
        let m = |i: usize| {
            let v = action.get(i).copied().unwrap_or(0.0);
            if v.is_finite() {
                f64::from(v.clamp(-1.0, 1.0))
            } else {
                0.0
            }
        };
        Modifiers {
            palm_offset_m: Vector3::new(m(0), m(1), m(2)) * self.modifier_palm_m,
            flex_rad: m(3) * self.modifier_flex_rad,
        }
    }
}

/// Corrections a demonstrator applies to its next action ([`crate::Controller::set_modifiers`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Modifiers {
    /// Added to every palm target of the demonstrator (world frame, m).
    pub palm_offset_m: Vector3<f64>,
    /// Added to each finger flexion of the closing posture (rad).
    pub flex_rad: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_scale_modifiers_are_the_documented_offsets() {
        let c = ActionConfig::default();
        let m = c.modifiers(&[1.0, -2.0, f32::NAN, 0.5]);
        // 1 unit = 3 cm; −2 clamps to −1; NaN counts as 0; 0.5 squeeze = 0.15 rad.
        assert!((m.palm_offset_m - Vector3::new(0.03, -0.03, 0.0)).norm() < 1e-12);
        assert!((m.flex_rad - 0.15).abs() < 1e-9);
        assert_eq!(c.act_dim(), crate::ACT_DIM);
        let c = ActionConfig {
            mode: ActionMode::DemonstratorModifiers,
            ..c
        };
        assert_eq!(c.act_dim(), MOD_DIM);
        let bad = ActionConfig {
            modifier_palm_m: f64::NAN,
            ..c
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("modifier_palm_m")
        );
    }
}
