//! The env registry: every FastGrasp env variant by name, so one test can reset and step all
//! of them (Isaac Lab / Playground style).

use std::sync::Arc;

use fastgrasp_core::VecEnv;

use crate::config::EnvConfig;
use crate::guidance::HeuristicGuidance;
use crate::model_bank::ModelBank;
use crate::randomization::RandomizationConfig;
use crate::vec_env::VecFastGrasp;

/// A named constructor: (num_envs, threads, seed) → env.
pub struct EnvSpec {
    pub name: &'static str,
    pub description: &'static str,
    pub make: fn(usize, usize, u64) -> fastgrasp_core::Result<Box<dyn VecEnv>>,
}

/// A vectorized env over the primitives with the heuristic guidance and `cfg`.
fn make_with(
    cfg: EnvConfig,
    n: usize,
    threads: usize,
    seed: u64,
) -> fastgrasp_core::Result<Box<dyn VecEnv>> {
    let bank = Arc::new(ModelBank::for_robot(
        fastgrasp_sim::primitives::default_primitives(),
        Default::default(),
        &cfg.robot,
    )?);
    Ok(Box::new(VecFastGrasp::new(
        cfg,
        bank,
        Arc::new(HeuristicGuidance),
        n,
        threads,
        seed,
    )?))
}

fn make_default(n: usize, threads: usize, seed: u64) -> fastgrasp_core::Result<Box<dyn VecEnv>> {
    make_with(EnvConfig::default(), n, threads, seed)
}

fn make_nodr(n: usize, threads: usize, seed: u64) -> fastgrasp_core::Result<Box<dyn VecEnv>> {
    let cfg = EnvConfig {
        randomization: RandomizationConfig::none(),
        ..Default::default()
    };
    make_with(cfg, n, threads, seed)
}

fn make_half_speed(n: usize, threads: usize, seed: u64) -> fastgrasp_core::Result<Box<dyn VecEnv>> {
    let mut cfg = EnvConfig::default();
    cfg.robot.max_forward_speed = 0.65;
    cfg.robot.max_yaw_rate = 0.5;
    make_with(cfg, n, threads, seed)
}

/// Every registered env.
pub fn registry() -> Vec<EnvSpec> {
    vec![
        EnvSpec {
            name: "fastgrasp",
            description: "FastGrasp task, primitives object set, heuristic guidance, default randomization (1.3 m/s, 1.0 rad/s)",
            make: make_default,
        },
        EnvSpec {
            name: "fastgrasp-nodr",
            description: "FastGrasp task without domain randomization",
            make: make_nodr,
        },
        EnvSpec {
            name: "fastgrasp-half-speed",
            description: "FastGrasp task at 0.65 m/s and 0.5 rad/s (paper Table III's reduced speed)",
            make: make_half_speed,
        },
    ]
}
