//! One training run of a preset (paper §IV-D, §V-B): the training objects → compiled scenes →
//! the grasp pipeline (guidance per episode) → N parallel envs → PPO with checkpoints, per-term
//! reward logs and the reward-curve PNG (Fig. 3 analogue). A run folder holds everything:
//! `preset.toml` (the resolved preset), `metrics.csv`, `reward_curve.png`, `checkpoints/`,
//! `summary.json`. Runs resume across sessions from their latest checkpoint.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use fastgrasp_core::{ObjectModel, Split};
use fastgrasp_env::{GuidanceProvider, HeuristicGuidance, ModelBank, VecFastGrasp};
use fastgrasp_pipeline::{CandidateSampler, GraspPipeline, PipelineStats};
use fastgrasp_rl::{Runner, TrainSummary};

use crate::error::{Result, TrainError};
use crate::preset::{GuidanceSource, ObjectsConfig, TrainPreset};

/// The policy's residual pass-throughs for `[pipeline] residual_actions`, from the env's
/// action decoding.
fn residual_terms(
    preset: &TrainPreset,
    bank: &ModelBank,
) -> anyhow::Result<Vec<fastgrasp_rl::ResidualTerm>> {
    if preset.pipeline.residual_actions == fastgrasp_env::ResidualActions::None {
        return Ok(Vec::new());
    }
    let scene = bank.scene(0)?;
    Ok(fastgrasp_env::residual_maps(
        preset.pipeline.residual_actions,
        &preset.env.robot,
        &preset.env.observation,
        &scene.layout,
    )
    .into_iter()
    .map(|m| fastgrasp_rl::ResidualTerm {
        obs: m.obs,
        action: m.action,
        gain: m.gain,
        bias: m.bias,
    })
    .collect())
}

/// The training objects of `cfg`: `train` (the default library's training split),
/// `primitives`, or a set folder (its train split; every object when it has no split).
pub fn training_objects(cfg: &ObjectsConfig) -> Result<Vec<ObjectModel>> {
    let mut objs = match cfg.source.as_str() {
        "train" | "primitives" => {
            fastgrasp_eval::objects::load_objects(&cfg.source, cfg.library_seed).map_err(
                |source| TrainError::ObjectLibrary {
                    name: cfg.source.clone(),
                    source,
                },
            )?
        }
        dir => {
            let p = Path::new(dir);
            if !p.is_dir() {
                return Err(TrainError::value(
                    "objects.source",
                    format!("`{dir}`"),
                    "neither `train`, `primitives` nor a set folder (write one with `fastgrasp objects generate --out DIR`)",
                ));
            }
            let all = fastgrasp_objects::load_set(p).map_err(|source| TrainError::ObjectSet {
                dir: dir.to_string(),
                source,
            })?;
            let train: Vec<ObjectModel> = all
                .iter()
                .filter(|o| o.split == Split::Train)
                .cloned()
                .collect();
            if train.is_empty() { all } else { train }
        }
    };
    if cfg.limit > 0 {
        objs.truncate(cfg.limit);
    }
    if objs.is_empty() {
        return Err(TrainError::value(
            "objects.source",
            format!("`{}`", cfg.source),
            "gave no objects",
        ));
    }
    Ok(objs)
}

/// The candidate sampler of a preset's guidance source.
pub fn candidate_sampler(preset: &TrainPreset) -> Result<Arc<dyn CandidateSampler>> {
    match preset.pipeline.guidance {
        GuidanceSource::Cvae => {
            fastgrasp_pipeline::cvae_sampler::load(&preset.pipeline.cvae).map_err(TrainError::from)
        }
        other => {
            let name = format!("{other:?}").to_lowercase();
            Err(TrainError::value(
                "pipeline.guidance",
                format!("\"{name}\""),
                "has no candidate sampler (only \"cvae\" has)",
            ))
        }
    }
}

/// A run's guidance provider and, when it is the grasp pipeline, the pipeline itself.
pub type Provider = (Arc<dyn GuidanceProvider>, Option<Arc<GraspPipeline>>);

/// The guidance provider of a preset (`slots` selectors: one per worker thread), and the
/// pipeline itself when there is one (its counters go into the run summary).
pub fn guidance_provider(preset: &TrainPreset, slots: usize) -> Result<Provider> {
    match preset.pipeline.guidance {
        GuidanceSource::Heuristic | GuidanceSource::None => Ok((Arc::new(HeuristicGuidance), None)),
        GuidanceSource::Cvae => {
            let sampler = candidate_sampler(preset)?;
            let p = Arc::new(
                GraspPipeline::new(preset.pipeline.select.clone(), sampler, slots)?
                    .with_reach(&preset.env)?,
            );
            Ok((p.clone(), Some(p)))
        }
    }
}

