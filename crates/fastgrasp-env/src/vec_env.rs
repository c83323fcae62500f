//! N FastGrasp envs stepped in parallel with rayon (one MjData per env, compiled models
//! shared through the [`ModelBank`]); bitwise identical for a seed whatever the thread count,
//! because every env owns its RNG streams and MuJoCo data.

use std::sync::Arc;

use fastgrasp_core::{EpisodeInfo, StepOut, VecEnv};
use rayon::prelude::*;

use crate::actions::ACT_DIM;
use crate::config::EnvConfig;
use crate::curriculum::CurriculumState;
use crate::env::{EpisodeSummary, FastGraspEnv, ObjectSchedule};
use crate::guidance::GuidanceProvider;
use crate::model_bank::ModelBank;
use crate::observation::OBS_DIM;

/// The vectorized FastGrasp env.
pub struct VecFastGrasp {
    envs: Vec<FastGraspEnv>,
    pool: rayon::ThreadPool,
    seed: u64,
    dt: f64,
    /// The training curriculum's state when `cfg.curriculum.enabled`.
    curriculum: Option<CurriculumState>,
}

/// Largest env count of a [`VecFastGrasp`] (each env holds a MuJoCo scene; the paper trains
/// 48; `runner.num_envs` has the same limit).
pub const MAX_ENVS: usize = 4096;

impl VecFastGrasp {
    /// `num_envs` envs over `bank` with `threads` rayon workers (0 = rayon's default).
    /// Compiles every scene and checks the demonstrator's name up front so a reset can never
    /// fail mid-run.
    pub fn new(
        cfg: EnvConfig,
        bank: Arc<ModelBank>,
        provider: Arc<dyn GuidanceProvider>,
        num_envs: usize,
        threads: usize,
        seed: u64,
    ) -> fastgrasp_core::Result<Self> {
        cfg.validate()?;
        if num_envs == 0 || num_envs > MAX_ENVS {
            return Err(fastgrasp_core::Error::config(
                "envs",
                format!(
                    "must be in [1, {MAX_ENVS}] (each env holds a MuJoCo scene), got {num_envs}"
                ),
            ));
        }
        bank.compile_all()?;
        // A demonstrator named by the config must be registered: refused here, with the
        // registered names, or its parameters refused, here rather than at the first reset
        // inside a step.
        if let Some(name) = &cfg.observation.demonstrator {
            crate::prior::make(name, &cfg.observation.demonstrator_params)?;
        }
        let cfg = Arc::new(cfg);
        let dt = cfg.control.policy_dt();
        let envs = (0..num_envs)
            .map(|i| {
                FastGraspEnv::new(
                    cfg.clone(),
                    bank.clone(),
                    provider.clone(),
                    i,
                    seed,
                    ObjectSchedule::Stride { stride: num_envs },
                )
            })
            .collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| fastgrasp_core::Error::Other(format!("thread pool: {e}")))?;
        let curriculum = cfg.curriculum.enabled.then(|| CurriculumState::new(0));
        let mut v = VecFastGrasp {
            envs,
            pool,
            seed,
            dt,
            curriculum,
        };
        v.apply_difficulty();
        Ok(v)
    }

    /// Curriculum level (0-based) when the curriculum is on.
    pub fn curriculum_level(&self) -> Option<u32> {
        self.curriculum.as_ref().map(|c| c.level)
    }

    fn apply_difficulty(&mut self) {
        if let Some(c) = &self.curriculum {
            let d = self.envs[0].config().curriculum.difficulty(c.level);
            self.envs.iter_mut().for_each(|e| e.set_difficulty(d));
        }
    }

    pub fn envs(&self) -> &[FastGraspEnv] {
        &self.envs
    }
    pub fn envs_mut(&mut self) -> &mut [FastGraspEnv] {
        &mut self.envs
    }
    /// Total divergence resets over all envs.
    pub fn diverged_total(&self) -> u64 {
        self.envs.iter().map(|e| e.diverged_total()).sum()
    }
    /// Run `f` inside this env's thread pool.
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        self.pool.install(f)
    }
}

