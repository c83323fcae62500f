//! Every registered env resets and steps with zero and random actions for a full episode
//! length without a NaN in observations or rewards (Isaac Lab's registry test).

use fastgrasp_core::StepOut;
use fastgrasp_env::registry::registry;
use rand::{RngExt, SeedableRng};

#[test]
fn every_registered_env_steps_without_nan() {
    for spec in registry() {
        let mut env = (spec.make)(3, 2, 11).unwrap_or_else(|e| panic!("{}: {e}", spec.name));
        let n = env.num_envs();
        let mut obs = vec![0f32; n * env.obs_dim()];
        env.reset(11, &mut obs, &mut []);
        assert!(
            obs.iter().all(|v| v.is_finite()),
            "{}: non-finite reset observation",
            spec.name
        );
        let mut out = StepOut::new(n, env.obs_dim(), 0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut episodes = 0;
        for k in 0..130 {
            let actions: Vec<f32> = if k % 2 == 0 {
                vec![0.0; n * env.act_dim()]
            } else {
                (0..n * env.act_dim())
                    .map(|_| rng.random_range(-1.0..=1.0))
                    .collect()
            };
            env.step(&actions, &mut out);
            assert!(
                out.obs.iter().all(|v| v.is_finite()),
                "{}: NaN observation at step {k}",
                spec.name
            );
            assert!(
                out.reward.iter().all(|v| v.is_finite()),
                "{}: NaN reward at step {k}",
                spec.name
            );
            episodes += out.episodes.len();
        }
        // 130 steps at 15 Hz exceed the 8 s time limit: every env finished an episode.
        assert!(
            episodes >= n,
            "{}: only {episodes} episodes ended in 130 steps",
            spec.name
        );
    }
}
