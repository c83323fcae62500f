//! Whole-body reachability of the generator's choice in `cvae eval` (issue 23 item 3): the
//! object rests at the reach-coverage placement (`fastgrasp_eval::reach_coverage::placement`,
//! table top at the middle of `scene.table_height`), turned about z so that the trial's robot
//! direction (object frame) points at the robot (world −y, the base drives along +x at y = 0),
//! and `fastgrasp_env::Reacher` checks the grasp as the pipeline's reach filter does
//! (`[pipeline.select.reach]`): IK for pre-grasp and grasp inside the action box, no
//! arm/base/palm–table contact, fingers at most `finger_table_depth_m` into the table.

use crate::error::{CvaeError, Result};
use fastgrasp_core::ObjectModel;
use fastgrasp_env::{EnvConfig, GraspPose, ReachFilter, ReachParams, Reacher};
use fastgrasp_grasp::{Grasp, ObjectFrame};
use nalgebra::{Rotation3, Vector3};

/// The reach check of an evaluation: the env (robot, joint-4 lock, scene) and the pipeline's
/// reach-filter settings.
pub struct ReachEval {
    filter: ReachFilter,
    /// Object x, y and table-top z of the check (m).
    placement: [f64; 3],
    /// Ranked candidates the pipeline's reach filter checks at most (`max_checks`).
    pub max_checks: usize,
}

impl std::fmt::Debug for ReachEval {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReachEval")
            .field("placement", &self.placement)
            .field("max_checks", &self.max_checks)
            .field("params", self.filter.params())
            .finish()
    }
}

impl ReachEval {
    /// A check over `cfg`'s robot and scene with `params`; `max_checks` ≥ 1.
    pub fn new(cfg: EnvConfig, params: ReachParams, max_checks: usize) -> Result<Self> {
        if max_checks == 0 {
            return Err(CvaeError::input(
                "pipeline.select.reach.max_checks",
                "must be at least 1",
            ));
        }
        let placement = fastgrasp_eval::reach_coverage::placement(&cfg);
        let filter = ReachFilter::new(cfg, params)
            .map_err(|e| CvaeError::Other(format!("reach check: {e}")))?;
        Ok(ReachEval {
            filter,
            placement,
            max_checks,
        })
    }

    /// The checker for one object (its scene compiled once).
    pub fn object(&self, model: &ObjectModel) -> Result<ObjectReach> {
        let [x, y, table_top] = self.placement;
        let reacher = self
            .filter
            .reacher(model, table_top)
            .map_err(|e| CvaeError::Other(format!("reach check of {}: {e}", model.id)))?;
        Ok(ObjectReach {
            reacher,
            centre: Vector3::new(x, y, table_top + model.rest_z),
        })
    }
}

/// Reach checks of one object's grasps.
pub struct ObjectReach {
    reacher: Reacher,
    /// Object-frame origin in the world (m).
    centre: Vector3<f64>,
}

/// Object yaw (rad) that turns the object-frame `robot_dir` (object → robot, horizontal) onto
/// the world's object → robot direction −y.
pub fn world_yaw(robot_dir: &Vector3<f64>) -> f64 {
    -std::f64::consts::FRAC_PI_2 - robot_dir.y.atan2(robot_dir.x)
}

impl ObjectReach {
    /// The world pose of the object-frame grasp `g` with the robot at `robot_dir`.
    fn world(&self, g: &Grasp<ObjectFrame>, robot_dir: &Vector3<f64>) -> GraspPose {
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), world_yaw(robot_dir)).into_inner();
        GraspPose {
            pos: self.centre + r * g.pos,
            rot: r * g.rotation_matrix(),
            qpos: g.qpos,
        }
    }

    /// Is the object-frame grasp `g` reachable with the robot at `robot_dir` from the object?
    pub fn reachable(&mut self, g: &Grasp<ObjectFrame>, robot_dir: &Vector3<f64>) -> bool {
        let pose = self.world(g, robot_dir);
        self.reacher.check(&pose).reachable
    }

    /// Render the robot reaching `g` (two views, `size` px each) into `png`; `Ok(false)`
    /// (nothing written) when the grasp is not reachable.
    pub fn picture(
        &mut self,
        g: &Grasp<ObjectFrame>,
        robot_dir: &Vector3<f64>,
        size: u32,
        png: &std::path::Path,
    ) -> Result<bool> {
        let pose = self.world(g, robot_dir);
        let res = self.reacher.check(&pose);
        let Some(sol) = res.grasp.filter(|_| res.reachable) else {
            return Ok(false);
        };
        self.reacher
            .picture(&sol, &pose, self.centre, world_yaw(robot_dir), size, png)
            .map_err(|e| CvaeError::Other(format!("picture {}: {e}", png.display())))?;
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_trial_direction_is_turned_onto_world_minus_y() {
        for k in 0..8 {
            let yaw = std::f64::consts::TAU * k as f64 / 8.0;
            // cvae eval's trial direction.
            let d = Vector3::new(yaw.sin(), -yaw.cos(), 0.0);
            let r = Rotation3::from_axis_angle(&Vector3::z_axis(), world_yaw(&d));
            let w = r * d;
            assert!(
                (w - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12,
                "{k}: {w}"
            );
        }
    }
}
