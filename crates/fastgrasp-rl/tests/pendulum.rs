//! Known-answer regression: PPO with the shipped pendulum preset (48 envs × 24 steps,
//! 64-64 ELU) balances the inverted pendulum — mean training return over the last 100
//! episodes ≥ 190 of at most 200 (1 per step alive) — within the preset's 80 iterations
//! (92 160 env steps); the deterministic policy then holds the pole for whole episodes.

use fastgrasp_rl::{Runner, TrainConfig, evaluate};

#[test]
fn ppo_balances_the_pendulum() {
    let mut cfg =
        TrainConfig::from_toml_str(include_str!("../../../configs/ppo/pendulum.toml")).unwrap();
    cfg.runner.progress = false;
    let info = fastgrasp_tasks::task_info("pendulum").unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let env = fastgrasp_tasks::make("pendulum", cfg.runner.num_envs).unwrap();
    let mut runner = Runner::new(env, cfg.clone(), tmp.path()).unwrap();
    let s = runner.train(cfg.runner.max_iterations).unwrap();
    let ret = s.final_mean_return.unwrap();
    eprintln!(
        "pendulum: mean return {ret:.1} after {} steps in {:.1} s",
        s.env_steps, s.wall_s
    );
    assert!(
        ret >= info.solved_return,
        "mean return {ret} below the solved level {}",
        info.solved_return
    );
    let mut env = fastgrasp_tasks::make_eval("pendulum", 16).unwrap();
    let e = evaluate(&runner.policy(), env.as_mut(), 1234, 16, 10_000).unwrap();
    assert!(
        e.mean_length >= 0.95 * info.max_steps as f64,
        "deterministic policy holds the pole ({} steps)",
        e.mean_length
    );
}
