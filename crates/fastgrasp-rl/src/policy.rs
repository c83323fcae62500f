//! Deterministic inference handle: a trained actor plus its observation normaliser, on a
//! plain (non-autodiff) device. Maps observations to the Gaussian mean, clamped to [-1, 1].

use crate::actor_critic::ActorCritic;
use crate::checkpoint;
use crate::normalizer::RunningNormalizer;
use crate::runner::default_device;
use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use fastgrasp_core::{Error, Result, SeedStream, seeded_rng};
use std::path::Path;

/// A policy ready for inference.
pub struct Policy {
    model: ActorCritic,
    obs_norm: Option<RunningNormalizer>,
    obs_dim: usize,
    act_dim: usize,
    device: Device,
}

impl Policy {
    /// Wrap an already-plain model (see [`crate::Runner::policy`]).
    pub fn from_parts(
        model: ActorCritic,
        obs_norm: Option<RunningNormalizer>,
        obs_dim: usize,
        act_dim: usize,
        device: Device,
    ) -> Self {
        Policy {
            model,
            obs_norm,
            obs_dim,
            act_dim,
            device,
        }
    }

    /// Load a checkpoint (its directory, or a run directory: its latest) on the `flex` CPU.
    pub fn load(path: &Path) -> Result<Self> {
        Self::load_on(path, default_device())
    }

    /// Load a checkpoint onto `device` (a plain device).
    pub fn load_on(path: &Path, device: Device) -> Result<Self> {
        let dir = checkpoint::resolve(path)?;
        let st = checkpoint::load_state(&dir)?;
        let critic_in = if st.critic_obs_dim > 0 {
            st.critic_obs_dim
        } else {
            st.obs_dim
        };
        let mut model = ActorCritic::new(
            st.obs_dim,
            critic_in,
            st.act_dim,
            &st.config.policy,
            &mut seeded_rng(0, SeedStream::Misc, 0),
            &device,
        );
        checkpoint::load_model(&dir, &mut model)?;
        model.residual = st.residual.clone();
        Ok(Policy {
            model: model.valid(),
            obs_norm: st.obs_norm,
            obs_dim: st.obs_dim,
            act_dim: st.act_dim,
            device,
        })
    }

    /// The network's parameters as flat row-major `f32` blocks (actor, critic, log-std θ),
    /// without burn's ParamIds: what to compare when asking whether two checkpoints hold the
    /// same network (their `model.bpk` bytes also differ in the ids, which are random per run).
    pub fn weights(&self) -> crate::flat_mlp::FlatActorCritic {
        crate::flat_mlp::FlatActorCritic::from_model(&self.model)
    }

    /// The Gaussian's σ per action dimension (training-time exploration; `act` ignores it).
    pub fn action_std(&self) -> Vec<f32> {
        self.model
            .log_std()
            .exp()
            .into_data()
            .try_to_vec::<f32>()
            .expect("f32 log-std")
    }

    /// Observation size the policy expects.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action size it returns.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Deterministic actions (the Gaussian mean clamped to [-1, 1]) for raw observations.
    /// # Shapes: `obs` [N·obs_dim] → [N·act_dim].
    pub fn act(&self, obs: &[f32]) -> Result<Vec<f32>> {
        if obs.is_empty() || !obs.len().is_multiple_of(self.obs_dim) {
            return Err(Error::config(
                "obs",
                format!(
                    "length {} is not a multiple of obs_dim {}",
                    obs.len(),
                    self.obs_dim
                ),
            ));
        }
        if obs.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite {
                what: "policy observation".into(),
                msg: "NaN or infinite entry".into(),
            });
        }
        let x = match &self.obs_norm {
            Some(n) => n.normalize(obs),
            None => obs.to_vec(),
        };
        let rows = x.len() / self.obs_dim;
        let t = Tensor::<2>::from_data(TensorData::new(x, [rows, self.obs_dim]), &self.device);
        let mean = self
            .model
            .action_mean(t)
            .into_data()
            .try_to_vec::<f32>()
            .map_err(|e| Error::Other(format!("{e:?}")))?;
        if mean.iter().any(|m| !m.is_finite()) {
            return Err(Error::NonFinite {
                what: "policy action".into(),
                msg: "the network returned NaN or infinite actions for finite observations: \
                      the checkpoint's weights or normaliser are damaged (retrain, or use an \
                      earlier checkpoint)"
                    .into(),
            });
        }
        Ok(mean.into_iter().map(|m| m.clamp(-1.0, 1.0)).collect())
    }
}
