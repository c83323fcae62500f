//! Throughput at the FastGrasp shape (ignored by default; run with
//! `cargo test --release -p fastgrasp-rl --test throughput -- --ignored --nocapture`):
//! 48 envs × 24 steps, obs 70, act 23, 512-256-128 actor and critic. The env is a cheap
//! synthetic linear system, so the figures isolate the learner: policy inference during the
//! rollout and the PPO update (5 epochs × 4 minibatches of 288).

use fastgrasp_core::{EpisodeInfo, StepOut, VecEnv};
use fastgrasp_rl::{Runner, TrainConfig};

/// `x' = 0.95·x + 0.1·[a, a, a, a[..1]]`, reward −|x|²/obs_dim, 100-step episodes.
struct Linear {
    x: Vec<f32>,
    t: Vec<u32>,
    n: usize,
}

const OBS: usize = 70;
const ACT: usize = 23;

impl VecEnv for Linear {
    fn num_envs(&self) -> usize {
        self.n
    }
    fn obs_dim(&self) -> usize {
        OBS
    }
    fn act_dim(&self) -> usize {
        ACT
    }
    fn dt(&self) -> f64 {
        1.0 / 15.0
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32], _c: &mut [f32]) {
        for (i, x) in self.x.iter_mut().enumerate() {
            *x = (((i as u64).wrapping_mul(2654435761).wrapping_add(seed)) % 1000) as f32 / 1000.0
                - 0.5;
        }
        self.t.iter_mut().for_each(|t| *t = 0);
        obs.copy_from_slice(&self.x);
    }
    fn step(&mut self, actions: &[f32], out: &mut StepOut) {
        out.episodes.clear();
        for e in 0..self.n {
            let x = &mut self.x[e * OBS..(e + 1) * OBS];
            let a = &actions[e * ACT..(e + 1) * ACT];
            for (k, xi) in x.iter_mut().enumerate() {
                *xi = 0.95 * *xi + 0.1 * a[k % ACT];
            }
            let r = -x.iter().map(|v| v * v).sum::<f32>() / OBS as f32;
            self.t[e] += 1;
            out.reward[e] = r;
            out.terminated[e] = false;
            out.truncated[e] = self.t[e] >= 100;
            out.terminal_obs[e * OBS..(e + 1) * OBS].copy_from_slice(x);
            if out.truncated[e] {
                out.episodes.push(EpisodeInfo {
                    env: e,
                    length: 100,
                    ..Default::default()
                });
                self.t[e] = 0;
            }
            out.obs[e * OBS..(e + 1) * OBS].copy_from_slice(x);
        }
    }
}

#[test]
#[ignore]
fn throughput_at_the_fastgrasp_shape() {
    let cfg =
        TrainConfig::from_toml_str(include_str!("../../../configs/ppo/throughput.toml")).unwrap();
    let n = cfg.runner.num_envs;
    let env = Linear {
        x: vec![0.0; n * OBS],
        t: vec![0; n],
        n,
    };
    let tmp = tempfile::tempdir().unwrap();
    let mut runner = Runner::new(Box::new(env), cfg.clone(), tmp.path()).unwrap();
    runner.train(2).unwrap(); // warm-up
    let s = runner.train(cfg.runner.max_iterations).unwrap();
    let it = cfg.runner.max_iterations as f64;
    println!(
        "{{\"iterations\": {it}, \"iteration_ms\": {:.1}, \"rollout_ms\": {:.1}, \"env_ms\": {:.1}, \"inference_ms\": {:.1}, \"update_ms\": {:.1}, \"steps_per_s\": {:.0}, \"rollout_steps_per_s\": {:.0}, \"update_steps_per_s\": {:.0}}}",
        1e3 * s.wall_s / it,
        1e3 * s.rollout_s / it,
        1e3 * s.env_s / it,
        1e3 * (s.rollout_s - s.env_s) / it,
        1e3 * s.update_s / it,
        s.steps_per_s,
        s.rollout_steps_per_s,
        s.update_steps_per_s
    );
    assert!(s.steps_per_s > 0.0 && s.update_s > 0.0);
}
