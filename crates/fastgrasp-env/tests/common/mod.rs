//! Shared fixture of the env crate's tests: the vectorized env on the primitive objects.

use std::sync::Arc;

use fastgrasp_env::{EnvConfig, HeuristicGuidance, ModelBank, VecFastGrasp};

/// `n` envs on the primitive objects (default config, heuristic guidance), `threads` worker
/// threads, seed `seed`.
pub fn primitives_vec_env(n: usize, threads: usize, seed: u64) -> VecFastGrasp {
    let bank = Arc::new(
        ModelBank::new(
            fastgrasp_sim::primitives::default_primitives(),
            Default::default(),
        )
        .unwrap(),
    );
    VecFastGrasp::new(
        EnvConfig::default(),
        bank,
        Arc::new(HeuristicGuidance),
        n,
        threads,
        seed,
    )
    .unwrap()
}
