//! One evaluation trial: a fresh env for (object, trial k) whose RNG streams depend only on
//! the run seed and the global trial id, so a trial's outcome never depends on which shard or
//! thread ran it. Records the env's success and HO.D. detectors' verdict (paper §V-A).

use std::sync::Arc;

use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_env::{
    EnvConfig, FastGraspEnv, GuidanceProvider, ModelBank, ObjectSchedule, StepResult,
};
use rand::RngExt;

use crate::controller::{ControllerFactory, EpisodeContext, StateView};
use fastgrasp_core::CloudKind;

/// The outcome of one trial, as stored in shard files.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrialRecord {
    /// Global trial id = object index × trials per object + k.
    pub trial: u64,
    /// Index of the object in the evaluated set.
    pub object: usize,
    /// Trial number k of this object (0-based).
    pub k: u32,
    /// Held for the hold duration (paper §V-A S.R.).
    pub success: bool,
    /// Why the episode ended (`success`, `collision`, `drop`, `diverged`, `time_limit`).
    pub reason: String,
    /// Collision detail (`"hand-table (th_tip_col, table_top)"`: the parts, then the geoms), empty
    /// otherwise.
    pub detail: String,
    /// Policy steps.
    pub length: u32,
    /// HO.D. (cm) from first hand contact to the end; `None` without contact.
    pub hod_cm: Option<f64>,
    /// Whether any action component was non-finite (a controller bug; the env zeroes it).
    pub nan_action: bool,
}

/// What an observer of [`TrialRunner::run_observed`] is told, with the env in its state then.
#[derive(Debug, Clone, Copy)]
pub enum TrialEvent<'a> {
    /// After the env's and the controller's reset, before the first step.
    Reset,
    /// After policy step `step` (0-based); `result.end` is set on the last one.
    Step { step: u32, result: &'a StepResult },
}

/// Everything a trial needs, shared by all trials of a run.
pub struct TrialRunner<'a> {
    pub env_config: Arc<EnvConfig>,
    pub bank: Arc<ModelBank>,
    pub guidance: Arc<dyn GuidanceProvider>,
    pub factory: &'a dyn ControllerFactory,
    pub point_cloud: CloudKind,
    pub seed: u64,
    pub trials_per_object: u32,
}

impl TrialRunner<'_> {
    /// The controller seed of trial `trial` (independent of sharding).
    pub fn controller_seed(&self, trial: u64) -> u64 {
        seeded_rng(self.seed, SeedStream::Policy, trial).random()
    }

    /// Run global trial `trial` to the end of its episode.
    pub fn run(&self, trial: u64) -> fastgrasp_core::Result<TrialRecord> {
        self.run_observed(trial, &mut |_, _| {})
    }

    /// Run the listed global trials one after another, printing each end to stderr as
    /// `LABEL: trial N OBJECT REASON DETAIL` (regression tests and probes of chosen trials).
    pub fn run_listed(
        &self,
        trials: &[u64],
        label: &str,
    ) -> fastgrasp_core::Result<Vec<TrialRecord>> {
        let mut recs = Vec::with_capacity(trials.len());
        for &t in trials {
            let r = self.run(t)?;
            eprintln!(
                "{label}: trial {} {} {} {}",
                r.trial,
                self.bank.object(r.object).id,
                r.reason,
                r.detail
            );
            recs.push(r);
        }
        Ok(recs)
    }

    /// [`TrialRunner::run`], calling `observe(event, env)` after the reset and after every env
    /// step (keyframes and recordings; the episode is the same as without an observer).
    pub fn run_observed(
        &self,
        trial: u64,
        observe: &mut dyn FnMut(TrialEvent<'_>, &mut FastGraspEnv),
    ) -> fastgrasp_core::Result<TrialRecord> {
        self.run_observed_with(trial, self.guidance.clone(), observe)
    }

    /// [`TrialRunner::run_observed`] with the env asking `guidance` instead of the run's
    /// provider (a recording wraps the run's provider to see the episode's request; it must
    /// return the same guidance for the trial to be the scored one).
    pub fn run_observed_with(
        &self,
        trial: u64,
        guidance: Arc<dyn GuidanceProvider>,
        observe: &mut dyn FnMut(TrialEvent<'_>, &mut FastGraspEnv),
    ) -> fastgrasp_core::Result<TrialRecord> {
        let per = self.trials_per_object.max(1) as u64;
        let object = (trial / per) as usize;
        let k = (trial % per) as u32;
        let mut env = FastGraspEnv::new(
            self.env_config.clone(),
            self.bank.clone(),
            guidance,
            trial as usize,
            self.seed,
            ObjectSchedule::Fixed(object),
        );
        let mut obs = vec![0f32; env.obs_len()];
        env.reset(&mut obs)?;
        let mut ctl = self.factory.make();
        let guidance = *env.guidance();
        {
            let ctx = EpisodeContext {
                trial,
                seed: self.controller_seed(trial),
                object: Some(self.bank.object(object)),
                env_config: &self.env_config,
                guidance: &guidance,
                point_cloud: self.point_cloud,
                state: Some(StateView::new(&env)),
            };
            ctl.reset(&ctx)?;
        }
        observe(TrialEvent::Reset, &mut env);
        let max_steps = (self.env_config.episode.time_limit_s / self.env_config.control.policy_dt())
            .ceil() as u32
            + 2;
        let mut nan_action = false;
        for step in 0..max_steps {
            let a = ctl.act(&obs, Some(&StateView::new(&env)))?;
            nan_action |= a.iter().any(|v| !v.is_finite());
            let result = env.step(&a, &mut obs);
            observe(
                TrialEvent::Step {
                    step,
                    result: &result,
                },
                &mut env,
            );
            if result.end.is_some() {
                let s = env.last_summary().expect("an ended episode has a summary");
                return Ok(TrialRecord {
                    trial,
                    object,
                    k,
                    success: s.success,
                    reason: s.reason.as_str().to_string(),
                    detail: s.detail.clone(),
                    length: s.length,
                    hod_cm: s.hod_cm,
                    nan_action,
                });
            }
        }
        Err(fastgrasp_core::Error::Other(format!(
            "trial {trial}: episode did not end within {max_steps} steps"
        )))
    }
}
