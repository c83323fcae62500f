//! The scripted demonstrators as env action priors (`fastgrasp_env::prior`): registers the
//! reach follower under `"reach-follower"` so that an env config with
//! `observation.demonstrator = "reach-follower"` runs it beside the policy and carries its
//! action in the observation (a policy trained with `residual_actions = "demonstrator"` is a
//! residual on it; docs/decisions.md "residual on the demonstrator").

use std::sync::Arc;

use fastgrasp_env::prior::{ActionPrior, register as register_prior};
use fastgrasp_env::{ACT_DIM, FastGraspEnv};

use crate::controller::{Controller, EpisodeContext, StateView};
use crate::reach_follower::{ReachFollower, ReachFollowerParams};
use fastgrasp_core::CloudKind;

/// The reach follower (its default parameters) as an action prior.
pub struct FollowerPrior {
    inner: ReachFollower,
    episodes: u64,
}

impl FollowerPrior {
    pub fn new(params: ReachFollowerParams) -> Self {
        FollowerPrior {
            inner: ReachFollower::new(params),
            episodes: 0,
        }
    }
}

impl ActionPrior for FollowerPrior {
    fn reset(&mut self, env: &FastGraspEnv) {
        let (bank, _) = env.shared();
        let object = bank.object(env.object_index());
        // The follower's only randomness is the object-surface sampling of its squeeze
        // posture: seeded by the object, so the prior is a function of the episode's state.
        let ctx = EpisodeContext {
            trial: self.episodes,
            seed: env.object_index() as u64,
            object,
            env_config: env.config(),
            guidance: env.guidance(),
            point_cloud: CloudKind::Full,
            state: StateView::new(env),
        };
        self.inner.reset(&ctx);
        self.episodes += 1;
    }

    fn act(&mut self, obs: &[f32], env: &FastGraspEnv) -> [f32; ACT_DIM] {
        self.inner.act(obs, &StateView::new(env))
    }
}

/// Register the scripted demonstrators with the env (idempotent; call before building envs
/// whose config names one).
pub fn register() {
    register_prior(
        "reach-follower",
        Arc::new(|| Box::new(FollowerPrior::new(ReachFollowerParams::default()))),
    );
}
