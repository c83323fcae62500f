//! The on-policy runner (rsl_rl `OnPolicyRunner`): collect `num_steps_per_env` steps from a
//! `VecEnv`, compute GAE, run the PPO update, log, plot and checkpoint; resume exactly.
//!
//! The autodiff device lives only here and in [`crate::ppo`]: rollouts use a plain copy of
//! the model (`Module::valid`), inference handles ([`crate::Policy`]) never see autodiff.
//!
//! An iteration (`Runner::iterate`) is three phases: the rollout and its returns
//! (`runner/rollout.rs`), the PPO update (here), and its log and CSV row (`runner/metrics.rs`).

mod metrics;
mod rollout;

use crate::actor_critic::ActorCritic;
use crate::checkpoint::{self, HistoryPoint, RunnerState, STATE_FORMAT};
use crate::config::TrainConfig;
use crate::csv_log::CsvLog;
use crate::normalizer::RunningNormalizer;
use crate::plot;
use crate::policy::Policy;
use crate::ppo::{UpdateStats, ppo_update};
use crate::residual;
use crate::storage::RolloutStorage;
use burn::module::Module;
use burn::optim::{AdamConfig, ModuleOptimizer};
use burn::tensor::Device;
use fastgrasp_core::{Error, Result, SeedStream, StepOut, VecEnv, seeded_rng};
use serde::Serialize;
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::time::Instant;

use metrics::PhaseTimes;

/// The CPU device the library uses when the caller picks none: burn's `flex` backend.
pub fn default_device() -> Device {
    Device::flex()
}

/// What one iteration measured.
#[derive(Debug, Clone, Serialize)]
pub struct IterationLog {
    pub iteration: usize,
    pub env_steps: u64,
    /// Steps per second over the whole iteration (CleanRL `charts/SPS`).
    pub sps: f64,
    /// Seconds spent collecting (env + inference), in the env alone, and in the update.
    pub rollout_s: f64,
    pub env_s: f64,
    pub update_s: f64,
    pub mean_return: Option<f64>,
    pub mean_length: Option<f64>,
    /// Fraction of the recent episodes that succeeded.
    pub success_rate: Option<f64>,
    /// Mean per-episode sum of each reward term over the recent episodes.
    pub terms: Vec<f64>,
    pub stats: UpdateStats,
}

/// Result of [`Runner::train`].
#[derive(Debug, Clone, Serialize)]
pub struct TrainSummary {
    /// Iterations completed in total (including those before a resume).
    pub iterations: usize,
    pub env_steps: u64,
    /// Mean return / length of the last `stats_window` training episodes.
    pub final_mean_return: Option<f64>,
    pub final_mean_length: Option<f64>,
    /// Success rate of the last `stats_window` training episodes.
    pub final_success_rate: Option<f64>,
    /// Training episodes finished since the run began (resumes included), and how many of
    /// them ended because the simulation diverged.
    pub episodes: u64,
    pub diverged_episodes: u64,
    /// Wall time of this call (s) and its split.
    pub wall_s: f64,
    pub rollout_s: f64,
    pub env_s: f64,
    pub update_s: f64,
    /// Env steps per second over this call: overall, during collection, during the update.
    pub steps_per_s: f64,
    pub rollout_steps_per_s: f64,
    pub update_steps_per_s: f64,
    /// Last checkpoint written.
    pub last_checkpoint: Option<PathBuf>,
    pub last: Option<IterationLog>,
}

/// Trains an [`ActorCritic`] on any [`VecEnv`] with PPO.
pub struct Runner {
    env: Box<dyn VecEnv>,
    cfg: TrainConfig,
    out_dir: PathBuf,
    /// Plain device (rollouts) and its autodiff twin (updates).
    device: Device,
    train_device: Device,
    model: Option<ActorCritic>,
    optim: ModuleOptimizer,
    state: RunnerState,
    storage: RolloutStorage,
    step_out: StepOut,
    csv: Option<CsvLog>,
    title: String,
    /// A checkpoint resume could not restore the env exactly (env lacks save_state).
    pub resumed_inexactly: bool,
    /// `[algorithm]` keys whose value in the config given to the resumed runner differs from
    /// the checkpoint's (the given config's values are used from the first resumed
    /// iteration; empty for an unchanged continuation).
    pub algorithm_changed_on_resume: Vec<String>,
    /// Demonstrations the BC regulariser anchors to (`crate::bc_anchor`; used when
    /// `algorithm.bc_coef > 0`).
    bc_anchor: Option<crate::behaviour_cloning::Demonstrations>,
}

