//! `fastgrasp ppo ...`: train PPO on a known-answer task, evaluate a checkpoint, list tasks.
//!
//! `ppo train --task pendulum` uses the task's shipped preset (`configs/ppo/<task>.toml`,
//! embedded in the binary) unless `--config` names another file; `--seed` overrides the
//! config's seed. The last stdout line (with `--json`) carries `final_mean_return`,
//! `solved_return`, `solved`, `env_steps`, `episodes`, `diverged_episodes`, `steps_per_s` and the
//! timing split.

use super::Output;
use anyhow::Context;
use fastgrasp_rl::{Policy, Runner, TrainConfig, evaluate};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub command: PpoCommand,
}

#[derive(clap::Subcommand, Debug)]
pub enum PpoCommand {
    /// Train PPO on a registered task (see `ppo tasks`).
    Train {
        /// Task name: pendulum | cartpole-swingup.
        #[arg(long)]
        task: String,
        /// TOML config; default: the task's shipped preset.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Seed (overrides the config's `runner.seed`).
        #[arg(long)]
        seed: Option<u64>,
        /// Output directory (metrics.csv, reward_curve.png, checkpoints/).
        #[arg(long, default_value = "runs/ppo")]
        out: PathBuf,
        /// Iterations to run (default: the config's `runner.max_iterations`).
        #[arg(long)]
        iterations: Option<usize>,
        /// Resume from a checkpoint directory or a run directory (its latest checkpoint).
        #[arg(long)]
        resume: Option<PathBuf>,
        /// Episodes of the deterministic evaluation after training (0: skip).
        #[arg(long, default_value_t = 48)]
        eval_episodes: usize,
        /// Replace the run --out holds (its checkpoints and metrics.csv) instead of refusing.
        #[arg(long)]
        force: bool,
        /// Hide the progress bar.
        #[arg(long)]
        no_progress: bool,
        /// Worker threads for env stepping and the network's kernels (0 = all cores; the
        /// results do not depend on it, the speed does).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        #[arg(long)]
        json: bool,
    },
    /// Evaluate a checkpoint deterministically (mean action) on a task.
    Eval {
        #[arg(long)]
        task: String,
        /// Checkpoint directory or run directory.
        #[arg(long)]
        checkpoint: PathBuf,
        #[arg(long, default_value_t = 48)]
        episodes: usize,
        #[arg(long, default_value_t = 1000)]
        seed: u64,
        /// Worker threads (0 = all cores).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        #[arg(long)]
        json: bool,
    },
    /// List the registered tasks and their solved returns.
    Tasks {
        #[arg(long)]
        json: bool,
    },
}

/// Largest `--episodes` / `--eval-episodes` of the deterministic evaluation.
pub const MAX_EVAL_EPISODES: usize = 100_000;

/// Whether the checkpoint path `resume` lies inside the run folder `out` (resuming it).
fn same_run(resume: &std::path::Path, out: &std::path::Path) -> bool {
    match (resume.canonicalize(), out.canonicalize()) {
        (Ok(r), Ok(o)) => r.starts_with(&o),
        _ => false,
    }
}

/// The shipped preset of `task` (TOML text).
pub fn shipped_config(task: &str) -> Option<&'static str> {
    match task {
        "pendulum" => Some(include_str!("../../../../configs/ppo/pendulum.toml")),
        "cartpole-swingup" => Some(include_str!(
            "../../../../configs/ppo/cartpole-swingup.toml"
        )),
        _ => None,
    }
}

