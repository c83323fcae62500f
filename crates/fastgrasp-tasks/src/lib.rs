//! Known-answer MuJoCo tasks behind `fastgrasp_core::VecEnv`, used to prove the PPO trainer.
//!
//! Each task is a [`Task`] (MJCF in `assets/tasks/`, reset, observation, named reward terms,
//! failure test) vectorised by [`TaskVecEnv`]; [`registry::make`] builds one by name.

pub mod cartpole_swingup;
pub mod pendulum;
pub mod registry;
pub mod task;
pub mod task_vec_env;

pub use cartpole_swingup::{CartpoleSwingup, CartpoleSwingupParams};
pub use pendulum::{Pendulum, PendulumParams};
pub use registry::{TaskInfo, make, make_eval, task_info, tasks};
pub use task::Task;
pub use task_vec_env::TaskVecEnv;
