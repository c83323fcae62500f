//! The grasp pipeline's view of one episode, rebuilt from the captured guidance request: the
//! episode point cloud (full or partial, world frame), the CVAE candidates (paper: 150) and
//! the one the selection chose, with the pipeline's own per-episode seed — so for a learned
//! policy the chosen candidate is exactly the guidance the policy observed.

use fastgrasp_core::HAND_DOF;
use fastgrasp_core::matrix_from_euler;
use fastgrasp_env::guidance::PALM_CENTER_IN_PALM;
use fastgrasp_env::{Guidance, GuidanceProvider, GuidanceRequest};
use fastgrasp_grasp::{Grasp, WorldFrame};
use fastgrasp_pipeline::GraspPipeline;
use nalgebra::Vector3;

/// Candidates per episode in the paper (§IV-B: 150 latent samples).
pub const CANDIDATES: usize = 150;

pub use fastgrasp_pipeline::pipeline::episode_seed;

/// A hand pose to draw: palm frame origin, palm centre and approach direction (world).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct HandPose {
    /// Palm frame origin (m) — the point the guidance and the reward use.
    pub pos: [f64; 3],
    /// Palm centre (the `palm_center` site, m).
    pub centre: [f64; 3],
    /// Unit palm normal (palm frame −z): the approach direction.
    pub approach: [f64; 3],
    /// Fixed-axis XYZ Euler angles of the palm (rad).
    pub rot: [f64; 3],
    /// Hand joint targets (rad).
    pub qpos: [f64; HAND_DOF],
}

impl HandPose {
    /// The pose of a palm at `pos` with Euler angles `rot` and joints `qpos`.
    pub fn new(pos: [f64; 3], rot: [f64; 3], qpos: [f64; HAND_DOF]) -> Self {
        let r = matrix_from_euler(rot);
        let c = Vector3::from(pos) + r * Vector3::from(PALM_CENTER_IN_PALM);
        let n = -r.column(2).into_owned();
        HandPose {
            pos,
            centre: c.into(),
            approach: n.into(),
            rot,
            qpos,
        }
    }

    /// The pose of a guidance.
    pub fn of_guidance(g: &Guidance) -> Self {
        HandPose::new(g.pos, g.rot, g.qpos)
    }

    /// The pose of a candidate grasp.
    pub fn of_grasp(g: &Grasp<WorldFrame>) -> Self {
        HandPose::new(g.pos.into(), g.rot, g.qpos)
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.pos
            .iter()
            .chain(&self.centre)
            .chain(&self.approach)
            .chain(&self.rot)
            .chain(&self.qpos)
            .all(|v| v.is_finite())
    }
}

/// What the grasp pipeline produced for the episode.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EpisodeCandidates {
    /// The pipeline (`cvae:models/cvae-default+es/full`).
    pub source: String,
    /// The episode point cloud (world frame, m).
    pub cloud: Vec<[f64; 3]>,
    /// The candidates, in sampling order.
    pub grasps: Vec<HandPose>,
    /// Index of the selected candidate.
    pub chosen: usize,
    /// The selected candidate as a guidance.
    pub chosen_guidance: Guidance,
    /// The pipeline's seed of this episode.
    pub seed: u64,
}

/// Rebuild the pipeline's cloud, candidates and choice for the episode `req`.
///
/// Errors (cloud or sampler failures) name the object; the episode itself does
/// not depend on this call.
pub fn episode_candidates(
    pipeline: &GraspPipeline,
    req: &GuidanceRequest<'_>,
) -> fastgrasp_core::Result<EpisodeCandidates> {
    let bad = |what: &str, e: fastgrasp_pipeline::PipelineError| {
        fastgrasp_core::Error::Other(format!("object `{}`: {what}: {e}", req.object.id))
    };
    let seed = episode_seed(pipeline.config().seed, req.env_index, req.episode);
    let cloud = pipeline
        .cloud_for(req, seed)
        .map_err(|e| bad("episode cloud", e))?;
    let (chosen_guidance, cands, chosen) = pipeline
        .select_for_episode(req, &cloud, seed)
        .map_err(|e| bad("candidates", e))?;
    Ok(EpisodeCandidates {
        source: GuidanceProvider::name(pipeline).to_string(),
        cloud,
        grasps: cands.iter().map(HandPose::of_grasp).collect(),
        chosen,
        chosen_guidance,
        seed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_pose_of_the_identity_palm() {
        let h = HandPose::new([1.0, 2.0, 3.0], [0.0; 3], [0.0; HAND_DOF]);
        assert_eq!(h.approach, [0.0, 0.0, -1.0]);
        for k in 0..3 {
            assert!((h.centre[k] - ([1.0, 2.0, 3.0][k] + PALM_CENTER_IN_PALM[k])).abs() < 1e-12);
        }
        assert!(h.is_finite());
    }

    #[test]
    fn episode_seeds_differ_by_env_and_episode() {
        let a = episode_seed(0, 0, 1);
        assert_eq!(a, episode_seed(0, 0, 1));
        assert_ne!(a, episode_seed(0, 1, 1));
        assert_ne!(a, episode_seed(0, 0, 2));
        assert_ne!(a, episode_seed(1, 0, 1));
    }
}
