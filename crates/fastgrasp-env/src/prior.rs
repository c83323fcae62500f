//! Action priors: a scripted demonstrator run inside the env whose action the observation
//! carries (`observation.demonstrator`), so that a policy can be trained as a residual on it
//! (`[pipeline] residual_actions = "demonstrator"`; docs/decisions.md "residual on the
//! demonstrator"). The env cannot name the demonstrators (they live in crates above it), so
//! they register a factory under a name here and the env config names it.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use crate::actions::ACT_DIM;
use crate::env::FastGraspEnv;

/// A demonstrator the env steps beside the policy: reset once per episode after the scene
/// and g are set, asked for its action (length [`ACT_DIM`], in [−1, 1]) each time the env
/// writes an observation.
pub trait ActionPrior: Send {
    /// Start an episode (`env` is reset: object, g and the robot at home).
    fn reset(&mut self, env: &FastGraspEnv);
    /// The demonstrator's action for the state of `env` (`obs` is the observation just
    /// written, without the prior's block).
    fn act(&mut self, obs: &[f32], env: &FastGraspEnv) -> [f32; ACT_DIM];
}

/// Makes one prior per env.
pub type PriorFactory = Arc<dyn Fn() -> Box<dyn ActionPrior> + Send + Sync>;

fn registry() -> &'static Mutex<HashMap<String, PriorFactory>> {
    static R: OnceLock<Mutex<HashMap<String, PriorFactory>>> = OnceLock::new();
    R.get_or_init(|| Mutex::new(HashMap::new()))
}

/// Register (or replace) the factory of the prior called `name`.
pub fn register(name: &str, factory: PriorFactory) {
    registry()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(name.to_string(), factory);
}

/// A new prior called `name`, or an error naming the registered ones.
pub fn make(name: &str) -> fastgrasp_core::Result<Box<dyn ActionPrior>> {
    let r = registry().lock().unwrap_or_else(|e| e.into_inner());
    match r.get(name) {
        Some(f) => Ok(f()),
        None => {
            let mut known: Vec<&str> = r.keys().map(String::as_str).collect();
            known.sort_unstable();
            Err(fastgrasp_core::Error::config(
                "observation.demonstrator",
                format!(
                    "no demonstrator `{name}` is registered (registered: {}); the scripted \
                     demonstrators register with `fastgrasp_eval::priors::register()`",
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    }
                ),
            ))
        }
    }
}
