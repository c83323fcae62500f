//! Diverged episodes are counted, not hidden: on a toy env whose every third episode ends
//! with the shared `DIVERGED` reason, the training summary and the evaluation report count
//! exactly those episodes, and the counts survive a checkpoint resume.

use fastgrasp_core::{DIVERGED, EpisodeInfo, StepOut, VecEnv};
use fastgrasp_rl::{Policy, Runner, TrainConfig, evaluate};

/// 1-D state, 5-step episodes; episode k of env e ends "diverged" when (k + e) % 3 == 0.
struct Flaky {
    n: usize,
    t: Vec<u32>,
    k: Vec<u32>,
}

impl VecEnv for Flaky {
    fn num_envs(&self) -> usize {
        self.n
    }
    fn obs_dim(&self) -> usize {
        1
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn dt(&self) -> f64 {
        0.1
    }
    fn reset(&mut self, _seed: u64, obs: &mut [f32], _c: &mut [f32]) {
        self.t.iter_mut().for_each(|t| *t = 0);
        self.k.iter_mut().for_each(|k| *k = 0);
        obs.fill(0.0);
    }
    fn step(&mut self, actions: &[f32], out: &mut StepOut) {
        out.episodes.clear();
        for (e, a) in actions.iter().enumerate() {
            self.t[e] += 1;
            out.reward[e] = -a.abs();
            let end = self.t[e] >= 5;
            let diverged = end && (self.k[e] + e as u32).is_multiple_of(3);
            out.terminated[e] = diverged;
            out.truncated[e] = end && !diverged;
            out.obs[e] = self.t[e] as f32 / 5.0;
            out.terminal_obs[e] = out.obs[e];
            if end {
                out.episodes.push(EpisodeInfo {
                    env: e,
                    length: 5,
                    reason: if diverged { DIVERGED } else { "time_limit" }.into(),
                    ..Default::default()
                });
                self.t[e] = 0;
                self.k[e] += 1;
                out.obs[e] = 0.0;
            }
        }
    }
    // No save_state: the runner resumes inexactly, which this test does not need.
}

fn flaky(n: usize) -> Box<dyn VecEnv> {
    Box::new(Flaky {
        n,
        t: vec![0; n],
        k: vec![0; n],
    })
}

#[test]
fn training_and_evaluation_count_the_diverged_episodes() {
    let mut cfg =
        TrainConfig::from_toml_str(include_str!("../../../configs/ppo/pendulum.toml")).unwrap();
    cfg.runner.num_envs = 3;
    cfg.runner.num_steps_per_env = 10;
    cfg.runner.max_iterations = 3;
    cfg.runner.save_interval = 1;
    cfg.runner.progress = false;
    cfg.policy.actor_hidden_dims = vec![8];
    cfg.policy.critic_hidden_dims = vec![8];
    let dir = tempfile::tempdir().unwrap();
    let mut runner = Runner::new(flaky(3), cfg.clone(), dir.path()).unwrap();
    let s = runner.train(2).unwrap();
    // 3 envs x 20 steps / 5 = 12 episodes; per env the episodes k = 0..3 diverge when
    // (k + e) % 3 == 0: env 0 at k = 0, 3; env 1 at k = 2; env 2 at k = 1 -> 4.
    assert_eq!(s.episodes, 12);
    assert_eq!(s.diverged_episodes, 4);
    // Resumed, the counts go on from the checkpoint.
    let mut again = Runner::new(flaky(3), cfg, dir.path()).unwrap();
    again.resume_from(dir.path()).unwrap();
    let s2 = again.train(1).unwrap();
    assert_eq!(s2.episodes, 18, "12 before the resume + 6");
    assert!(s2.diverged_episodes >= 4);
    let policy: Policy = again.policy();
    let e = evaluate(&policy, flaky(3).as_mut(), 0, 9, 100).unwrap();
    // First 9 episodes: per batched step of ends, envs 0,1,2: k=0 -> e0; k=1 -> e2; k=2 -> e1.
    assert_eq!((e.episodes, e.diverged), (9, 3));
}