impl Runner {
    /// A runner on burn's `flex` CPU device; resets `env` with `cfg.runner.seed`. Logs and
    /// checkpoints go to `out_dir`.
    pub fn new(env: Box<dyn VecEnv>, cfg: TrainConfig, out_dir: impl AsRef<Path>) -> Result<Self> {
        Self::with_device(env, cfg, out_dir, default_device())
    }

    /// As [`Runner::new`] with the model and Adam on `device` (a plain device; autodiff is
    /// added for burn's optimizer). Gradients and rollout inference are computed on the CPU
    /// (`crate::flat_mlp`) whatever the device.
    pub fn with_device(
        mut env: Box<dyn VecEnv>,
        cfg: TrainConfig,
        out_dir: impl AsRef<Path>,
        device: Device,
    ) -> Result<Self> {
        cfg.validate()?;
        let out_dir = out_dir.as_ref().to_path_buf();
        std::fs::create_dir_all(&out_dir).map_err(|e| Error::io(&out_dir, e))?;
        let (n, d, dc, a) = (
            env.num_envs(),
            env.obs_dim(),
            env.critic_obs_dim(),
            env.act_dim(),
        );
        if n != cfg.runner.num_envs {
            return Err(Error::config(
                "runner.num_envs",
                format!("config says {} but the env has {n}", cfg.runner.num_envs),
            ));
        }
        if n * cfg.runner.num_steps_per_env < cfg.algorithm.num_mini_batches {
            return Err(Error::config(
                "algorithm.num_mini_batches",
                "more minibatches than transitions",
            ));
        }
        let seed = cfg.runner.seed;
        let train_device = device.clone().autodiff();
        let critic_in = if dc > 0 { dc } else { d };
        let model = ActorCritic::new(
            d,
            critic_in,
            a,
            &cfg.policy,
            &mut seeded_rng(seed, SeedStream::Policy, 1),
            &train_device,
        );
        let optim = adam(&cfg);
        let mut obs = vec![0.0; n * d];
        let mut critic_obs = vec![0.0; n * dc];
        env.reset(seed, &mut obs, &mut critic_obs);
        let norm = cfg.runner.empirical_normalization;
        let state = RunnerState {
            format: STATE_FORMAT,
            config: cfg.clone(),
            obs_dim: d,
            critic_obs_dim: dc,
            act_dim: a,
            term_names: env.reward_term_names(),
            iteration: 0,
            env_steps: 0,
            learning_rate: cfg.algorithm.learning_rate,
            rng: seeded_rng(seed, SeedStream::Policy, 0),
            // The residual heads' pass-through observations are never clipped, so the affine
            // map reproduces their raw values (`crate::residual`).
            obs_norm: norm.then(|| {
                RunningNormalizer::new(d)
                    .with_clip(cfg.runner.obs_clip)
                    .with_unclipped(cfg.policy.residual.iter().map(|t| t.obs))
            }),
            critic_norm: (norm && dc > 0)
                .then(|| RunningNormalizer::new(dc).with_clip(cfg.runner.obs_clip)),
            obs,
            critic_obs,
            ep_returns: VecDeque::new(),
            ep_lengths: VecDeque::new(),
            ep_terms: VecDeque::new(),
            ep_success: VecDeque::new(),
            episodes_total: 0,
            diverged_total: 0,
            history: Vec::new(),
            elapsed_s: 0.0,
            curriculum: env.curriculum(),
            residual: Vec::new(),
        };
        residual::validate_terms(&cfg.policy.residual, d, a)?;
        let storage = RolloutStorage::new(n, cfg.runner.num_steps_per_env, d, critic_in, dc > 0, a);
        let mut runner = Runner {
            step_out: StepOut::new(n, d, dc),
            env,
            cfg,
            out_dir,
            device,
            train_device,
            model: Some(model),
            optim,
            state,
            storage,
            csv: None,
            title: "PPO".into(),
            resumed_inexactly: false,
            algorithm_changed_on_resume: Vec::new(),
            bc_anchor: None,
        };
        runner.sync_residual();
        Ok(runner)
    }

