//! What maps an observation to an action in the loop: the project's one controller trait
//! (`fastgrasp_env::controller`, re-exported here), implemented by the scripted baseline, by
//! [`FnController`] (a closure: a test's stand-in), and by a trained policy the binary loads
//! with `fastgrasp_train::deployed_controller` (the deploy crate does not depend on the RL
//! crate, ARCHITECTURE.md boundaries). The loop has no
//! simulator: it passes a [`fastgrasp_env::StateView`] of the robot's measured state
//! ([`fastgrasp_env::RobotState`]), and a controller that needs the simulator's own state (the
//! object's pose or mesh) refuses to act.

use fastgrasp_core::HAND_DOF;
use fastgrasp_env::observation::idx;
use fastgrasp_env::{ACT_DIM, OBS_DIM};

use fastgrasp_env::controller::StateView;
pub use fastgrasp_env::controller::{ControlError, Controller, EpisodeContext};

/// A named closure `(observation, action out) → Result` as a [`Controller`] that reads the
/// observation only (a loaded policy, a test's stand-in).
pub struct FnController<F> {
    name: String,
    f: F,
}

impl<F> FnController<F>
where
    F: FnMut(&[f32], &mut [f32]) -> Result<(), ControlError> + Send,
{
    /// `f` under `name` (reports, errors).
    pub fn new(name: impl Into<String>, f: F) -> Self {
        FnController {
            name: name.into(),
            f,
        }
    }
}

impl<F> Controller for FnController<F>
where
    F: FnMut(&[f32], &mut [f32]) -> Result<(), ControlError> + Send,
{
    fn name(&self) -> &str {
        &self.name
    }
    fn act(
        &mut self,
        obs: &[f32],
        _state: Option<&StateView<'_>>,
    ) -> Result<[f32; ACT_DIM], ControlError> {
        let mut a = [0.0; ACT_DIM];
        (self.f)(obs, &mut a)?;
        Ok(a)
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
    fn reset(&mut self, _ctx: &EpisodeContext<'_>) -> Result<(), ControlError> {
        self.closed = false;
        Ok(())
    }
    fn act(
        &mut self,
        obs: &[f32],
        _state: Option<&StateView<'_>>,
    ) -> Result<[f32; ACT_DIM], ControlError> {
        if obs.len() != OBS_DIM {
            return Err(ControlError::new(
                "scripted",
                format!(
                    "observation {} long, expected the paper's {OBS_DIM}",
                    obs.len()
                ),
            ));
        }
        let p = &self.params;
        let mut action = [0.0; ACT_DIM];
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
        Ok(action)
    }
}
