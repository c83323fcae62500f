//! Synthesis for one object: the surface model, proposals (optimise → validate) in rounds until
//! K diverse valid grasps are kept or the rounds run out, and the object's shard arrays.
//! Deterministic by seed: proposal `j` of object `index` draws from
//! `seeded_rng(seed, Misc, 1<<48 | index<<24 | j)`, independent of threads and of resumes.

use fastgrasp_core::{ObjectModel, SeedStream, seeded_rng};
use fastgrasp_objects::{FullCloudConfig, full_cloud};

use crate::close::close_fingers;
use crate::config::SynthConfig;
use crate::diversity::select_diverse;
use crate::energy::{EnergyObject, closing_path_depth, support_depth};
use crate::error::SynthError;
use crate::hand::HandModel;
use crate::optimize::{grasp_terms, optimize};
use crate::resolve::resolve_penetration;
use crate::shard::ShardData;
use crate::surface::{ObjectSurface, check_mesh};
use crate::validation::Validator;

/// RNG stream index of proposal `j` of object `index` (`j = 0xFF_FFFF` is the object's own
/// stream: surface samples and cloud).
pub fn stream(index: usize, j: usize) -> u64 {
    (1u64 << 48) | ((index as u64 & 0xFF_FFFF) << 24) | (j as u64 & 0xFF_FFFF)
}

/// Wall time (s) one object spent in each stage of the pipeline (the synthesis profile:
/// `fastgrasp synth --json` key `stage_s`, `summary.md`).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct StageSeconds {
    /// Surface samples, cloud, validation scene and hand model.
    pub setup: f64,
    /// The energy descent ([`optimize`]).
    pub optimize: f64,
    /// Finger closing ([`close_fingers`]).
    pub close: f64,
    /// Penetration resolution ([`resolve_penetration`]) and the final energy terms.
    pub resolve: f64,
    /// The physics validation (squeeze, six directional tests, support depth).
    pub validate: f64,
    /// Diversity selection.
    pub diversity: f64,
}

impl StageSeconds {
    /// Add `other` stage by stage.
    pub fn add(&mut self, other: &StageSeconds) {
        self.setup += other.setup;
        self.optimize += other.optimize;
        self.close += other.close;
        self.resolve += other.resolve;
        self.validate += other.validate;
        self.diversity += other.diversity;
    }

    /// The sum over the stages (s).
    pub fn total(&self) -> f64 {
        self.setup + self.optimize + self.close + self.resolve + self.validate + self.diversity
    }