    /// Fix the residual heads' normalised-space map from the current observation normaliser
    /// (`crate::residual`): at construction, after the warm start's normaliser fit, and at
    /// the start of every iteration. A no-op without `policy.residual`.
    pub(crate) fn sync_residual(&mut self) {
        if self.cfg.policy.residual.is_empty() {
            return;
        }
        let affine =
            residual::residual_affine(&self.cfg.policy.residual, self.state.obs_norm.as_ref());
        if let Some(m) = self.model.as_mut() {
            m.residual = affine.clone();
        }
        self.state.residual = affine;
    }

    /// Policy observation size.
    pub fn obs_dim(&self) -> usize {
        self.state.obs_dim
    }
    /// Critic observation size (0: the critic reads the policy observation).
    pub fn critic_obs_dim(&self) -> usize {
        self.state.critic_obs_dim
    }
    /// Action size.
    pub fn act_dim(&self) -> usize {
        self.state.act_dim
    }
    pub(crate) fn train_device(&self) -> &Device {
        &self.train_device
    }
    pub(crate) fn take_model(&mut self) -> ActorCritic {
        self.model.take().expect("model present")
    }
    pub(crate) fn put_model(&mut self, m: ActorCritic) {
        self.model = Some(m);
    }
    /// Fold `obs` (N·obs_dim) into the policy normaliser (when empirical normalisation is on)
    /// and return it normalised.
    pub(crate) fn fit_normalizer(&mut self, obs: &[f32]) -> Vec<f32> {
        match self.state.obs_norm.as_mut() {
            Some(n) => {
                n.update(obs);
                n.normalize(obs)
            }
            None => obs.to_vec(),
        }
    }

    /// Set the demonstrations the BC regulariser anchors to (`algorithm.bc_coef > 0`); their
    /// dimensions must be the env's.
    pub fn set_bc_anchor(&mut self, demos: crate::behaviour_cloning::Demonstrations) -> Result<()> {
        if (demos.obs_dim, demos.act_dim) != (self.obs_dim(), self.act_dim()) || demos.is_empty() {
            return Err(Error::config(
                "algorithm.bc_coef",
                format!(
                    "the BC anchor holds {} transitions of {}→{}, the env is {}→{}",
                    demos.len(),
                    demos.obs_dim,
                    demos.act_dim,
                    self.obs_dim(),
                    self.act_dim()
                ),
            ));
        }
        self.bc_anchor = Some(demos);
        Ok(())
    }

    /// Whether a BC anchor is set.
    pub fn has_bc_anchor(&self) -> bool {
        self.bc_anchor.is_some()
    }

    /// Name shown in the plot title and progress bar.
    pub fn set_title(&mut self, title: impl Into<String>) {
        self.title = title.into();
    }

