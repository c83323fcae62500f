//! Demonstrations for the behaviour-cloning warm start (docs/decisions.md "warm start"): the
//! Burgess et al. scripted controller (the Table I baseline, privileged state) drives training
//! episodes at chosen curriculum difficulties; the policy observations it saw, the actions it
//! sent and the rewards the env paid become a [`Demonstrations`] set that
//! `fastgrasp_rl::Runner::behaviour_clone` fits before PPO starts. Optional DAgger rounds
//! (Ross et al. 2011; docs/decisions.md "DAgger warm start") then let the cloned policy drive,
//! label every state it visits with the demonstrator's action, and refit on the aggregate.

use std::sync::Arc;

use fastgrasp_env::{
    ARM_ACTIONS, BASE_ACTIONS, FastGraspEnv, GuidanceProvider, HAND_ACTIONS, ModelBank,
    ObjectSchedule,
};
use fastgrasp_eval::burgess::{BurgessFactory, BurgessParams};
use fastgrasp_eval::reach_follower::{ReachFollowerFactory, ReachFollowerParams};
use fastgrasp_eval::{CloudKind, ControllerFactory, EpisodeContext, StateView};
use fastgrasp_rl::{BcConfig, Demonstrations, Policy};
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Result, TrainError};

/// The `[warm_start]` table of a training preset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WarmStartConfig {
    /// Clone the demonstrations before the first PPO iteration (never on `--resume`).
    pub enabled: bool,
    /// The demonstrating controller: `"burgess"` (the Table I baseline, which tracks the
    /// object as a point), `"burgess-guided"` (the same QP following the episode's guidance
    /// g: its palm pose, then its joints; `BurgessParams::follow_guidance`) or
    /// `"reach-follower"` (follows g's whole-body reach solution in joint space,
    /// `fastgrasp_eval::reach_follower`; drives past when g is not reachable).
    pub controller: String,
    /// Demonstration episodes (objects in turn from the training set).
    pub episodes: usize,
    /// Curriculum difficulties the episodes cycle through (0 = easiest level, 1 = paper).
    pub difficulties: Vec<f64>,
    /// Which demonstration episodes the fit sees.
    pub keep: DemoFilter,
    /// Seed of the demonstration episodes (object poses, randomisation).
    pub seed: u64,
    /// The supervised fit.
    pub bc: BcConfig,
    /// The demonstrator's gains and limits (`[warm_start.burgess]`, every key optional;
    /// `follow_guidance` is set by `controller`). The Table I baseline's own parameters are
    /// not touched by these.
    pub burgess: BurgessParams,
    /// The reach follower's gains and triggers (`[warm_start.reach_follower]`, every key
    /// optional; used when `controller = "reach-follower"`).
    pub reach_follower: ReachFollowerParams,
    /// DAgger rounds after the first fit (`rounds = 0`: plain behaviour cloning).
    pub dagger: DaggerConfig,
}

/// DAgger (Ross, Gordon & Bagnell 2011) after the behaviour-cloning fit
/// (`[warm_start.dagger]`): each round runs `episodes` episodes in which the current cloned
/// policy drives (the demonstrator's action is executed instead with probability β per
/// step), labels every visited observation with the demonstrator's action in that state,
/// adds them to the aggregate and refits on all of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DaggerConfig {
    /// Rounds (0 = off).
    pub rounds: usize,
    /// Policy-driven episodes per round.
    pub episodes: usize,
    /// β of the first round: per-step probability of executing the demonstrator's action
    /// (DAgger's mixture); it halves every later round.
    pub beta: f64,
    /// Passes over the aggregate in each round's refit (the first fit uses `bc.epochs`).
    pub epochs: usize,
}

impl Default for DaggerConfig {
    fn default() -> Self {
        DaggerConfig {
            rounds: 0,
            episodes: 480,
            beta: 0.5,
            epochs: 10,
        }
    }
}

impl DaggerConfig {
    /// β of round `r` (1-based): `beta · 0.5^(r−1)`.
    pub fn beta_of_round(&self, r: usize) -> f64 {
        self.beta * 0.5f64.powi(r.saturating_sub(1) as i32)
    }

    /// Errors name the key.
    pub fn validate(&self) -> Result<()> {
        if self.rounds > 0 && self.episodes == 0 {
            return Err(TrainError::config(
                "warm_start.dagger.episodes",
                "must be ≥ 1 when rounds > 0",
            ));
        }
        if !(self.beta.is_finite() && (0.0..=1.0).contains(&self.beta)) {
            return Err(TrainError::value(
                "warm_start.dagger.beta",
                self.beta,
                "must be in [0, 1]",
            ));
        }
        if self.rounds > 0 && self.epochs == 0 {
            return Err(TrainError::config(
                "warm_start.dagger.epochs",
                "must be ≥ 1 when rounds > 0",
            ));
        }
        Ok(())
    }
}

