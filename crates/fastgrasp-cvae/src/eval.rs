//! Evaluation of the generator (issue 6 / §IV-B): on held-out objects, sample candidates from
//! the object's cloud, validate them with the synthesis 6-direction MuJoCo test
//! (`fastgrasp_synth::Validator`), measure penetration and diversity, then run the §IV-C
//! selection (filters + ES ranking) and validate the top-1 choice, the grasp the policy gets.
//!
//! Per object: trial 0 validates every one of the `n` samples (raw rate, the rate among
//! candidates passing the filters, penetration, diversity, coverage of the object's dataset
//! grasps); each of the `trials` trials (trial 0 included) draws `n` samples with its own seed,
//! sets the robot direction to `−y` rotated by `2π·t/trials` about z (the object seen from
//! every side) and validates the ES top-1.
//!
//! With a refinement (`EvalParams::refine`, `cvae eval --refine`; `refine.rs`) the same samples
//! are also refined against the object and the refined candidates go through the same
//! filters, ES selection and validation: the `refined_*` figures, beside the unrefined ones.
//! The validation is the same `Validator` with the same parameters for both.
//! Refining every sample costs ≈ 35 ms × n per trial; `EvalParams::refine_all_trials` limits
//! that to the first K trials (the `refined_*` top-1 figures are then over K trials; K = 0
//! leaves them out) while the policy pipeline's refined choice (`refined_choice_top1_valid_rate`:
//! the ES ranking's `refine_top_k` best refined, the ES choice among them validated; one
//! refinement per trial for `refine_top_k` = 1) is still measured on every trial.

use crate::augment::partial_view;
use crate::config::CloudKind;
use crate::dataset::GraspDataset;
use crate::diversity::{coverage, mean_pairwise};
use crate::error::{CvaeError, Result};
use crate::refine::{RefineConfig, RefinedChoice, Refiner, lowest_energy};
use crate::sampler::CvaeSampler;
use fastgrasp_core::ObjectModel;
use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_grasp::{Grasp, ObjectFrame, SelectionMode, SelectionParams, Selector};
use fastgrasp_synth::{ValidationParams, Validator};
use nalgebra::Vector3;
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

use crate::eval_bins::GroupFigures;
use crate::eval_reach::ReachEval;

/// Per-object reach counts over the trials.
#[derive(Default)]
struct ReachCounts {
    top1_reachable: usize,
    top1_valid_reachable: usize,
    choice_reachable: usize,
    choice_valid: usize,
    choice_valid_reachable: usize,
}

/// Evaluation settings.
#[derive(Debug, Clone)]
pub struct EvalParams {
    /// Candidates per cloud (the paper's 150).
    pub n: usize,
    /// Selection trials per object (robot directions around the object).
    pub trials: usize,
    /// Seed of the samples.
    pub seed: u64,
    /// Which cloud the sampler sees (`Partial`: the single-view approximation of `augment.rs`).
    pub cloud: CloudKind,
    pub validation: ValidationParams,
    pub selection: SelectionParams,
    /// Also evaluate the refined samples (None: unrefined figures only).
    pub refine: Option<RefineConfig>,
    /// With `refine`: refine all `n` samples in the first this-many trials only (trial 0's
    /// samples give the refined raw figures; 0 = none, those figures are then `None`);
    /// `usize::MAX`: every trial.
    pub refine_all_trials: usize,
    /// With `refine`: how many of the ES ranking's best candidates the pipeline's choice
    /// refines before choosing again among them (`[pipeline.select.refine] top_k`; ≥ 1).
    pub refine_top_k: usize,
    /// With `refine_top_k` > 1: how the choice among the refined is made
    /// (`[pipeline.select.refine] choose`).
    pub refine_choose: RefinedChoice,
    /// Whole-body reach check of the choices (`eval_reach.rs`; None: not measured). With it the
    /// pipeline's choice is the first reachable of the ES ranking's `max_checks` best (the
    /// ES choice when none is), as `[pipeline.select.reach]` makes it, and the refinement
    /// starts from that choice.
    pub reach: Option<Arc<ReachEval>>,
    /// With `reach` and `refine`: refine the ranking's first `refine_top_k` *reachable*
    /// candidates and choose among the refined ones that stay reachable
    /// (`[pipeline.select.refine] reach_aware`).
    pub refine_reach_aware: bool,
}

impl Default for EvalParams {
    fn default() -> Self {
        EvalParams {
            n: 150,
            trials: 4,
            seed: 0,
            cloud: CloudKind::Full,
            validation: ValidationParams::default(),
            selection: SelectionParams::default(),
            refine: None,
            refine_all_trials: usize::MAX,
            refine_top_k: 1,
            refine_choose: RefinedChoice::Es,
            reach: None,
            refine_reach_aware: false,
        }
    }
}

