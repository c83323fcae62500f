//! Atomic checkpoints: `checkpoints/iter_NNNNNN/` holding the model (`model.bpk`, burnpack via
//! burn-store, ParamIds kept), the Adam state (`optim.bpk`), the runner state (`state.json`:
//! iteration, learning rate, RNG, normalisers, current observations, episode windows, config)
//! and the env state (`env.bin`). Written into `*.tmp` and renamed; `checkpoints/latest`
//! names the newest complete one.

use crate::actor_critic::ActorCritic;
use crate::config::TrainConfig;
use crate::normalizer::RunningNormalizer;
use burn::optim::ModuleOptimizer;
use burn_store::{BurnpackStore, ModuleSnapshot};
use fastgrasp_core::{Error, Result};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};

/// One point of the reward curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HistoryPoint {
    pub iteration: usize,
    pub env_steps: u64,
    /// Mean return of the recent episodes (None before the first episode ends).
    pub mean_return: Option<f64>,
    /// Mean per-episode sum of each reward term, aligned with the env's term names.
    pub terms: Vec<f64>,
    /// Fraction of the recent episodes that ended in task success (None before the first).
    #[serde(default)]
    pub success_rate: Option<f64>,
}

/// Everything but the tensors.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunnerState {
    /// Format version of this struct.
    pub format: u32,
    pub config: TrainConfig,
    pub obs_dim: usize,
    pub critic_obs_dim: usize,
    pub act_dim: usize,
    pub term_names: Vec<String>,
    /// Iterations completed.
    pub iteration: usize,
    pub env_steps: u64,
    pub learning_rate: f64,
    /// Action-noise and minibatch RNG.
    pub rng: ChaCha8Rng,
    pub obs_norm: Option<RunningNormalizer>,
    pub critic_norm: Option<RunningNormalizer>,
    /// Raw current observations. # Shapes: [N·obs_dim], [N·critic_obs_dim].
    pub obs: Vec<f32>,
    pub critic_obs: Vec<f32>,
    pub ep_returns: VecDeque<f64>,
    pub ep_lengths: VecDeque<f64>,
    pub ep_terms: VecDeque<Vec<f64>>,
    /// Success (1) or not (0) of the recent episodes.
    #[serde(default)]
    pub ep_success: VecDeque<f64>,
    /// Training episodes finished since the run began, and how many of them diverged
    /// ([`fastgrasp_core::EpisodeInfo::diverged`]).
    #[serde(default)]
    pub episodes_total: u64,
    #[serde(default)]
    pub diverged_total: u64,
    pub history: Vec<HistoryPoint>,
    /// Training wall time so far (s).
    pub elapsed_s: f64,
    /// The env's curriculum difficulty at this point ([`fastgrasp_core::VecEnv::curriculum`]).
    #[serde(default)]
    pub curriculum: Option<f64>,
    /// The residual heads' normalised-space map in force (`crate::residual`; empty without
    /// `policy.residual`, and in checkpoints written before it existed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub residual: Vec<crate::residual::ResidualAffine>,
}

/// Current format of [`RunnerState`].
pub const STATE_FORMAT: u32 = 1;

/// Directory of the checkpoint after `iteration` iterations.
pub fn checkpoint_dir(out_dir: &Path, iteration: usize) -> PathBuf {
    out_dir
        .join("checkpoints")
        .join(format!("iter_{iteration:06}"))
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |e| Error::io(path, e)
}

/// Write a checkpoint atomically; returns its directory.
pub fn save(
    out_dir: &Path,
    state: &RunnerState,
    model: &ActorCritic,
    optim: &ModuleOptimizer,
    env_state: Option<&[u8]>,
) -> Result<PathBuf> {
    let w = fastgrasp_core::DirWrite::begin(&checkpoint_dir(out_dir, state.iteration))?;
    let tmp = w.path();
    let mut store = BurnpackStore::from_file(tmp.join("model.bpk")).overwrite(true);
    model
        .save_into(&mut store)
        .map_err(|e| Error::Other(format!("saving model: {e:?}")))?;
    optim
        .save(tmp.join("optim.bpk"))
        .map_err(|e| Error::Other(format!("saving optimizer: {e:?}")))?;
    let json = serde_json::to_vec(state).map_err(|e| Error::Other(e.to_string()))?;
    std::fs::write(tmp.join("state.json"), json).map_err(io(tmp))?;
    if let Some(bytes) = env_state {
        std::fs::write(tmp.join("env.bin"), bytes).map_err(io(tmp))?;
    }
    w.commit()
}