impl Default for WarmStartConfig {
    fn default() -> Self {
        WarmStartConfig {
            enabled: false,
            controller: "burgess".into(),
            episodes: 480,
            difficulties: vec![0.0, 0.25, 0.5, 0.75, 1.0],
            keep: DemoFilter::NoCollision,
            seed: 0,
            bc: BcConfig::default(),
            burgess: BurgessParams::default(),
            reach_follower: ReachFollowerParams::default(),
            dagger: DaggerConfig::default(),
        }
    }
}

impl WarmStartConfig {
    /// The demonstrator's factory; the error names the key and the accepted values.
    pub fn factory(&self) -> Result<Box<dyn ControllerFactory>> {
        let follow_guidance = match self.controller.as_str() {
            "burgess" => false,
            "burgess-guided" => true,
            "reach-follower" => {
                return Ok(Box::new(ReachFollowerFactory {
                    params: self.reach_follower.clone(),
                }));
            }
            other => {
                return Err(TrainError::value(
                    "warm_start.controller",
                    format!("\"{other}\""),
                    "use \"burgess\", \"burgess-guided\" or \"reach-follower\"",
                ));
            }
        };
        Ok(Box::new(BurgessFactory {
            params: BurgessParams {
                follow_guidance,
                ..self.burgess.clone()
            },
        }))
    }

    /// Errors name the key.
    pub fn validate(&self) -> Result<()> {
        self.factory()?;
        // The demonstrators' errors name their key from `burgess.` / `reach_follower.` on.
        let demonstrator = |e: fastgrasp_core::Error| match e {
            fastgrasp_core::Error::Config { key, msg } => {
                TrainError::Demonstrator(format!("{key}: {msg}"))
            }
            other => TrainError::Demonstrator(other.to_string()),
        };
        self.burgess.validate().map_err(demonstrator)?;
        self.reach_follower.validate().map_err(demonstrator)?;
        if self.enabled && self.episodes == 0 {
            return Err(TrainError::config(
                "warm_start.episodes",
                "must be ≥ 1 when warm_start.enabled",
            ));
        }
        if self.difficulties.is_empty()
            || self
                .difficulties
                .iter()
                .any(|d| !(d.is_finite() && (0.0..=1.0).contains(d)))
        {
            return Err(TrainError::config(
                "warm_start.difficulties",
                "must hold one or more values in [0, 1]",
            ));
        }
        self.dagger.validate()?;
        self.bc.validate().map_err(TrainError::BcConfig)
    }
}

/// Which demonstration episodes are cloned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DemoFilter {
    /// Only episodes that end in success (few: the controller succeeds in ≈ 2 % of training
    /// episodes, docs/decisions.md "warm start").
    Success,
    /// Every episode except those ending in an unintended collision (approach, grasp
    /// attempts, drops and successes; the collisions are behaviour PPO would have to unlearn).
    NoCollision,
    /// Every episode.
    All,
}

impl DemoFilter {
    /// Whether an episode that ended with `reason` is kept.
    pub fn keeps(self, reason: &str) -> bool {
        match self {
            DemoFilter::Success => reason == "success",
            DemoFilter::NoCollision => reason != "collision" && reason != "diverged",
            DemoFilter::All => reason != "diverged",
        }
    }
}

/// Per-difficulty outcome of the demonstration episodes.
#[derive(Debug, Clone, Serialize)]
pub struct DemoLevel {
    pub difficulty: f64,
    pub episodes: usize,
    pub successes: usize,
}

/// What the demonstrations held.
#[derive(Debug, Clone, Serialize)]
pub struct DemoStats {
    pub episodes: usize,
    pub successes: usize,
    /// Episodes kept by the filter.
    pub kept_episodes: usize,
    pub transitions: usize,
    pub per_difficulty: Vec<DemoLevel>,
    /// End reasons over all episodes (reason → count).
    pub end_reasons: std::collections::BTreeMap<String, usize>,
    /// What the reward table paid the episodes of each end reason (reason → mean return and
    /// mean weighted term sums): whether grasping earns more than driving past or hovering
    /// is read here (issue 24, "what the reward table makes best").
    pub returns_by_reason: std::collections::BTreeMap<String, ReasonReturn>,
    pub wall_s: f64,
}

