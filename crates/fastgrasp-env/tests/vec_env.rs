//! Vectorized env: results are bitwise identical for a seed whatever the thread count, and a
//! diverging simulation is reset and counted instead of panicking.

use std::sync::Arc;

use fastgrasp_core::{StepOut, VecEnv};
use fastgrasp_env::*;
use rand::{RngExt, SeedableRng};

fn rollout(threads: usize, seed: u64) -> (Vec<f32>, Vec<f32>, Vec<String>) {
    let bank = Arc::new(
        ModelBank::new(
            fastgrasp_sim::primitives::default_primitives(),
            Default::default(),
        )
        .unwrap(),
    );
    let mut v = VecFastGrasp::new(
        EnvConfig::default(),
        bank,
        Arc::new(HeuristicGuidance),
        6,
        threads,
        seed,
    )
    .unwrap();
    let mut obs = vec![0f32; 6 * OBS_DIM];
    v.reset(seed, &mut obs, &mut []);
    let mut out = StepOut::new(6, OBS_DIM, 0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let mut rewards = Vec::new();
    let mut reasons = Vec::new();
    for _ in 0..120 {
        let a: Vec<f32> = (0..6 * ACT_DIM)
            .map(|_| rng.random_range(-1.0..=1.0))
            .collect();
        v.step(&a, &mut out);
        rewards.extend_from_slice(&out.reward);
        reasons.extend(
            out.episodes
                .iter()
                .map(|e| format!("{}:{}:{}", e.env, e.reason, e.length)),
        );
    }
    (out.obs.clone(), rewards, reasons)
}

#[test]
fn identical_for_a_seed_with_1_and_2_threads() {
    let a = rollout(1, 42);
    let b = rollout(2, 42);
    assert_eq!(
        a.0.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        b.0.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(
        a.1.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        b.1.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(a.2, b.2);
    let c = rollout(2, 43);
    assert_ne!(a.1, c.1, "a different seed must give a different rollout");
}

#[test]
fn a_diverging_env_is_reset_and_counted() {
    let bank = Arc::new(
        ModelBank::new(
            fastgrasp_sim::primitives::default_primitives(),
            Default::default(),
        )
        .unwrap(),
    );
    let mut v = VecFastGrasp::new(
        EnvConfig::default(),
        bank,
        Arc::new(HeuristicGuidance),
        2,
        1,
        1,
    )
    .unwrap();
    let mut obs = vec![0f32; 2 * OBS_DIM];
    v.reset(1, &mut obs, &mut []);
    // Corrupt env 1's state with a NaN velocity.
    {
        let env = &mut v.envs_mut()[1];
        let adr = env.layout().object_qvel;
        env.data_mut().qvel_mut()[adr] = f64::NAN;
    }
    let mut out = StepOut::new(2, OBS_DIM, 0);
    v.step(&[0.0; 2 * ACT_DIM], &mut out);
    assert!(out.terminated[1], "the diverged env must end its episode");
    assert_eq!(out.episodes.len(), 1);
    assert_eq!(out.episodes[0].reason, "diverged");
    assert_eq!(v.diverged_total(), 1);
    assert!(
        out.obs.iter().all(|x| x.is_finite()),
        "after the reset the observation is finite again"
    );
    // And it keeps stepping.
    v.step(&[0.0; 2 * ACT_DIM], &mut out);
    assert!(out.reward.iter().all(|r| r.is_finite()));
}
