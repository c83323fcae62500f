//! The one interface every evaluated method implements: a per-env [`Controller`] made by a
//! [`ControllerFactory`], deterministic given its episode seed.
//!
//! Learned policies read only the observation O_t (paper §IV-D). Scripted controllers (the
//! Burgess et al. baseline) may also read privileged simulator state through [`StateView`]:
//! the object's position stands in for the perception the original system had, and the
//! robot's own joint state and kinematics are what its controller reads on the real robot.

use fastgrasp_core::{CloudKind, ObjectModel};
use fastgrasp_env::{ACT_DIM, EnvConfig, FastGraspEnv, Guidance};
use fastgrasp_sim::RobotLayout;
use fastgrasp_sim::mujoco_rs::prelude::*;

/// What a controller learns at the start of an episode.
pub struct EpisodeContext<'a> {
    /// Global trial id (unique over the whole evaluation; independent of sharding).
    pub trial: u64,
    /// Seed of this trial's controller randomness (derived from the run seed and `trial`).
    pub seed: u64,
    /// The object of this trial.
    pub object: &'a ObjectModel,
    /// The env configuration (limits, control period).
    pub env_config: &'a EnvConfig,
    /// The episode's grasp guidance g (world frame), as the env computed it.
    pub guidance: &'a Guidance,
    /// Which point cloud the method's perception uses.
    pub point_cloud: CloudKind,
    /// Privileged state at reset (scripted controllers only).
    pub state: StateView<'a>,
}

/// Read-only view of the simulator state, for scripted controllers only.
///
/// Everything is in the world frame (m, rad). Learned policies must not read it: the harness
/// passes it to every controller, and a learned policy's `act` uses its `obs` argument alone.
#[derive(Clone, Copy)]
pub struct StateView<'a> {
    env: &'a FastGraspEnv,
}

impl<'a> StateView<'a> {
    /// A view of `env` (after its reset).
    pub fn new(env: &'a FastGraspEnv) -> Self {
        StateView { env }
    }
    /// The MuJoCo data (positions, velocities, kinematics after the last step).
    pub fn data(&self) -> &'a MjData<Box<MjModel>> {
        self.env.data()
    }
    /// Ids and addresses of the robot's joints, actuators, bodies and sites.
    pub fn layout(&self) -> &'a RobotLayout {
        self.env.layout()
    }
    /// Table-top height of this episode (m).
    pub fn table_top(&self) -> f64 {
        self.env.table_top()
    }
    /// Object centre of mass, world (m): "the object as a single point".
    pub fn object_point(&self) -> [f64; 3] {
        self.data().xipos()[self.layout().body_object]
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
        self.env.touch()
    }
    /// The arm joint targets and base commands currently sent (after rate limiting).
    pub fn sent(&self) -> &'a fastgrasp_env::actions::Commands {
        self.env.sent_commands()
    }
    /// The env configuration.
    pub fn config(&self) -> &'a EnvConfig {
        self.env.config()
    }
}

/// A per-env controller: one instance drives one episode at a time.
pub trait Controller: Send {
    /// Start an episode.
    fn reset(&mut self, ctx: &EpisodeContext<'_>);
    /// The action for observation `obs` (length [`fastgrasp_env::OBS_DIM`]); entries in
    /// [-1, 1] (the env clips). `state` is for scripted controllers only.
    fn act(&mut self, obs: &[f32], state: &StateView<'_>) -> [f32; ACT_DIM];
    /// Told, after `act`, that another driver's `action` was executed instead of this
    /// controller's (a DAgger round, where the demonstrator only labels; `state` is the env
    /// before that step). Controllers that integrate internal targets resynchronise them so
    /// their next action is a label for the state actually reached. Default: nothing.
    fn executed(&mut self, _action: &[f32], _state: &StateView<'_>) {}
}

/// Makes controllers; shared by every worker thread.
pub trait ControllerFactory: Sync {
    /// Short name for reports (`"burgess"`, `"zero"`, `"random"`, a checkpoint name).
    fn name(&self) -> String;
    /// Parameters that determine the controller's behaviour (recorded in shard headers, so
    /// shards of different settings never merge).
    fn params(&self) -> serde_json::Value;
    /// A fresh controller.
    fn make(&self) -> Box<dyn Controller>;
    /// The observation length a learned controller needs (None: any; scripted controllers
    /// read the state). Runs check it against the env config's before the first trial.
    fn obs_dim(&self) -> Option<usize> {
        None
    }
}