/// Options of one training call.
#[derive(Debug, Clone, Default)]
pub struct TrainOptions {
    /// Run folder.
    pub out: PathBuf,
    /// Iterations to run now (default: up to the preset's `ppo.runner.max_iterations` in total).
    pub iterations: Option<usize>,
    /// Continue the run in `out` from its latest checkpoint.
    pub resume: bool,
    /// Show a progress bar while the warm start's demonstrations run.
    pub progress: bool,
}

/// What a training call did.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TrainOutcome {
    pub preset: String,
    pub out: PathBuf,
    pub objects: usize,
    pub guidance: String,
    pub resumed_from: Option<PathBuf>,
    /// The resume could not restore the env's episodes (the FastGrasp env saves no episode
    /// state): model, optimiser, normalisers, RNG and curriculum level are restored, and the
    /// envs start fresh episodes, so the run differs from an uninterrupted one from the first
    /// resumed iteration on.
    pub resumed_inexactly: bool,
    /// `[ppo.algorithm]` keys the preset changed against the resumed checkpoint (the
    /// preset's values are used; `fastgrasp_rl::Runner::algorithm_changed_on_resume`).
    pub algorithm_changed_on_resume: Vec<String>,
    pub summary: TrainSummary,
    pub pipeline: Option<PipelineStats>,
    pub pipeline_last_error: Option<String>,
    /// The behaviour-cloning warm start of this call (fresh runs with `warm_start.enabled`).
    pub warm_start: Option<WarmStartOutcome>,
}

/// Demonstrations and fit of a warm start (also written to `warm_start.json` in the run).
#[derive(Debug, Clone, serde::Serialize)]
pub struct WarmStartOutcome {
    pub demonstrations: crate::warm_start::DemoStats,
    pub fit: fastgrasp_rl::BcStats,
    /// DAgger rounds after the fit (empty when `warm_start.dagger.rounds = 0`).
    pub dagger: Vec<DaggerRoundOutcome>,
}

/// One DAgger round: the policy-driven episodes' outcomes (the cloned policy's own success
/// rate at the warm start's difficulties, with β of the steps executed by the
/// demonstrator), the aggregate's size and the refit.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DaggerRoundOutcome {
    pub round: usize,
    pub beta: f64,
    pub episodes: crate::warm_start::DemoStats,
    pub fit: fastgrasp_rl::BcStats,
}

/// Whether `out` already holds checkpoints of a run.
pub fn has_checkpoints(out: &Path) -> bool {
    std::fs::read_dir(out.join("checkpoints"))
        .map(|mut d| d.next().is_some())
        .unwrap_or(false)
}

/// Train `preset` into `opts.out`. Refuses to start over an existing run unless
/// `opts.resume` (nothing finished is ever overwritten).
pub fn train(preset: &TrainPreset, opts: &TrainOptions) -> anyhow::Result<TrainOutcome> {
    preset.validate().map_err(anyhow::Error::msg)?;
    let exists = has_checkpoints(&opts.out);
    if exists && !opts.resume {
        anyhow::bail!(
            "{} already holds a training run; pass --resume to continue it or choose another --out",
            opts.out.display()
        );
    }
    if opts.resume && !exists {
        anyhow::bail!(
            "--resume: {} has no checkpoints to continue from (drop --resume to start a run)",
            opts.out.display()
        );
    }
    std::fs::create_dir_all(&opts.out)?;
    let objects = training_objects(&preset.objects).map_err(anyhow::Error::msg)?;
    let n_objects = objects.len();
    let threads = preset.run.threads;
    let bank = Arc::new(ModelBank::for_robot(
        objects,
        Default::default(),
        &preset.env.robot,
    )?);
    let (provider, pipeline) =
        guidance_provider(preset, threads.max(1)).map_err(anyhow::Error::msg)?;
    let guidance = provider.name().to_string();
    let (bank_for_demos, provider_for_demos) = (bank.clone(), provider.clone());
    // `env.observation.demonstrator` names a scripted demonstrator run inside the env.
    fastgrasp_eval::priors::register();
    let env = VecFastGrasp::new(
        preset.env.clone(),
        bank,
        provider,
        preset.ppo.runner.num_envs,
        threads,
        preset.ppo.runner.seed,
    )?;
    let mut ppo = preset.ppo.clone();
    ppo.policy.residual = residual_terms(preset, &bank_for_demos)?;
    let mut runner = Runner::new(Box::new(env), ppo, &opts.out)?;
    runner.set_title(format!("{} — {}", preset.name, preset.description));
    let resumed_from = if opts.resume {
        Some(runner.resume_from(&opts.out)?)
    } else {
        None
    };
    if opts.resume && runner.config().algorithm.bc_coef > 0.0 {
        // BC-regularised PPO resumes toward the anchor its warm start wrote.
        let anchor = fastgrasp_rl::load_anchor(&opts.out.join(fastgrasp_rl::ANCHOR_FILE))?;
        runner.set_bc_anchor(anchor)?;
    }
    let warm_start = if preset.warm_start.enabled && !opts.resume {
        Some(warm_start(
            preset,
            &mut runner,
            bank_for_demos,
            provider_for_demos,
            opts,
        )?)
    } else {
        None
    };
    fastgrasp_core::write_atomic(
        &opts.out.join("preset.toml"),
        preset.to_toml_string().as_bytes(),
    )?;
    let done = runner.iteration();
    let iters = opts
        .iterations
        .unwrap_or_else(|| preset.ppo.runner.max_iterations.saturating_sub(done));
    let summary = runner.train(iters)?;
    let outcome = TrainOutcome {
        preset: preset.name.clone(),
        out: opts.out.clone(),
        objects: n_objects,
        guidance,
        resumed_inexactly: resumed_from.is_some() && runner.resumed_inexactly,
        algorithm_changed_on_resume: runner.algorithm_changed_on_resume.clone(),
        resumed_from,
        summary,
        pipeline: pipeline.as_ref().map(|p| p.stats()),
        pipeline_last_error: pipeline.as_ref().and_then(|p| p.last_error()),
        warm_start,
    };
    fastgrasp_core::write_atomic(
        &opts.out.join("summary.json"),
        serde_json::to_string_pretty(&outcome)?.as_bytes(),
    )?;
    Ok(outcome)
}

