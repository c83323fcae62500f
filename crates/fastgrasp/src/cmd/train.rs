//! `fastgrasp train`: train the FastGrasp whole-body policy from a preset (paper §IV-D, §V-B).
//!
//! `--config` names a preset (default `configs/fastgrasp.toml`; ablations in `configs/train/`);
//! the run folder gets `preset.toml`, `metrics.csv` (per-term rewards, success rate, SPS),
//! `reward_curve.png`, `checkpoints/` and `summary.json`. `--resume` continues the run in
//! `--out` from its latest checkpoint (across sessions), with the run's own `preset.toml`
//! unless `--config` names another. The JSON last line carries `preset`,
//! `out`, `iterations`, `env_steps`, `steps_per_s`, `wall_s`, `final_mean_return`,
//! `final_success_rate`, `episodes`, `diverged_episodes`, `resumed_inexactly`, `guidance`,
//! `pipeline_errors`,
//! `last_checkpoint`.

use super::Output;
use fastgrasp_train::TrainPreset;
use fastgrasp_train::train::{TrainOptions, train};
use serde_json::json;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Training preset (TOML; `extends` chains allowed) [default: configs/fastgrasp.toml; with
    /// --resume, the run folder's preset.toml].
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Run folder (default: runs/<preset name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Iterations to run now (default: up to the preset's ppo.runner.max_iterations in total).
    #[arg(long)]
    pub iterations: Option<usize>,
    /// Continue the run in --out from its latest checkpoint.
    #[arg(long)]
    pub resume: bool,
    /// Seed (overrides ppo.runner.seed; not allowed with --resume).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Env worker threads (overrides run.threads).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print the resolved preset (TOML) and exit.
    #[arg(long)]
    pub print_preset: bool,
    /// Hide the progress bar.
    #[arg(long)]
    pub no_progress: bool,
    #[arg(long)]
    pub json: bool,
}

/// The main preset, used when `--config` is not given (and, with `--resume`, the run folder
/// has no `preset.toml`).
const MAIN_PRESET: &str = "configs/fastgrasp.toml";

/// The preset file to load: `--config` if given; with `--resume`, else the run folder's own
/// `preset.toml` (the folder is `--out`, or the main preset's default `runs/<name>`), so a
/// resumed run keeps the env and pipeline it was trained with; else the main preset.
fn preset_path(a: &Args) -> anyhow::Result<PathBuf> {
    if let Some(c) = &a.config {
        return Ok(c.clone());
    }
    let main = PathBuf::from(MAIN_PRESET);
    if a.resume {
        let out = match &a.out {
            Some(o) => o.clone(),
            None => {
                let name = TrainPreset::load(&main).map_err(anyhow::Error::msg)?.name;
                PathBuf::from("runs").join(name)
            }
        };
        let own = out.join("preset.toml");
        if own.is_file() {
            return Ok(own);
        }
    }
    Ok(main)
}

pub fn run(a: Args) -> anyhow::Result<Output> {
    let config = preset_path(&a)?;
    let mut preset = TrainPreset::load(&config).map_err(anyhow::Error::msg)?;
    if let Some(s) = a.seed {
        if a.resume {
            anyhow::bail!("--seed with --resume: a resumed run keeps its seed; drop --seed");
        }
        preset.ppo.runner.seed = s;
    }
    if let Some(t) = a.threads {
        preset.run.threads = t;
    }
    if a.no_progress {
        preset.ppo.runner.progress = false;
    }
    if a.print_preset {
        let text = preset.to_toml_string();
        return Ok(Output {
            json: a.json,
            human: text.clone(),
            value: json!({ "preset": preset.name, "toml": text }),
        });
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(&preset.name));
    eprintln!(
        "training `{}` ({}) into {} ...",
        preset.name,
        preset.description,
        out.display()
    );
    let o = train(
        &preset,
        &TrainOptions {
            out: out.clone(),
            iterations: a.iterations,
            resume: a.resume,
            progress: preset.ppo.runner.progress,
        },
    )?;
    let s = &o.summary;
    let pct = |x: Option<f64>| {
        x.map(|v| format!("{:.1} %", 100.0 * v))
            .unwrap_or_else(|| "-".into())
    };
    let human = format!(
        "{}: {} iterations, {} env steps ({:.0} steps/s over {:.0} s); mean return {}, success {}; guidance {}{}\n  run folder: {}",
        o.preset,
        s.iterations,
        s.env_steps,
        s.steps_per_s,
        s.wall_s,
        s.final_mean_return
            .map(|r| format!("{r:.1}"))
            .unwrap_or_else(|| "-".into()),
        pct(s.final_success_rate),
        o.guidance,
        match (&o.pipeline, &o.pipeline_last_error) {
            (Some(p), Some(e)) if p.errors > 0 =>
                format!("\n  warning: {} pipeline errors, last: {e}", p.errors),
            _ => String::new(),
        },
        out.display()
    ) + &super::ppo::diverged_warning(s.diverged_episodes, s.episodes)
        + if o.resumed_inexactly {
            "\n  note: resumed inexactly: the env saves no episode state, so the envs started fresh \
             episodes (model, optimiser, normalisers, RNG and curriculum level were restored); \
             the run differs from an uninterrupted one from the first resumed iteration on"
        } else {
            ""
        }
        + &if o.algorithm_changed_on_resume.is_empty() {
            String::new()
        } else {
            format!(
                "\n  note: resumed with the preset's ppo.algorithm values for {} (they differ from the checkpoint's)",
                o.algorithm_changed_on_resume.join(", ")
            )
        };
    Ok(Output {
        json: a.json,
        human,
        value: json!({
            "preset": o.preset,
            "out": out,
            "objects": o.objects,
            "guidance": o.guidance,
            "resumed_from": o.resumed_from,
            "resumed_inexactly": o.resumed_inexactly,
            "algorithm_changed_on_resume": o.algorithm_changed_on_resume,
            "iterations": s.iterations,
            "env_steps": s.env_steps,
            "steps_per_s": s.steps_per_s,
            "rollout_steps_per_s": s.rollout_steps_per_s,
            "wall_s": s.wall_s,
            "final_mean_return": s.final_mean_return,
            "final_mean_length": s.final_mean_length,
            "final_success_rate": s.final_success_rate,
            "episodes": s.episodes,
            "diverged_episodes": s.diverged_episodes,
            "pipeline": o.pipeline,
            "pipeline_errors": o.pipeline.map(|p| p.errors).unwrap_or(0),
            "last_checkpoint": s.last_checkpoint,
            "warm_start": o.warm_start,
        }),
    })
}
