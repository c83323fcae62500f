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

/// A policy over the modifiers and the demonstrator it corrects, as one [`crate::Controller`]:
/// what the env's `step` does under `mode = "demonstrator_modifiers"`, for a loop that runs
/// without the env (a deployed robot). The policy sees O_t followed by the demonstrator's last
/// executed action (the `observation.demonstrator` block, zeros at an episode's start); its
/// first [`MOD_DIM`] outputs become [`Modifiers`] ([`ActionConfig::modifiers`]); the
/// demonstrator acts with them, and its action is what the loop executes.
pub struct ModifiedDemonstrator {
    name: String,
    policy: Box<dyn crate::Controller>,
    demonstrator: Box<dyn crate::Controller>,
    actions: ActionConfig,
    /// Where the demonstrator block starts in the policy's observation.
    offset: usize,
    obs: Vec<f32>,
    last: [f32; crate::ACT_DIM],
    /// `false`: the policy is not asked, the modifiers stay zero (the demonstrator's own
    /// figure, for a paired comparison).
    policy_on: bool,
}

impl ModifiedDemonstrator {
    /// `policy` correcting `demonstrator` as `cfg` (the policy's trained env) says; errors
    /// when `cfg` is not a modifiers env with a demonstrator, or sets the reach plan (its
    /// observation block is computed in the simulator only).
    pub fn new(
        policy: Box<dyn crate::Controller>,
        demonstrator: Box<dyn crate::Controller>,
        cfg: &crate::EnvConfig,
    ) -> Result<Self, crate::ControlError> {
        let name = format!("{}+{}", policy.name(), demonstrator.name());
        let err = |msg: &str| crate::ControlError::new(name.clone(), msg);
        if cfg.actions.mode != ActionMode::DemonstratorModifiers {
            return Err(err(
                "the policy's env has actions.mode = \"joints\": its action is executed as is, \
                 there are no modifiers to apply",
            ));
        }
        if cfg.observation.demonstrator.is_none() {
            return Err(err(
                "actions.mode = \"demonstrator_modifiers\" needs observation.demonstrator",
            ));
        }
        if cfg.observation.reach_plan {
            return Err(err(
                "observation.reach_plan is computed in the simulator only; deploy a policy \
                 trained without it",
            ));
        }
        let offset = cfg.observation.demonstrator_offset();
        Ok(ModifiedDemonstrator {
            name,
            policy,
            demonstrator,
            actions: cfg.actions.clone(),
            offset,
            obs: vec![0.0; offset + crate::ACT_DIM],
            last: [0.0; crate::ACT_DIM],
            policy_on: true,
        })
    }

    /// The demonstrator alone (modifiers zero, the policy never asked): what the policy's
    /// corrections add is the difference to [`Self::new`]'s figure on the same episodes.
    pub fn demonstrator_only(mut self) -> Self {
        self.policy_on = false;
        self.name = format!("{}(modifiers off)", self.name);
        self
    }

    /// The demonstrator's last executed action (the policy's observation block).
    pub fn last_executed(&self) -> &[f32; crate::ACT_DIM] {
        &self.last
    }
}

impl crate::Controller for ModifiedDemonstrator {
    fn name(&self) -> &str {
        &self.name
    }
    fn reset(&mut self, ctx: &crate::EpisodeContext<'_>) -> Result<(), crate::ControlError> {
        self.last = [0.0; crate::ACT_DIM];
        self.demonstrator.reset(ctx)?;
        self.policy.reset(ctx)
    }
    fn act(
        &mut self,
        obs: &[f32],
        state: Option<&crate::StateView<'_>>,
    ) -> Result<[f32; crate::ACT_DIM], crate::ControlError> {
        let off = self.offset;
        if obs.len() < off {
            return Err(crate::ControlError::new(
                self.name.clone(),
                format!(
                    "observation has {} values, the policy reads {off} + its demonstrator block",
                    obs.len()
                ),
            ));
        }
        self.obs[..off].copy_from_slice(&obs[..off]);
        self.obs[off..].copy_from_slice(&self.last);
        let m = if self.policy_on {
            let a = self.policy.act(&self.obs, state)?;
            self.actions.modifiers(&a[..MOD_DIM])
        } else {
            Modifiers::default()
        };
        self.demonstrator.set_modifiers(&m);
        let executed = self.demonstrator.act(&[], state)?;
        self.last = executed;
        Ok(executed)
    }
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

    /// A demonstrator that echoes the modifiers it was given (palm x offset → entry 0,
    /// squeeze → entry 1) and a policy that outputs 0.5 everywhere.
    struct Echo(Modifiers);
    impl crate::Controller for Echo {
        fn name(&self) -> &str {
            "echo"
        }
        fn set_modifiers(&mut self, m: &Modifiers) {
            self.0 = *m;
        }
        fn act(
            &mut self,
            _obs: &[f32],
            _state: Option<&crate::StateView<'_>>,
        ) -> Result<[f32; crate::ACT_DIM], crate::ControlError> {
            let mut a = [0.0; crate::ACT_DIM];
            a[0] = self.0.palm_offset_m.x as f32;
            a[1] = self.0.flex_rad as f32;
            Ok(a)
        }
    }
    struct Half(usize);
    impl crate::Controller for Half {
        fn name(&self) -> &str {
            "half"
        }
        fn act(
            &mut self,
            obs: &[f32],
            _state: Option<&crate::StateView<'_>>,
        ) -> Result<[f32; crate::ACT_DIM], crate::ControlError> {
            self.0 = obs.len();
            Ok([0.5; crate::ACT_DIM])
        }
    }

    #[test]
    fn the_policy_corrects_the_demonstrator_as_the_env_does() {
        use crate::Controller;
        let mut cfg = crate::EnvConfig::default();
        let joints =
            ModifiedDemonstrator::new(Box::new(Half(0)), Box::new(Echo(Default::default())), &cfg);
        assert!(joints.err().unwrap().msg.contains("joints"));
        cfg.actions.mode = ActionMode::DemonstratorModifiers;
        cfg.observation.demonstrator = Some("echo".into());
        let mut c =
            ModifiedDemonstrator::new(Box::new(Half(0)), Box::new(Echo(Default::default())), &cfg)
                .unwrap();
        let obs = [0.0f32; crate::OBS_DIM];
        let a = c.act(&obs, None).unwrap();
        // 0.5 of 3 cm and of 0.3 rad.
        assert!(
            (a[0] - 0.015).abs() < 1e-6 && (a[1] - 0.15).abs() < 1e-6,
            "{a:?}"
        );
        assert_eq!(c.last_executed(), &a);
        let mut alone = c.demonstrator_only();
        assert_eq!(alone.act(&obs, None).unwrap()[..2], [0.0, 0.0]);
        assert!(alone.name().ends_with("(modifiers off)"));
    }
}
