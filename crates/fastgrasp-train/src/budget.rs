//! Training at a shared budget (issue 24 item 4: Tables I and II "each trained with the same
//! recipe and budget"): one preset trained (or resumed) to exactly `[train] iterations` of
//! `configs/tables.toml`, and its checkpoint at that iteration shipped as a small folder the
//! table runners evaluate.
//!
//! Layout: the run trains in `<runs>/<preset stem>` (resumable across sessions: a run
//! interrupted at iteration k resumes from its last checkpoint); when it holds
//! `checkpoints/iter_<B>` the shipped folder `<shipped>/<preset stem>` gets that checkpoint's
//! weights and normalisers (`model.bpk`, `state.json`; the optimiser state, 2/3 of the bytes,
//! is left in the run), `checkpoints/latest`, and the run's `preset.toml`, `metrics.csv`,
//! `reward_curve.png` and `summary.json`. A shipped folder is never overwritten.

use std::path::{Path, PathBuf};

use fastgrasp_eval::table_runner::TablesTrainConfig;

use crate::TrainPreset;
use crate::train::{TrainOptions, has_checkpoints, train};

/// What [`train_at_budget`] did for one preset.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BudgetStatus {
    /// The shipped folder already held the budget's checkpoint; nothing ran.
    Shipped,
    /// The run already reached the budget; its checkpoint was shipped now.
    ShippedFromRun,
    /// Trained from iteration 0 to the budget and shipped.
    Trained,
    /// Resumed from an interrupted run and trained to the budget, then shipped.
    Resumed,
}

/// One preset's outcome.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BudgetOutcome {
    pub preset: PathBuf,
    pub stem: String,
    pub status: BudgetStatus,
    /// Iterations the run had before this call.
    pub from_iteration: usize,
    pub iterations: usize,
    /// Seconds of training in this call (0 when nothing ran).
    pub wall_s: f64,
    /// The run's training success rate over its last episodes (None when nothing ran).
    pub final_success_rate: Option<f64>,
    pub shipped: PathBuf,
}

/// The iteration of a run's latest checkpoint (0 without checkpoints).
pub fn latest_iteration(run: &Path) -> anyhow::Result<usize> {
    if !has_checkpoints(run) {
        return Ok(0);
    }
    let latest = run.join("checkpoints").join("latest");
    let name = std::fs::read_to_string(&latest).map_err(|e| {
        anyhow::anyhow!(
            "{}: {e} (a run folder's checkpoints/latest names its newest checkpoint)",
            latest.display()
        )
    })?;
    parse_iteration(name.trim()).ok_or_else(|| {
        anyhow::anyhow!(
            "{}: `{}` is not a checkpoint name (iter_NNNNNN)",
            latest.display(),
            name.trim()
        )
    })
}

fn parse_iteration(name: &str) -> Option<usize> {
    name.strip_prefix("iter_")?.parse().ok()
}

/// The preset as the budget trains it: the file's, with the budget's env threads and a
/// progress bar (neither changes what is computed).
pub fn budget_preset(path: &Path, cfg: &TablesTrainConfig) -> anyhow::Result<TrainPreset> {
    let mut p = TrainPreset::load(path).map_err(anyhow::Error::msg)?;
    p.run.threads = cfg.threads;
    p.ppo.runner.progress = true;
    Ok(p)
}

/// Refuse to continue a run trained with another preset than `preset` (its `preset.toml` read
/// as [`budget_preset`] reads a preset file, so threads and progress do not count).
fn check_same_preset(
    run: &Path,
    preset: &TrainPreset,
    cfg: &TablesTrainConfig,
) -> anyhow::Result<()> {
    let theirs = budget_preset(&run.join("preset.toml"), cfg)?;
    if theirs.to_toml_string() != preset.to_toml_string() {
        anyhow::bail!(
            "{} was trained with another preset than `{}` (its preset.toml differs); move the run \
             folder away to train the preset afresh, or restore the preset it was trained with",
            run.display(),
            preset.name
        );
    }
    Ok(())
}