/// Per-object figures.
#[derive(Debug, Clone, Serialize)]
pub struct ObjectEval {
    pub id: String,
    pub difficulty: String,
    /// Resting height of the object (m; the library's `dims_m[2]`).
    pub height_m: f64,
    /// Raw samples validated (trial 0's `n`).
    pub samples: usize,
    pub raw_valid_rate: f64,
    /// Valid fraction among trial-0 candidates that passed both filters (None: none passed).
    pub filtered_valid_rate: Option<f64>,
    pub filtered_count: usize,
    pub top1_valid: usize,
    pub top1_trials: usize,
    pub fell_back: usize,
    pub mean_penetration_mm: f64,
    pub diversity_m: f64,
    pub diversity_pos_m: f64,
    pub diversity_rot_rad: f64,
    pub coverage: f64,
    pub dataset_grasps: usize,
    /// Count per validation failure reason over the raw samples.
    pub fail_reasons: Vec<(String, usize)>,
    /// The same figures for the refined samples (when refining).
    pub refined: Option<Figures>,
    /// Trials whose ES top-1 the whole body reaches (None: no reach check).
    pub top1_reachable: Option<usize>,
    /// Trials whose ES top-1 is valid and reachable.
    pub top1_valid_reachable: Option<usize>,
    /// Trials in which the pipeline's reach filter found a reachable candidate among the ES
    /// ranking's `max_checks` best.
    pub choice_reachable: Option<usize>,
    /// Trials whose pipeline choice (ES ranking, then the reach filter) is valid.
    pub choice_valid: Option<usize>,
    /// Trials whose pipeline choice is valid and reachable.
    pub choice_valid_reachable: Option<usize>,
    /// Trial 0's guidance as the pipeline gives it with the reach check (the refined choice
    /// when refining); None without the reach check.
    pub choice: Option<ChosenGrasp>,
}

/// One chosen guidance (object frame) and its outcome.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChosenGrasp {
    /// Palm origin (m).
    pub pos: [f64; 3],
    /// Palm rotation, first two columns.
    pub rot6d: [f64; 6],
    /// Hand joints (rad).
    pub qpos: [f64; fastgrasp_core::HAND_DOF],
    /// The trial's object → robot direction (object frame).
    pub robot_dir: [f64; 3],
    /// Refined (`--refine`) or as sampled.
    pub refined: bool,
    /// Passes the 6-direction validation.
    pub valid: bool,
    /// Reachable by the whole body (None: not checked).
    pub reachable: Option<bool>,
}

impl ChosenGrasp {
    fn of(
        g: &Grasp<ObjectFrame>,
        robot_dir: Vector3<f64>,
        refined: bool,
        valid: bool,
        reachable: Option<bool>,
    ) -> Self {
        ChosenGrasp {
            pos: [g.pos.x, g.pos.y, g.pos.z],
            rot6d: g.rot6d(),
            qpos: g.qpos,
            robot_dir: [robot_dir.x, robot_dir.y, robot_dir.z],
            refined,
            valid,
            reachable,
        }
    }

    /// The grasp (object frame).
    pub fn grasp(&self) -> Grasp<ObjectFrame> {
        Grasp::from_rot6d(Vector3::from(self.pos), self.rot6d, self.qpos)
    }
}

/// The validation figures of one object's candidates (used for the refined ones).
#[derive(Debug, Clone, Serialize, Default)]
pub struct Figures {
    pub raw_valid_rate: f64,
    pub filtered_valid_rate: Option<f64>,
    pub filtered_count: usize,
    pub top1_valid: usize,
    pub mean_penetration_mm: f64,
    pub diversity_m: f64,
    pub diversity_pos_m: f64,
    pub diversity_rot_rad: f64,
    pub coverage: f64,
    pub fail_reasons: Vec<(String, usize)>,
    /// Trials whose selection fell back (no candidate passed the filters).
    pub fell_back: usize,
    /// Validation outcome of each trial's ES top-1 (reason name → count).
    pub top1_reasons: Vec<(String, usize)>,
    /// Mean wall time of one refinement (ms, one thread).
    pub refine_ms: f64,
    /// Refinements timed.
    pub refined_grasps: usize,
    /// Trials in which every sample was refined (the denominator of `top1_valid`).
    pub top1_trials: usize,
    /// Trials whose refined guidance passes validation, chosen as the policy pipeline's
    /// `[pipeline.select.refine]` does: select among the unrefined samples, refine the
    /// ranking's `refine_top_k` best (the choice first), and with more than one choose again
    /// among the refined ones (`top_k` = 1: the unrefined ES choice refined alone).
    pub choice_refined_valid: usize,
    /// Trials whose refined choice is valid and reachable (None: no reach check).
    pub choice_refined_valid_reachable: Option<usize>,
}

