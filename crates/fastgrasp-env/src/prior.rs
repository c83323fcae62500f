//! Action priors: a scripted demonstrator run inside the env whose action the observation
//! carries (`observation.demonstrator`), so that a policy can be trained as a residual on it
//! (`[pipeline] residual_actions = "demonstrator"`; docs/decisions.md "residual on the
//! demonstrator"). The env cannot name the demonstrators (they live in crates above it), so
//! they register a factory under a name here and the env config names it.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use crate::controller::Controller;

/// Makes one demonstrator per env: a [`Controller`] the env resets once per episode after the
/// scene and g are set and asks for its action (length [`crate::ACT_DIM`], in [−1, 1]) each
/// time it writes an observation, with the simulator state ([`crate::controller::StateView`])
/// of that env. Its episode seed is the object's index, so the block is a function of the
/// episode's state.
pub type PriorFactory = Arc<dyn Fn() -> Box<dyn Controller> + Send + Sync>;

/// A [`PriorFactory`] that takes the env config's `observation.demonstrator_params` table (its
/// parameters, e.g. the reach follower's gains); the error names the bad key.
pub type ParamPriorFactory =
    Arc<dyn Fn(&toml::Table) -> fastgrasp_core::Result<Box<dyn Controller>> + Send + Sync>;

fn registry() -> &'static Mutex<HashMap<String, ParamPriorFactory>> {
    static R: OnceLock<Mutex<HashMap<String, ParamPriorFactory>>> = OnceLock::new();
    R.get_or_init(|| Mutex::new(HashMap::new()))
}

/// Register (or replace) the factory of the prior called `name`, which takes no parameters (a
/// non-empty `observation.demonstrator_params` is then a config error).
pub fn register(name: &str, factory: PriorFactory) {
    let owned = name.to_string();
    register_with_params(
        name,
        Arc::new(move |params: &toml::Table| {
            if let Some(k) = params.keys().next() {
                return Err(fastgrasp_core::Error::config(
                    format!("observation.demonstrator_params.{k}"),
                    format!("the demonstrator `{owned}` takes no parameters; remove the table"),
                ));
            }
            Ok(factory())
        }),
    );
}

/// Register (or replace) the factory of the prior called `name`, given its parameters.
pub fn register_with_params(name: &str, factory: ParamPriorFactory) {
    registry()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(name.to_string(), factory);
}

/// A new prior called `name` with `params` (the env config's
/// `observation.demonstrator_params`), or an error naming the registered ones or the bad
/// parameter.
pub fn make(name: &str, params: &toml::Table) -> fastgrasp_core::Result<Box<dyn Controller>> {
    let f = {
        let r = registry().lock().unwrap_or_else(|e| e.into_inner());
        r.get(name).cloned().ok_or_else(|| {
            let mut known: Vec<&str> = r.keys().map(String::as_str).collect();
            known.sort_unstable();
            known.join(", ")
        })
    };
    match f {
        Ok(f) => f(params),
        Err(known) => Err(fastgrasp_core::Error::config(
            "observation.demonstrator",
            format!(
                "no demonstrator `{name}` is registered (registered: {}); the scripted \
                 demonstrators register with `fastgrasp_eval::priors::register()`",
                if known.is_empty() {
                    "none"
                } else {
                    known.as_str()
                }
            ),
        )),
    }
}