fn info_from(i: usize, s: &EpisodeSummary) -> EpisodeInfo {
    EpisodeInfo {
        env: i,
        length: s.length,
        ret: s.ret,
        success: s.success,
        reason: s.reason.as_str().to_string(),
        term_sums: s.term_sums.to_vec(),
        object: s.object.clone(),
        hod_cm: s.hod_cm,
    }
}

impl VecEnv for VecFastGrasp {
    fn num_envs(&self) -> usize {
        self.envs.len()
    }
    fn obs_dim(&self) -> usize {
        self.envs.first().map_or(OBS_DIM, |e| e.obs_len())
    }
    fn act_dim(&self) -> usize {
        self.envs
            .first()
            .map_or(ACT_DIM, |e| e.config().actions.act_dim())
    }
    fn dt(&self) -> f64 {
        self.dt
    }

    fn reset(&mut self, seed: u64, obs: &mut [f32], _critic_obs: &mut [f32]) {
        if seed != self.seed {
            // Re-seed: rebuild the envs with the new streams.
            let cfg = Arc::new(self.envs[0].config().clone());
            let n = self.envs.len();
            let (bank, provider) = self.envs[0].shared();
            self.envs = (0..n)
                .map(|i| {
                    FastGraspEnv::new(
                        cfg.clone(),
                        bank.clone(),
                        provider.clone(),
                        i,
                        seed,
                        ObjectSchedule::Stride { stride: n },
                    )
                })
                .collect();
            self.seed = seed;
            self.apply_difficulty();
        }
        let d = self.obs_dim();
        let envs = &mut self.envs;
        self.pool.install(|| {
            envs.par_iter_mut()
                .zip(obs.par_chunks_mut(d))
                .for_each(|(e, o)| {
                    e.reset(o).expect("scenes are compiled at construction");
                });
        });
    }

    fn step(&mut self, actions: &[f32], out: &mut StepOut) {
        let n = self.envs.len();
        let ad = self.act_dim();
        assert_eq!(actions.len(), n * ad, "actions must be num_envs × {ad}");
        let d = self.obs_dim();
        if out.obs.len() != n * d {
            *out = StepOut::new(n, d, 0);
        }
        out.episodes.clear();
        let envs = &mut self.envs;
        let StepOut {
            obs,
            reward,
            terminated,
            truncated,
            terminal_obs,
            ..
        } = out;
        self.pool.install(|| {
            envs.par_iter_mut()
                .zip(actions.par_chunks(ad))
                .zip(obs.par_chunks_mut(d))
                .zip(terminal_obs.par_chunks_mut(d))
                .zip(reward.par_iter_mut())
                .zip(terminated.par_iter_mut().zip(truncated.par_iter_mut()))
                .for_each(|(((((e, a), o), to), r), (term, trunc))| {
                    let res = e.step(a, o);
                    *r = res.reward as f32;
                    *term = false;
                    *trunc = false;
                    if let Some(end) = res.end {
                        *term = end.is_terminal();
                        *trunc = !end.is_terminal();
                        to.copy_from_slice(o);
                        e.reset(o).expect("scenes are compiled at construction");
                    }
                });
        });
        for (i, e) in self.envs.iter().enumerate() {
            if (out.terminated[i] || out.truncated[i])
                && let Some(s) = e.last_summary()
            {
                out.episodes.push(info_from(i, s));
            }
        }
        if let Some(c) = self.curriculum.as_mut() {
            let cc = &self.envs[0].config().curriculum;
            let mut promoted = false;
            for ep in &out.episodes {
                promoted |= c.record(cc, ep.success).is_some();
            }
            if promoted {
                self.apply_difficulty();
            }
        }
    }

    fn curriculum(&self) -> Option<f64> {
        let c = self.curriculum.as_ref()?;
        Some(self.envs[0].config().curriculum.difficulty(c.level))
    }

    fn set_curriculum(&mut self, difficulty: f64) {
        if let Some(c) = self.curriculum.as_mut() {
            let levels = self.envs[0].config().curriculum.levels;
            let k = (difficulty.clamp(0.0, 1.0) * (levels - 1) as f64).round() as u32;
            *c = CurriculumState::new(k);
            self.apply_difficulty();
        }
    }

    fn reward_term_names(&self) -> Vec<String> {
        crate::rewards::term_names()
    }
}
