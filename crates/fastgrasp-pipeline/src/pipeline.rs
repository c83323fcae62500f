//! The grasp pipeline of one episode (paper §IV-B → §IV-C → §IV-D): point cloud → K candidates
//! → executability + collision filters → score (ES / FS / GDC / GWC) or random pick → the
//! guidance g (palm pose + 16 joints, world frame) the policy observes and is rewarded on.
//!
//! One [`GraspPipeline`] serves every env of a run: it is a [`GuidanceProvider`] (training and
//! evaluation, where the object's mesh gives the cloud) and a [`CloudGuidance`] (deployment,
//! where the camera gives it). Each episode's randomness comes from (seed, env, episode), so a
//! run is the same whatever the thread count.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use fastgrasp_core::{ObjectModel, SeedStream, seeded_rng};
use fastgrasp_env::guidance::heuristic_at;
use fastgrasp_env::{CloudGuidance, Guidance, GuidanceProvider, GuidanceRequest, check_cloud};
use fastgrasp_grasp::{Grasp, SelectionMode, SelectionParams, Selector, WorldFrame};
use nalgebra::Vector3;
use rand::RngExt;

use crate::cloud::{self, CloudConfig, CloudKind};
use crate::error::{PipelineError, Result};
use crate::refine::{GuidanceRefineConfig, GuidanceRefiner, ObjectPose};
use crate::sampler::{CandidateSampler, SampleRequest};
use fastgrasp_cvae::{RefinedChoice, keep_reachable, lowest_energy};

/// Parameters of the pipeline (the `[pipeline]` table of a training preset, minus the source).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SelectionConfig {
    /// Candidates per episode (paper: 150 latent samples).
    pub candidates: usize,
    /// `es` (ours), `fs` (TS+FS), `gdc` (w/o GWC), `gwc` (w/o GDC), `random`.
    pub selection: String,
    /// Full or partial cloud (Table I).
    pub cloud: CloudKind,
    /// Cloud construction.
    pub cloud_params: CloudConfig,
    /// Seed of the pipeline's per-episode randomness (cloud sampling, latents, random pick).
    pub seed: u64,
    /// Half-angle of the executability filter's forward cone around −robot_dir (deg): 90
    /// (default, the paper's "rotations exceeding 90 degrees are filtered", so top-down grasps
    /// pass and the reach filter judges them); the shipped pre-fix policies pin 60.
    pub forward_cone_deg: f64,
    /// The collision filter (§IV-C "collision detection filtering").
    pub collision: CollisionConfig,
    /// Test-time refinement of the best candidates against the object (off by default;
    /// docs/decisions.md "guidance refinement").
    pub refine: GuidanceRefineConfig,
    /// The whole-body reach filter of the executability step (§IV-C: "grasps requiring the
    /// arm to circumvent the object"; docs/robot.md "reach").
    pub reach: ReachSelectConfig,
}

/// The `[pipeline.select.reach]` table: after scoring, the candidates are taken in rank order
/// (the ES choice first, then the filter-passing ones by score, then the rest) and the first
/// that `fastgrasp_env::reach` accepts at the episode's object pose becomes g; when none of the
/// first `max_checks` is reachable the scored choice stays (counted in
/// `PipelineStats::reach_fell_back`). Needs the table top: from the object's pose in training
/// and evaluation, from the deployed loop on a robot (`CloudGuidance::guidance_on_table`);
/// `guidance_from_cloud` alone skips it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReachSelectConfig {
    /// Apply the reach filter (default on; the shipped pre-fix policies pin it off).
    pub enabled: bool,
    /// Ranked candidates checked per episode at most.
    pub max_checks: usize,
    /// IK and contact parameters of the check.
    pub params: fastgrasp_env::ReachParams,
}

impl Default for ReachSelectConfig {
    fn default() -> Self {
        ReachSelectConfig {
            enabled: true,
            max_checks: 16,
            params: fastgrasp_env::ReachParams::default(),
        }
    }
}

