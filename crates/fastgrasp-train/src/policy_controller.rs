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
}

impl Controller for PolicyController {
    fn name(&self) -> &str {
        "policy"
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
        })
    }
    fn obs_dim(&self) -> Option<usize> {
        Some(self.policy.obs_dim())
    }
}
