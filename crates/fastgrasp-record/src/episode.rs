//! The gathered data of one recorded episode: what is fixed for the episode (object mesh,
//! drawn bodies, point cloud, candidates, guidance) and one [`Frame`] per policy step
//! (15 Hz), the first one at reset (t = 0).

use fastgrasp_env::Guidance;
use fastgrasp_eval::TrialRecord;

use crate::bodies::{Pose, SceneBodies};
use crate::candidates::{EpisodeCandidates, HandPose};

/// Scalar names of the 9 touch bits (palm first, then the middle and distal segments of
/// index, middle, ring and the thumb's proximal and distal ones): `tactile/<name>`.
pub const TACTILE_NAMES: [&str; 9] = [
    "palm", "if_md", "if_ds", "mf_md", "mf_ds", "rf_md", "rf_ds", "th_px", "th_ds",
];

/// The state after one policy step (or at reset for the first frame).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Frame {
    /// Policy steps taken (0 at reset).
    pub step: u32,
    /// Sim time (s) = step × policy period.
    pub time_s: f64,
    /// World poses of [`Episode::bodies`] (same order).
    pub bodies: Vec<Pose>,
    /// World pose of the object body.
    pub object: Pose,
    /// Binary touch bits, palm first ([`TACTILE_NAMES`]).
    pub touch: [bool; 9],
    /// Weighted reward terms of the step (paper order; zeros at reset).
    pub terms: [f64; 10],
    /// Total reward of the step.
    pub reward: f64,
    /// Forward speed of the base (m/s).
    pub base_speed: f64,
    /// Whether the episode ended with this step.
    pub ended: bool,
}

/// One recorded episode.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Episode {
    /// The harness's verdict on the trial (identical to an evaluation run's record).
    pub record: TrialRecord,
    /// Object id.
    pub object_id: String,
    /// Object surface mesh in the object body frame (m).
    pub object_vertices: Vec<[f64; 3]>,
    pub object_faces: Vec<[u32; 3]>,
    /// Controller name (`burgess`, a checkpoint, ...).
    pub controller: String,
    /// The env's guidance provider (`heuristic`, `cvae:...+es/full`).
    pub guidance_source: String,
    /// Point cloud kind given to the method (`full` / `partial`).
    pub point_cloud: String,
    /// The guidance g the env used this episode (observed by policies, rewarded on).
    pub guidance: HandPose,
    /// Its raw value.
    pub guidance_raw: Guidance,
    /// The pipeline's cloud, candidates and choice; `None` with the reason in
    /// [`Episode::candidates_error`] when the pipeline failed.
    pub candidates: Option<EpisodeCandidates>,
    pub candidates_error: Option<String>,
    /// Whether the env's guidance is the pipeline's chosen candidate (learned policies with
    /// the CVAE pipeline); `false` for the heuristic guidance of scripted controllers.
    pub guidance_is_chosen: bool,
    /// Drawn bodies.
    pub bodies: SceneBodies,
    /// Reward term names (`reward/<name>`), paper order.
    pub term_names: Vec<String>,
    /// Policy period (s).
    pub policy_dt: f64,
    /// Table top height (m).
    pub table_top: f64,
    /// Frames: reset, then one per policy step.
    pub frames: Vec<Frame>,
}

impl Episode {
    /// Check the gathered data: every number finite, one body pose per drawn body, frames
    /// one policy period apart. Returns the first problem.
    pub fn validate(&self) -> fastgrasp_core::Result<()> {
        self.first_problem()
            .map_err(|msg| fastgrasp_core::Error::Other(format!("episode record: {msg}")))
    }

    /// [`Episode::validate`]'s checks; the message says which frame or field.
    fn first_problem(&self) -> Result<(), String> {
        let nb = self.bodies.bodies.len();
        for (i, f) in self.frames.iter().enumerate() {
            if f.step as usize != i {
                return Err(format!("frame {i} has step {}", f.step));
            }
            if (f.time_s - i as f64 * self.policy_dt).abs() > 1e-9 {
                return Err(format!("frame {i} at t = {} s", f.time_s));
            }
            if f.bodies.len() != nb {
                return Err(format!(
                    "frame {i}: {} body poses for {nb} bodies",
                    f.bodies.len()
                ));
            }
            if !f.bodies.iter().all(Pose::is_finite) || !f.object.is_finite() {
                return Err(format!("frame {i}: a non-finite pose"));
            }
            if !f.terms.iter().all(|v| v.is_finite()) || !f.reward.is_finite() {
                return Err(format!("frame {i}: a non-finite reward term"));
            }
        }
        if let Some(c) = &self.candidates {
            if c.chosen >= c.grasps.len() {
                return Err(format!(
                    "chosen candidate {} of {}",
                    c.chosen,
                    c.grasps.len()
                ));
            }
            if !c.grasps.iter().all(HandPose::is_finite) {
                return Err("a non-finite candidate".into());
            }
            if !c.cloud.iter().flatten().all(|v| v.is_finite()) {
                return Err("a non-finite cloud point".into());
            }
        }
        if !self.guidance.is_finite() {
            return Err("non-finite guidance".into());
        }
        Ok(())
    }

    /// Policy steps of the episode.
    pub fn steps(&self) -> u32 {
        self.record.length
    }
}
