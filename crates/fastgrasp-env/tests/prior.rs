//! Action priors (`observation.demonstrator`): the env appends the registered demonstrator's
//! action (23 entries, action units) after O_t and the reach plan, at reset and after every
//! step; an unregistered name is a config error naming the key; the `demonstrator` residual
//! maps pass each action entry through its block entry with gain 1.

use std::sync::Arc;

use fastgrasp_env::env::ObjectSchedule;
use fastgrasp_env::prior::register;
use fastgrasp_env::*;

/// A demonstrator whose action is a constant ramp, and counts its resets in entry 0.
struct Ramp {
    resets: f32,
}

impl Controller for Ramp {
    fn name(&self) -> &str {
        "ramp-test"
    }
    fn reset(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), ControlError> {
        assert!(
            ctx.state.is_some() && ctx.object.is_some(),
            "the env gives its demonstrator the simulator state and the object"
        );
        self.resets += 1.0;
        Ok(())
    }
    fn act(
        &mut self,
        obs: &[f32],
        state: Option<&StateView<'_>>,
    ) -> Result<[f32; ACT_DIM], ControlError> {
        assert!(state.is_some(), "the env passes its state");
        assert_eq!(
            obs.len(),
            OBS_DIM,
            "the prior sees O_t without its own block"
        );
        let mut a: [f32; ACT_DIM] = std::array::from_fn(|i| i as f32 / ACT_DIM as f32);
        a[0] = self.resets / 10.0;
        Ok(a)
    }
}

/// A demonstrator that needs what the env cannot give (it fails at its first action).
struct Failing;

impl Controller for Failing {
    fn name(&self) -> &str {
        "failing-test"
    }
    fn act(
        &mut self,
        _obs: &[f32],
        _state: Option<&StateView<'_>>,
    ) -> Result<[f32; ACT_DIM], ControlError> {
        Err(ControlError::new(
            "failing-test",
            "no camera in the simulator",
        ))
    }
}

#[test]
fn a_demonstrator_that_cannot_act_fails_the_reset_with_its_name_and_cause() {
    register("failing-test", Arc::new(|| Box::new(Failing)));
    let mut cfg = EnvConfig::default();
    cfg.observation.demonstrator = Some("failing-test".into());
    let mut e = env(cfg);
    let mut obs = vec![0f32; e.obs_len()];
    let err = e.reset(&mut obs).unwrap_err().to_string();
    assert!(
        err.contains("observation.demonstrator")
            && err.contains("failing-test")
            && err.contains("no camera"),
        "{err}"
    );
}

fn env(cfg: EnvConfig) -> FastGraspEnv {
    let bank = Arc::new(
        ModelBank::new(
            fastgrasp_sim::primitives::default_primitives(),
            Default::default(),
        )
        .unwrap(),
    );
    FastGraspEnv::new(
        Arc::new(cfg),
        bank,
        Arc::new(HeuristicGuidance),
        0,
        5,
        ObjectSchedule::Stride { stride: 1 },
    )
}

#[test]
fn the_observation_carries_the_demonstrators_action() {
    register("ramp-test", Arc::new(|| Box::new(Ramp { resets: 0.0 })));
    let mut cfg = EnvConfig::default();
    cfg.observation.demonstrator = Some("ramp-test".into());
    assert_eq!(cfg.observation.obs_dim(), OBS_DIM + ACT_DIM);
    assert_eq!(cfg.observation.demonstrator_offset(), OBS_DIM);
    let mut e = env(cfg);
    let mut obs = vec![f32::NAN; e.obs_len()];
    e.reset(&mut obs).unwrap();
    let block = |o: &[f32]| o[OBS_DIM..].to_vec();
    assert_eq!(block(&obs)[0], 0.1, "one reset");
    assert_eq!(block(&obs)[5], 5.0 / ACT_DIM as f32);
    let hold = vec![0f32; ACT_DIM];
    let r = e.step(&hold, &mut obs);
    assert!(r.end.is_none());
    assert_eq!(block(&obs)[0], 0.1, "still the first episode");
    assert_eq!(block(&obs)[22], 22.0 / ACT_DIM as f32);
    assert!(obs[..OBS_DIM].iter().all(|v| v.is_finite()));
    e.reset(&mut obs).unwrap();
    assert_eq!(block(&obs)[0], 0.2, "the same prior, reset again");

    // With the reach plan on, the block follows it.
    let mut cfg = EnvConfig::default();
    cfg.observation.reach_plan = true;
    cfg.observation.demonstrator = Some("ramp-test".into());
    let off = OBS_DIM + observation::PLAN_DIM;
    assert_eq!(cfg.observation.demonstrator_offset(), off);
    let (robot, layout) = (e.robot_limits().clone(), e.layout().clone());
    let maps = residual_maps(
        ResidualActions::Demonstrator,
        &robot,
        &cfg.observation,
        &layout,
    );
    assert_eq!(maps.len(), ACT_DIM);
    for (i, m) in maps.iter().enumerate() {
        assert_eq!((m.obs, m.action, m.gain, m.bias), (off + i, i, 1.0, 0.0));
    }
    let plain = EnvConfig::default().observation;
    assert!(residual_maps(ResidualActions::Demonstrator, &robot, &plain, &layout).is_empty());
}

#[test]
fn an_unregistered_demonstrator_is_a_config_error() {
    let mut cfg = EnvConfig::default();
    cfg.observation.demonstrator = Some("no-such-demonstrator".into());
    let mut e = env(cfg);
    let mut obs = vec![0f32; e.obs_len()];
    let err = e.reset(&mut obs).unwrap_err().to_string();
    assert!(err.contains("observation.demonstrator"), "{err}");
    assert!(err.contains("no-such-demonstrator"), "{err}");

    // The vectorised env refuses it at construction, not at a reset inside a step.
    let mut cfg = EnvConfig::default();
    cfg.observation.demonstrator = Some("no-such-demonstrator".into());
    let bank = Arc::new(
        ModelBank::new(
            fastgrasp_sim::primitives::default_primitives(),
            Default::default(),
        )
        .unwrap(),
    );
    let err = VecFastGrasp::new(cfg, bank, Arc::new(HeuristicGuidance), 2, 1, 0)
        .err()
        .expect("an unregistered demonstrator is refused")
        .to_string();
    assert!(err.contains("no-such-demonstrator"), "{err}");
}