/// Collect the warm start's demonstrations, clone them into `runner` and write
/// `warm_start.json` into the run folder.
fn warm_start(
    preset: &TrainPreset,
    runner: &mut Runner,
    bank: Arc<ModelBank>,
    provider: Arc<dyn fastgrasp_env::GuidanceProvider>,
    opts: &TrainOptions,
) -> anyhow::Result<WarmStartOutcome> {
    let ws = &preset.warm_start;
    let bar = if opts.progress {
        indicatif::ProgressBar::new((ws.episodes + ws.dagger.rounds * ws.dagger.episodes) as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "warm start: {bar:30} {pos}/{len} demonstration episodes {elapsed_precise} (eta {eta})",
        )
        .expect("static template"),
    );
    let (mut demos, stats) = crate::warm_start::collect_demonstrations(
        &preset.env,
        bank.clone(),
        provider.clone(),
        ws,
        preset.ppo.algorithm.gamma,
        preset.run.threads,
        &|| bar.inc(1),
    )
    .map_err(anyhow::Error::msg)?;
    if demos.is_empty() {
        anyhow::bail!(
            "warm start: the filter warm_start.keep kept none of the {} demonstration episodes \
             ({:?}); raise warm_start.episodes or choose keep = \"no_collision\" or \"all\"",
            stats.episodes,
            stats.end_reasons
        );
    }
    let fit = runner.behaviour_clone(&demos, &ws.bc)?;
    let mut dagger = Vec::new();
    for round in 1..=ws.dagger.rounds {
        let policy = runner.policy();
        let episodes = crate::warm_start::dagger_round(
            &preset.env,
            bank.clone(),
            provider.clone(),
            ws,
            &policy,
            round,
            preset.ppo.algorithm.gamma,
            &mut demos,
            preset.run.threads,
            &|| bar.inc(1),
        )
        .map_err(anyhow::Error::msg)?;
        let refit = fastgrasp_rl::BcConfig {
            epochs: ws.dagger.epochs,
            ..ws.bc.clone()
        };
        let fit = runner.behaviour_clone(&demos, &refit)?;
        bar.println(format!(
            "DAgger round {round}: policy succeeded in {} of {} episodes; {} transitions; action MSE {:.4}",
            episodes.successes, episodes.episodes, episodes.transitions, fit.action_mse_last
        ));
        dagger.push(DaggerRoundOutcome {
            round,
            beta: ws.dagger.beta_of_round(round),
            episodes,
            fit,
        });
    }
    bar.finish_and_clear();
    if preset.ppo.algorithm.bc_coef > 0.0 {
        // The aggregate is the BC regulariser's anchor (fastgrasp_rl::bc_anchor), kept with the
        // run so that a resumed run regularises toward the same data.
        fastgrasp_rl::save_anchor(&demos, &opts.out.join(fastgrasp_rl::ANCHOR_FILE))?;
        runner.set_bc_anchor(demos)?;
    }
    // The cloned policy is a checkpoint of its own (iteration 0): it can be evaluated, and a
    // run killed during PPO resumes without collecting the demonstrations again.
    runner.save_checkpoint()?;
    let outcome = WarmStartOutcome {
        demonstrations: stats,
        fit,
        dagger,
    };
    fastgrasp_core::write_atomic(
        &opts.out.join("warm_start.json"),
        serde_json::to_string_pretty(&outcome)?.as_bytes(),
    )?;
    Ok(outcome)
}