    /// Continue from a checkpoint (a checkpoint dir, or a run dir: its latest). Model, Adam
    /// state, normalisers, RNG, learning rate, iteration, current observations and (when the
    /// env supports it) the env state are restored, so the next iteration is the one the
    /// original run computed. The checkpoint's `[runner]`/`[algorithm]` settings are kept
    /// except `max_iterations`, `save_interval`, `plot_interval` and `progress` from `self`.
    pub fn resume_from(&mut self, path: &Path) -> Result<PathBuf> {
        let dir = checkpoint::resolve(path)?;
        let mut st = checkpoint::load_state(&dir)?;
        let env = &self.env;
        if (st.obs_dim, st.critic_obs_dim, st.act_dim)
            != (env.obs_dim(), env.critic_obs_dim(), env.act_dim())
            || st.obs.len() != env.num_envs() * env.obs_dim()
        {
            return Err(Error::Input {
                path: dir.clone(),
                msg: format!(
                    "checkpoint was trained on an env of another shape (observation / critic \
                     observation / action sizes and stored observations {} / {} / {} / {}, the \
                     env's {} / {} / {} / {}); resume with the preset and env it was trained with",
                    st.obs_dim,
                    st.critic_obs_dim,
                    st.act_dim,
                    st.obs.len(),
                    env.obs_dim(),
                    env.critic_obs_dim(),
                    env.act_dim(),
                    env.num_envs() * env.obs_dim()
                ),
            });
        }
        if st.config.policy != self.cfg.policy {
            return Err(Error::Input {
                path: dir.clone(),
                msg: "checkpoint network differs from the config's [policy]".into(),
            });
        }
        let mut model = self.model.take().expect("model present");
        checkpoint::load_model(&dir, &mut model)?;
        self.model = Some(model);
        self.optim = checkpoint::load_optim(&dir, adam(&st.config))?;
        match checkpoint::load_env_state(&dir)? {
            Some(bytes) => {
                self.env.load_state(&bytes).map_err(|e| Error::Input {
                    path: dir.join("env.bin"),
                    msg: e.to_string(),
                })?;
                self.resumed_inexactly = false;
            }
            None => {
                // Not exact: start fresh episodes from a seed derived from the iteration.
                if let Some(d) = st.curriculum {
                    self.env.set_curriculum(d);
                }
                let seed = st.config.runner.seed
                    ^ (st.iteration as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
                self.env.reset(seed, &mut st.obs, &mut st.critic_obs);
                self.resumed_inexactly = true;
            }
        }
        // The update's hyperparameters are the given config's (a continuation may change
        // them, e.g. the learning-rate schedule); the rate itself continues from the
        // checkpoint under the adaptive schedule (kept inside the new bounds) and is the
        // config's under the fixed one.
        self.algorithm_changed_on_resume = changed_keys(&st.config.algorithm, &self.cfg.algorithm);
        let alg = self.cfg.algorithm.clone();
        st.learning_rate = match alg.schedule {
            crate::config::LrSchedule::Fixed => alg.learning_rate,
            crate::config::LrSchedule::Adaptive => st.learning_rate.clamp(alg.min_lr, alg.max_lr),
        };
        st.config.algorithm = alg;
        let keep = &self.cfg.runner;
        st.config.runner.max_iterations = keep.max_iterations;
        st.config.runner.save_interval = keep.save_interval;
        st.config.runner.plot_interval = keep.plot_interval;
        st.config.runner.progress = keep.progress;
        self.cfg = st.config.clone();
        if let Some(m) = self.model.as_mut() {
            m.residual = st.residual.clone();
        }
        self.state = st;
        self.csv = None;
        Ok(dir)
    }

    /// Completed iterations.
    pub fn iteration(&self) -> usize {
        self.state.iteration
    }

    /// Env steps collected so far.
    pub fn env_steps(&self) -> u64 {
        self.state.env_steps
    }

    /// The run's output directory.
    pub fn out_dir(&self) -> &Path {
        &self.out_dir
    }

    /// The config in force.
    pub fn config(&self) -> &TrainConfig {
        &self.cfg
    }

    /// Reward-curve history (one point per iteration).
    pub fn history(&self) -> &[HistoryPoint] {
        &self.state.history
    }

    /// A deterministic inference handle on the current weights (plain device).
    pub fn policy(&self) -> Policy {
        Policy::from_parts(
            self.model().valid(),
            self.state.obs_norm.clone(),
            self.state.obs_dim,
            self.state.act_dim,
            self.device.clone(),
        )
    }

    fn model(&self) -> &ActorCritic {
        self.model.as_ref().expect("model present")
    }

    /// Write a checkpoint of the current state now.
    pub fn save_checkpoint(&self) -> Result<PathBuf> {
        let env_state = self.env.save_state();
        checkpoint::save(
            &self.out_dir,
            &self.state,
            self.model(),
            &self.optim,
            env_state.as_deref(),
        )
    }

    /// Run `iterations` more iterations; checkpoints every `save_interval` and after the last.
    pub fn train(&mut self, iterations: usize) -> Result<TrainSummary> {
        if self.cfg.algorithm.bc_coef > 0.0 && self.bc_anchor.is_none() && iterations > 0 {
            return Err(Error::config(
                "algorithm.bc_coef",
                "> 0 regularises toward the warm start's demonstrations, and this run has none: \
                 enable [warm_start] on a fresh run, or resume a run folder that holds bc_anchor.bin \
                 (or set bc_coef = 0 for plain PPO)",
            ));
        }
        if self.csv.is_none() {
            let keep = (self.state.iteration > 0).then_some(self.state.iteration);
            self.csv = Some(CsvLog::open(
                &self.out_dir.join("metrics.csv"),
                self.csv_columns(),
                keep,
            )?);
        }
        let bar = if self.cfg.runner.progress {
            indicatif::ProgressBar::new(iterations as u64)
        } else {
            indicatif::ProgressBar::hidden()
        };
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{prefix} [{elapsed_precise}] {wide_bar} {pos}/{len} it  {msg}",
            )
            .expect("valid template"),
        );
        bar.set_prefix(self.title.clone());
        let start = Instant::now();
        let steps0 = self.state.env_steps;
        let (mut rollout_s, mut env_s, mut update_s) = (0.0, 0.0, 0.0);
        let mut last = None;
        let mut last_checkpoint = None;
        for k in 0..iterations {
            let log = self.iterate()?;
            rollout_s += log.rollout_s;
            env_s += log.env_s;
            update_s += log.update_s;
            bar.set_message(format!(
                "return {}  success {}  SPS {:.0}",
                log.mean_return
                    .map(|r| format!("{r:.1}"))
                    .unwrap_or_else(|| "-".into()),
                log.success_rate
                    .map(|r| format!("{:.1}%", 100.0 * r))
                    .unwrap_or_else(|| "-".into()),
                log.sps
            ));
            bar.inc(1);
            let it = self.state.iteration;
            let r = &self.cfg.runner;
            if (r.save_interval > 0 && it.is_multiple_of(r.save_interval)) || k + 1 == iterations {
                last_checkpoint = Some(self.save_checkpoint()?);
            }
            if (r.plot_interval > 0 && it.is_multiple_of(r.plot_interval)) || k + 1 == iterations {
                self.plot()?;
            }
            last = Some(log);
        }
        bar.finish_and_clear();
        let wall = start.elapsed().as_secs_f64();
        let steps = (self.state.env_steps - steps0) as f64;
        let (ret, len) = self.recent_means();
        Ok(TrainSummary {
            iterations: self.state.iteration,
            env_steps: self.state.env_steps,
            final_mean_return: ret,
            final_mean_length: len,
            final_success_rate: mean(&self.state.ep_success),
            episodes: self.state.episodes_total,
            diverged_episodes: self.state.diverged_total,
            wall_s: wall,
            rollout_s,
            env_s,
            update_s,
            steps_per_s: steps / wall.max(1e-9),
            rollout_steps_per_s: steps / rollout_s.max(1e-9),
            update_steps_per_s: steps / update_s.max(1e-9),
            last_checkpoint,
            last,
        })
    }

    /// Draw `reward_curve.png` from the history.
    pub fn plot(&self) -> Result<()> {
        plot::reward_curve(
            &self.out_dir.join("reward_curve.png"),
            &self.title,
            &self.state.term_names,
            &self.state.history,
        )
    }

    fn recent_means(&self) -> (Option<f64>, Option<f64>) {
        (mean(&self.state.ep_returns), mean(&self.state.ep_lengths))
    }

    /// Normalised copy of the policy obs (updating the statistics when `update`).
    fn norm_obs(&mut self, update: bool) -> Vec<f32> {
        match self.state.obs_norm.as_mut() {
            Some(n) => {
                if update {
                    n.update(&self.state.obs);
                }
                n.normalize(&self.state.obs)
            }
            None => self.state.obs.clone(),
        }
    }

    fn norm_critic_obs(&mut self, update: bool) -> Vec<f32> {
        match self.state.critic_norm.as_mut() {
            Some(n) => {
                if update {
                    n.update(&self.state.critic_obs);
                }
                n.normalize(&self.state.critic_obs)
            }
            None => self.state.critic_obs.clone(),
        }
    }

    /// One PPO iteration: rollout (with its returns), update, log.
    fn iterate(&mut self) -> Result<IterationLog> {
        let t0 = Instant::now();
        let env_s = self.collect_rollout();
        let rollout_s = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let stats = self.update();
        let update_s = t1.elapsed().as_secs_f64();
        check_finite_update(&stats, self.state.iteration)?;
        let times = PhaseTimes {
            rollout_s,
            env_s,
            update_s,
        };
        self.log_iteration(times, stats)
    }

    /// The PPO update of the model on the collected rollout, with the BC regulariser's
    /// batches (drawn first) once the critic warm-up is over and when `bc_coef > 0`.
    fn update(&mut self) -> UpdateStats {
        let alg = self.cfg.algorithm.clone();
        let model = self.model.take().expect("model present");
        let train_actor = self.state.iteration >= alg.critic_warmup_iterations;
        let bc = match (&self.bc_anchor, train_actor && alg.bc_coef > 0.0) {
            (Some(anchor), true) => Some(crate::bc_anchor::BcBatches::draw(
                anchor,
                self.state.obs_norm.as_ref(),
                alg.num_learning_epochs * alg.num_mini_batches,
                self.storage.len() / alg.num_mini_batches,
                crate::bc_anchor::bc_weight(
                    alg.bc_coef,
                    alg.bc_coef_decay,
                    self.state.iteration - alg.critic_warmup_iterations,
                ),
                &mut self.state.rng,
            )),
            _ => None,
        };
        let (model, stats) = ppo_update(
            model,
            &mut self.optim,
            &mut self.state.learning_rate,
            &self.storage,
            &alg,
            &mut self.state.rng,
            &self.train_device,
            train_actor,
            bc.as_ref(),
        );
        self.model = Some(model);
        stats
    }
}

