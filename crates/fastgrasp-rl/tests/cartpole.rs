//! Known-answer regression (long, ignored): PPO with the shipped cart-pole swing-up preset
//! solves the task — mean training return over the last 100 episodes ≥ 350 of at most 500 —
//! and is *still* solved at the end of its 400-iteration budget on seeds 1, 2 and 3: the
//! training return at the last iteration ≥ 350 and the mean-action evaluation ≥ 350. This
//! guards the late collapse (docs/ppo.md, "Late collapse": the previous preset ended seed 1 at
//! 46.5 after a peak of 423.5). It prints the lowest return of the last 50 iterations, which
//! docs/ppo.md quotes. About 20–30 s per seed on one core (AVX-512 kernels; 35 s on AVX2):
//! `cargo test --release -p fastgrasp-rl --test cartpole -- --ignored --nocapture`.

use fastgrasp_rl::{Runner, TrainConfig, evaluate};

fn returns_per_iteration(run: &std::path::Path) -> Vec<f64> {
    let text = std::fs::read_to_string(run.join("metrics.csv")).expect("metrics.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "charts/episodic_return")
        .expect("episodic_return column");
    lines
        .map(|l| l.split(',').nth(col).unwrap().parse().unwrap_or(f64::NAN))
        .collect()
}

#[test]
#[ignore = "long: 3 × 400 PPO iterations (≈ 1–2 min on one core)"]
fn cartpole_swingup_is_solved_and_stays_solved_on_three_seeds() {
    let info = fastgrasp_tasks::task_info("cartpole-swingup").unwrap();
    for seed in [1u64, 2, 3] {
        let mut cfg =
            TrainConfig::from_toml_str(include_str!("../../../configs/ppo/cartpole-swingup.toml"))
                .unwrap();
        cfg.runner.progress = false;
        cfg.runner.seed = seed;
        let tmp = tempfile::tempdir().unwrap();
        let env = fastgrasp_tasks::make("cartpole-swingup", cfg.runner.num_envs).unwrap();
        let mut runner = Runner::new(env, cfg.clone(), tmp.path()).unwrap();
        let s = runner.train(cfg.runner.max_iterations).unwrap();
        let rets = returns_per_iteration(tmp.path());
        let tail = &rets[rets.len() - 50..];
        let tail_min = tail.iter().cloned().fold(f64::INFINITY, f64::min);
        let mut env = fastgrasp_tasks::make_eval("cartpole-swingup", 48).unwrap();
        let e = evaluate(&runner.policy(), env.as_mut(), 1000 + seed, 48, 50_000).unwrap();
        eprintln!(
            "seed {seed}: final training return {:.1}, min of the last 50 iterations {tail_min:.1}, eval {:.1}",
            s.final_mean_return.unwrap_or(f64::NAN),
            e.mean_return
        );
        let last = s.final_mean_return.unwrap_or(f64::NAN);
        assert!(
            last >= info.solved_return,
            "seed {seed}: training return {last:.1} at the last iteration (solved ≥ {}); lowest of the last 50: {tail_min:.1}",
            info.solved_return
        );
        assert!(
            e.mean_return >= info.solved_return,
            "seed {seed}: mean-action evaluation {:.1} < {}",
            e.mean_return,
            info.solved_return
        );
    }
}
