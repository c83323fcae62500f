//! The paper's candidate generator (§IV-B, eq. 1) behind [`CandidateSampler`]: the trained
//! CVAE decodes `n` latent draws z ~ N(0, I) conditioned on the PointNet feature of the
//! episode's cloud into grasps in the cloud's (world) frame.

use std::path::Path;
use std::sync::{Arc, Mutex};

use fastgrasp_cvae::CvaeSampler;
use fastgrasp_grasp::{Grasp, WorldFrame};

use crate::error::{PipelineError, Result};
use crate::sampler::{CandidateSampler, SampleRequest};

/// A loaded CVAE checkpoint (one model shared by every env; sampling is serialised).
pub struct CvaeCandidates {
    inner: Mutex<CvaeSampler>,
    name: String,
}

/// Load the CVAE checkpoint at `dir` (a checkpoint or run folder); the error names the folder
/// and the fix.
pub fn load(dir: &Path) -> Result<Arc<dyn CandidateSampler>> {
    let s = CvaeSampler::load(dir).map_err(|source| PipelineError::CvaeLoad {
        dir: dir.to_path_buf(),
        source,
    })?;
    Ok(Arc::new(CvaeCandidates {
        inner: Mutex::new(s),
        name: format!("cvae:{}", dir.display()),
    }))
}

impl CandidateSampler for CvaeCandidates {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn sample(&self, req: &SampleRequest<'_>) -> Result<Vec<Grasp<WorldFrame>>> {
        let s = self
            .inner
            .lock()
            .map_err(|e| PipelineError::lock("cvae lock", e))?;
        s.sample::<WorldFrame>(req.cloud_world, req.n, req.seed)
            .map_err(|e| PipelineError::Sampler {
                name: self.name.clone(),
                msg: e.to_string(),
            })
    }
}
