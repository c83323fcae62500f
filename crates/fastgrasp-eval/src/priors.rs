//! The scripted demonstrators as env action priors (`fastgrasp_env::prior`): registers the
//! reach follower under `"reach-follower"` so that an env config with
//! `observation.demonstrator = "reach-follower"` runs it beside the policy and carries its
//! action in the observation (a policy trained with `residual_actions = "demonstrator"` is a
//! residual on it; docs/decisions.md "residual on the demonstrator"). The env seeds the
//! follower's only randomness (the surface sampling of its squeeze posture) by the object.

use std::sync::Arc;

use fastgrasp_env::prior::register_with_params;

use crate::reach_follower::{ReachFollower, ReachFollowerParams};

/// Register the scripted demonstrators with the env (idempotent; call before building envs
/// whose config names one). The reach follower takes `observation.demonstrator_params` as its
/// [`ReachFollowerParams`] (absent keys at their defaults; an unknown key or a bad value is a
/// config error naming it).
pub fn register() {
    register_with_params(
        "reach-follower",
        Arc::new(|params: &toml::Table| {
            let p = follower_params(params)?;
            Ok(Box::new(ReachFollower::new(p)) as Box<dyn fastgrasp_env::Controller>)
        }),
    );
}

/// The reach follower's parameters from the env config's `observation.demonstrator_params`,
/// validated; errors carry the key `observation.demonstrator_params[.KEY]`.
pub fn follower_params(params: &toml::Table) -> fastgrasp_core::Result<ReachFollowerParams> {
    let p: ReachFollowerParams = toml::Value::Table(params.clone()).try_into().map_err(|e| {
        fastgrasp_core::Error::config(
            "observation.demonstrator_params",
            format!("invalid reach-follower parameters: {e}"),
        )
    })?;
    p.validate().map_err(|e| match e {
        fastgrasp_core::Error::Config { key, msg } => fastgrasp_core::Error::config(
            format!(
                "observation.demonstrator_params.{}",
                key.trim_start_matches("reach_follower.")
            ),
            msg,
        ),
        other => other,
    })?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reach_follower::SqueezeSource;

    #[test]
    fn the_in_env_follower_takes_its_parameters_from_the_env_config() {
        // No table: the defaults (what every shipped preset ran with).
        assert_eq!(
            follower_params(&toml::Table::new()).unwrap(),
            ReachFollowerParams::default()
        );
        let t: toml::Table =
            toml::from_str("squeeze_source = \"joints\"\nslow_fraction = 0.05\n").unwrap();
        let p = follower_params(&t).unwrap();
        assert_eq!(p.squeeze_source, SqueezeSource::Joints);
        assert_eq!(p.slow_fraction, 0.05);
        assert_eq!(p.close_s, ReachFollowerParams::default().close_s);
        // Registered: the env's factory builds it from the table and refuses a bad one with
        // the key.
        register();
        assert!(fastgrasp_env::prior::make("reach-follower", &t).is_ok());
        let bad: toml::Table = toml::from_str("close_s = -1.0\n").unwrap();
        let e = fastgrasp_env::prior::make("reach-follower", &bad)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("observation.demonstrator_params.close_s"), "{e}");
        let typo: toml::Table = toml::from_str("close_ss = 1.0\n").unwrap();
        let e = follower_params(&typo).unwrap_err().to_string();
        assert!(e.contains("close_ss"), "{e}");
    }
}
