//! Checkpoints: `OUT/checkpoints/epoch_NNNN/` holding the weights (`model.bpk`, burnpack via
//! burn-store), the Adam state (`optim.bpk`), the config (`config.toml`), the normalisation
//! statistics of g (`stats.json`) and the training state (`state.json`: epochs done, split,
//! history). Written into `*.tmp` and renamed; `OUT/checkpoints/latest` names the newest
//! complete one (also renamed into place), and only the two newest are kept.

use crate::config::CvaeConfig;
use crate::error::{CvaeError, Result};
use crate::loss::LossValues;
use crate::model::Cvae;
use crate::split::ObjectSplit;
use crate::stats::GraspStats;
use burn::optim::ModuleOptimizer;
use burn_store::{BurnpackStore, ModuleSnapshot};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Format version of [`TrainState`].
pub const STATE_FORMAT: u32 = 1;

/// One epoch's logged figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochLog {
    /// 1-based epoch.
    pub epoch: usize,
    pub beta: f64,
    pub learning_rate: f64,
    pub train: LossLog,
    /// Validation loss (None without validation objects).
    pub val: Option<LossLog>,
    /// Wall time since the run started (s).
    pub elapsed_s: f64,
}

/// Serialisable [`LossValues`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LossLog {
    pub total: f64,
    pub pos: f64,
    pub rot: f64,
    pub joint: f64,
    pub kl: f64,
}

impl From<LossValues> for LossLog {
    fn from(v: LossValues) -> Self {
        LossLog {
            total: v.total,
            pos: v.pos,
            rot: v.rot,
            joint: v.joint,
            kl: v.kl,
        }
    }
}

/// Everything of a run but the tensors.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrainState {
    pub format: u32,
    /// Epochs completed.
    pub epoch: usize,
    pub split: ObjectSplit,
    /// The dataset directory trained on (as given).
    pub dataset: String,
    pub train_grasps: usize,
    pub val_grasps: usize,
    pub history: Vec<EpochLog>,
    pub elapsed_s: f64,
}

/// The files of one loaded checkpoint (no tensors).
pub struct CheckpointMeta {
    pub dir: PathBuf,
    pub config: CvaeConfig,
    pub stats: GraspStats,
    pub state: TrainState,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CvaeError + '_ {
    move |e| CvaeError::io(path, e)
}

/// Directory of the checkpoint after `epoch` epochs.
pub fn checkpoint_dir(out: &Path, epoch: usize) -> PathBuf {
    out.join("checkpoints").join(format!("epoch_{epoch:04}"))
}

/// Write a checkpoint atomically; returns its directory.
pub fn save(
    out: &Path,
    cfg: &CvaeConfig,
    stats: &GraspStats,
    state: &TrainState,
    model: &Cvae,
    optim: &ModuleOptimizer,
) -> Result<PathBuf> {
    let w = fastgrasp_core::DirWrite::begin(&checkpoint_dir(out, state.epoch))?;
    let tmp = w.path().to_path_buf();
    let mut store = BurnpackStore::from_file(tmp.join("model.bpk")).overwrite(true);
    model
        .save_into(&mut store)
        .map_err(|e| CvaeError::checkpoint(&tmp, format!("saving model: {e:?}")))?;
    optim
        .save(tmp.join("optim.bpk"))
        .map_err(|e| CvaeError::checkpoint(&tmp, format!("saving optimizer: {e:?}")))?;
    let w_file = |name: &str, bytes: Vec<u8>| {
        let p = tmp.join(name);
        std::fs::write(&p, bytes).map_err(|e| CvaeError::io(&p, e))
    };
    w_file("config.toml", cfg.to_toml().into_bytes())?;
    w_file(
        "stats.json",
        serde_json::to_vec_pretty(stats).expect("json"),
    )?;
    w_file("state.json", serde_json::to_vec(state).expect("json"))?;
    let dir = w.commit()?;
    prune(out, 2)?;
    Ok(dir)
}

/// Keep the `keep` newest `epoch_*` directories.
fn prune(out: &Path, keep: usize) -> Result<()> {
    let root = out.join("checkpoints");
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(&root)
        .map_err(io(&root))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_dir()
                && p.extension().is_none()
                && p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("epoch_"))
        })
        .collect();
    dirs.sort();
    let n = dirs.len().saturating_sub(keep);
    for d in &dirs[..n] {
        std::fs::remove_dir_all(d).map_err(io(d))?;
    }
    Ok(())
}

fn is_checkpoint(dir: &Path) -> bool {
    dir.join("model.bpk").is_file() && dir.join("stats.json").is_file()
}

/// Resolve a checkpoint: a checkpoint directory itself, a run directory / its
/// `checkpoints/` folder (then the one named by `latest`), or the `latest` pointer file
/// (`fastgrasp_core::resolve_checkpoint`).
pub fn resolve(path: &Path) -> Result<PathBuf> {
    fastgrasp_core::resolve_checkpoint(path, is_checkpoint).ok_or_else(|| {
        CvaeError::checkpoint(
            path,
            "no CVAE checkpoint here (expected model.bpk + stats.json, or checkpoints/latest); \
             train one with `fastgrasp cvae train --dataset DIR --out CKPT` or pass models/cvae-default",
        )
    })
}

/// Read config, stats and state of a resolved checkpoint directory.
pub fn load_meta(dir: &Path) -> Result<CheckpointMeta> {
    let cpath = dir.join("config.toml");
    let config = CvaeConfig::load(&cpath).map_err(|e| {
        CvaeError::checkpoint(
            &cpath,
            format!("{e}; the checkpoint is incomplete or from another build"),
        )
    })?;
    let spath = dir.join("stats.json");
    let bytes = std::fs::read(&spath).map_err(io(&spath))?;
    let stats: GraspStats = serde_json::from_slice(&bytes)
        .map_err(|e| CvaeError::checkpoint(&spath, format!("not normalisation stats: {e}")))?;
    if !stats.is_valid() {
        return Err(CvaeError::checkpoint(
            &spath,
            "stats need 25 finite means and 25 positive stds",
        ));
    }
    let tpath = dir.join("state.json");
    let bytes = std::fs::read(&tpath).map_err(io(&tpath))?;
    let state: TrainState = serde_json::from_slice(&bytes)
        .map_err(|e| CvaeError::checkpoint(&tpath, format!("not a training state: {e}")))?;
    if state.format != STATE_FORMAT {
        return Err(CvaeError::checkpoint(
            &tpath,
            format!(
                "state format {} (this build reads {STATE_FORMAT})",
                state.format
            ),
        ));
    }
    Ok(CheckpointMeta {
        dir: dir.to_path_buf(),
        config,
        stats,
        state,
    })
}

/// Load the weights of a checkpoint into `model` (built from the checkpoint's config).
pub fn load_model(dir: &Path, model: &mut Cvae) -> Result<()> {
    let p = dir.join("model.bpk");
    let mut store = BurnpackStore::from_file(&p);
    let res = model
        .load_from(&mut store)
        .map_err(|e| CvaeError::checkpoint(&p, format!("{e:?}")))?;
    if !res.missing.is_empty() || !res.errors.is_empty() {
        return Err(CvaeError::checkpoint(
            &p,
            format!("weights do not match config.toml: {res:?}"),
        ));
    }
    Ok(())
}

/// Load the Adam state of a checkpoint.
pub fn load_optim(dir: &Path, optim: ModuleOptimizer) -> Result<ModuleOptimizer> {
    let p = dir.join("optim.bpk");
    optim
        .load(&p)
        .map_err(|e| CvaeError::checkpoint(&p, format!("{e:?}")))
}
