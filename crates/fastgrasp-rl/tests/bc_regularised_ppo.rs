//! BC-regularised PPO (`fastgrasp_rl::bc_anchor`) on the pendulum task: after cloning the
//! linear law a = 0.6·o₀ − 0.4·o₁ (action units), 15 PPO iterations with a large λ keep the
//! actor within a small fraction of the drift plain PPO shows from that law (the anchor is a
//! restoring force), the BC columns are logged, and a run with `bc_coef > 0` but no anchor is
//! refused with a message naming the key.

mod common;

use fastgrasp_rl::{BcConfig, Demonstrations, Runner};

/// Mean squared error (action units²) of the deterministic policy against the anchor law.
fn drift(r: &Runner, test: &Demonstrations) -> f64 {
    let p = r.policy();
    let (d, a) = (test.obs_dim, test.act_dim);
    let mut s = 0.0;
    for (o, act) in test.obs.chunks(d).zip(test.actions.chunks(a)) {
        let m = p.act(o).unwrap();
        s += m
            .iter()
            .zip(act)
            .map(|(x, y)| ((x - y) as f64).powi(2))
            .sum::<f64>();
    }
    s / test.len() as f64
}

fn run(bc_coef: f64, dir: &std::path::Path) -> (f64, f64, Runner) {
    let mut cfg = common::small_config(5, 0, &[32, 32]);
    cfg.algorithm.bc_coef = bc_coef;
    cfg.algorithm.learning_rate = 3e-3;
    let mut r = Runner::new(fastgrasp_tasks::make("pendulum", 8).unwrap(), cfg, dir).unwrap();
    let (d, a) = (r.obs_dim(), r.act_dim());
    let anchor = common::linear_law_demos(d, a, 2000, 1);
    let bc = BcConfig {
        epochs: 40,
        batch_size: 256,
        init_noise_std: 0.3,
        ..Default::default()
    };
    r.behaviour_clone(&anchor, &bc).unwrap();
    let test = common::linear_law_demos(d, a, 400, 2);
    let before = drift(&r, &test);
    if bc_coef > 0.0 {
        r.set_bc_anchor(anchor).unwrap();
    }
    r.train(15).unwrap();
    (before, drift(&r, &test), r)
}

#[test]
fn the_anchor_holds_the_actor_near_the_demonstrations() {
    let (d0, d1) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (b0, plain, _) = run(0.0, d0.path());
    let (b1, anchored, _) = run(1.0, d1.path());
    eprintln!("MSE to the law: plain {b0:.5} → {plain:.5}, anchored {b1:.5} → {anchored:.5}");
    assert!(
        (b0 - b1).abs() < 1e-12,
        "same clone before PPO: {b0} vs {b1}"
    );
    assert!(
        plain > b0 + 0.01,
        "plain PPO should move the actor off the law (MSE {b0} → {plain})"
    );
    assert!(
        anchored - b1 < 0.25 * (plain - b0),
        "anchored drift {} vs plain drift {} (action units²)",
        anchored - b1,
        plain - b0
    );
    let csv = std::fs::read_to_string(d1.path().join("metrics.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.contains("losses/bc_loss") && header.contains("charts/bc_weight"));
    // The logged BC figures of the last iteration: a positive, finite MSE (action units²) on
    // the anchor rows, of the order of the measured drift, at weight λ = 1.
    let col = |name: &str| {
        let i = header.split(',').position(|h| h == name).unwrap();
        let last = csv.lines().last().unwrap();
        last.split(',').nth(i).unwrap().parse::<f64>().unwrap()
    };
    let mse = col("losses/bc_mse");
    assert!(mse.is_finite() && mse > 0.0 && mse < 1.0, "bc_mse {mse}");
    assert!(col("losses/bc_loss") > 0.0);
    assert_eq!(col("charts/bc_weight"), 1.0);
    let plain_csv = std::fs::read_to_string(d0.path().join("metrics.csv")).unwrap();
    assert!(!plain_csv.lines().next().unwrap().contains("bc_loss"));
}

#[test]
fn bc_coef_without_an_anchor_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = common::small_config(5, 0, &[32, 32]);
    cfg.algorithm.bc_coef = 0.5;
    let mut r = Runner::new(
        fastgrasp_tasks::make("pendulum", 8).unwrap(),
        cfg,
        dir.path(),
    )
    .unwrap();
    let e = r.train(1).unwrap_err().to_string();
    assert!(
        e.contains("algorithm.bc_coef") && e.contains("bc_anchor.bin"),
        "{e}"
    );
    assert_eq!(r.iteration(), 0);
    // Mismatched anchors are refused too.
    let e = r
        .set_bc_anchor(Demonstrations::new(99, 1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("algorithm.bc_coef"), "{e}");
}