/// Resolve a checkpoint path: a checkpoint directory itself, a run directory / its
/// `checkpoints/` folder (then the one named by `latest`), or the `checkpoints/latest`
/// pointer file itself.
pub fn resolve(path: &Path) -> Result<PathBuf> {
    fastgrasp_core::resolve_checkpoint(path, |d| d.join("state.json").exists()).ok_or_else(|| {
        Error::Input {
            path: path.into(),
            msg: "no checkpoint here (expected state.json, or checkpoints/latest)".into(),
        }
    })
}

/// Read the runner state of a checkpoint directory.
pub fn load_state(dir: &Path) -> Result<RunnerState> {
    let p = dir.join("state.json");
    let bytes = std::fs::read(&p).map_err(io(&p))?;
    let st: RunnerState = serde_json::from_slice(&bytes).map_err(|e| Error::Input {
        path: p.clone(),
        msg: e.to_string(),
    })?;
    if st.format != STATE_FORMAT {
        return Err(Error::Input {
            path: p,
            msg: format!(
                "state format {} (this build reads {STATE_FORMAT})",
                st.format
            ),
        });
    }
    st.validate().map_err(|e| Error::Input {
        path: p,
        msg: format!("{e}; the checkpoint is damaged: use another checkpoint or retrain"),
    })?;
    Ok(st)
}

impl RunnerState {
    /// Check what a file may have broken before anything indexes or allocates by it: the
    /// config's ranges, the normalisers against the observation sizes, finite learning rate
    /// and observations of a whole number of envs. The message names the field.
    pub fn validate(&self) -> Result<()> {
        // A part's own error, its key put under the part's name.
        let under = |part: &str, e: Error| match e {
            Error::Config { key, msg } => Error::config(format!("{part}.{key}"), msg),
            other => Error::config(part, other.to_string()),
        };
        self.config.validate().map_err(|e| under("config", e))?;
        if self.obs_dim == 0 || self.act_dim == 0 {
            return Err(Error::config(
                "obs_dim / act_dim",
                format!("{} / {}: both must be >= 1", self.obs_dim, self.act_dim),
            ));
        }
        if let Some(n) = &self.obs_norm {
            n.validate(self.obs_dim).map_err(|e| under("obs_norm", e))?;
        }
        if let Some(n) = &self.critic_norm {
            n.validate(self.critic_obs_dim)
                .map_err(|e| under("critic_norm", e))?;
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return Err(Error::config(
                "learning_rate",
                format!("{}: must be a finite number > 0", self.learning_rate),
            ));
        }
        if !self.obs.len().is_multiple_of(self.obs_dim)
            || (self.critic_obs_dim > 0
                && !self.critic_obs.len().is_multiple_of(self.critic_obs_dim))
        {
            return Err(Error::config(
                "obs / critic_obs",
                format!(
                    "{} / {} values are not whole rows of {} / {}",
                    self.obs.len(),
                    self.critic_obs.len(),
                    self.obs_dim,
                    self.critic_obs_dim
                ),
            ));
        }
        Ok(())
    }
}

/// Load the model weights (and their ParamIds) of a checkpoint into `model`.
pub fn load_model(dir: &Path, model: &mut ActorCritic) -> Result<()> {
    let p = dir.join("model.bpk");
    let mut store = BurnpackStore::from_file(&p);
    let res = model.load_from(&mut store).map_err(|e| Error::Input {
        path: p.clone(),
        msg: format!("{e:?}"),
    })?;
    if !res.missing.is_empty() || !res.errors.is_empty() {
        return Err(Error::Input {
            path: p,
            msg: format!("model does not match the checkpoint: {res:?}"),
        });
    }
    if let Some(what) = non_finite_weight(model) {
        return Err(Error::Input {
            path: p,
            msg: format!(
                "{what} holds NaN or infinite weights (the run that wrote it diverged, or the \
                 file is damaged); resume from an earlier checkpoint or retrain"
            ),
        });
    }
    Ok(())
}

