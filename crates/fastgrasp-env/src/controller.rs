//! The one controller interface of the project: whatever maps an observation O_t to an
//! action — a learned policy, a scripted baseline, a demonstrator — in evaluation
//! (`fastgrasp_eval`), in the env as an action prior ([`crate::prior`]) and in the deployed
//! loop (`fastgrasp_deploy`).
//!
//! Learned policies read only the observation (paper §IV-D). Scripted controllers (the
//! Burgess et al. baseline, the reach follower) may also read privileged simulator state
//! through [`StateView`]: the object's position stands in for the perception the original
//! system had, and the robot's own joint state and kinematics are what its controller reads
//! on the real robot. A deployed loop builds its view from the robot's sensors
//! ([`crate::robot_state::RobotState`]: the kinematic model at the measured joints, the
//! perceived cloud, the tracked object centre); a controller that needs what only the
//! simulator has (the object's mesh pose) returns [`ControlError`] instead of acting.

use fastgrasp_core::{CloudKind, ObjectModel};
use fastgrasp_sim::RobotLayout;
use fastgrasp_sim::mujoco_rs::prelude::*;

use crate::actions::{ACT_DIM, Commands};
use crate::config::EnvConfig;
use crate::contacts::{ContactSummary, HandTableRule, summarize};
use crate::env::FastGraspEnv;
use crate::guidance::Guidance;
use crate::robot_state::RobotState;

/// What a controller learns at the start of an episode.
pub struct EpisodeContext<'a> {
    /// Global trial id (unique over the whole evaluation; independent of sharding; the
    /// episode counter of a deployed loop).
    pub trial: u64,
    /// Seed of this trial's controller randomness (derived from the run seed and `trial`).
    pub seed: u64,
    /// The object of this trial (`None` on a real robot: only its point cloud is known).
    pub object: Option<&'a ObjectModel>,
    /// The env configuration (limits, control period).
    pub env_config: &'a EnvConfig,
    /// The episode's grasp guidance g, as the env (or the deployed pipeline) computed it.
    pub guidance: &'a Guidance,
    /// Which point cloud the method's perception uses.
    pub point_cloud: CloudKind,
    /// Privileged state at reset (`None` outside the simulator).
    pub state: Option<StateView<'a>>,
}

/// Read-only view of the simulator state or of a robot's measured state ([`RobotState`]), for
/// scripted controllers only.
///
/// Everything is in the world frame (m, rad). Learned policies must not read it: the harness
/// passes it to every controller, and a learned policy's `act` uses its `obs` argument alone.
#[derive(Clone, Copy)]
pub struct StateView<'a> {
    src: Source<'a>,
}

