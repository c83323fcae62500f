//! The FastGrasp task MDP (paper §III Simulation Setup, §IV-D Policy Learning) over MuJoCo:
//! config, action mapping and rate limits, observation, the ten reward terms, contacts and
//! terminations, domain randomization, the training curriculum, guidance input, whole-body reachability, single and vectorized envs, registry.

pub mod actions;
pub mod bench;
pub mod config;
pub mod contacts;
pub mod controller;
pub mod curriculum;
pub mod env;
pub mod guidance;
pub mod hand_posture;
pub mod model_bank;
pub mod modifiers;
pub mod observation;
pub mod prior;
pub mod randomization;
pub mod reach;
pub mod registry;
pub mod rewards;
pub mod robot_state;
#[cfg(feature = "render")]
pub mod snapshot;
pub mod terminations;
pub mod vec_env;

pub use actions::{
    ACT_DIM, ARM_ACTIONS, BASE_ACTIONS, HAND_ACTIONS, ResidualActions, ResidualMap, residual_maps,
};
pub use config::{EnvConfig, RobotConfig};
pub use controller::{ControlError, Controller, EpisodeContext, StateView, require_state};
pub use curriculum::{CurriculumConfig, CurriculumState};
pub use env::{EndReason, EpisodeSummary, FastGraspEnv, ObjectSchedule, StepResult};
pub use guidance::{
    CloudGuidance, Guidance, GuidanceProvider, GuidanceRequest, HeuristicGuidance, check_cloud,
};
pub use model_bank::ModelBank;
pub use modifiers::{ActionConfig, ActionMode, MOD_DIM, ModifiedDemonstrator, Modifiers};
pub use observation::OBS_DIM;
pub use reach::{GraspPose, ReachFilter, ReachParams, ReachResult, ReachVerdict, Reacher};
pub use robot_state::RobotState;
pub use vec_env::{MAX_ENVS, VecFastGrasp};