fn adam(cfg: &TrainConfig) -> ModuleOptimizer {
    AdamConfig::new()
        .with_epsilon(cfg.algorithm.adam_eps as f32)
        .init()
}

/// Mean of a window (None when empty).
fn mean(v: &VecDeque<f64>) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn push_window(v: &mut VecDeque<f64>, x: f64, w: usize) {
    v.push_back(x);
    while v.len() > w {
        v.pop_front();
    }
}

/// A NaN or infinite loss, gradient norm or learning rate ends the run with an error (the
/// update that produced it is not checkpointed; the last checkpoint stays the last good one).
fn check_finite_update(stats: &UpdateStats, iteration: usize) -> Result<()> {
    let bad: Vec<String> = [
        ("value_loss", stats.value_loss),
        ("policy_loss", stats.policy_loss),
        ("entropy", stats.entropy),
        ("grad_norm", stats.grad_norm),
        ("learning_rate", stats.learning_rate),
        ("action_std", stats.action_std),
    ]
    .iter()
    .filter(|(_, v)| !v.is_finite())
    .map(|(k, v)| format!("{k} = {v}"))
    .collect();
    if bad.is_empty() {
        return Ok(());
    }
    Err(Error::NonFinite {
        what: format!("the PPO update of iteration {}", iteration + 1),
        msg: format!(
            "{}; training stopped (nothing of this iteration was saved). Lower \
             algorithm.learning_rate / entropy_coef, check the rewards and observations for \
             NaN, or resume from an earlier checkpoint",
            bad.join(", ")
        ),
    })
}

/// Top-level keys whose values differ between two `[algorithm]` tables.
fn changed_keys(old: &crate::config::PpoConfig, new: &crate::config::PpoConfig) -> Vec<String> {
    let (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) =
        (serde_json::to_value(old), serde_json::to_value(new))
    else {
        return Vec::new();
    };
    b.iter()
        .filter(|(k, v)| a.get(*k) != Some(v))
        .map(|(k, _)| k.clone())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_nan_loss_stops_training_with_the_term_named() {
        let ok = UpdateStats {
            value_loss: 1.0,
            policy_loss: -0.1,
            entropy: 0.5,
            grad_norm: 2.0,
            learning_rate: 1e-3,
            action_std: 0.8,
            ..Default::default()
        };
        check_finite_update(&ok, 0).unwrap();
        let bad = UpdateStats {
            value_loss: f64::NAN,
            learning_rate: f64::INFINITY,
            ..ok
        };
        let e = check_finite_update(&bad, 4).unwrap_err().to_string();
        assert!(
            e.contains("value_loss = NaN")
                && e.contains("learning_rate = inf")
                && e.contains("iteration 5"),
            "{e}"
        );
    }
}
