//! Vectorized env: results are bitwise identical for a seed whatever the thread count, and a
//! diverging simulation is reset and counted instead of panicking.

mod common;

use std::sync::Arc;

use fastgrasp_core::{StepOut, VecEnv};
use fastgrasp_env::*;
use rand::{RngExt, SeedableRng};

fn rollout(threads: usize, seed: u64) -> (Vec<f32>, Vec<f32>, Vec<String>) {
    let mut v = common::primitives_vec_env(6, threads, seed);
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
    let mut v = common::primitives_vec_env(2, 1, 1);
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

/// The curriculum: training envs start at difficulty 0 (objects 0.7–0.9 m ahead, base limit
/// 0.3 × 1.3 = 0.39 m/s), a restored difficulty applies to every env, and a single env (the
/// evaluation harness's) runs the paper's setting (objects ≥ 2.0 m ahead, 1.3 m/s).
#[test]
fn curriculum_starts_easy_and_evaluation_stays_at_the_papers_setting() {
    let bank = Arc::new(
        ModelBank::new(
            fastgrasp_sim::primitives::default_primitives(),
            Default::default(),
        )
        .unwrap(),
    );
    let mut cfg = EnvConfig::default();
    cfg.curriculum.enabled = true;
    let mut v = VecFastGrasp::new(
        cfg.clone(),
        bank.clone(),
        Arc::new(HeuristicGuidance),
        3,
        1,
        0,
    )
    .unwrap();
    let mut obs = vec![0f32; 3 * OBS_DIM];
    v.reset(0, &mut obs, &mut []);
    assert_eq!(v.curriculum(), Some(0.0));
    let object_x = |e: &FastGraspEnv| e.data().qpos()[e.layout().object_qpos];
    for e in v.envs() {
        assert_eq!(e.difficulty(), 0.0);
        assert!((e.robot_limits().max_forward_speed - 0.39).abs() < 1e-12);
        let x = object_x(e);
        assert!((0.7..=0.9).contains(&x), "object x {x} m outside 0.7–0.9 m");
    }
    v.set_curriculum(0.5);
    v.reset(1, &mut obs, &mut []);
    assert_eq!(v.curriculum(), Some(0.5));
    for e in v.envs() {
        // d = ½: objects 1.35–1.65 m ahead, 0.65 × 1.3 = 0.845 m/s.
        assert!((e.robot_limits().max_forward_speed - 0.845).abs() < 1e-12);
        let x = object_x(e);
        assert!(
            (1.35..=1.65).contains(&x),
            "object x {x} m outside 1.35–1.65 m"
        );
    }
    let mut single = FastGraspEnv::new(
        Arc::new(cfg),
        bank,
        Arc::new(HeuristicGuidance),
        0,
        0,
        ObjectSchedule::Fixed(0),
    );
    let mut o = vec![0f32; OBS_DIM];
    single.reset(&mut o).unwrap();
    assert_eq!(single.difficulty(), 1.0);
    assert_eq!(single.robot_limits().max_forward_speed, 1.3);
    assert!(object_x(&single) >= 2.0);
}
