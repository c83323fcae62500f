//! No train/deploy skew (issue 9): on a recorded simulator trajectory, the observation the
//! deployment loop assembles from its sensor streams (joint states, base velocity, tactile
//! bits, tracked object, odometry, each passed through the robot I/O traits) is bit for bit the
//! observation `FastGraspEnv` computes for PPO at the same state, with the same guidance
//! (observation noise off: it is a training-time randomization). Also checks that the loop
//! runs a whole episode with zero watchdog trips in lock step.

use fastgrasp_deploy::controller::ScriptedParams;
use fastgrasp_deploy::*;
use fastgrasp_env::randomization::RandomizationConfig;
use fastgrasp_env::{CloudGuidance, EnvConfig, Guidance};

/// Returns the env's guidance whatever the cloud (so both sides use the same g).
struct Fixed(Guidance);
impl CloudGuidance for Fixed {
    fn name(&self) -> &str {
        "fixed"
    }
    fn guidance_from_cloud(
        &mut self,
        c: &[[f64; 3]],
        _: [f64; 3],
    ) -> fastgrasp_core::Result<Guidance> {
        assert!(!c.is_empty());
        Ok(self.0)
    }
}

#[test]
fn loop_observations_equal_the_env_bit_for_bit() {
    let cfg = DeployConfig::default();
    let env_cfg = EnvConfig {
        randomization: RandomizationConfig {
            obs_noise_joint: 0.0,
            obs_noise_object: 0.0,
            ..Default::default()
        },
        ..Default::default()
    };
    let model = RobotModel::from_env_config(&env_cfg).unwrap();
    let sim = SimRobot::with_env_config(&cfg, env_cfg).unwrap();
    sim.core().start_obs_log();
    let mut guidance = Fixed(sim.core().env_guidance());
    let mut ctl = ScriptedBaseline::new(
        &model,
        ScriptedParams {
            cruise: 0.8,
            ..Default::default()
        },
    );
    let report = DeployLoop {
        cfg: &cfg,
        model: &model,
        controller: &mut ctl,
        guidance: &mut guidance,
        record: true,
    }
    .run(sim.io())
    .unwrap();
    let env_log = sim.core().env_obs_log.take().unwrap();
    let n = report.obs_log.len();
    assert!(n >= 30, "only {n} ticks recorded ({:?})", report.results);
    assert!(env_log.len() >= n);
    for (k, (a, b)) in report.obs_log.iter().zip(&env_log).enumerate() {
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert_eq!(
                x.to_bits(),
                y.to_bits(),
                "tick {k}, obs[{i}]: loop {x} vs env {y}"
            );
        }
    }
    // The robot moved (the comparison is not of a standing still robot) ...
    let vf_max = report.obs_log.iter().map(|o| o[21]).fold(0f32, f32::max);
    assert!(vf_max > 0.3, "base forward velocity peaked at {vf_max} m/s");
    // ... a whole episode ran, nothing tripped.
    assert_eq!(report.episodes, 1);
    assert_eq!(report.watchdog_trips, 0);
    assert_eq!(report.nan_rejections, 0);
}
