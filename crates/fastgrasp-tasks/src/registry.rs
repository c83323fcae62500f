//! The task registry: every known-answer task by name, with its solved level.

use crate::cartpole_swingup::CartpoleSwingup;
use crate::pendulum::Pendulum;
use crate::task::Task;
use crate::task_vec_env::TaskVecEnv;
use fastgrasp_core::{Error, Result, VecEnv};

/// What the registry tells about a task without building it.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskInfo {
    /// Registry name, as given to `fastgrasp ppo train --task`.
    pub name: &'static str,
    /// Mean episode return at and above which the task counts as solved.
    pub solved_return: f64,
    /// Policy steps per episode (time limit).
    pub max_steps: u32,
    /// Observation and action sizes.
    pub obs_dim: usize,
    pub act_dim: usize,
    /// Reward term names, in `EpisodeInfo::term_sums` order.
    pub reward_terms: &'static [&'static str],
}

fn info<T: Task>(t: &T) -> TaskInfo {
    TaskInfo {
        name: t.name(),
        solved_return: t.solved_return(),
        max_steps: t.max_steps(),
        obs_dim: t.obs_dim(),
        act_dim: t.act_dim(),
        reward_terms: t.reward_term_names(),
    }
}

/// Every registered task, in a stable order.
pub fn tasks() -> Vec<TaskInfo> {
    vec![
        info(&Pendulum::default()),
        info(&CartpoleSwingup::default()),
    ]
}

/// The registry entry named `name`.
pub fn task_info(name: &str) -> Result<TaskInfo> {
    tasks()
        .into_iter()
        .find(|t| t.name == name)
        .ok_or_else(|| unknown(name))
}

/// Build `num_envs` envs of task `name` (default parameters) for training: the first
/// episodes end at random lengths so the batch covers every phase of an episode
/// ([`TaskVecEnv::with_random_start`]).
pub fn make(name: &str, num_envs: usize) -> Result<Box<dyn VecEnv>> {
    build(name, num_envs, true)
}

/// As [`make`] but every episode runs its full length (for evaluation).
pub fn make_eval(name: &str, num_envs: usize) -> Result<Box<dyn VecEnv>> {
    build(name, num_envs, false)
}

fn build(name: &str, num_envs: usize, random_start: bool) -> Result<Box<dyn VecEnv>> {
    Ok(match name {
        "pendulum" => Box::new(
            TaskVecEnv::new(Pendulum::default(), num_envs)?.with_random_start(random_start),
        ),
        "cartpole-swingup" => Box::new(
            TaskVecEnv::new(CartpoleSwingup::default(), num_envs)?.with_random_start(random_start),
        ),
        _ => return Err(unknown(name)),
    })
}

fn unknown(name: &str) -> Error {
    let names: Vec<&str> = tasks().iter().map(|t| t.name).collect();
    Error::config(
        "task",
        format!("unknown task `{name}`; registered: {}", names.join(", ")),
    )
}
