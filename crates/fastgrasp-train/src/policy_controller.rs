//! A trained policy as a controller of the evaluation harness (paper §V-A): it acts on the
//! observation alone (never on the privileged [`StateView`]), deterministically (the Gaussian
//! mean), exactly as in deployment.

use std::path::Path;
use std::sync::Arc;

use fastgrasp_env::actions::ACT_DIM;
use fastgrasp_eval::{ControlError, Controller, ControllerFactory, StateView};
use fastgrasp_rl::Policy;

use crate::error::{Result, TrainError};

/// Makes controllers that share one loaded policy.
pub struct PolicyFactory {
    policy: Arc<Policy>,
    name: String,
    path: String,
}

impl PolicyFactory {
    /// Load the checkpoint at `path` (a checkpoint folder or a run folder: its latest);
    /// the error names the path and the fix. Checks the policy's sizes against the env's.
    pub fn load(path: &Path) -> Result<Self> {
        let policy = Policy::load(path).map_err(|source| TrainError::PolicyLoad {
            path: path.to_path_buf(),
            source,
        })?;
        let plan = fastgrasp_env::OBS_DIM + fastgrasp_env::observation::PLAN_DIM;
        // O_t, + the reach plan, + the demonstrator's action (either or both).
        let sizes = [fastgrasp_env::OBS_DIM, plan];
        if !sizes
            .iter()
            .any(|&n| [n, n + ACT_DIM].contains(&policy.obs_dim()))
            || ![ACT_DIM, fastgrasp_env::MOD_DIM].contains(&policy.act_dim())
        {
            return Err(TrainError::Checkpoint {
                path: path.to_path_buf(),
                msg: format!(
                    "policy sizes obs {} / act {} do not match the FastGrasp env (obs {} or, with observation.reach_plan, {}; + {} with observation.demonstrator / act {}, or {} with actions.mode = \"demonstrator_modifiers\")",
                    policy.obs_dim(),
                    policy.act_dim(),
                    fastgrasp_env::OBS_DIM,
                    plan,
                    ACT_DIM,
                    ACT_DIM,
                    fastgrasp_env::MOD_DIM
                ),
            });
        }
        let name = path
            .file_name()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "policy".into());
        Ok(PolicyFactory {
            policy: Arc::new(policy),
            name: format!("policy:{name}"),
            path: path.display().to_string(),
        })
    }

    /// The shared policy.
    pub fn policy(&self) -> &Arc<Policy> {
        &self.policy
    }
}

/// One env's controller.
struct PolicyController {
    policy: Arc<Policy>,
    /// Its name in reports (`"policy"` in evaluation, `"policy:DIR"` deployed).
    name: String,
}

impl Controller for PolicyController {
    fn name(&self) -> &str {
        &self.name
    }
    fn act(
        &mut self,
        obs: &[f32],
        _state: Option<&StateView<'_>>,
    ) -> std::result::Result<[f32; ACT_DIM], ControlError> {
        Ok(match self.policy.act(obs) {
            // A modifier policy's MOD_DIM entries lead; the env reads only those.
            Ok(a) if a.len() <= ACT_DIM => {
                std::array::from_fn(|i| a.get(i).copied().unwrap_or(0.0))
            }
            // Sizes were checked at load; a failure here means a non-finite observation:
            // the zero action (base stops, arm/hand hold) is the safe answer.
            _ => [0.0; ACT_DIM],
        })
    }
}

impl ControllerFactory for PolicyFactory {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn params(&self) -> serde_json::Value {
        serde_json::json!({ "checkpoint": self.path })
    }
    fn make(&self) -> Box<dyn Controller> {
        Box::new(PolicyController {
            policy: self.policy.clone(),
            name: "policy".into(),
        })
    }
    fn obs_dim(&self) -> Option<usize> {
        Some(self.policy.obs_dim())
    }
}

/// A policy checkpoint made ready for a loop without the simulator (`fastgrasp deploy`).
pub struct DeployedPolicy {
    /// What the loop runs: the policy, or the policy correcting its demonstrator.
    pub controller: Box<dyn Controller>,
    /// The demonstrator the policy corrects (`observation.demonstrator`), if any.
    pub demonstrator: Option<String>,
    /// Changes made for the robot, each with its reason (for the user's log).
    pub notes: Vec<String>,
}