impl SelectionConfig {
    /// The §IV-C filter and selection parameters this table sets (forward cone, collision
    /// filter, fallback); the rest at `SelectionParams::default()`. `cvae eval` uses the same.
    pub fn selection_params(&self) -> SelectionParams {
        let mut params = SelectionParams::default();
        params.filters.executability.cone_half_angle_rad = self.forward_cone_deg.to_radians();
        params.filters.collision.include_palm_corners = self.collision.palm_corners;
        params.filters.collision.margin_m = -self.collision.clearance_m;
        params.fallback_by_clearance = self.collision.clearance_fallback;
        params
    }
}

impl Default for SelectionConfig {
    fn default() -> Self {
        SelectionConfig {
            candidates: 150,
            selection: "es".into(),
            cloud: CloudKind::Full,
            cloud_params: CloudConfig::default(),
            seed: 0,
            forward_cone_deg: 90.0,
            collision: CollisionConfig::default(),
            refine: GuidanceRefineConfig::default(),
            reach: ReachSelectConfig::default(),
        }
    }
}

/// The `[pipeline.select.collision]` table: which hand points must stay above the object's
/// lowest point (≈ the supporting table top) and by how much (docs/decisions.md "collision
/// filter of the pipeline").
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CollisionConfig {
    /// Test the 8 corners of the palm box as well as the 4 fingertips and the palm centre.
    pub palm_corners: bool,
    /// Clearance the tested points keep above the object's lowest point (m): the fingertip
    /// sites sit at the centre of ≈ 1 cm-radius pads.
    pub clearance_m: f64,
    /// When no candidate passes, take the forward one whose hand stays highest (instead of
    /// the best-scoring forward one, which may reach through the table).
    pub clearance_fallback: bool,
}

impl Default for CollisionConfig {
    fn default() -> Self {
        CollisionConfig {
            palm_corners: true,
            clearance_m: 0.01,
            clearance_fallback: true,
        }
    }
}

impl SelectionConfig {
    /// The parsed selection mode; the error names the key and the accepted values.
    pub fn mode(&self) -> Result<SelectionMode> {
        SelectionMode::parse(&self.selection).ok_or_else(|| {
            PipelineError::value(
                "pipeline.selection",
                format!("`{}`", self.selection),
                "use es, fs, gdc, gwc or random",
            )
        })
    }

    /// Check ranges; errors name the key.
    pub fn validate(&self) -> Result<()> {
        self.mode()?;
        if self.candidates == 0 {
            return Err(PipelineError::config(
                "pipeline.candidates",
                "must be ≥ 1 (paper: 150)",
            ));
        }
        if self.cloud_params.points == 0 || self.cloud_params.dense_samples == 0 {
            return Err(PipelineError::config(
                "pipeline.cloud_params.points and dense_samples",
                "must be ≥ 1",
            ));
        }
        if !self.collision.clearance_m.is_finite() {
            return Err(PipelineError::config(
                "pipeline.select.collision.clearance_m",
                "must be finite (m)",
            ));
        }
        if !(self.forward_cone_deg.is_finite() && (0.0..=180.0).contains(&self.forward_cone_deg)) {
            return Err(PipelineError::config(
                "pipeline.select.forward_cone_deg",
                "must be in [0, 180] (deg)",
            ));
        }
        if self.reach.max_checks == 0 || self.reach.max_checks > 1024 {
            return Err(PipelineError::config(
                "pipeline.select.reach.max_checks",
                "must be in 1..=1024",
            ));
        }
        self.reach
            .params
            .validate()
            .map_err(|source| PipelineError::Reach {
                what: "pipeline.select",
                source,
            })?;
        self.refine.validate()
    }
}