/// The first parameter block of `model` with a NaN or infinite entry (`"actor layer 2
/// weight"`, `"log_std"`, ...), or `None` when every weight is finite.
pub fn non_finite_weight(model: &ActorCritic) -> Option<String> {
    let flat = crate::flat_mlp::FlatActorCritic::from_model(model);
    let bad = |v: &[f32]| v.iter().any(|x| !x.is_finite());
    for (name, mlp) in [("actor", &flat.actor), ("critic", &flat.critic)] {
        for (i, (w, b)) in mlp.w.iter().zip(&mlp.b).enumerate() {
            if bad(w) {
                return Some(format!("{name} layer {i} weight"));
            }
            if bad(b) {
                return Some(format!("{name} layer {i} bias"));
            }
        }
    }
    bad(&flat.log_std_param).then(|| "log_std".to_string())
}

/// Load the optimizer state of a checkpoint.
pub fn load_optim(dir: &Path, optim: ModuleOptimizer) -> Result<ModuleOptimizer> {
    let p = dir.join("optim.bpk");
    optim.load(&p).map_err(|e| Error::Input {
        path: p,
        msg: format!("{e:?}"),
    })
}

/// The env state bytes of a checkpoint, when the env saved one.
pub fn load_env_state(dir: &Path) -> Result<Option<Vec<u8>>> {
    let p = dir.join("env.bin");
    if !p.exists() {
        return Ok(None);
    }
    std::fs::read(&p).map(Some).map_err(io(&p))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::PolicyConfig;
    use burn::module::Param;
    use burn::tensor::TensorData;
    use rand::SeedableRng;

    fn model(seed: u64) -> ActorCritic {
        let cfg = PolicyConfig {
            actor_hidden_dims: vec![8],
            critic_hidden_dims: vec![8],
            ..PolicyConfig::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        ActorCritic::new(3, 3, 2, &cfg, &mut rng, &crate::default_device())
    }

    fn write_model(dir: &Path, m: &ActorCritic) {
        let mut store = BurnpackStore::from_file(dir.join("model.bpk")).overwrite(true);
        m.save_into(&mut store).unwrap();
    }

    #[test]
    fn a_run_its_checkpoints_folder_and_the_latest_pointer_all_resolve() {
        let d = tempfile::tempdir().unwrap();
        let ck = d.path().join("checkpoints");
        let it = ck.join("iter_000100");
        std::fs::create_dir_all(&it).unwrap();
        std::fs::write(it.join("state.json"), "{}").unwrap();
        std::fs::write(ck.join("latest"), "iter_000100").unwrap();
        for p in [
            d.path().to_path_buf(),
            ck.clone(),
            ck.join("latest"),
            it.clone(),
        ] {
            assert_eq!(resolve(&p).unwrap(), it, "{}", p.display());
        }
        // A pointer to a missing checkpoint names the path given.
        std::fs::write(ck.join("latest"), "iter_000200").unwrap();
        let e = resolve(&ck.join("latest")).unwrap_err().to_string();
        assert!(e.contains("latest") && e.contains("no checkpoint"), "{e}");
    }

    #[test]
    fn weights_with_a_nan_are_refused_at_load_and_named() {
        let d = tempfile::tempdir().unwrap();
        let good = model(1);
        assert_eq!(non_finite_weight(&good), None);
        write_model(d.path(), &good);
        let mut into = model(2);
        load_model(d.path(), &mut into).unwrap();

        // A diverged run's log-std: NaN in one of 2 entries.
        let mut bad = model(1);
        bad.log_std = Param::from_data(
            TensorData::new(vec![0.0f32, f32::NAN], [2]),
            &crate::default_device(),
        );
        assert_eq!(non_finite_weight(&bad).as_deref(), Some("log_std"));
        write_model(d.path(), &bad);
        let e = load_model(d.path(), &mut model(2)).unwrap_err().to_string();
        assert!(
            e.contains("model.bpk") && e.contains("log_std") && e.contains("NaN"),
            "{e}"
        );
    }
}
