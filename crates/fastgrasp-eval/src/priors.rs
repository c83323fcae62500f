//! The scripted demonstrators as env action priors (`fastgrasp_env::prior`): registers the
//! reach follower under `"reach-follower"` so that an env config with
//! `observation.demonstrator = "reach-follower"` runs it beside the policy and carries its
//! action in the observation (a policy trained with `residual_actions = "demonstrator"` is a
//! residual on it; docs/decisions.md "residual on the demonstrator"). The env seeds the
//! follower's only randomness (the surface sampling of its squeeze posture) by the object.

use std::sync::Arc;

use fastgrasp_env::prior::register as register_prior;

use crate::reach_follower::{ReachFollower, ReachFollowerParams};

/// Register the scripted demonstrators with the env (idempotent; call before building envs
/// whose config names one).
pub fn register() {
    register_prior(
        "reach-follower",
        Arc::new(|| Box::new(ReachFollower::new(ReachFollowerParams::default()))),
    );
}
