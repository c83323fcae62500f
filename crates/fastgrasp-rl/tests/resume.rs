//! Checkpoint → resume continues exactly: a run resumed from its iteration-2 checkpoint
//! computes the same third iteration (losses, KL, learning rate, returns, bit for bit) as
//! the run that never stopped; two runs with one seed are identical; the inference handle
//! loaded from a checkpoint acts like the live policy.

mod common;

use fastgrasp_rl::{Policy, Runner, TrainConfig};

fn small_config(seed: u64) -> TrainConfig {
    common::small_config(seed, 2, &[32, 16])
}

fn runner(task: &str, seed: u64, dir: &std::path::Path) -> Runner {
    let cfg = small_config(seed);
    Runner::new(
        fastgrasp_tasks::make(task, cfg.runner.num_envs).unwrap(),
        cfg,
        dir,
    )
    .unwrap()
}

#[test]
fn resumed_run_repeats_the_next_iteration_exactly() {
    // Cart-pole exercises joint limits (solver warm start); pendulum ends episodes early
    // (termination statistics and reward terms in the windows).
    for task in ["cartpole-swingup", "pendulum"] {
        let tmp = tempfile::tempdir().unwrap();
        let (a_dir, b_dir) = (tmp.path().join("a"), tmp.path().join("b"));
        let mut a = runner(task, 3, &a_dir);
        a.train(2).unwrap();
        let third = a.train(1).unwrap().last.unwrap();

        let mut b = runner(task, 99, &b_dir); // another seed: everything must come from the checkpoint
        let dir = b
            .resume_from(&a_dir.join("checkpoints").join("iter_000002"))
            .unwrap();
        assert!(dir.ends_with("iter_000002"));
        assert!(!b.resumed_inexactly, "tasks restore their env state");
        assert_eq!(b.iteration(), 2);
        let again = b.train(1).unwrap().last.unwrap();
        assert_eq!(again.iteration, 3);
        assert_eq!(
            again.stats, third.stats,
            "{task}: same losses, KL, clip fraction and learning rate"
        );
        assert_eq!(again.mean_return, third.mean_return);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&again.terms), bits(&third.terms));
        assert!(third.stats.value_loss > 0.0 && third.stats.steps == 20);

        // The CSV of the resumed run continues at iteration 3.
        let csv = std::fs::read_to_string(b_dir.join("metrics.csv")).unwrap();
        assert!(csv.lines().nth(1).unwrap().starts_with("3,"), "{csv}");
    }
}

#[test]
fn same_seed_same_run_and_policy_loads_from_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let mut a = runner("pendulum", 5, &tmp.path().join("a"));
    let mut b = runner("pendulum", 5, &tmp.path().join("b"));
    let (sa, sb) = (
        a.train(2).unwrap().last.unwrap(),
        b.train(2).unwrap().last.unwrap(),
    );
    assert_eq!(sa.stats, sb.stats);
    let mut c = runner("pendulum", 6, &tmp.path().join("c"));
    let sc = c.train(2).unwrap().last.unwrap();
    assert_ne!(
        sc.stats.value_loss, sa.stats.value_loss,
        "another seed gives another run"
    );

    let obs = [0.01f32, -0.05, 0.2, -0.3, 0.0, 0.1, 0.0, 0.0];
    let live = a.policy().act(&obs).unwrap();
    let loaded = Policy::load(&tmp.path().join("a"))
        .unwrap()
        .act(&obs)
        .unwrap();
    assert_eq!(live, loaded, "the checkpointed policy is the live one");
    assert_eq!(live.len(), 2);
    assert!(live.iter().all(|x| (-1.0..=1.0).contains(x)));
    assert!(Policy::load(&tmp.path().join("nothing-here")).is_err());
    let csv = std::fs::read_to_string(tmp.path().join("a").join("metrics.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for key in [
        "charts/SPS",
        "losses/approx_kl",
        "losses/clipfrac",
        "losses/explained_variance",
        "losses/value_loss",
        "losses/policy_loss",
        "losses/entropy",
        "reward/alive",
        "reward/action",
        "charts/episodic_return",
        "charts/episodic_length",
    ] {
        assert!(header.split(',').any(|c| c == key), "CSV lacks {key}");
    }
    assert_eq!(csv.lines().count(), 3, "header + one row per iteration");
    assert!(tmp.path().join("a").join("reward_curve.png").exists());
}

/// A continuation may change the update's hyperparameters: the resumed runner uses the given
/// config's `[algorithm]` (here a fixed learning rate of 2e-4 instead of the adaptive rule's
/// rate) and names the keys that changed; an unchanged continuation names none.
#[test]
fn resuming_with_a_changed_algorithm_uses_it_and_names_the_keys() {
    let tmp = tempfile::tempdir().unwrap();
    let (a_dir, b_dir, c_dir) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("c"),
    );
    let mut a = runner("pendulum", 3, &a_dir);
    a.train(2).unwrap();
    let ckpt = a_dir.join("checkpoints").join("iter_000002");

    let mut same = runner("pendulum", 3, &c_dir);
    same.resume_from(&ckpt).unwrap();
    assert!(same.algorithm_changed_on_resume.is_empty());

    let mut cfg = small_config(3);
    cfg.algorithm.schedule = fastgrasp_rl::config::LrSchedule::Fixed;
    cfg.algorithm.learning_rate = 2e-4;
    let mut b = Runner::new(
        fastgrasp_tasks::make("pendulum", cfg.runner.num_envs).unwrap(),
        cfg,
        &b_dir,
    )
    .unwrap();
    b.resume_from(&ckpt).unwrap();
    let mut changed = b.algorithm_changed_on_resume.clone();
    changed.sort();
    assert!(changed.contains(&"schedule".to_string()), "{changed:?}");
    let next = b.train(1).unwrap().last.unwrap();
    assert_eq!(
        next.stats.learning_rate, 2e-4,
        "the fixed rate of the given config"
    );
}
