//! Guidance from a synthesized grasp dataset, filtered by whole-body reach: at each episode the
//! first validated grasp of the object (shard order) that `fastgrasp_env::reach` accepts at the
//! episode's object pose and table height becomes g. An oracle guidance (it knows the object's
//! identity and pose) that measures the robot and the guided demonstrator apart from the grasp
//! generator (`fastgrasp eval --guidance dataset:DIR`; docs/robot.md "reach").

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use fastgrasp_env::guidance::heuristic_at;
use fastgrasp_env::{
    EnvConfig, GraspPose, Guidance, GuidanceProvider, GuidanceRequest, ModelBank, ReachParams,
    Reacher,
};
use nalgebra::{Matrix3, Vector3};

use crate::reach_coverage::ObjectGrasp;

/// The validated grasps of object `id` in the dataset folder `dataset` (a `fastgrasp synth
/// --out` folder), object frame, at most `max` (0 = all); `None` when the dataset holds no shard
/// for that object.
pub fn dataset_grasps(
    dataset: &Path,
    id: &str,
    max: usize,
) -> fastgrasp_core::Result<Option<Vec<ObjectGrasp>>> {
    use fastgrasp_core::Error;
    let shards = dataset.join("shards");
    let suffix = format!("_{id}.npz");
    let rd = std::fs::read_dir(&shards).map_err(|e| Error::Input {
        path: shards.clone(),
        msg: format!("{e}: give a `fastgrasp synth --out` folder (it holds shards/)"),
    })?;
    let mut path = None;
    for e in rd {
        let e = e.map_err(|e| Error::io(&shards, e))?;
        let name = e.file_name().to_string_lossy().to_string();
        if name.ends_with(&suffix)
            && name.len() == suffix.len() + 4
            && name[..4].chars().all(|c| c.is_ascii_digit())
        {
            path = Some(e.path());
        }
    }
    let Some(path) = path else {
        return Ok(None);
    };
    let d = fastgrasp_synth::shard::read_shard(&path).map_err(|e| Error::Input {
        path: path.clone(),
        msg: e.to_string(),
    })?;
    let mut out = Vec::new();
    for k in 0..d.len() {
        if d.valid[k] != 1 {
            continue;
        }
        out.push(ObjectGrasp {
            pos: Vector3::from(d.pos[k]),
            rot: fastgrasp_core::matrix_from_euler(d.rot[k]),
            qpos: d.qpos[k],
        });
        if max > 0 && out.len() >= max {
            break;
        }
    }
    Ok(Some(out))
}

/// The dataset's grasps of every object of `objects` by id (objects without a shard get none).
pub fn load_dataset(
    dataset: &Path,
    objects: &[fastgrasp_core::ObjectModel],
    max: usize,
) -> fastgrasp_core::Result<HashMap<String, Vec<ObjectGrasp>>> {
    let mut m = HashMap::new();
    for o in objects {
        m.insert(
            o.id.clone(),
            dataset_grasps(dataset, &o.id, max)?.unwrap_or_default(),
        );
    }
    Ok(m)
}

/// [`GuidanceProvider`] over a dataset, reach-filtered per episode.
pub struct ReachableDatasetGuidance {
    bank: Arc<ModelBank>,
    index: HashMap<String, usize>,
    grasps: HashMap<String, Vec<ObjectGrasp>>,
    cfg: EnvConfig,
    params: ReachParams,
    name: String,
    /// Episodes that got a reachable dataset grasp / fell back to the heuristic guidance.
    pub reachable: AtomicU64,
    pub fallback: AtomicU64,
}

impl ReachableDatasetGuidance {
    /// A provider whose check is the reach follower's own (`follower.reach_params()`: the
    /// pre-grasp and the descent posed with its pre-shaped hand), for guidance it executes.
    pub fn for_follower(
        bank: Arc<ModelBank>,
        grasps: HashMap<String, Vec<ObjectGrasp>>,
        cfg: EnvConfig,
        follower: &crate::reach_follower::ReachFollowerParams,
    ) -> fastgrasp_core::Result<Self> {
        Self::new(bank, grasps, cfg, follower.reach_params())
    }

    /// A provider for the objects of `bank` (compiled with `cfg.robot`'s joint-4 lock).
    pub fn new(
        bank: Arc<ModelBank>,
        grasps: HashMap<String, Vec<ObjectGrasp>>,
        cfg: EnvConfig,
        params: ReachParams,
    ) -> fastgrasp_core::Result<Self> {
        params.validate()?;
        if (bank.q4() - cfg.robot.q4()).abs() > 1e-9 {
            return Err(fastgrasp_core::Error::config(
                "robot.joint4_lock",
                "the guidance's model bank and env config lock joint 4 differently",
            ));
        }
        let index = (0..bank.len())
            .map(|i| (bank.object(i).id.clone(), i))
            .collect();
        Ok(ReachableDatasetGuidance {
            bank,
            index,
            grasps,
            cfg,
            params,
            name: "dataset+reach".into(),
            reachable: AtomicU64::new(0),
            fallback: AtomicU64::new(0),
        })
    }

    /// The first reachable grasp of the request's object at its pose, world frame.
    fn reachable_grasp(&self, req: &GuidanceRequest<'_>) -> Option<Guidance> {
        let i = *self.index.get(&req.object.id)?;
        let grasps = self.grasps.get(&req.object.id)?;
        if grasps.is_empty() {
            return None;
        }
        let scene = self.bank.scene(i).ok()?;
        let table_top = req.object_pos[2] - req.object.rest_z;
        let mut reacher = Reacher::new(&scene, &self.cfg, table_top, self.params.clone()).ok()?;
        let c = Vector3::from(req.object_pos);
        let r: Matrix3<f64> = req.object_rot;
        for g in grasps {
            let pose = GraspPose {
                pos: c + r * g.pos,
                rot: r * g.rot,
                qpos: g.qpos,
            };
            if reacher.check(&pose).reachable {
                return Some(Guidance {
                    pos: [pose.pos.x, pose.pos.y, pose.pos.z],
                    rot: fastgrasp_core::euler_from_matrix(&pose.rot),
                    qpos: g.qpos,
                });
            }
        }
        None
    }
}

impl GuidanceProvider for ReachableDatasetGuidance {
    fn name(&self) -> &str {
        &self.name
    }
    fn guidance(&self, req: &GuidanceRequest<'_>) -> Guidance {
        match self.reachable_grasp(req) {
            Some(g) => {
                self.reachable.fetch_add(1, Ordering::Relaxed);
                g
            }
            None => {
                self.fallback.fetch_add(1, Ordering::Relaxed);
                heuristic_at(req.object_pos, req.object.dims_m, req.toward_robot)
            }
        }
    }
}
