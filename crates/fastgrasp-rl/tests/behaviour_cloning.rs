//! The behaviour-cloning warm start fits a known controller: on 4 000 demonstrated states of
//! the pendulum task's observation space with the linear law a = 0.6·o₀ − 0.4·o₁ (action
//! units), the actor's MSE falls by more than 10× and the deterministic policy reproduces the
//! law on unseen states to within 0.1; σ is reset to the configured value; it refuses to run
//! after PPO has started or on mismatched dimensions.

mod common;

use fastgrasp_rl::{BcConfig, Demonstrations, Runner, TrainConfig};

fn runner(dir: &std::path::Path) -> Runner {
    let cfg = common::small_config(3, 0, &[32, 32]);
    Runner::new(fastgrasp_tasks::make("pendulum", 8).unwrap(), cfg, dir).unwrap()
}

fn demos(d: usize, a: usize, n: usize, seed: u64) -> Demonstrations {
    common::linear_law_demos(d, a, n, seed)
}

#[test]
fn warm_start_clones_a_linear_law() {
    let dir = tempfile::tempdir().unwrap();
    let mut r = runner(dir.path());
    let (d, a) = (r.obs_dim(), r.act_dim());
    let cfg = BcConfig {
        epochs: 40,
        batch_size: 256,
        init_noise_std: 0.25,
        ..Default::default()
    };
    let stats = r.behaviour_clone(&demos(d, a, 4000, 1), &cfg).unwrap();
    assert_eq!(stats.transitions, 4000);
    assert!(
        stats.action_mse_last < stats.action_mse_first / 10.0,
        "action MSE {} → {}",
        stats.action_mse_first,
        stats.action_mse_last
    );
    assert!(stats.value_mse_last < stats.value_mse_first, "{stats:?}");
    // The per-dimension figures of the last epoch average to its overall MSE.
    assert_eq!(stats.action_mse_per_dim_last.len(), a);
    let per = stats.action_mse_per_dim_last.iter().sum::<f64>() / a as f64;
    assert!(
        (per - stats.action_mse_last).abs() <= 0.25 * stats.action_mse_last,
        "per-dimension mean {per} vs {}",
        stats.action_mse_last
    );
    let policy = r.policy();
    let test = demos(d, a, 400, 2);
    let mut worst = 0f32;
    for (o, act) in test.obs.chunks(d).zip(test.actions.chunks(a)) {
        let p = policy.act(o).unwrap();
        worst = worst.max((p[0] - act[0]).abs());
    }
    assert!(worst < 0.1, "worst action error {worst} (action units)");
    let std = policy.action_std();
    assert!(std.iter().all(|s| (s - 0.25).abs() < 1e-4), "σ {std:?}");

    // Dimension mismatch and empty sets are refused with a message naming warm_start.
    let e = r
        .behaviour_clone(&Demonstrations::new(d + 1, a), &cfg)
        .unwrap_err();
    assert!(e.to_string().contains("warm_start"), "{e}");
    let e = r
        .behaviour_clone(&Demonstrations::new(d, a), &cfg)
        .unwrap_err();
    assert!(e.to_string().contains("no demonstrations"), "{e}");

    // After PPO has run an iteration, a warm start is refused.
    r.train(1).unwrap();
    let e = r.behaviour_clone(&demos(d, a, 400, 3), &cfg).unwrap_err();
    assert!(
        e.to_string().contains("before the first PPO iteration"),
        "{e}"
    );
}

/// During the critic warm-up the actor (mean and σ) does not move and the learning rate
/// stays at its initial value; the first iteration after it changes the actor.
#[test]
fn critic_warmup_freezes_the_actor() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = TrainConfig::default();
    cfg.runner.num_envs = 8;
    cfg.runner.num_steps_per_env = 16;
    cfg.runner.save_interval = 0;
    cfg.runner.plot_interval = 0;
    cfg.runner.progress = false;
    cfg.policy.actor_hidden_dims = vec![16];
    cfg.policy.critic_hidden_dims = vec![16];
    cfg.algorithm.critic_warmup_iterations = 2;
    // Fixed inputs: the running normaliser would move the actor's output by itself.
    cfg.runner.empirical_normalization = false;
    let lr0 = cfg.algorithm.learning_rate;
    let mut r = Runner::new(
        fastgrasp_tasks::make("pendulum", 8).unwrap(),
        cfg,
        dir.path(),
    )
    .unwrap();
    let probe: Vec<f32> = (0..r.obs_dim()).map(|i| 0.1 * i as f32).collect();
    let before = (r.policy().act(&probe).unwrap(), r.policy().action_std());
    let s = r.train(2).unwrap();
    let after = (r.policy().act(&probe).unwrap(), r.policy().action_std());
    assert_eq!(before, after, "actor moved during the warm-up");
    assert_eq!(s.last.as_ref().unwrap().stats.learning_rate, lr0);
    r.train(1).unwrap();
    assert_ne!(
        r.policy().act(&probe).unwrap(),
        before.0,
        "actor frozen after the warm-up"
    );
}