/// Where a [`StateView`] reads from.
#[derive(Clone, Copy)]
enum Source<'a> {
    /// The simulator: every body, the object's included.
    Sim(&'a FastGraspEnv),
    /// A robot's own sensors ([`RobotState`]): the kinematic model posed at the measured
    /// joints, the object only as perceived.
    Robot(&'a RobotState),
}

impl<'a> StateView<'a> {
    /// A view of `env` (after its reset).
    pub fn new(env: &'a FastGraspEnv) -> Self {
        StateView {
            src: Source::Sim(env),
        }
    }
    /// A view of a robot's measured state (a deployed loop): [`Self::data`] is the robot's
    /// kinematic model at the measured joints (its object body a placeholder parked out of
    /// reach), [`Self::object_point`] the tracked object centre.
    pub fn robot(state: &'a RobotState) -> Self {
        StateView {
            src: Source::Robot(state),
        }
    }
    /// `true` for the simulator's state (the object's pose and mesh are real); `false` for a
    /// robot's measured state, where only the perceived cloud and the tracked centre are.
    pub fn is_simulated(&self) -> bool {
        matches!(self.src, Source::Sim(_))
    }
    /// The MuJoCo data (positions, velocities, kinematics after the last step; on a robot the
    /// kinematic model at the measured joints, velocities zero).
    pub fn data(&self) -> &'a MjData<Box<MjModel>> {
        match self.src {
            Source::Sim(e) => e.data(),
            Source::Robot(r) => r.data(),
        }
    }
    /// Ids and addresses of the robot's joints, actuators, bodies and sites.
    pub fn layout(&self) -> &'a RobotLayout {
        match self.src {
            Source::Sim(e) => e.layout(),
            Source::Robot(r) => r.layout(),
        }
    }
    /// Table-top height of this episode (m).
    pub fn table_top(&self) -> f64 {
        match self.src {
            Source::Sim(e) => e.table_top(),
            Source::Robot(r) => r.table_top(),
        }
    }
    /// The point cloud the episode's guidance g was computed from (world, m: what the
    /// perception saw, full or partial) and the wrist camera position at reset (world, m);
    /// `None` when the guidance provider perceives none (heuristic, dataset grasps).
    pub fn guidance_cloud(&self) -> Option<(&'a crate::guidance::PerceivedCloud, [f64; 3])> {
        match self.src {
            Source::Sim(e) => e.guidance_cloud(),
            Source::Robot(r) => r.cloud(),
        }
    }
    /// Object centre of mass, world (m): "the object as a single point".
    /// On a robot: the tracked object centre (the measurement's wrist-camera position,
    /// in the world).
    pub fn object_point(&self) -> [f64; 3] {
        match self.src {
            Source::Sim(_) => self.data().xipos()[self.layout().body_object],
            Source::Robot(r) => r.object(),
        }
    }
    /// Palm-centre site, world (m).
    pub fn palm_center(&self) -> [f64; 3] {
        self.data().site_xpos()[self.layout().site_palm_center]
    }
    /// Base pose (x, y, yaw) in the world (m, m, rad).
    pub fn base_pose(&self) -> [f64; 3] {
        let l = self.layout();
        let q = self.data().qpos();
        [q[l.base_qpos[0]], q[l.base_qpos[1]], q[l.base_qpos[2]]]
    }
    /// Arm joint positions j1 j2 j3 j5 j6 (rad).
    pub fn arm_q(&self) -> [f64; 5] {
        let l = self.layout();
        let q = self.data().qpos();
        std::array::from_fn(|i| q[l.arm_qpos[i]])
    }
    /// The 9 binary touch bits (palm first) of the last observation.
    pub fn touch(&self) -> [bool; 9] {
        match self.src {
            Source::Sim(e) => e.touch(),
            Source::Robot(r) => r.touch(),
        }
    }
    /// The current state's contacts classified as the env classifies them at every step
    /// ([`crate::contacts::summarize`] under the episode's hand–table rule): hand–object and
    /// hand–table counts among them. The touch bits cannot tell these apart: a sensor sums
    /// every contact in its volume, the table's included. On a robot: the contacts the
    /// kinematic model predicts at the measured joints (robot and table; no object).
    /// Allocates; for diagnostics.
    pub fn contacts(&self) -> ContactSummary {
        let mut pairs = Vec::new();
        FastGraspEnv::collect_contacts(self.data(), &mut pairs);
        let ep = &self.config().episode;
        summarize(
            &pairs,
            self.layout(),
            HandTableRule::of(ep.hand_table_terminates, ep.finger_table_allowed),
        )
    }
    /// The colliding hand geom whose lowest point is lowest, and that point's height over the
    /// table top (m; negative = below it). Boxes by their corners, other shapes by their
    /// bounding radius (an upper bound on how low they reach).
    pub fn lowest_hand_point(&self) -> (usize, f64) {
        let d = self.data();
        let m = d.model();
        let (xpos, xmat, size, rbound) =
            (d.geom_xpos(), d.geom_xmat(), m.geom_size(), m.geom_rbound());
        let mut best = (0, f64::INFINITY);
        for (g, p) in self.layout().geom_part.iter().enumerate() {
            // Visual geoms (the wrist camera's box) collide with nothing.
            if *p != fastgrasp_sim::Part::Hand
                || (m.geom_contype()[g] | m.geom_conaffinity()[g]) == 0
            {
                continue;
            }
            let low = if m.geom_type()[g] == MjtGeomBase::mjGEOM_BOX {
                let r = xmat[g];
                xpos[g][2] - (0..3).map(|k| r[6 + k].abs() * size[g][k]).sum::<f64>()
            } else {
                xpos[g][2] - rbound[g]
            };
            if low < best.1 {
                best = (g, low);
            }
        }
        (best.0, best.1 - self.table_top())
    }
    /// The arm joint targets and base commands currently sent (after rate limiting).
    pub fn sent(&self) -> &'a Commands {
        match self.src {
            Source::Sim(e) => e.sent_commands(),
            Source::Robot(r) => r.sent(),
        }
    }
    /// The env configuration.
    pub fn config(&self) -> &'a EnvConfig {
        match self.src {
            Source::Sim(e) => e.config(),
            Source::Robot(r) => r.config(),
        }
    }
}