/// The aggregate (object-weighted means).
#[derive(Debug, Clone, Serialize)]
pub struct EvalReport {
    pub objects: Vec<ObjectEval>,
    pub raw_valid_rate: f64,
    pub filtered_valid_rate: f64,
    pub top1_valid_rate: f64,
    pub mean_penetration_mm: f64,
    pub diversity: f64,
    pub diversity_pos_m: f64,
    pub diversity_rot_rad: f64,
    pub coverage: f64,
    /// Same metrics of the held-out dataset grasps themselves (reference diversity).
    pub dataset_diversity: f64,
    pub n: usize,
    pub trials: usize,
    pub raw_grasps: usize,
    pub elapsed_s: f64,
    /// The refined samples' figures (None without refinement), object-weighted as above.
    pub refined_raw_valid_rate: Option<f64>,
    pub refined_filtered_valid_rate: Option<f64>,
    pub refined_top1_valid_rate: Option<f64>,
    pub refined_mean_penetration_mm: Option<f64>,
    pub refined_diversity: Option<f64>,
    pub refined_diversity_pos_m: Option<f64>,
    pub refined_diversity_rot_rad: Option<f64>,
    pub refined_coverage: Option<f64>,
    /// Validity of the policy pipeline's refined guidance (select, refine the `refine_top_k`
    /// best, choose again among them; `refine_top_k` = 1: the ES choice refined alone),
    /// object-weighted.
    pub refined_choice_top1_valid_rate: Option<f64>,
    /// The `top_k` of that choice (None without refinement).
    pub refine_top_k: Option<usize>,
    /// How that choice picks among the refined (`es` / `energy`; None without refinement).
    pub refine_choose: Option<RefinedChoice>,
    /// Mean wall time of one refinement over all refined grasps (ms, one thread).
    pub refine_ms_per_grasp: Option<f64>,
    /// The refinement settings used.
    pub refine: Option<RefineConfig>,
    /// Whole-body reach (None without the reach check), object-weighted: the ES top-1
    /// reachable, valid and reachable; the pipeline's choice (reach filter) valid and
    /// reachable; the refined choice valid and reachable.
    pub top1_reachable_rate: Option<f64>,
    pub top1_valid_reachable_rate: Option<f64>,
    pub choice_valid_reachable_rate: Option<f64>,
    pub refined_choice_valid_reachable_rate: Option<f64>,
    /// Every figure with its 95 % interval over all objects (`eval_bins.rs`).
    pub all: GroupFigures,
    /// The same per resting-height bin (< 6, 6–9, 9–13, ≥ 13 cm).
    pub by_height: Vec<GroupFigures>,
}

#[derive(Default)]
struct RefinedAcc {
    valid: usize,
    pen: (f64, usize),
    /// (passed the filters, of those valid)
    filt: (usize, usize),
    reasons: std::collections::BTreeMap<String, usize>,
    top1: std::collections::BTreeMap<String, usize>,
    ms: f64,
    count: usize,
}

fn object_frame(o: &crate::dataset::ObjectGrasps) -> Vec<Grasp<ObjectFrame>> {
    (0..o.len())
        .map(|i| Grasp::from_rot6d(Vector3::from(o.pos[i]), o.rot6d[i], o.qpos[i]))
        .collect()
}