/// A rayon pool of `threads` workers (0: all cores) that every parallel part of a PPO
/// command (env stepping, flex's matmul kernels) runs in; errors name `--threads`.
fn thread_pool(threads: usize) -> anyhow::Result<rayon::ThreadPool> {
    let max = super::sim::MAX_THREADS;
    if threads > max {
        anyhow::bail!("--threads {threads}: must be in [0, {max}] (0: all cores)");
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("--threads: building the thread pool")
}

pub fn run(args: Args) -> anyhow::Result<Output> {
    let threads = match &args.command {
        PpoCommand::Train { threads, .. } | PpoCommand::Eval { threads, .. } => *threads,
        PpoCommand::Tasks { .. } => 1,
    };
    let pool = thread_pool(threads)?;
    pool.install(|| run_in_pool(args))
}

fn run_in_pool(args: Args) -> anyhow::Result<Output> {
    match args.command {
        PpoCommand::Train {
            task,
            config,
            seed,
            out,
            iterations,
            resume,
            eval_episodes,
            force,
            no_progress,
            threads: _,
            json,
        } => {
            let info = fastgrasp_tasks::task_info(&task)?;
            // The overwrite rule (README "Existing outputs"), as `fastgrasp train` has it: a
            // folder holding a run is continued with --resume from that run or replaced with
            // --force, never rewritten silently.
            let resumes_out = resume.as_ref().is_some_and(|r| same_run(r, &out));
            if !resumes_out {
                if force {
                    super::remove_outputs(&out, &["checkpoints", "metrics.csv"])?;
                } else if let Some(m) = ["checkpoints", "metrics.csv"]
                    .iter()
                    .find(|m| out.join(m).exists())
                {
                    anyhow::bail!(
                        "--out {} already holds a PPO run ({m}); continue it with --resume {}, pass --force to replace it, or choose another --out",
                        out.display(),
                        out.display()
                    );
                }
            }
            if eval_episodes > MAX_EVAL_EPISODES {
                anyhow::bail!(
                    "--eval-episodes {eval_episodes}: must be in [0, {MAX_EVAL_EPISODES}] (default 48)"
                );
            }
            let mut cfg = match &config {
                Some(p) => TrainConfig::load(p)?,
                None => TrainConfig::from_toml_str(
                    shipped_config(&task).context("task has no shipped preset; pass --config")?,
                )?,
            };
            if let Some(s) = seed {
                cfg.runner.seed = s;
            }
            cfg.runner.progress = !no_progress;
            let iters = iterations.unwrap_or(cfg.runner.max_iterations);
            let env = fastgrasp_tasks::make(&task, cfg.runner.num_envs)?;
            let mut runner = Runner::new(env, cfg.clone(), &out)?;
            runner.set_title(task.clone());
            let resumed = match &resume {
                Some(p) => Some(runner.resume_from(p)?),
                None => None,
            };
            std::fs::write(out.join("config.toml"), runner.config().to_toml_string())
                .with_context(|| format!("writing {}", out.join("config.toml").display()))?;
            let s = runner.train(iters)?;
            let eval = if eval_episodes > 0 {
                let mut env = fastgrasp_tasks::make_eval(&task, cfg.runner.num_envs)?;
                Some(evaluate(
                    &runner.policy(),
                    env.as_mut(),
                    1000 + runner.config().runner.seed,
                    eval_episodes,
                    100 * info.max_steps as usize,
                )?)
            } else {
                None
            };
            let solved = s.final_mean_return.is_some_and(|r| r >= info.solved_return);
            let last = s.last.as_ref();
            let value = serde_json::json!({
                "ok": true,
                "task": task,
                "seed": runner.config().runner.seed,
                "threads": rayon::current_num_threads(),
                "iterations": s.iterations,
                "env_steps": s.env_steps,
                "final_mean_return": s.final_mean_return,
                "final_mean_length": s.final_mean_length,
                "solved_return": info.solved_return,
                "solved": solved,
                "eval_mean_return": eval.as_ref().map(|e| e.mean_return),
                "eval_min_return": eval.as_ref().map(|e| e.min_return),
                "eval_episodes": eval.as_ref().map(|e| e.episodes),
                "eval_diverged": eval.as_ref().map(|e| e.diverged),
                "episodes": s.episodes,
                "diverged_episodes": s.diverged_episodes,
                "wall_s": s.wall_s,
                "steps_per_s": s.steps_per_s,
                "rollout_steps_per_s": s.rollout_steps_per_s,
                "update_steps_per_s": s.update_steps_per_s,
                "rollout_s": s.rollout_s,
                "env_s": s.env_s,
                "update_s": s.update_s,
                "approx_kl": last.map(|l| l.stats.approx_kl),
                "explained_variance": last.map(|l| l.stats.explained_variance),
                "learning_rate": last.map(|l| l.stats.learning_rate),
                "resumed_from": resumed.map(|p| p.display().to_string()),
                "resumed_inexactly": runner.resumed_inexactly,
                "algorithm_changed_on_resume": runner.algorithm_changed_on_resume,
                "checkpoint": s.last_checkpoint.map(|p| p.display().to_string()),
                "out": out.display().to_string(),
            });
            let human = format!(
                "{task}: {} iterations, {} env steps in {:.1} s ({:.0} steps/s); mean return {} (solved ≥ {}){}",
                s.iterations,
                s.env_steps,
                s.wall_s,
                s.steps_per_s,
                s.final_mean_return
                    .map(|r| format!("{r:.1}"))
                    .unwrap_or_else(|| "-".into()),
                info.solved_return,
                if solved { " — solved" } else { "" }
            ) + &diverged_warning(s.diverged_episodes, s.episodes);
            Ok(Output { json, human, value })
        }
        PpoCommand::Eval {
            task,
            checkpoint,
            episodes,
            seed,
            threads: _,
            json,
        } => {
            let info = fastgrasp_tasks::task_info(&task)?;
            if episodes == 0 || episodes > MAX_EVAL_EPISODES {
                anyhow::bail!(
                    "--episodes {episodes}: must be in [1, {MAX_EVAL_EPISODES}] (default 48)"
                );
            }
            let policy = Policy::load(&checkpoint)
                .with_context(|| format!("--checkpoint {}", checkpoint.display()))?;
            let mut env = fastgrasp_tasks::make_eval(&task, episodes.clamp(1, 48))?;
            anyhow::ensure!(
                policy.obs_dim() == env.obs_dim() && policy.act_dim() == env.act_dim(),
                "checkpoint does not fit task {task}"
            );
            let e = evaluate(
                &policy,
                env.as_mut(),
                seed,
                episodes,
                100 * info.max_steps as usize,
            )?;
            let value = serde_json::json!({
                "ok": true, "task": task, "episodes": e.episodes, "mean_return": e.mean_return,
                "min_return": e.min_return, "mean_length": e.mean_length, "diverged": e.diverged,
                "solved_return": info.solved_return, "solved": e.mean_return >= info.solved_return,
            });
            Ok(Output {
                json,
                human: format!(
                    "{task}: mean return {:.1} over {} episodes{}",
                    e.mean_return,
                    e.episodes,
                    if e.diverged > 0 {
                        format!(" ({} diverged)", e.diverged)
                    } else {
                        String::new()
                    }
                ),
                value,
            })
        }
        PpoCommand::Tasks { json } => {
            let list: Vec<_> = fastgrasp_tasks::tasks()
                .iter()
                .map(|t| serde_json::json!({"name": t.name, "solved_return": t.solved_return, "max_steps": t.max_steps, "obs_dim": t.obs_dim, "act_dim": t.act_dim, "reward_terms": t.reward_terms}))
                .collect();
            Ok(Output {
                json,
                human: String::new(),
                value: serde_json::json!({"ok": true, "tasks": list}),
            })
        }
    }
}

/// The human report's line for diverged training episodes (empty when none diverged).
pub fn diverged_warning(diverged: u64, episodes: u64) -> String {
    if diverged == 0 {
        return String::new();
    }
    format!(
        "\n  warning: {diverged} of {episodes} training episodes ended because the simulation \
         diverged (NaN or unstable state) and count in the returns above; check the action \
         scale, the gains and the model's timestep"
    )
}