    /// `(name, seconds)` per stage, pipeline order.
    pub fn named(&self) -> [(&'static str, f64); 6] {
        [
            ("setup", self.setup),
            ("optimize", self.optimize),
            ("close", self.close),
            ("resolve", self.resolve),
            ("validate", self.validate),
            ("diversity", self.diversity),
        ]
    }
}

/// Run the whole per-object pipeline; `on_proposal` is called after each validated proposal.
pub fn synth_object(
    object: &ObjectModel,
    index: usize,
    cfg: &SynthConfig,
    on_proposal: &(dyn Fn() + Sync),
) -> Result<ShardData, SynthError> {
    synth_object_timed(object, index, cfg, on_proposal).map(|(d, _)| d)
}

/// [`synth_object`], also returning the wall time of each stage.
pub fn synth_object_timed(
    object: &ObjectModel,
    index: usize,
    cfg: &SynthConfig,
    on_proposal: &(dyn Fn() + Sync),
) -> Result<(ShardData, StageSeconds), SynthError> {
    let mut st = StageSeconds::default();
    let mut clock = std::time::Instant::now();
    let mut lap = |slot: &mut f64| {
        let now = std::time::Instant::now();
        *slot += (now - clock).as_secs_f64();
        clock = now;
    };
    check_mesh(object)?;
    fastgrasp_sim::robot_mjcf::validate_object(object)
        .map_err(|e| SynthError::object(&object.id, e.to_string()))?;
    let mut rng = seeded_rng(cfg.seed, SeedStream::Misc, stream(index, 0xFF_FFFF));
    let surface = ObjectSurface::new(object, cfg.surface.samples, cfg.surface.cell_m, &mut rng)?;
    let cloud = full_cloud(
        object,
        &FullCloudConfig {
            points: cfg.dataset.cloud_points,
            oversample: 8,
        },
        &mut rng,
    )
    .map_err(|e| SynthError::object(&object.id, e.to_string()))?;
    let mut validator = Validator::new(object, &cfg.validation)?;
    let mut hand = HandModel::new()?;
    let eobj = EnergyObject::new(
        &surface,
        cfg.surface.clearance_m,
        cfg.surface.support_plane.then_some(-object.rest_z),
    );
    lap(&mut st.setup);
    let k = cfg.dataset.grasps_per_object;
    let mut d = ShardData {
        cloud,
        ..Default::default()
    };
    let mut cands = Vec::new();
    let mut kept = Vec::new();
    let mut j = 0usize;
    for _round in 0..cfg.dataset.max_rounds {
        for _ in 0..cfg.dataset.proposals_per_round {
            let mut prng = seeded_rng(cfg.seed, SeedStream::Misc, stream(index, j));
            j += 1;
            let mut p = optimize(&mut hand, &eobj, cfg, &mut prng);
            lap(&mut st.optimize);
            if cfg.close.enabled {
                let c = close_fingers(
                    &mut hand,
                    &mut validator,
                    &surface,
                    &p.grasp,
                    &cfg.close,
                    eobj.support_z,
                );
                if c.passes > 0 {
                    p.grasp = c.grasp;
                }
            }
            lap(&mut st.close);
            if cfg.resolve.enabled {
                let res = resolve_penetration(&mut hand, &mut validator, &p.grasp, &cfg.resolve);
                if res.passes > 0 {
                    p.grasp = res.grasp;
                }
            }
            // Energy terms of the grasp as validated (the stages above may have moved it).
            p.terms = grasp_terms(&mut hand, &eobj, &p.grasp);
            p.energy = p.terms.total(&cfg.energy);
            lap(&mut st.resolve);
            let mut v = validator.validate(&p.grasp);
            if let Some(z0) = eobj.support_z {
                // The table: a hand point deeper below it than the penetration bound fails.
                let shape = hand.shape(&p.grasp.qpos);
                let rot = p.grasp.rotation_matrix();
                let depth =
                    support_depth(&hand, &shape, &rot, &p.grasp.pos, z0).max(closing_path_depth(
                        &mut hand,
                        &p.grasp.qpos,
                        &rot,
                        &p.grasp.pos,
                        z0,
                        cfg.surface.closing_path_start,
                        cfg.surface.closing_path_checks,
                    ));
                if depth > cfg.validation.max_penetration_m {
                    v.valid = false;
                    v.fail_reason = crate::FailReason::Penetration;
                    v.penetration_mm = v.penetration_mm.max(depth * 1e3);
                }
            }
            d.object_index.push(index as i64);
            d.pos.push([p.grasp.pos.x, p.grasp.pos.y, p.grasp.pos.z]);
            d.rot.push(p.grasp.rot);
            d.rot6d.push(p.grasp.rot6d());
            d.qpos.push(p.grasp.qpos);
            d.energy.push(p.terms.to_array());
            d.valid.push(u8::from(v.valid));
            d.fail_reason.push(v.fail_reason.code());
            d.penetration_mm.push(v.penetration_mm);
            d.max_displacement_mm.push(v.max_displacement_mm);
            cands.push((p.grasp, p.energy, v.valid));
            lap(&mut st.validate);
            on_proposal();
        }
        kept = select_diverse(&cands, k, &cfg.diversity);
        lap(&mut st.diversity);
        if kept.len() >= k {
            break;
        }
    }
    d.kept = vec![0; d.pos.len()];
    for i in kept {
        d.kept[i] = 1;
    }
    Ok((d, st))
}