/// Train `preset_path` to the budget (or resume it there) and ship its checkpoint.
pub fn train_at_budget(
    preset_path: &Path,
    cfg: &TablesTrainConfig,
) -> anyhow::Result<BudgetOutcome> {
    let stem = TablesTrainConfig::stem(preset_path).map_err(anyhow::Error::msg)?;
    let shipped = cfg.shipped_dir(preset_path).map_err(anyhow::Error::msg)?;
    let run = cfg.run_dir(preset_path).map_err(anyhow::Error::msg)?;
    let ck = cfg.checkpoint_name();
    let outcome = |status, from_iteration, wall_s, final_success_rate| BudgetOutcome {
        preset: preset_path.to_path_buf(),
        stem: stem.clone(),
        status,
        from_iteration,
        iterations: cfg.iterations,
        wall_s,
        final_success_rate,
        shipped: shipped.clone(),
    };
    if shipped
        .join("checkpoints")
        .join(&ck)
        .join("model.bpk")
        .is_file()
    {
        return Ok(outcome(BudgetStatus::Shipped, cfg.iterations, 0.0, None));
    }
    let preset = budget_preset(preset_path, cfg)?;
    let done = latest_iteration(&run)?;
    if done > 0 {
        check_same_preset(&run, &preset, cfg)?;
    }
    if run.join("checkpoints").join(&ck).is_dir() {
        ship(&run, &shipped, cfg.iterations)?;
        return Ok(outcome(BudgetStatus::ShippedFromRun, done, 0.0, None));
    }
    if done > cfg.iterations {
        anyhow::bail!(
            "{} is at iteration {done}, past the budget of {}, without a checkpoint at {ck}; \
             train the preset afresh in another run folder ([train] runs)",
            run.display(),
            cfg.iterations
        );
    }
    let o = train(
        &preset,
        &TrainOptions {
            out: run.clone(),
            iterations: Some(cfg.iterations - done),
            resume: done > 0,
            progress: true,
        },
    )?;
    if o.summary.iterations != cfg.iterations {
        anyhow::bail!(
            "{}: training stopped at iteration {} of {}",
            run.display(),
            o.summary.iterations,
            cfg.iterations
        );
    }
    ship(&run, &shipped, cfg.iterations)?;
    let status = if done > 0 {
        BudgetStatus::Resumed
    } else {
        BudgetStatus::Trained
    };
    Ok(outcome(
        status,
        done,
        o.summary.wall_s,
        o.summary.final_success_rate,
    ))
}

/// Copy the run's checkpoint at `iteration` and its records into `shipped` (written into a
/// `.tmp` folder and renamed; an existing shipped folder is refused).
pub fn ship(run: &Path, shipped: &Path, iteration: usize) -> anyhow::Result<()> {
    if shipped.exists() {
        anyhow::bail!(
            "{} exists; a shipped folder is never overwritten (remove it to ship the run again)",
            shipped.display()
        );
    }
    let name = format!("iter_{iteration:06}");
    let src = run.join("checkpoints").join(&name);
    let mut tmp_name = shipped.file_name().unwrap_or_default().to_os_string();
    tmp_name.push(".tmp");
    let tmp = shipped.with_file_name(tmp_name);
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp)?;
    }
    let dst = tmp.join("checkpoints").join(&name);
    std::fs::create_dir_all(&dst)?;
    for f in ["model.bpk", "state.json"] {
        std::fs::copy(src.join(f), dst.join(f))
            .map_err(|e| anyhow::anyhow!("{}: {e}", src.join(f).display()))?;
    }
    std::fs::write(tmp.join("checkpoints").join("latest"), &name)?;
    for f in [
        "preset.toml",
        "metrics.csv",
        "reward_curve.png",
        "summary.json",
    ] {
        if run.join(f).is_file() {
            std::fs::copy(run.join(f), tmp.join(f))?;
        }
    }
    if let Some(parent) = shipped.parent() {
        std::fs::create_dir_all(parent)?;
    }
    std::fs::rename(&tmp, shipped)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoint_names_parse() {
        assert_eq!(parse_iteration("iter_000050"), Some(50));
        assert_eq!(parse_iteration("epoch_0003"), None);
        let d = tempfile::tempdir().unwrap();
        assert_eq!(latest_iteration(d.path()).unwrap(), 0);
        std::fs::create_dir_all(d.path().join("checkpoints/iter_000025")).unwrap();
        std::fs::write(d.path().join("checkpoints/latest"), "iter_000025\n").unwrap();
        assert_eq!(latest_iteration(d.path()).unwrap(), 25);
        std::fs::write(d.path().join("checkpoints/latest"), "garbage").unwrap();
        let e = latest_iteration(d.path()).unwrap_err().to_string();
        assert!(e.contains("garbage") && e.contains("iter_NNNNNN"), "{e}");
    }
}