/// Load the policy at `dir` for deployment, against the env it was trained in (`trained`:
/// its run preset's `[env]`; `None` when the run has no preset, then it must be the paper's
/// O_t → A_t policy).
///
/// A modifiers policy (`actions.mode = "demonstrator_modifiers"`) is wrapped with its
/// demonstrator ([`fastgrasp_env::ModifiedDemonstrator`]), built from the preset's
/// `observation.demonstrator_params`; a robot has no object mesh, so a reach follower whose
/// `squeeze_source` is `"mesh"` (the default) squeezes against the perceived cloud instead
/// (`"cloud"`, docs/decisions.md "follower squeeze source"), and a note says so. With
/// `demonstrator_only` the demonstrator runs with zero modifiers (its own figure on the same
/// episodes; an error for a policy without one). Errors name the checkpoint and the fix.
pub fn deployed_controller(
    dir: &Path,
    trained: Option<&fastgrasp_env::EnvConfig>,
    demonstrator_only: bool,
) -> Result<DeployedPolicy> {
    use fastgrasp_env::{ActionMode, MOD_DIM, OBS_DIM};
    let policy = Policy::load(dir).map_err(|source| TrainError::PolicyLoad {
        path: dir.to_path_buf(),
        source,
    })?;
    let name = format!("policy:{}", dir.display());
    let modifiers = trained.filter(|e| e.actions.mode == ActionMode::DemonstratorModifiers);
    let (obs_dim, act_dim) = match modifiers {
        Some(e) => (e.observation.demonstrator_offset() + ACT_DIM, MOD_DIM),
        None => (OBS_DIM, ACT_DIM),
    };
    if policy.obs_dim() != obs_dim || policy.act_dim() != act_dim {
        return Err(TrainError::Checkpoint {
            path: dir.to_path_buf(),
            msg: format!(
                "the policy maps {} → {} values, the deployed loop gives {obs_dim} → {act_dim} \
                 (the paper's O_t → A_t, or with its preset's actions.mode = \
                 \"demonstrator_modifiers\" O_t + the demonstrator's action → {MOD_DIM} \
                 modifiers); the reach plan and a joint-space residual on the demonstrator are \
                 computed in simulation only: deploy a policy trained without them",
                policy.obs_dim(),
                policy.act_dim()
            ),
        });
    }
    let inner = Box::new(PolicyController {
        policy: Arc::new(policy),
        name,
    });
    let Some(env) = modifiers else {
        if demonstrator_only {
            return Err(TrainError::Checkpoint {
                path: dir.to_path_buf(),
                msg: "the policy corrects no demonstrator (its preset's actions.mode is not \
                      \"demonstrator_modifiers\"): there is no demonstrator to run alone"
                    .into(),
            });
        }
        return Ok(DeployedPolicy {
            controller: inner,
            demonstrator: None,
            notes: Vec::new(),
        });
    };
    let demo = env.observation.demonstrator.clone().unwrap_or_default();
    let mut params = env.observation.demonstrator_params.clone();
    let mut notes = Vec::new();
    if demo == fastgrasp_eval::reach_follower::NAME {
        let source = params
            .get("squeeze_source")
            .and_then(|v| v.as_str())
            .unwrap_or("mesh")
            .to_string();
        if source == "mesh" {
            params.insert("squeeze_source".into(), toml::Value::String("cloud".into()));
            notes.push(
                "the reach follower squeezes against the perceived cloud (squeeze_source = \
                 \"cloud\"): the robot has no object mesh (docs/decisions.md \"follower squeeze \
                 source\")"
                    .into(),
            );
        }
    }
    fastgrasp_eval::priors::register();
    let demonstrator = fastgrasp_env::prior::make(&demo, &params).map_err(TrainError::EnvConfig)?;
    let controller =
        fastgrasp_env::ModifiedDemonstrator::new(inner, demonstrator, env).map_err(|e| {
            TrainError::Checkpoint {
                path: dir.to_path_buf(),
                msg: e.to_string(),
            }
        })?;
    let controller = if demonstrator_only {
        controller.demonstrator_only()
    } else {
        controller
    };
    Ok(DeployedPolicy {
        controller: Box::new(controller),
        demonstrator: Some(demo),
        notes,
    })
}
