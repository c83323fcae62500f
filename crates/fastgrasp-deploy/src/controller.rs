//! What maps an observation to an action in the loop: a trained policy (adapted by the binary,
//! `fastgrasp_rl::Policy`) or the scripted baseline. The deploy crate does not depend on the RL
//! crate (ARCHITECTURE.md boundaries).

use fastgrasp_core::HAND_DOF;
use fastgrasp_env::observation::idx;
use fastgrasp_env::{ACT_DIM, OBS_DIM};

use crate::error::{DeployError, Result};

/// An observation (length [`OBS_DIM`]) → action (length [`ACT_DIM`], in [−1, 1]) map.
pub trait Controller {
    /// Short name for reports (`"policy:<dir>"`, `"scripted"`).
    fn name(&self) -> &str;
    /// Write the action for `obs` into `action`. Errors name the cause.
    fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<()>;
    /// Called at each episode start.
    fn reset(&mut self) {}
}

impl<F: FnMut(&[f32], &mut [f32]) -> Result<()>> Controller for (String, F) {
    fn name(&self) -> &str {
        &self.0
    }
    fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<()> {
        (self.1)(obs, action)
    }
}

/// Parameters of [`ScriptedBaseline`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScriptedParams {
    /// Cruise action a₀ (fraction of the 1.3 m/s speed limit).
    pub cruise: f32,
    /// Object – palm distance (m) under which the hand closes.
    pub close_distance_m: f32,
    /// Guidance x in the base frame (m) under which the base stops (the object is beside the arm).
    pub stop_ahead_m: f32,
}

impl Default for ScriptedParams {
    fn default() -> Self {
        ScriptedParams {
            cruise: 0.3,
            close_distance_m: 0.08,
            stop_ahead_m: 0.0,
        }
    }
}

/// A simple scripted controller (no learning, no privileged state: it reads the observation
/// only): drive forward at a cruise speed with the arm at home until the guidance is beside
/// the base, and close the hand once the object is within reach of the palm. A loop exerciser
/// and lower bound, not a grasping method.
#[derive(Debug, Clone)]
pub struct ScriptedBaseline {
    pub params: ScriptedParams,
    /// Hand actions of the open hand (q = 0) and of the power grasp
    /// (`fastgrasp_env::hand_posture::POWER_GRASP`), through the inverse of the action mapping.
    hand_open: [f32; HAND_DOF],
    hand_closed: [f32; HAND_DOF],
    closed: bool,
}

impl ScriptedBaseline {
    /// The baseline for a robot with these hand joint ranges.
    pub fn new(model: &crate::RobotModel, params: ScriptedParams) -> Self {
        let r = model.hand_range();
        let enc = |i: usize, q: f64| {
            let (lo, hi) = (r[i][0], r[i][1]);
            (2.0 * (q.clamp(lo, hi) - lo) / (hi - lo) - 1.0) as f32
        };
        ScriptedBaseline {
            params,
            hand_open: std::array::from_fn(|i| enc(i, 0.0)),
            hand_closed: std::array::from_fn(|i| {
                enc(i, fastgrasp_env::hand_posture::POWER_GRASP[i])
            }),
            closed: false,
        }
    }
}

impl Controller for ScriptedBaseline {
    fn name(&self) -> &str {
        "scripted"
    }
    fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<()> {
        if obs.len() != OBS_DIM || action.len() != ACT_DIM {
            return Err(DeployError::input(
                "scripted baseline",
                format!(
                    "observation {} / action {} long, expected {OBS_DIM} / {ACT_DIM}",
                    obs.len(),
                    action.len()
                ),
            ));
        }
        let p = &self.params;
        action.fill(0.0);
        if obs[idx::OBJ_DIST] < p.close_distance_m {
            self.closed = true;
        }
        let beside = obs[idx::G_POS] < p.stop_ahead_m;
        action[0] = if beside || self.closed { 0.0 } else { p.cruise };
        let hand = if self.closed {
            &self.hand_closed
        } else {
            &self.hand_open
        };
        action[7..].copy_from_slice(hand);
        Ok(())
    }
    fn reset(&mut self) {
        self.closed = false;
    }
}