/// Evaluate `sampler` on `ids` of `ds`, with `models` the object library (matched by id).
pub fn evaluate(
    sampler: &CvaeSampler,
    ds: &GraspDataset,
    ids: &[String],
    models: &[ObjectModel],
    p: &EvalParams,
    mut progress: impl FnMut(usize, usize),
) -> Result<EvalReport> {
    let t0 = Instant::now();
    if ids.is_empty() {
        return Err(CvaeError::input("--objects", "no objects to evaluate"));
    }
    let mut sel = Selector::new(p.selection)
        .map_err(|e| CvaeError::Other(format!("hand kinematics: {e}")))?;
    let mut out = Vec::new();
    let mut ds_div = 0.0;
    for (k, id) in ids.iter().enumerate() {
        let o = ds.find(id).ok_or_else(|| {
            CvaeError::input(
                "--objects",
                format!("object `{id}` has no shard in dataset {}", ds.dir.display()),
            )
        })?;
        let model = models.iter().find(|m| &m.id == id).ok_or_else(|| {
            CvaeError::input(
                "--library-seed",
                format!("object `{id}` is not in the object library; pass the library seed the dataset was made with"),
            )
        })?;
        let mut validator = Validator::new(model, &p.validation)
            .map_err(|e| CvaeError::Other(format!("validator for {id}: {e}")))?;
        let reference = object_frame(o);
        // Objects without dataset grasps have no reference diversity.
        ds_div += if reference.len() > 1 {
            mean_pairwise(&reference).0
        } else {
            0.0
        };
        let mut reacher = match &p.reach {
            Some(re) => Some(re.object(model)?),
            None => None,
        };
        let mut rc = ReachCounts::default();
        // Trial 0's guidance as the pipeline gives it (pictures, `choice`).
        let mut shown: Option<ChosenGrasp> = None;
        let mut refiner = match &p.refine {
            Some(rc) => Some(Refiner::new(model, rc, &p.validation)?),
            None => None,
        };
        let mut rf = Figures {
            choice_refined_valid_reachable: p.reach.as_ref().map(|_| 0),
            ..Default::default()
        };
        let mut rf_acc = RefinedAcc::default();
        let mut raw_valid = 0usize;
        let (mut filt_n, mut filt_valid) = (0usize, 0usize);
        let (mut top1_valid, mut fell_back) = (0usize, 0usize);
        let mut pen = (0.0, 0usize);
        let mut reasons: std::collections::BTreeMap<String, usize> = Default::default();
        let mut div = (0.0, 0.0, 0.0);
        let mut cov = 0.0;
        for t in 0..p.trials {
            let seed = p.seed.wrapping_add(1_000 * k as u64 + t as u64);
            let cloud = match p.cloud {
                CloudKind::Full => o.cloud.clone(),
                CloudKind::Partial => partial_view(
                    &o.cloud,
                    &sampler.config().augment,
                    &mut seeded_rng(seed, SeedStream::Misc, 31),
                ),
            };
            let cands = sampler.sample::<ObjectFrame>(&cloud, p.n, seed)?;
            let yaw = std::f64::consts::TAU * t as f64 / p.trials as f64;
            let robot_dir = Vector3::new(yaw.sin(), -yaw.cos(), 0.0);
            let s = sel
                .select(&cloud, &cands, SelectionMode::Es, robot_dir)
                .map_err(|e| CvaeError::Other(format!("selection on {id}: {e}")))?;
            let passed: Vec<bool> = s.candidates.iter().map(|c| c.passed).collect();
            fell_back += s.fell_back as usize;
            let chosen = s.chosen;
            let mut ranked = s.top_k(p.refine_top_k);
            let mut top1_ok = None;
            if t == 0 {
                div = mean_pairwise(&cands);
                cov = coverage(&cands, &reference);
                for (i, g) in cands.iter().enumerate() {
                    let r = validator.validate(g);
                    raw_valid += r.valid as usize;
                    if r.penetration_mm.is_finite() {
                        pen.0 += r.penetration_mm;
                        pen.1 += 1;
                    }
                    *reasons.entry(r.fail_reason.name().to_string()).or_default() += 1;
                    if passed[i] {
                        filt_n += 1;
                        filt_valid += r.valid as usize;
                    }
                    if Some(i) == chosen {
                        top1_valid += r.valid as usize;
                        top1_ok = Some(r.valid);
                    }
                }
            } else if let Some(c) = chosen {
                let v = validator.validate(&cands[c]).valid;
                top1_valid += v as usize;
                top1_ok = Some(v);
            }
            // The pipeline's choice with its reach filter (`[pipeline.select.reach]`).
            let mut memo: Vec<Option<bool>> = vec![None; cands.len()];
            if let (Some(rch), Some(c)) = (reacher.as_mut(), chosen) {
                let max_checks = p.reach.as_ref().map_or(1, |r| r.max_checks);
                let mut reach =
                    |i: usize| *memo[i].get_or_insert_with(|| rch.reachable(&cands[i], &robot_dir));
                let top1_reach = reach(c);
                let found = if top1_reach {
                    Some(c)
                } else {
                    s.top_k(max_checks)
                        .into_iter()
                        .filter(|&i| i != c)
                        .find(|&i| reach(i))
                };
                let c_ok = top1_ok.unwrap_or(false);
                rc.top1_reachable += top1_reach as usize;
                rc.top1_valid_reachable += (top1_reach && c_ok) as usize;
                let (pick, pick_ok) = if let Some(f) = found {
                    let f_ok = if f == c {
                        c_ok
                    } else {
                        validator.validate(&cands[f]).valid
                    };
                    rc.choice_reachable += 1;
                    rc.choice_valid += f_ok as usize;
                    rc.choice_valid_reachable += f_ok as usize;
                    (f, f_ok)
                } else {
                    rc.choice_valid += c_ok as usize;
                    (c, c_ok)
                };
                if t == 0 {
                    shown = Some(ChosenGrasp::of(
                        &cands[pick],
                        robot_dir,
                        false,
                        pick_ok,
                        Some(found.is_some()),
                    ));
                }
                // The refinement starts from the reach filter's pick, as in the pipeline; a
                // reach-aware refinement takes the ranking's first `refine_top_k` reachable.
                if let Some(f) = found {
                    if p.refine_reach_aware {
                        ranked = s
                            .top_k(max_checks)
                            .into_iter()
                            .filter(|&i| reach(i))
                            .take(p.refine_top_k.max(1))
                            .collect();
                    } else {
                        ranked.retain(|&i| i != f);
                        ranked.insert(0, f);
                        ranked.truncate(p.refine_top_k.max(1));
                    }
                }
            }
            if let Some(refiner) = refiner.as_mut().filter(|_| !ranked.is_empty()) {
                let all: Vec<Grasp<ObjectFrame>> = ranked
                    .iter()
                    .map(|&i| refiner.refine(&cands[i]).grasp)
                    .collect();
                // Reach-aware: choose among the refined that stay reachable (all when none do).
                let mut still: Vec<Option<bool>> = vec![None; all.len()];
                let keep = match reacher.as_mut().filter(|_| p.refine_reach_aware) {
                    Some(rch) => {
                        let r: Vec<bool> =
                            all.iter().map(|g| rch.reachable(g, &robot_dir)).collect();
                        still = r.iter().map(|&b| Some(b)).collect();
                        crate::refine::keep_reachable(&r)
                    }
                    None => (0..all.len()).collect(),
                };
                let top: Vec<Grasp<ObjectFrame>> = keep.iter().map(|&j| all[j]).collect();
                let pick = match p.refine_choose {
                    _ if top.len() == 1 => 0,
                    RefinedChoice::Es => sel
                        .select(&cloud, &top, SelectionMode::Es, robot_dir)
                        .map_err(|e| CvaeError::Other(format!("selection on {id}: {e}")))?
                        .chosen
                        .unwrap_or(0),
                    RefinedChoice::Energy => {
                        lowest_energy(&top.iter().map(|g| refiner.energy(g)).collect::<Vec<_>>())
                    }
                };
                let ok = validator.validate(&top[pick]).valid;
                rf.choice_refined_valid += ok as usize;
                if let (Some(rch), Some(n)) =
                    (reacher.as_mut(), rf.choice_refined_valid_reachable.as_mut())
                {
                    let reached = match still[keep[pick]] {
                        Some(r) => r,
                        None => rch.reachable(&top[pick], &robot_dir),
                    };
                    *n += (ok && reached) as usize;
                    if t == 0 {
                        shown = Some(ChosenGrasp::of(
                            &top[pick],
                            robot_dir,
                            true,
                            ok,
                            Some(reached),
                        ));
                    }
                }
            }
            if let Some(refiner) = refiner.as_mut().filter(|_| t < p.refine_all_trials) {
                rf.top1_trials += 1;
                let refined = refiner.refine_all(&cands);
                rf_acc.ms += refined.iter().map(|r| r.ms).sum::<f64>();
                rf_acc.count += refined.len();
                let rc: Vec<Grasp<ObjectFrame>> = refined.iter().map(|r| r.grasp).collect();
                let s = sel
                    .select(&cloud, &rc, SelectionMode::Es, robot_dir)
                    .map_err(|e| CvaeError::Other(format!("selection on {id}: {e}")))?;
                rf.fell_back += s.fell_back as usize;
                if t == 0 {
                    (rf.diversity_m, rf.diversity_pos_m, rf.diversity_rot_rad) = mean_pairwise(&rc);
                    rf.coverage = coverage(&rc, &reference);
                    for (i, g) in rc.iter().enumerate() {
                        let r = validator.validate(g);
                        rf_acc.valid += r.valid as usize;
                        if r.penetration_mm.is_finite() {
                            rf_acc.pen.0 += r.penetration_mm;
                            rf_acc.pen.1 += 1;
                        }
                        *rf_acc
                            .reasons
                            .entry(r.fail_reason.name().to_string())
                            .or_default() += 1;
                        if s.candidates[i].passed {
                            rf_acc.filt.0 += 1;
                            rf_acc.filt.1 += r.valid as usize;
                        }
                        if Some(i) == s.chosen {
                            rf.top1_valid += r.valid as usize;
                            *rf_acc
                                .top1
                                .entry(r.fail_reason.name().to_string())
                                .or_default() += 1;
                        }
                    }
                } else if let Some(c) = s.chosen {
                    let r = validator.validate(&rc[c]);
                    rf.top1_valid += r.valid as usize;
                    *rf_acc
                        .top1
                        .entry(r.fail_reason.name().to_string())
                        .or_default() += 1;
                }
            }
        }
        let refined = refiner.is_some().then(|| {
            rf.raw_valid_rate = rf_acc.valid as f64 / p.n as f64;
            rf.filtered_count = rf_acc.filt.0;
            rf.filtered_valid_rate =
                (rf_acc.filt.0 > 0).then(|| rf_acc.filt.1 as f64 / rf_acc.filt.0 as f64);
            rf.mean_penetration_mm = if rf_acc.pen.1 > 0 {
                rf_acc.pen.0 / rf_acc.pen.1 as f64
            } else {
                f64::NAN
            };
            rf.fail_reasons = rf_acc.reasons.into_iter().collect();
            rf.top1_reasons = rf_acc.top1.into_iter().collect();
            rf.refine_ms = rf_acc.ms / rf_acc.count.max(1) as f64;
            rf.refined_grasps = rf_acc.count;
            rf
        });
        let measured = |v: usize| reacher.is_some().then_some(v);
        out.push(ObjectEval {
            id: id.clone(),
            difficulty: o.difficulty.clone(),
            height_m: model.dims_m[2],
            samples: p.n,
            top1_reachable: measured(rc.top1_reachable),
            top1_valid_reachable: measured(rc.top1_valid_reachable),
            choice_reachable: measured(rc.choice_reachable),
            choice_valid: measured(rc.choice_valid),
            choice_valid_reachable: measured(rc.choice_valid_reachable),
            choice: shown,
            raw_valid_rate: raw_valid as f64 / p.n as f64,
            filtered_valid_rate: (filt_n > 0).then(|| filt_valid as f64 / filt_n as f64),
            filtered_count: filt_n,
            top1_valid,
            top1_trials: p.trials,
            fell_back,
            mean_penetration_mm: if pen.1 > 0 {
                pen.0 / pen.1 as f64
            } else {
                f64::NAN
            },
            diversity_m: div.0,
            diversity_pos_m: div.1,
            diversity_rot_rad: div.2,
            coverage: cov,
            dataset_grasps: reference.len(),
            fail_reasons: reasons.into_iter().collect(),
            refined,
        });
        progress(k + 1, ids.len());
    }
    let m = out.len() as f64;
    let mean = |f: &dyn Fn(&ObjectEval) -> f64| out.iter().map(f).sum::<f64>() / m;
    let (fv, fc) = out.iter().fold((0usize, 0usize), |a, o| {
        let v = o
            .filtered_valid_rate
            .map(|r| (r * o.filtered_count as f64).round() as usize);
        (a.0 + v.unwrap_or(0), a.1 + o.filtered_count)
    });
    let pens: Vec<f64> = out
        .iter()
        .map(|o| o.mean_penetration_mm)
        .filter(|v| v.is_finite())
        .collect();
    let refined: Vec<&Figures> = out.iter().filter_map(|o| o.refined.as_ref()).collect();
    let rmean = |f: &dyn Fn(&Figures) -> f64| {
        (!refined.is_empty()).then(|| refined.iter().map(|r| f(r)).sum::<f64>() / m)
    };
    // The all-samples figures exist only where some trial refined every sample.
    let all_refined = refined.iter().any(|r| r.top1_trials > 0);
    let amean = |f: &dyn Fn(&Figures) -> f64| rmean(f).filter(|_| all_refined);
    let (rfv, rfc) = refined.iter().fold((0usize, 0usize), |a, r| {
        let v = r
            .filtered_valid_rate
            .map(|x| (x * r.filtered_count as f64).round() as usize);
        (a.0 + v.unwrap_or(0), a.1 + r.filtered_count)
    });
    let rpens: Vec<f64> = refined
        .iter()
        .map(|r| r.mean_penetration_mm)
        .filter(|v| v.is_finite())
        .collect();
    let rcount: usize = refined.iter().map(|r| r.refined_grasps).sum();
    let omean = |f: &dyn Fn(&ObjectEval) -> Option<usize>| {
        let v: Option<Vec<f64>> = out
            .iter()
            .map(|o| f(o).map(|k| k as f64 / o.top1_trials.max(1) as f64))
            .collect();
        v.map(|v| v.iter().sum::<f64>() / m)
    };
    let (all, by_height) = crate::eval_bins::summarize(&out, p.seed);
    Ok(EvalReport {
        top1_reachable_rate: omean(&|o| o.top1_reachable),
        top1_valid_reachable_rate: omean(&|o| o.top1_valid_reachable),
        choice_valid_reachable_rate: omean(&|o| o.choice_valid_reachable),
        refined_choice_valid_reachable_rate: omean(&|o| {
            o.refined
                .as_ref()
                .and_then(|r| r.choice_refined_valid_reachable)
        }),
        all,
        by_height,
        refined_raw_valid_rate: amean(&|r| r.raw_valid_rate),
        refined_filtered_valid_rate: all_refined.then(|| {
            if rfc > 0 {
                rfv as f64 / rfc as f64
            } else {
                0.0
            }
        }),
        refined_top1_valid_rate: amean(&|r| r.top1_valid as f64 / r.top1_trials.max(1) as f64),
        refined_choice_top1_valid_rate: rmean(&|r| r.choice_refined_valid as f64 / p.trials as f64),
        refine_top_k: p.refine.as_ref().map(|_| p.refine_top_k.max(1)),
        refine_choose: p.refine.as_ref().map(|_| p.refine_choose),
        refined_mean_penetration_mm: all_refined
            .then(|| rpens.iter().sum::<f64>() / rpens.len().max(1) as f64),
        refined_diversity: amean(&|r| r.diversity_m),
        refined_diversity_pos_m: amean(&|r| r.diversity_pos_m),
        refined_diversity_rot_rad: amean(&|r| r.diversity_rot_rad),
        refined_coverage: amean(&|r| r.coverage),
        refine_ms_per_grasp: (rcount > 0).then(|| {
            refined
                .iter()
                .map(|r| r.refine_ms * r.refined_grasps as f64)
                .sum::<f64>()
                / rcount as f64
        }),
        refine: p.refine.clone(),
        raw_valid_rate: mean(&|o| o.raw_valid_rate),
        filtered_valid_rate: if fc > 0 { fv as f64 / fc as f64 } else { 0.0 },
        top1_valid_rate: mean(&|o| o.top1_valid as f64 / o.top1_trials as f64),
        mean_penetration_mm: pens.iter().sum::<f64>() / pens.len().max(1) as f64,
        diversity: mean(&|o| o.diversity_m),
        diversity_pos_m: mean(&|o| o.diversity_pos_m),
        diversity_rot_rad: mean(&|o| o.diversity_rot_rad),
        // Coverage and the dataset's own diversity exist only where the dataset has grasps.
        coverage: {
            let w: Vec<f64> = out
                .iter()
                .filter(|o| o.dataset_grasps > 0)
                .map(|o| o.coverage)
                .collect();
            w.iter().sum::<f64>() / w.len().max(1) as f64
        },
        dataset_diversity: ds_div
            / out.iter().filter(|o| o.dataset_grasps > 1).count().max(1) as f64,
        n: p.n,
        trials: p.trials,
        raw_grasps: out.len() * p.n,
        elapsed_s: t0.elapsed().as_secs_f64(),
        objects: out,
    })
}

