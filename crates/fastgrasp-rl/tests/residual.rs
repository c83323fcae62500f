//! Residual action heads (`policy.residual`): on demonstrations of a "hold plus a small
//! step" law a = 0.8·o₀ + 0.05 (an absolute target that is the measured value plus an
//! increment, as the arm's joint targets are), the same short fit lands much closer with
//! the pass-through than without it; the map survives a checkpoint bit for bit, and a term
//! outside the env's sizes is refused with the key.

mod common;

use fastgrasp_rl::{BcConfig, Demonstrations, Policy, ResidualTerm, Runner, TrainConfig};
use rand::{RngExt, SeedableRng};

fn config(residual: bool) -> TrainConfig {
    let mut cfg = common::small_config(5, 0, &[32, 32]);
    if residual {
        cfg.policy.residual = vec![ResidualTerm {
            obs: 0,
            action: 0,
            gain: 0.8,
            bias: 0.0,
        }];
    }
    cfg
}

fn law(o: &[f32]) -> f32 {
    0.8 * o[0] + 0.05
}

/// States with o₀ spread over ±1.2 around an offset of 0.3 (the normaliser has work to do).
fn demos(d: usize, a: usize, n: usize, seed: u64) -> Demonstrations {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut demo = Demonstrations::new(d, a);
    for _ in 0..n / 40 {
        let obs: Vec<f32> = (0..40 * d)
            .map(|i| {
                if i % d == 0 {
                    0.3 + rng.random_range(-0.9f32..0.9)
                } else {
                    rng.random_range(-1.0f32..1.0)
                }
            })
            .collect();
        let act: Vec<f32> = obs.chunks(d).map(law).collect();
        demo.push_episode(&obs, &act, &[1.0; 40], 0.9);
    }
    demo
}

/// Worst |policy − law| on unseen states after a 3-epoch fit (action units).
fn fit_error(residual: bool, dir: &std::path::Path) -> (f32, Runner) {
    let mut r = Runner::new(
        fastgrasp_tasks::make("pendulum", 8).unwrap(),
        config(residual),
        dir,
    )
    .unwrap();
    assert_eq!(r.act_dim(), 1);
    let d = r.obs_dim();
    let cfg = BcConfig {
        epochs: 3,
        batch_size: 256,
        ..Default::default()
    };
    r.behaviour_clone(&demos(d, 1, 4000, 1), &cfg).unwrap();
    let policy = r.policy();
    let test = demos(d, 1, 400, 2);
    let worst = test
        .obs
        .chunks(d)
        .zip(&test.actions)
        .map(|(o, &want)| (policy.act(o).unwrap()[0] - want).abs())
        .fold(0.0f32, f32::max);
    (worst, r)
}

#[test]
fn the_pass_through_makes_a_short_fit_precise() {
    let (plain_dir, res_dir) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (plain, _) = fit_error(false, plain_dir.path());
    let (res, r) = fit_error(true, res_dir.path());
    eprintln!("worst error: pass-through {res}, plain {plain} (action units)");
    assert!(
        res < 0.05 && res < plain / 3.0,
        "worst error with the pass-through {res}, without {plain} (action units)"
    );
    // The checkpoint carries the map: a loaded policy acts bit for bit like the runner's.
    let dir = r.save_checkpoint().unwrap();
    let loaded = Policy::load(&dir).unwrap();
    let probe: Vec<f32> = (0..r.obs_dim()).map(|i| 0.2 - 0.1 * i as f32).collect();
    assert_eq!(loaded.act(&probe).unwrap(), r.policy().act(&probe).unwrap());
}

#[test]
fn a_term_outside_the_env_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(true);
    cfg.policy.residual[0].action = 3;
    let e = Runner::new(
        fastgrasp_tasks::make("pendulum", 8).unwrap(),
        cfg,
        dir.path(),
    )
    .err()
    .expect("refused");
    assert!(e.to_string().contains("policy.residual"), "{e}");
}