/// Mean undiscounted return of the episodes that ended for one reason, and its split by term.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ReasonReturn {
    pub episodes: usize,
    /// Mean Σ r over the episode (the env's weighted reward, undiscounted).
    pub mean_return: f64,
    /// Mean weighted sum of each term over the episode (`fastgrasp_env::rewards::term_names`).
    pub mean_terms: std::collections::BTreeMap<String, f64>,
    /// Mean episode length (policy steps).
    pub mean_steps: f64,
}

struct Episode {
    difficulty: usize,
    success: bool,
    reason: String,
    obs: Vec<f32>,
    /// The demonstrator's action in each visited state (the fit's targets).
    labels: Vec<f32>,
    rewards: Vec<f32>,
    /// Weighted term sums over the episode (paper order (i)–(x)).
    term_sums: [f64; 10],
}

/// Who executes the actions of an episode: the demonstrator, or a cloned policy with the
/// demonstrator's action executed instead with probability `beta` per step.
#[derive(Clone, Copy)]
enum Driver<'a> {
    Demonstrator,
    Policy { policy: &'a Policy, beta: f64 },
}

/// Run `count` episodes on `threads` workers. Round `round` (0 = the demonstrations) shifts
/// the objects, the env indices and the noise so rounds see fresh episodes.
#[allow(clippy::too_many_arguments)]
fn run_episodes(
    env: &fastgrasp_env::EnvConfig,
    bank: Arc<ModelBank>,
    provider: Arc<dyn GuidanceProvider>,
    cfg: &WarmStartConfig,
    driver: Driver<'_>,
    round: usize,
    count: usize,
    threads: usize,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<Episode>> {
    let env_cfg = Arc::new(env.clone());
    let factory = cfg.factory()?;
    let n_obj = bank.len();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(TrainError::ThreadPool)?;
    let run = |j: usize| -> Result<Episode> {
        let level = j % cfg.difficulties.len();
        // Global episode number: rounds continue where the previous one stopped.
        let i = j + round * 1_000_003;
        let seed = cfg.seed.wrapping_add(round as u64);
        let mut e = FastGraspEnv::new(
            env_cfg.clone(),
            bank.clone(),
            provider.clone(),
            // Env indices past any training env's, so guidance seeds differ from training's.
            100_000 + i,
            seed,
            ObjectSchedule::Fixed((j + round * count) % n_obj),
        );
        e.set_difficulty(cfg.difficulties[level]);
        let mut obs = vec![0f32; e.obs_len()];
        e.reset(&mut obs).map_err(|source| TrainError::Sim {
            what: "demonstration episode reset",
            source,
        })?;
        let mut ctl = factory.make();
        let guidance = *e.guidance();
        ctl.reset(&EpisodeContext {
            trial: i as u64,
            seed: seed ^ i as u64,
            object: Some(bank.object((j + round * count) % n_obj)),
            env_config: &env_cfg,
            guidance: &guidance,
            point_cloud: CloudKind::Full,
            state: Some(StateView::new(&e)),
        })?;
        let mut mix =
            fastgrasp_core::seeded_rng(seed, fastgrasp_core::SeedStream::Policy, i as u64);
        let mut ep = Episode {
            difficulty: level,
            success: false,
            reason: String::new(),
            obs: Vec::new(),
            labels: Vec::new(),
            rewards: Vec::new(),
            term_sums: [0.0; 10],
        };
        let max_steps =
            (env_cfg.episode.time_limit_s / env_cfg.control.policy_dt()).ceil() as usize + 2;
        for _ in 0..max_steps {
            let label = ctl.act(&obs, Some(&StateView::new(&e)))?;
            let executed: Vec<f32> = match driver {
                Driver::Demonstrator => label.to_vec(),
                Driver::Policy { policy, beta } => {
                    if beta > 0.0 && mix.random::<f64>() < beta {
                        label.to_vec()
                    } else {
                        let a = policy.act(&obs).map_err(TrainError::PolicyAct)?;
                        ctl.executed(&a, &StateView::new(&e));
                        a
                    }
                }
            };
            ep.obs.extend_from_slice(&obs);
            ep.labels.extend_from_slice(&label);
            let r = e.step(&executed, &mut obs);
            ep.rewards.push(r.reward as f32);
            for (s, t) in ep.term_sums.iter_mut().zip(r.terms) {
                *s += t;
            }
            if r.end.is_some() {
                let s = e.last_summary().expect("an ended episode has a summary");
                ep.success = s.success;
                ep.reason = s.reason.as_str().to_string();
                break;
            }
        }
        tick();
        Ok(ep)
    };
    pool.install(|| {
        (0..count)
            .into_par_iter()
            .map(run)
            .collect::<Result<Vec<_>>>()
    })
}

/// Count outcomes and push the episodes `keep` accepts into `demos`.
fn aggregate(
    episodes: &[Episode],
    difficulties: &[f64],
    keep: DemoFilter,
    gamma: f64,
    demos: &mut Demonstrations,
    wall_s: f64,
) -> DemoStats {
    let mut per: Vec<DemoLevel> = difficulties
        .iter()
        .map(|&d| DemoLevel {
            difficulty: d,
            episodes: 0,
            successes: 0,
        })
        .collect();
    let mut reasons = std::collections::BTreeMap::new();
    let (mut successes, mut kept) = (0, 0);
    let names = fastgrasp_env::rewards::term_names();
    let mut returns: std::collections::BTreeMap<String, ReasonReturn> = Default::default();
    for ep in episodes {
        per[ep.difficulty].episodes += 1;
        *reasons.entry(ep.reason.clone()).or_insert(0) += 1;
        let r = returns.entry(ep.reason.clone()).or_default();
        r.episodes += 1;
        r.mean_return += ep.rewards.iter().map(|&x| x as f64).sum::<f64>();
        r.mean_steps += ep.rewards.len() as f64;
        for (name, t) in names.iter().zip(ep.term_sums) {
            *r.mean_terms.entry(name.clone()).or_insert(0.0) += t;
        }
        if ep.success {
            per[ep.difficulty].successes += 1;
            successes += 1;
        }
        if keep.keeps(&ep.reason) {
            kept += 1;
            demos.push_episode(&ep.obs, &ep.labels, &ep.rewards, gamma);
        }
    }
    for r in returns.values_mut() {
        let n = r.episodes as f64;
        r.mean_return /= n;
        r.mean_steps /= n;
        r.mean_terms.values_mut().for_each(|t| *t /= n);
    }
    DemoStats {
        returns_by_reason: returns,
        episodes: episodes.len(),
        successes,
        kept_episodes: kept,
        transitions: demos.len(),
        per_difficulty: per,
        end_reasons: reasons,
        wall_s,
    }
}

/// Run `cfg.episodes` Burgess episodes on `bank`'s objects with `env` settings (on `threads`
/// workers; `tick` is called after each) and gather their transitions, discounted by `gamma`.
pub fn collect_demonstrations(
    env: &fastgrasp_env::EnvConfig,
    bank: Arc<ModelBank>,
    provider: Arc<dyn GuidanceProvider>,
    cfg: &WarmStartConfig,
    gamma: f64,
    threads: usize,
    tick: &(dyn Fn() + Sync),
) -> Result<(Demonstrations, DemoStats)> {
    cfg.validate()?;
    let t0 = std::time::Instant::now();
    let episodes = run_episodes(
        env,
        bank,
        provider,
        cfg,
        Driver::Demonstrator,
        0,
        cfg.episodes,
        threads,
        tick,
    )?;
    let mut demos = Demonstrations::new(env.observation.obs_dim(), fastgrasp_env::ACT_DIM);
    let stats = aggregate(
        &episodes,
        &cfg.difficulties,
        cfg.keep,
        gamma,
        &mut demos,
        t0.elapsed().as_secs_f64(),
    );
    Ok((demos, stats))
}

/// One DAgger round (`round` ≥ 1): `cfg.dagger.episodes` episodes driven by `policy` with
/// the round's β, every visited state labelled by the demonstrator and appended to `demos`
/// (all episodes but diverged ones: the labels, not the outcomes, are what is learned).
/// The returned stats count the policy-driven episodes' outcomes; `transitions` is the
/// aggregate's new size.
#[allow(clippy::too_many_arguments)]
pub fn dagger_round(
    env: &fastgrasp_env::EnvConfig,
    bank: Arc<ModelBank>,
    provider: Arc<dyn GuidanceProvider>,
    cfg: &WarmStartConfig,
    policy: &Policy,
    round: usize,
    gamma: f64,
    demos: &mut Demonstrations,
    threads: usize,
    tick: &(dyn Fn() + Sync),
) -> Result<DemoStats> {
    cfg.validate()?;
    let t0 = std::time::Instant::now();
    let beta = cfg.dagger.beta_of_round(round);
    let episodes = run_episodes(
        env,
        bank,
        provider,
        cfg,
        Driver::Policy { policy, beta },
        round,
        cfg.dagger.episodes,
        threads,
        tick,
    )?;
    Ok(aggregate(
        &episodes,
        &cfg.difficulties,
        DemoFilter::All,
        gamma,
        demos,
        t0.elapsed().as_secs_f64(),
    ))
}

/// Mean squared error (action units²) between `policy`'s mean action and the labels of
/// `demos`, per action block: base (v_f, v_y), arm (5 joints), hand (16), on at most
/// `max_samples` evenly spaced transitions (all when 0). How far a clone is from its
/// demonstrator, by block (`examples/clone_fit`, `examples/plan_observation`).
pub fn imitation_block_mse(
    policy: &Policy,
    demos: &Demonstrations,
    max_samples: usize,
) -> Result<[f64; 3]> {
    if demos.is_empty() {
        return Err(TrainError::input("imitation_block_mse", "no transitions"));
    }
    let (d, a) = (demos.obs_dim, demos.act_dim);
    let stride = if max_samples == 0 {
        1
    } else {
        demos.len().div_ceil(max_samples).max(1)
    };
    let (mut s, mut n) = ([0.0f64; 3], 0usize);
    for i in (0..demos.len()).step_by(stride) {
        n += 1;
        let act = policy
            .act(&demos.obs[i * d..(i + 1) * d])
            .map_err(TrainError::PolicyAct)?;
        for (j, (x, y)) in act
            .iter()
            .zip(&demos.actions[i * a..(i + 1) * a])
            .enumerate()
        {
            let k = if BASE_ACTIONS.contains(&j) {
                0
            } else if ARM_ACTIONS.contains(&j) {
                1
            } else {
                2
            };
            s[k] += ((x - y) as f64).powi(2);
        }
    }
    let n = n as f64;
    let width = |r: std::ops::Range<usize>| r.len() as f64 * n;
    Ok([
        s[0] / width(BASE_ACTIONS),
        s[1] / width(ARM_ACTIONS),
        s[2] / ((a - HAND_ACTIONS.start) as f64 * n),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_demonstrator_is_named_in_config() {
        let mut c = WarmStartConfig::default();
        let follows =
            |c: &WarmStartConfig| c.factory().unwrap().params()["follow_guidance"].clone();
        assert_eq!(
            follows(&c),
            serde_json::json!(false),
            "burgess = the baseline"
        );
        c.controller = "burgess-guided".into();
        assert_eq!(follows(&c), serde_json::json!(true));
        c.controller = "reach-follower".into();
        assert_eq!(c.factory().unwrap().name(), "reach-follower");
        c.controller = "ppo".into();
        let e = c.validate().unwrap_err().to_string();
        assert!(
            e.contains("warm_start.controller") && e.contains("reach-follower"),
            "{e}"
        );
    }

    #[test]
    fn returns_are_averaged_per_end_reason() {
        let ep = |reason: &str, rewards: Vec<f32>, stable: f64| {
            let mut term_sums = [0.0; 10];
            term_sums[7] = stable;
            Episode {
                difficulty: 0,
                success: reason == "success",
                reason: reason.into(),
                obs: vec![0.0; FastGraspEnv::obs_dim() * rewards.len()],
                labels: vec![0.0; fastgrasp_env::ACT_DIM * rewards.len()],
                rewards,
                term_sums,
            }
        };
        let eps = [
            ep("success", vec![1.0, 2.0, 3.0], 4.0),
            ep("success", vec![1.0], 2.0),
            ep("time_limit", vec![0.5; 4], 0.0),
        ];
        let mut demos = Demonstrations::new(FastGraspEnv::obs_dim(), fastgrasp_env::ACT_DIM);
        let s = aggregate(&eps, &[1.0], DemoFilter::All, 0.99, &mut demos, 0.0);
        let ok = &s.returns_by_reason["success"];
        assert_eq!(ok.episodes, 2);
        assert!((ok.mean_return - 3.5).abs() < 1e-9, "(6 + 1) / 2 = 3.5");
        assert!((ok.mean_steps - 2.0).abs() < 1e-9);
        assert!((ok.mean_terms["stable"] - 3.0).abs() < 1e-9, "(4 + 2) / 2");
        let past = &s.returns_by_reason["time_limit"];
        assert!((past.mean_return - 2.0).abs() < 1e-9 && past.episodes == 1);
        assert_eq!(s.successes, 2);
        assert_eq!(demos.len(), 8, "every transition kept");
    }
}