/// Why a controller could not start an episode or act: it names the controller and the
/// cause (a scripted controller run without the simulator state it reads, an observation of
/// the wrong length, a policy that returned a non-finite action).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ControlError {
    /// The controller's [`Controller::name`].
    pub controller: String,
    /// What went wrong and what to do about it.
    pub msg: String,
}

impl ControlError {
    /// An error of `controller`.
    pub fn new(controller: impl Into<String>, msg: impl Into<String>) -> Self {
        ControlError {
            controller: controller.into(),
            msg: msg.into(),
        }
    }

    /// `controller` reads simulator state ([`StateView`]) and was run without it.
    pub fn needs_state(controller: &str) -> Self {
        ControlError::new(
            controller,
            "reads the robot's state (joint state, kinematics, the perceived object), which \
             the simulator or a deployed loop's `RobotState` provides, and was given none",
        )
    }
}

impl std::fmt::Display for ControlError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "controller `{}`: {}", self.controller, self.msg)
    }
}

impl std::error::Error for ControlError {}

/// `state`, or [`ControlError::needs_state`] naming `controller`: the first line of a
/// scripted controller's `act`.
pub fn require_state<'s, 'a>(
    controller: &str,
    state: Option<&'s StateView<'a>>,
) -> Result<&'s StateView<'a>, ControlError> {
    state.ok_or_else(|| ControlError::needs_state(controller))
}

/// A per-env controller: one instance drives one episode at a time.
pub trait Controller: Send {
    /// Short name for reports and errors (`"burgess"`, `"reach-follower"`, `"policy"`).
    fn name(&self) -> &str;
    /// Start an episode. Default: nothing to reset (a stateless controller).
    fn reset(&mut self, _ctx: &EpisodeContext<'_>) -> Result<(), ControlError> {
        Ok(())
    }
    /// The action for observation `obs` (length [`crate::OBS_DIM`] or the policy's own
    /// observation length); entries in [-1, 1] (the env clips). `state` is the simulator's
    /// (`None` on a real robot) and is for scripted controllers only.
    fn act(
        &mut self,
        obs: &[f32],
        state: Option<&StateView<'_>>,
    ) -> Result<[f32; ACT_DIM], ControlError>;
    /// Told, after `act`, that another driver's `action` was executed instead of this
    /// controller's (a DAgger round, where the demonstrator only labels; `state` is the env
    /// before that step). Controllers that integrate internal targets resynchronise them so
    /// their next action is a label for the state actually reached. Default: nothing.
    fn executed(&mut self, _action: &[f32], _state: &StateView<'_>) {}
    /// Corrections for the next [`Controller::act`] (`[env.actions] mode =
    /// "demonstrator_modifiers"`: the policy's action, decoded by
    /// [`crate::ActionConfig::modifiers`]). Default: ignored (a controller without named
    /// targets to correct).
    fn set_modifiers(&mut self, _m: &crate::Modifiers) {}
}

impl From<ControlError> for fastgrasp_core::Error {
    fn from(e: ControlError) -> Self {
        fastgrasp_core::Error::Other(e.to_string())
    }
}