/// Counters of a pipeline's life (read them for logs).
#[derive(Debug, Default, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PipelineStats {
    /// Episodes served.
    pub episodes: u64,
    /// Episodes where no candidate passed the filters (the best unfiltered one was used).
    pub fell_back: u64,
    /// Episodes where the pipeline failed (cloud, sampler or selection error) and the
    /// heuristic guidance stood in. Should stay 0; a non-zero count is logged.
    pub errors: u64,
    /// Mean number of candidates that passed both filters (over served episodes).
    pub mean_passed: f64,
    /// Episodes whose guidance was refined (`[pipeline.select.refine]`).
    pub refined: u64,
    /// Mean deepest hand–object contact of the chosen guidance before / after its refinement
    /// (mm, over refined episodes; 0 without refinement).
    pub refined_depth_before_mm: f64,
    pub refined_depth_after_mm: f64,
    /// Mean refinement wall time per refined episode (ms).
    pub refine_ms: f64,
    /// Episodes whose guidance went through the reach filter, and those where none of the
    /// checked candidates was reachable (the scored choice stayed).
    pub reach_episodes: u64,
    pub reach_fell_back: u64,
    /// Mean candidates checked and mean reach wall time per filtered episode (ms).
    pub reach_mean_checked: f64,
    pub reach_ms: f64,
}

/// An object's dense object-frame surface sample (m) and its surface area (m²).
type DenseSurface = Arc<(Vec<[f64; 3]>, f64)>;

/// The one pipeline object of a run.
pub struct GraspPipeline {
    cfg: SelectionConfig,
    mode: SelectionMode,
    sampler: Arc<dyn CandidateSampler>,
    selectors: Vec<Mutex<Selector>>,
    dense: Mutex<HashMap<String, DenseSurface>>,
    episodes: AtomicU64,
    fell_back: AtomicU64,
    errors: AtomicU64,
    passed_sum: AtomicU64,
    refiner: Option<GuidanceRefiner>,
    /// Refined episodes, Σ depth before (µm), Σ depth after (µm), Σ wall time (µs).
    refine_sums: [AtomicU64; 4],
    deploy_episode: AtomicU64,
    last_error: Mutex<Option<String>>,
    name: String,
    /// The reach filter ([`Self::with_reach`]); `None` = no reach filtering.
    reach: Option<fastgrasp_env::ReachFilter>,
    /// The object of the reach filter's scene when no object is given (a robot): the check
    /// moves the object out of the way, so any object compiles the same robot and table.
    reach_probe: ObjectModel,
    /// Reach-filtered episodes, fell back, Σ checked, Σ wall time (µs).
    reach_sums: [AtomicU64; 4],
}

/// Mix (seed, env, episode) into one 64-bit seed: the seed of an episode's cloud, latents and
/// random pick (public so that replays, e.g. `fastgrasp eval record`, redraw the same ones).
pub fn episode_seed(seed: u64, env: usize, episode: u64) -> u64 {
    let mut r = seeded_rng(seed ^ episode.rotate_left(32), SeedStream::Misc, env as u64);
    r.random()
}

