//! Test-time refinement of the chosen guidance (issue 6's refinement, `fastgrasp_cvae::refine`,
//! applied inside the §IV-C pipeline; docs/decisions.md "guidance refinement"): the CVAE's
//! samples sit at roughly the right pose but penetrate the object by ≈ 2 cm, so the palm pose the
//! policy is guided to lies inside the object. With `[pipeline.select.refine] enabled`, the ES
//! ranking's `top_k` best candidates are refined against the episode object's mesh (resolve →
//! optimise → close → resolve, in the object frame) and the selection is run again on the
//! refined grasps; the guidance is the refined choice.
//!
//! Refinement needs the object's mesh, so it runs in training and evaluation (where the env
//! knows the object) and not in deployment, where only the camera's cloud exists.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use fastgrasp_core::ObjectModel;
pub use fastgrasp_cvae::RefinedChoice;
use fastgrasp_cvae::{RefineConfig, Refiner};
use fastgrasp_grasp::{FrameTransform, Grasp, ObjectFrame, WorldFrame};
use fastgrasp_synth::ValidationParams;
use nalgebra::{Matrix3, Vector3};

use crate::error::{PipelineError, Result};

/// The `[pipeline.select.refine]` table.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuidanceRefineConfig {
    /// Refine the guidance of every training / evaluation episode (off = the paper's pipeline).
    pub enabled: bool,
    /// How many of the selection's best candidates are refined before the final choice
    /// (count ≥ 1; 1 = refine the chosen one only). Each costs ≈ 35 ms on one core.
    pub top_k: usize,
    /// With `top_k` > 1, how the guidance is chosen among the refined: `"es"` (the selection
    /// run again on them) or `"energy"` (the lowest synthesis energy; `cvae eval
    /// --refine-choose`, docs/cvae.md).
    pub choose: RefinedChoice,
    /// The refinement stages (`fastgrasp cvae` `[refine]`; its `enabled` key is not read here).
    pub stages: RefineConfig,
    /// Objects whose refiners (mesh surface + contact scene, ≈ 1 MB each) are kept; beyond it
    /// the cache is emptied and refilled (count ≥ 1).
    pub cache_objects: usize,
    /// With the reach filter on: refine the ranking's first `top_k` *reachable* candidates
    /// (not the reach filter's pick and the `top_k − 1` best) and choose among the refined
    /// that stay reachable (all when none does). docs/decisions.md "reach-aware refinement".
    pub reach_aware: bool,
}

impl Default for GuidanceRefineConfig {
    fn default() -> Self {
        GuidanceRefineConfig {
            enabled: false,
            top_k: 1,
            choose: RefinedChoice::Es,
            stages: RefineConfig::default(),
            cache_objects: 512,
            reach_aware: true,
        }
    }
}

impl GuidanceRefineConfig {
    /// Check ranges; errors name the key.
    pub fn validate(&self) -> Result<()> {
        if self.top_k == 0 {
            return Err(PipelineError::config(
                "pipeline.select.refine.top_k",
                "must be ≥ 1",
            ));
        }
        if self.cache_objects == 0 {
            return Err(PipelineError::config(
                "pipeline.select.refine.cache_objects",
                "must be ≥ 1",
            ));
        }
        self.stages.validate().map_err(PipelineError::RefineConfig)
    }
}

/// The object's pose in the world (m, rotation matrix): world = rot · p_object + pos.
#[derive(Debug, Clone, Copy)]
pub struct ObjectPose<'a> {
    pub object: &'a ObjectModel,
    pub pos: [f64; 3],
    pub rot: &'a Matrix3<f64>,
}

impl ObjectPose<'_> {
    fn transform(&self) -> FrameTransform<ObjectFrame, WorldFrame> {
        FrameTransform::new(*self.rot, Vector3::from(self.pos))
    }
}

/// Outcome of refining a set of world-frame grasps.
#[derive(Debug, Clone)]
pub struct RefinedSet {
    /// The refined grasps (world frame), in input order.
    pub grasps: Vec<Grasp<WorldFrame>>,
    /// Deepest hand–object contact before and after, per grasp (m).
    pub depth_before_m: Vec<f64>,
    pub depth_after_m: Vec<f64>,
    /// Synthesis energy of each refined grasp (dimensionless, lower is better); computed only
    /// for the `energy` choice among more than one grasp, empty otherwise.
    pub energy: Vec<f64>,
    /// Wall time of the refinements (ms, summed).
    pub ms: f64,
}

/// Per-object refiners of one run, shared by every env.
pub struct GuidanceRefiner {
    cfg: GuidanceRefineConfig,
    validation: ValidationParams,
    cache: Mutex<HashMap<String, Arc<Mutex<Refiner>>>>,
}

impl GuidanceRefiner {
    /// A refiner measuring contacts in the synthesis validation scene (`ValidationParams`
    /// defaults: the same scene the grasps were validated in).
    pub fn new(cfg: GuidanceRefineConfig) -> Result<Self> {
        cfg.validate()?;
        Ok(GuidanceRefiner {
            cfg,
            validation: ValidationParams::default(),
            cache: Mutex::new(HashMap::new()),
        })
    }

    /// The settings.
    pub fn config(&self) -> &GuidanceRefineConfig {
        &self.cfg
    }

    fn refiner_of(&self, object: &ObjectModel) -> Result<Arc<Mutex<Refiner>>> {
        let mut cache = self
            .cache
            .lock()
            .map_err(|e| PipelineError::lock("refiner cache", e))?;
        if let Some(r) = cache.get(&object.id) {
            return Ok(r.clone());
        }
        if cache.len() >= self.cfg.cache_objects {
            cache.clear();
        }
        let r = Refiner::new(object, &self.cfg.stages, &self.validation).map_err(|source| {
            PipelineError::Refine {
                object: object.id.clone(),
                source,
            }
        })?;
        let r = Arc::new(Mutex::new(r));
        cache.insert(object.id.clone(), r.clone());
        Ok(r)
    }

    /// Refine `grasps` (world frame) against the object at `pose`. Deterministic.
    pub fn refine(
        &self,
        pose: &ObjectPose<'_>,
        grasps: &[Grasp<WorldFrame>],
    ) -> Result<RefinedSet> {
        let refiner = self.refiner_of(pose.object)?;
        let mut r = refiner
            .lock()
            .map_err(|e| PipelineError::lock("refiner lock", e))?;
        let to_world = pose.transform();
        let to_object = to_world.inverse();
        let mut out = RefinedSet {
            grasps: Vec::with_capacity(grasps.len()),
            depth_before_m: Vec::with_capacity(grasps.len()),
            depth_after_m: Vec::with_capacity(grasps.len()),
            energy: Vec::new(),
            ms: 0.0,
        };
        for g in grasps {
            let res = r.refine(&g.to_frame(&to_object));
            out.grasps.push(res.grasp.to_frame(&to_world));
            out.depth_before_m.push(res.initial_depth_m);
            out.depth_after_m.push(res.depth_m);
            if self.cfg.choose == RefinedChoice::Energy && grasps.len() > 1 {
                out.energy.push(r.energy(&res.grasp));
            }
            out.ms += res.ms;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_top_k_is_refused_by_key() {
        let c = GuidanceRefineConfig {
            top_k: 0,
            ..Default::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("top_k"));
    }
}