impl EvalReport {
    /// The 95 % intervals over all objects and per height bin (`eval_bins.rs`).
    pub fn intervals_markdown(&self) -> String {
        format!(
            "## 95 % intervals (bootstrap over objects) and resting-height bins\n\n\
             Unrefined figures first; reach = the whole-body check of the pipeline's reach \
             filter with the object at the coverage placement, the robot at each trial's \
             direction ({}).\n\n{}",
            if self.top1_reachable_rate.is_some() {
                "measured"
            } else {
                "not measured: --no-reach"
            },
            crate::eval_bins::markdown(&self.all, &self.by_height)
        )
    }

    /// The Markdown report.
    pub fn markdown(&self, title: &str) -> String {
        let mut s = format!(
            "# CVAE generator evaluation: {title}\n\n\
             {} held-out objects, {} samples each (z ~ N(0, I)), {} ES selections per object; \
             validation = the synthesis 6-direction MuJoCo test.\n\n\
             | metric | value |\n|---|---|\n\
             | raw samples valid | {:.1} % |\n\
             | valid among filter-passing samples | {:.1} % |\n\
             | ES top-1 valid | {:.1} % |\n\
             | mean penetration | {:.2} mm |\n\
             | diversity (mean pairwise ‖Δp‖ + 0.1 m·θ) | {:.3} m (position {:.3} m, rotation {:.2} rad) |\n\
             | dataset grasps' own diversity | {:.3} m |\n\
             | coverage of dataset grasps (2 cm, 30°) | {:.1} % |\n\
             | wall time | {:.1} s |\n\n\
             {}\n\
             | object | difficulty | raw valid | filtered valid (n) | top-1 valid | penetration mm | diversity m | coverage |\n\
             |---|---|---|---|---|---|---|---|\n",
            self.objects.len(),
            self.n,
            self.trials,
            100.0 * self.raw_valid_rate,
            100.0 * self.filtered_valid_rate,
            100.0 * self.top1_valid_rate,
            self.mean_penetration_mm,
            self.diversity,
            self.diversity_pos_m,
            self.diversity_rot_rad,
            self.dataset_diversity,
            100.0 * self.coverage,
            self.elapsed_s,
            self.intervals_markdown(),
        );
        for o in &self.objects {
            s.push_str(&format!(
                "| {} | {} | {:.1} % | {} ({}) | {}/{} | {:.2} | {:.3} | {:.1} % |\n",
                o.id,
                o.difficulty,
                100.0 * o.raw_valid_rate,
                o.filtered_valid_rate
                    .map(|r| format!("{:.1} %", 100.0 * r))
                    .unwrap_or_else(|| "–".into()),
                o.filtered_count,
                o.top1_valid,
                o.top1_trials,
                o.mean_penetration_mm,
                o.diversity_m,
                100.0 * o.coverage
            ));
        }
        if let (Some(raw), Some(top1), Some(pen), Some(div)) = (
            self.refined_raw_valid_rate,
            self.refined_top1_valid_rate,
            self.refined_mean_penetration_mm,
            self.refined_diversity,
        ) {
            s.push_str(&format!(
                "\n## Refined samples (test-time refinement against the object, refine.rs)\n\n\
                 The same samples refined (resolve, {} optimiser iterations, close, resolve), then \
                 the same filters, ES selection and validation; {:.1} ms per refinement (one thread).\n\n\
                 | metric | unrefined | refined |\n|---|---|---|\n\
                 | raw samples valid | {:.1} % | {:.1} % |\n\
                 | valid among filter-passing samples | {:.1} % | {:.1} % |\n\
                 | ES top-1 valid | {:.1} % | {:.1} % |\n\
                 | the pipeline's refined choice (top_k = {}) | – | {:.1} % |\n\
                 | mean penetration | {:.2} mm | {:.2} mm |\n\
                 | diversity | {:.3} m | {:.3} m |\n\
                 | coverage | {:.1} % | {:.1} % |\n\n\
                 | object | refined raw valid | filtered valid (n) | top-1 valid (fell back) | top-1 outcomes | penetration mm | failure reasons |\n\
                 |---|---|---|---|---|---|---|\n",
                self.refine.as_ref().map_or(0, |r| r.optimizer_iterations),
                self.refine_ms_per_grasp.unwrap_or(f64::NAN),
                100.0 * self.raw_valid_rate,
                100.0 * raw,
                100.0 * self.filtered_valid_rate,
                100.0 * self.refined_filtered_valid_rate.unwrap_or(0.0),
                100.0 * self.top1_valid_rate,
                100.0 * top1,
                self.refine_top_k.unwrap_or(1),
                100.0 * self.refined_choice_top1_valid_rate.unwrap_or(f64::NAN),
                self.mean_penetration_mm,
                pen,
                self.diversity,
                div,
                100.0 * self.coverage,
                100.0 * self.refined_coverage.unwrap_or(0.0),
            ));
            for o in &self.objects {
                let Some(r) = &o.refined else { continue };
                let reasons: Vec<String> = r
                    .fail_reasons
                    .iter()
                    .map(|(k, v)| format!("{k} {v}"))
                    .collect();
                let top1: Vec<String> = r
                    .top1_reasons
                    .iter()
                    .map(|(k, v)| format!("{k} {v}"))
                    .collect();
                s.push_str(&format!(
                    "| {} | {:.1} % | {} ({}) | {}/{} ({}) | {} | {:.2} | {} |\n",
                    o.id,
                    100.0 * r.raw_valid_rate,
                    r.filtered_valid_rate
                        .map(|x| format!("{:.1} %", 100.0 * x))
                        .unwrap_or_else(|| "–".into()),
                    r.filtered_count,
                    r.top1_valid,
                    r.top1_trials,
                    r.fell_back,
                    top1.join(", "),
                    r.mean_penetration_mm,
                    reasons.join(", ")
                ));
            }
        } else if let Some(choice) = self.refined_choice_top1_valid_rate {
            s.push_str(&format!(
                "\n## Refined guidance (test-time refinement against the object, refine.rs)\n\n\
                 The pipeline's refined choice (the ES ranking's {} best refined, the ES choice \
                 among them): {:.1} % valid over {} trials per object (no trial refined every \
                 sample, so the refined raw figures are not measured).\n\n\
                 | object | refined choice valid |\n|---|---|\n",
                self.refine_top_k.unwrap_or(1),
                100.0 * choice,
                self.trials,
            ));
            for o in &self.objects {
                if let Some(r) = &o.refined {
                    s.push_str(&format!(
                        "| {} | {}/{} |\n",
                        o.id, r.choice_refined_valid, self.trials
                    ));
                }
            }
        }
        s
    }
}
