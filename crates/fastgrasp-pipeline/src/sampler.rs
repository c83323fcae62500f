//! Stage one's candidate source (paper §IV-B, eq. 1): something that turns an object's point
//! cloud into K grasp candidates. The CVAE is the paper's; the trait lets tests, ablations and
//! users plug in others (a dataset oracle, a different generator).

use fastgrasp_grasp::{Grasp, WorldFrame};

/// What a sampler sees for one episode.
pub struct SampleRequest<'a> {
    /// The episode's cloud (N×3, world frame, m, z up).
    pub cloud_world: &'a [[f64; 3]],
    /// Candidates wanted (paper: 150).
    pub n: usize,
    /// Seed of this episode's latent draws.
    pub seed: u64,
}

/// A grasp candidate generator.
pub trait CandidateSampler: Send + Sync {
    /// Short name for logs and reports (`"cvae:models/cvae-default"`).
    fn name(&self) -> String;
    /// `req.n` candidates in the world frame; errors name the input (a sampler of its own
    /// reports its failures as [`PipelineError::Sampler`](crate::PipelineError::Sampler)).
    fn sample(&self, req: &SampleRequest<'_>) -> crate::Result<Vec<Grasp<WorldFrame>>>;
}
