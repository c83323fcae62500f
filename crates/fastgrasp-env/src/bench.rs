//! Throughput of the vectorized env against bare `mj_step` of the same models, measured side
//! by side in one process (interleaved slices so machine noise hits both alike).
//!
//! Each slice first copies every env's MuJoCo state and records the controls the env sends at
//! every MuJoCo step; the raw loop then replays exactly those controls on the copies with bare
//! `mj_step` (same model, same substeps, same trajectory, the same one-batch-per-policy-step
//! structure) and no env logic (no action decoding, rate limiting, contacts, observations,
//! rewards or resets).

use std::time::{Duration, Instant};

use fastgrasp_core::{SeedStream, StepOut, VecEnv, seeded_rng};
use fastgrasp_sim::mujoco_rs::prelude::*;
use rand::RngExt;
use rayon::prelude::*;

use crate::actions::ACT_DIM;
use crate::vec_env::VecFastGrasp;

/// Bench results (steps are policy steps summed over envs).
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchReport {
    pub envs: usize,
    pub threads: usize,
    pub seconds: f64,
    pub policy_steps_per_s: f64,
    pub raw_policy_steps_per_s: f64,
    /// policy_steps_per_s / raw_policy_steps_per_s.
    pub ratio: f64,
    /// MuJoCo steps per policy step.
    pub mj_steps_per_policy_step: u32,
    pub env_policy_steps: u64,
    pub raw_policy_steps: u64,
    pub episodes: usize,
    pub diverged: u64,
}

/// Run `seconds` of wall time split evenly between the env and the raw loop, in slices of
/// `slice` seconds, random actions in [-1, 1].
pub fn bench(env: &mut VecFastGrasp, threads: usize, seconds: f64, seed: u64) -> BenchReport {
    let n = env.num_envs();
    let d = env.obs_dim();
    let mut obs = vec![0f32; n * d];
    env.reset(seed, &mut obs, &mut []);
    let mut out = StepOut::new(n, d, 0);
    let mut rng = seeded_rng(seed, SeedStream::Policy, 0);
    let cfg = env.envs()[0].config().clone();
    let mj_per_policy = cfg.control.decimation * cfg.control.substeps;
    let nu = env.envs()[0].data().ctrl().len();
    let actions: Vec<Vec<f32>> = (0..64)
        .map(|_| {
            (0..n * ACT_DIM)
                .map(|_| rng.random_range(-1.0..=1.0))
                .collect()
        })
        .collect();
    let slice = Duration::from_secs_f64((seconds / 10.0).clamp(0.05, 1.0));
    let half = Duration::from_secs_f64(seconds / 2.0);
    let (mut t_env, mut t_raw) = (Duration::ZERO, Duration::ZERO);
    let (mut s_env, mut s_raw) = (0u64, 0u64);
    let mut episodes = 0;
    let mut k = 0usize;
    while t_env < half || t_raw < half {
        // Copy the states, record the controls during the env slice.
        let mut raw: Vec<MjData<Box<MjModel>>> = env
            .envs()
            .iter()
            .map(|e| {
                let d = e.data();
                let mut c = MjData::new(Box::new(d.model().clone()));
                d.copy_to(&mut c).expect("same model");
                c
            })
            .collect();
        for e in env.envs_mut() {
            e.record_ctrl(Some(Vec::with_capacity(1 << 16)));
        }
        let t0 = Instant::now();
        let mut steps = 0u64;
        while t0.elapsed() < slice {
            env.step(&actions[k % actions.len()], &mut out);
            episodes += out.episodes.len();
            k += 1;
            steps += 1;
        }
        t_env += t0.elapsed();
        s_env += steps * n as u64;
        let records: Vec<Vec<f64>> = env
            .envs_mut()
            .iter_mut()
            .map(|e| e.record_ctrl(None).unwrap_or_default())
            .collect();
        // Raw slice: bare mj_step replaying the recorded controls, one policy step at a time
        // across all envs (the same batch structure as the env, without its logic).
        let t0 = Instant::now();
        let per_step = nu * mj_per_policy as usize;
        env.install(|| {
            for k in 0..steps as usize {
                raw.par_iter_mut()
                    .zip(records.par_iter())
                    .for_each(|(d, rec)| {
                        // An episode cut short (divergence) recorded fewer steps.
                        let chunk = rec.get(k * per_step..(k + 1) * per_step).unwrap_or(&[]);
                        for c in chunk.chunks_exact(nu) {
                            d.ctrl_mut().copy_from_slice(c);
                            d.step();
                        }
                    });
            }
        });
        t_raw += t0.elapsed();
        s_raw += records
            .iter()
            .map(|r| (r.len() / per_step) as u64)
            .sum::<u64>();
    }
    let pe = s_env as f64 / t_env.as_secs_f64();
    let pr = s_raw as f64 / t_raw.as_secs_f64();
    BenchReport {
        envs: n,
        threads,
        seconds,
        policy_steps_per_s: pe,
        raw_policy_steps_per_s: pr,
        ratio: pe / pr,
        mj_steps_per_policy_step: mj_per_policy,
        env_policy_steps: s_env,
        raw_policy_steps: s_raw,
        episodes,
        diverged: env.diverged_total(),
    }
}
