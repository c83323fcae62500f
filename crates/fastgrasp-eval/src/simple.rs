//! Reference controllers without any skill: `zero` (the all-zero action: base still, arm at
//! home, hand at mid-range) and `random` (uniform actions in [-1, 1]²³, seeded per trial).
//! They bound the harness from below: neither should ever succeed.

use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_env::ACT_DIM;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::controller::{ControlError, Controller, ControllerFactory, EpisodeContext, StateView};

/// The all-zero action.
#[derive(Debug, Default, Clone)]
pub struct ZeroController;

impl Controller for ZeroController {
    fn name(&self) -> &str {
        "zero"
    }
    fn act(
        &mut self,
        _obs: &[f32],
        _state: Option<&StateView<'_>>,
    ) -> Result<[f32; ACT_DIM], ControlError> {
        Ok([0.0; ACT_DIM])
    }
}

/// Factory of [`ZeroController`].
#[derive(Debug, Default, Clone)]
pub struct ZeroFactory;

impl ControllerFactory for ZeroFactory {
    fn name(&self) -> String {
        "zero".into()
    }
    fn params(&self) -> serde_json::Value {
        serde_json::json!({})
    }
    fn make(&self) -> Box<dyn Controller> {
        Box::new(ZeroController)
    }
}

/// Uniform random actions from `seeded_rng(trial seed, Policy, 0)`.
pub struct RandomController {
    rng: ChaCha8Rng,
}

impl Default for RandomController {
    fn default() -> Self {
        RandomController {
            rng: seeded_rng(0, SeedStream::Policy, 0),
        }
    }
}

impl Controller for RandomController {
    fn name(&self) -> &str {
        "random"
    }
    fn reset(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), ControlError> {
        self.rng = seeded_rng(ctx.seed, SeedStream::Policy, 0);
        Ok(())
    }
    fn act(
        &mut self,
        _obs: &[f32],
        _state: Option<&StateView<'_>>,
    ) -> Result<[f32; ACT_DIM], ControlError> {
        Ok(std::array::from_fn(|_| {
            self.rng.random_range(-1.0f32..=1.0)
        }))
    }
}

/// Factory of [`RandomController`].
#[derive(Debug, Default, Clone)]
pub struct RandomFactory;

impl ControllerFactory for RandomFactory {
    fn name(&self) -> String {
        "random".into()
    }
    fn params(&self) -> serde_json::Value {
        serde_json::json!({})
    }
    fn make(&self) -> Box<dyn Controller> {
        Box::new(RandomController::default())
    }
}