/// A stable 64-bit hash of an object id (FNV-1a), for its dense-cloud seed.
fn id_hash(id: &str) -> u64 {
    id.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The reach check's pose of a world-frame grasp.
fn grasp_pose(g: &Grasp<WorldFrame>) -> fastgrasp_env::GraspPose {
    fastgrasp_env::GraspPose {
        pos: g.pos,
        rot: fastgrasp_core::matrix_from_euler(g.rot),
        qpos: g.qpos,
    }
}

impl GraspPipeline {
    /// A pipeline over `sampler` with `slots` selectors (one per worker thread is enough).
    pub fn new(
        cfg: SelectionConfig,
        sampler: Arc<dyn CandidateSampler>,
        slots: usize,
    ) -> Result<Self> {
        cfg.validate()?;
        let mode = cfg.mode()?;
        let params = cfg.selection_params();
        let selectors = (0..slots.max(1))
            .map(|_| {
                Selector::new(params)
                    .map(Mutex::new)
                    .map_err(PipelineError::Selector)
            })
            .collect::<Result<Vec<_>>>()?;
        let refiner = if cfg.refine.enabled {
            Some(GuidanceRefiner::new(cfg.refine.clone())?)
        } else {
            None
        };
        let name = format!(
            "{}+{}/{}{}",
            sampler.name(),
            mode.name(),
            cfg.cloud.as_str(),
            if refiner.is_some() { "+refine" } else { "" }
        );
        Ok(GraspPipeline {
            cfg,
            mode,
            sampler,
            selectors,
            dense: Mutex::new(HashMap::new()),
            episodes: AtomicU64::new(0),
            fell_back: AtomicU64::new(0),
            errors: AtomicU64::new(0),
            passed_sum: AtomicU64::new(0),
            refiner,
            refine_sums: Default::default(),
            deploy_episode: AtomicU64::new(0),
            last_error: Mutex::new(None),
            name,
            reach: None,
            reach_probe: fastgrasp_sim::primitives::probe_object(),
            reach_sums: Default::default(),
        })
    }

    /// Turn the reach filter on for the robot of `env` when `[pipeline.select.reach] enabled`
    /// (its joint-4 lock, action box and scene layout; no-op otherwise).
    pub fn with_reach(mut self, env: &fastgrasp_env::EnvConfig) -> Result<Self> {
        if self.cfg.reach.enabled {
            self.reach = Some(
                fastgrasp_env::ReachFilter::new(env.clone(), self.cfg.reach.params.clone())
                    .map_err(|source| PipelineError::Reach {
                        what: "pipeline.select.reach",
                        source,
                    })?,
            );
            self.name += "+reach";
        }
        Ok(self)
    }

    /// The configuration.
    pub fn config(&self) -> &SelectionConfig {
        &self.cfg
    }

    /// Counters so far.
    pub fn stats(&self) -> PipelineStats {
        let episodes = self.episodes.load(Ordering::Relaxed);
        let n_ref = self.refine_sums[0].load(Ordering::Relaxed);
        let per_ref = |i: usize| {
            if n_ref > 0 {
                self.refine_sums[i].load(Ordering::Relaxed) as f64 / n_ref as f64
            } else {
                0.0
            }
        };
        PipelineStats {
            episodes,
            fell_back: self.fell_back.load(Ordering::Relaxed),
            errors: self.errors.load(Ordering::Relaxed),
            mean_passed: if episodes > 0 {
                self.passed_sum.load(Ordering::Relaxed) as f64 / episodes as f64
            } else {
                0.0
            },
            refined: n_ref,
            refined_depth_before_mm: per_ref(1) * 1e-3,
            refined_depth_after_mm: per_ref(2) * 1e-3,
            refine_ms: per_ref(3) * 1e-3,
            reach_episodes: self.reach_sums[0].load(Ordering::Relaxed),
            reach_fell_back: self.reach_sums[1].load(Ordering::Relaxed),
            reach_mean_checked: {
                let n = self.reach_sums[0].load(Ordering::Relaxed);
                if n > 0 {
                    self.reach_sums[2].load(Ordering::Relaxed) as f64 / n as f64
                } else {
                    0.0
                }
            },
            reach_ms: {
                let n = self.reach_sums[0].load(Ordering::Relaxed);
                if n > 0 {
                    self.reach_sums[3].load(Ordering::Relaxed) as f64 / n as f64 * 1e-3
                } else {
                    0.0
                }
            },
        }
    }

    /// The last pipeline error (when `stats().errors > 0`).
    pub fn last_error(&self) -> Option<String> {
        self.last_error.lock().ok().and_then(|e| e.clone())
    }

    /// The dense object-frame surface sample of `object` and its area (cached per id; its
    /// seed depends on the id alone).
    fn dense_of(&self, object: &ObjectModel) -> Result<DenseSurface> {
        if let Some(d) = self
            .dense
            .lock()
            .map_err(|e| PipelineError::lock("dense cloud cache", e))?
            .get(&object.id)
        {
            return Ok(d.clone());
        }
        let mut rng = seeded_rng(id_hash(&object.id), SeedStream::Objects, 0);
        let pts = cloud::dense_surface(object, self.cfg.cloud_params.dense_samples, &mut rng)?;
        let d = Arc::new((pts, cloud::surface_area(object)));
        self.dense
            .lock()
            .map_err(|e| PipelineError::lock("dense cloud cache", e))?
            .insert(object.id.clone(), d.clone());
        Ok(d)
    }

    /// Candidates and the chosen guidance for a cloud (world frame), `slot` picking the
    /// selector. Returns the guidance, the candidates and the chosen index. With
    /// `[pipeline.select.refine]` enabled and the object's pose given, the guidance is the
    /// refined choice among the refined `top_k` best candidates (the returned candidates stay
    /// unrefined; the index is that of the candidate whose refinement was chosen).
    pub fn select_for_cloud(
        &self,
        slot: usize,
        cloud_world: &[[f64; 3]],
        toward_robot: [f64; 3],
        seed: u64,
        object: Option<ObjectPose<'_>>,
    ) -> Result<(Guidance, Vec<Grasp<WorldFrame>>, usize)> {
        let table_top = object.as_ref().map(|p| p.pos[2] - p.object.rest_z);
        self.select_inner(slot, cloud_world, toward_robot, seed, object, table_top)
    }

    /// [`Self::select_for_cloud`] on a robot: no object pose (no refinement), the reach filter
    /// checks against a table whose top is at `table_top` (m, world).
    pub fn select_on_table(
        &self,
        slot: usize,
        cloud_world: &[[f64; 3]],
        toward_robot: [f64; 3],
        seed: u64,
        table_top: f64,
    ) -> Result<(Guidance, Vec<Grasp<WorldFrame>>, usize)> {
        if !table_top.is_finite() {
            return Err(PipelineError::Cloud(format!(
                "the table top is {table_top}; set loop.table_top_m or give a finite cloud"
            )));
        }
        self.select_inner(slot, cloud_world, toward_robot, seed, None, Some(table_top))
    }

    fn select_inner(
        &self,
        slot: usize,
        cloud_world: &[[f64; 3]],
        toward_robot: [f64; 3],
        seed: u64,
        object: Option<ObjectPose<'_>>,
        table_top: Option<f64>,
    ) -> Result<(Guidance, Vec<Grasp<WorldFrame>>, usize)> {
        check_cloud(cloud_world).map_err(|e| PipelineError::Cloud(e.to_string()))?;
        let cands = self.sampler.sample(&SampleRequest {
            cloud_world,
            n: self.cfg.candidates,
            seed,
        })?;
        if cands.is_empty() {
            return Err(PipelineError::NoCandidates {
                sampler: self.sampler.name(),
            });
        }
        let robot_dir = Vector3::from(toward_robot);
        // The refinement needs the object's mesh (training / evaluation only).
        let refiner = self.refiner.as_ref().zip(object);
        let mut ranked = Vec::new();
        let mut reacher: Option<fastgrasp_env::Reacher> = None;
        let (mut chosen, passed, fell_back) = if self.mode == SelectionMode::Random {
            let mut rng = seeded_rng(seed, SeedStream::Policy, 1);
            let c = rng.random_range(0..cands.len());
            ranked.push(c);
            (c, 0, false)
        } else {
            let mut sel = self.selectors[slot % self.selectors.len()]
                .lock()
                .map_err(|e| PipelineError::lock("selector lock", e))?;
            let s = sel
                .select(cloud_world, &cands, self.mode, robot_dir)
                .map_err(|source| PipelineError::Selection {
                    what: "grasp selection",
                    source,
                })?;
            let mut c = s.chosen.ok_or(PipelineError::Unscored)?;
            // Reach-aware refinement wants the first `top_k` reachable, else the first.
            let want = match refiner {
                Some((r, _)) if r.config().reach_aware => r.config().top_k.max(1),
                _ => 1,
            };
            let mut reachable = Vec::new();
            if let (Some(reach), Some(table_top)) = (&self.reach, table_top) {
                let scene_object = object.as_ref().map_or(&self.reach_probe, |p| p.object);
                let (found, r) = self.reachable_ranked(
                    reach,
                    scene_object,
                    table_top,
                    &cands,
                    &s.top_k(self.cfg.reach.max_checks),
                    want,
                )?;
                reachable = found;
                reacher = Some(r);
                c = reachable.first().copied().unwrap_or(c);
            }
            if let Some((r, _)) = refiner {
                if r.config().reach_aware && !reachable.is_empty() {
                    ranked = reachable;
                } else {
                    ranked = s.top_k(r.config().top_k);
                    // The reach filter's pick leads the refinement's list.
                    ranked.retain(|&i| i != c);
                    ranked.insert(0, c);
                    ranked.truncate(r.config().top_k.max(1));
                }
            }
            (c, s.n_passed, s.fell_back)
        };
        self.passed_sum.fetch_add(passed as u64, Ordering::Relaxed);
        if fell_back {
            self.fell_back.fetch_add(1, Ordering::Relaxed);
        }
        let mut g = cands[chosen];
        if let Some((r, pose)) = refiner {
            let top: Vec<Grasp<WorldFrame>> = ranked.iter().map(|&i| cands[i]).collect();
            let refined = r.refine(&pose, &top)?;
            // Reach-aware: choose among the refined that stay reachable (all when none does).
            let keep = match reacher.as_mut().filter(|_| r.config().reach_aware) {
                Some(rch) => keep_reachable(
                    &refined
                        .grasps
                        .iter()
                        .map(|g| rch.check(&grasp_pose(g)).reachable)
                        .collect::<Vec<_>>(),
                ),
                None => (0..top.len()).collect(),
            };
            let mut pick = keep[0];
            if keep.len() > 1 && r.config().choose == RefinedChoice::Energy {
                let e: Vec<f64> = keep.iter().map(|&j| refined.energy[j]).collect();
                pick = keep[lowest_energy(&e)];
            } else if keep.len() > 1 {
                let mut sel = self.selectors[slot % self.selectors.len()]
                    .lock()
                    .map_err(|e| PipelineError::lock("selector lock", e))?;
                let kept: Vec<Grasp<WorldFrame>> =
                    keep.iter().map(|&j| refined.grasps[j]).collect();
                let s = sel
                    .select(cloud_world, &kept, self.mode, robot_dir)
                    .map_err(|source| PipelineError::Selection {
                        what: "grasp selection (refined)",
                        source,
                    })?;
                pick = keep[s.chosen.unwrap_or(0)];
            }
            chosen = ranked[pick];
            g = refined.grasps[pick];
            let um = |m: f64| (m.max(0.0) * 1e6).round() as u64;
            self.refine_sums[0].fetch_add(1, Ordering::Relaxed);
            self.refine_sums[1].fetch_add(um(refined.depth_before_m[pick]), Ordering::Relaxed);
            self.refine_sums[2].fetch_add(um(refined.depth_after_m[pick]), Ordering::Relaxed);
            self.refine_sums[3].fetch_add((refined.ms * 1e3).round() as u64, Ordering::Relaxed);
        }
        let guidance = Guidance {
            pos: [g.pos.x, g.pos.y, g.pos.z],
            rot: g.rot,
            qpos: g.qpos,
        };
        Ok((guidance, cands, chosen))
    }

    /// The first `want` of `ranked` (rank order) that the whole-body reach check accepts with
    /// the object at `pose` (its table top = object height − resting height; empty when none
    /// is), and the checker (reused for the refined grasps).
    fn reachable_ranked(
        &self,
        reach: &fastgrasp_env::ReachFilter,
        scene_object: &ObjectModel,
        table_top: f64,
        cands: &[Grasp<WorldFrame>],
        ranked: &[usize],
        want: usize,
    ) -> Result<(Vec<usize>, fastgrasp_env::Reacher)> {
        let t0 = std::time::Instant::now();
        let mut reacher =
            reach
                .reacher(scene_object, table_top)
                .map_err(|source| PipelineError::Reach {
                    what: "reach filter",
                    source,
                })?;
        let mut found = Vec::new();
        let mut checked = 0u64;
        for &i in ranked {
            checked += 1;
            if reacher.check(&grasp_pose(&cands[i])).reachable {
                found.push(i);
                if found.len() >= want {
                    break;
                }
            }
        }
        self.reach_sums[0].fetch_add(1, Ordering::Relaxed);
        if found.is_empty() {
            self.reach_sums[1].fetch_add(1, Ordering::Relaxed);
        }
        self.reach_sums[2].fetch_add(checked, Ordering::Relaxed);
        self.reach_sums[3].fetch_add(t0.elapsed().as_micros() as u64, Ordering::Relaxed);
        Ok((found, reacher))
    }

    /// [`Self::select_for_cloud`] for the episode `req` (its env slot, robot direction and, for
    /// the refinement, its object and pose) on the episode cloud `cloud_world`.
    pub fn select_for_episode(
        &self,
        req: &GuidanceRequest<'_>,
        cloud_world: &[[f64; 3]],
        seed: u64,
    ) -> Result<(Guidance, Vec<Grasp<WorldFrame>>, usize)> {
        let pose = ObjectPose {
            object: req.object,
            pos: req.object_pos,
            rot: &req.object_rot,
        };
        self.select_for_cloud(
            req.env_index,
            cloud_world,
            req.toward_robot,
            seed,
            Some(pose),
        )
    }

    /// The episode cloud of a guidance request (world frame).
    pub fn cloud_for(&self, req: &GuidanceRequest<'_>, seed: u64) -> Result<Vec<[f64; 3]>> {
        let d = self.dense_of(req.object)?;
        let mut rng = seeded_rng(seed, SeedStream::Misc, 2);
        cloud::episode_cloud(
            &d.0,
            d.1,
            req.object_pos,
            &req.object_rot,
            self.cfg.cloud,
            req.camera_pos,
            &self.cfg.cloud_params,
            &mut rng,
        )
    }

    fn record_error(&self, e: String) {
        self.errors.fetch_add(1, Ordering::Relaxed);
        if let Ok(mut l) = self.last_error.lock() {
            *l = Some(e);
        }
    }
}

impl GuidanceProvider for GraspPipeline {
    fn name(&self) -> &str {
        &self.name
    }

    /// §IV-B/C for a training or evaluation episode. A failure (which the tests keep at zero)
    /// is counted in [`PipelineStats::errors`] and the heuristic guidance stands in, so a long
    /// training run is never killed by one bad episode.
    fn guidance(&self, req: &GuidanceRequest<'_>) -> Guidance {
        self.guidance_with_cloud(req).0
    }

    /// [`Self::guidance`] and the episode's cloud (world frame) it selected from.
    fn guidance_with_cloud(
        &self,
        req: &GuidanceRequest<'_>,
    ) -> (Guidance, Option<fastgrasp_env::guidance::PerceivedCloud>) {
        self.episodes.fetch_add(1, Ordering::Relaxed);
        let seed = episode_seed(self.cfg.seed, req.env_index, req.episode);
        let fallback = |e: &dyn std::fmt::Display| {
            self.record_error(format!("object `{}`: {e}", req.object.id));
            heuristic_at(req.object_pos, req.object.dims_m, req.toward_robot)
        };
        match self.cloud_for(req, seed) {
            Ok(c) => {
                let g = match self.select_for_episode(req, &c, seed) {
                    Ok((g, _, _)) => g,
                    Err(e) => fallback(&e),
                };
                let kind = self.cfg.cloud;
                (
                    g,
                    Some(fastgrasp_env::guidance::PerceivedCloud { points: c, kind }),
                )
            }
            Err(e) => (fallback(&e), None),
        }
    }
}

impl CloudGuidance for GraspPipeline {
    fn name(&self) -> &str {
        &self.name
    }
    fn guidance_from_cloud(
        &mut self,
        cloud_world: &[[f64; 3]],
        toward_robot: [f64; 3],
    ) -> fastgrasp_core::Result<Guidance> {
        let seed = self.next_deploy_seed();
        self.select_for_cloud(0, cloud_world, toward_robot, seed, None)
            .map(|r| r.0)
            .map_err(fastgrasp_core::Error::from)
    }
    fn guidance_on_table(
        &mut self,
        cloud_world: &[[f64; 3]],
        toward_robot: [f64; 3],
        table_top: f64,
    ) -> fastgrasp_core::Result<Guidance> {
        let seed = self.next_deploy_seed();
        self.select_on_table(0, cloud_world, toward_robot, seed, table_top)
            .map(|r| r.0)
            .map_err(fastgrasp_core::Error::from)
    }
}

impl GraspPipeline {
    /// Count a deployed episode and return its seed (the run seed and the episode number).
    fn next_deploy_seed(&self) -> u64 {
        self.episodes.fetch_add(1, Ordering::Relaxed);
        let ep = self.deploy_episode.fetch_add(1, Ordering::Relaxed) + 1;
        episode_seed(self.cfg.seed, 0, ep)
    }
}
