//! Test-time refinement of sampled grasps against the object (GraspTTA, Jiang et al. 2021;
//! DexGraspNet's energy refinement, Wang et al. 2023): the CVAE's samples sit at roughly the
//! right pose but penetrate the object by ~2 cm, and the MuJoCo validation needs millimetre
//! contact (docs/cvae.md). The refinement reuses the synthesis crate's own stages on each
//! sample, in the object frame, against the object's mesh (`fastgrasp_synth`, docs/synth.md):
//!
//! 1. **resolve** ([`fastgrasp_synth::resolve::resolve_penetration`]): fingers pushed out along
//!    the validation scene's MuJoCo contacts, the palm moved along them, then backed off along
//!    its approach axis in `resolve.backoff_step_m` steps when the passes stall;
//! 2. **optimise** (optional, `optimizer_iterations` > 0;
//!    [`fastgrasp_synth::optimize::optimize_from`]): a few iterations of the synthesis energy
//!    descent (contact distance, force closure, penetration, self-penetration, joint limits)
//!    from the resolved grasp, with small steps;
//! 3. **close** ([`fastgrasp_synth::close::close_fingers`]): palm moved onto the surface in
//!    1 mm steps, fingers closed until they touch (GraspIt! auto-grasp);
//! 4. **resolve** again, to clear what the closing left above the target.
//!
//! The validation is not part of the refinement and is unchanged: a refined grasp is
//! validated by the same `Validator::validate` (2 mm, six directions, 2 cm) as a raw one.

use crate::error::{CvaeError, Result};
use fastgrasp_core::{ObjectModel, SeedStream, seeded_rng};
use fastgrasp_grasp::{Frame, Grasp, ObjectFrame};
use fastgrasp_synth::close::{CloseParams, close_fingers};
use fastgrasp_synth::config::OptimizerParams;
use fastgrasp_synth::energy::EnergyObject;
use fastgrasp_synth::hand::HandModel;
use fastgrasp_synth::optimize::{grasp_terms, optimize_from};
use fastgrasp_synth::resolve::{ResolveParams, resolve_penetration};
use fastgrasp_synth::surface::ObjectSurface;
use fastgrasp_synth::{SynthConfig, ValidationParams, Validator};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Settings of the test-time refinement (`[refine]` of the CVAE config).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RefineConfig {
    /// Refine by default: `cvae sample` refines its candidates (it then needs the object,
    /// `--object`), `cvae eval` adds the refined figures. `--refine` turns it on per call.
    pub enabled: bool,
    /// Energy-descent iterations after the first resolution (0 = skip the stage; each costs
    /// ≈ 1.6 ms on the dev machine, the other stages together ≈ 3.6 ms per grasp).
    pub optimizer_iterations: usize,
    /// Initial palm-position step of that descent (m).
    pub optimizer_step_pos_m: f64,
    /// Initial palm-rotation step (rad).
    pub optimizer_step_rot_rad: f64,
    /// Initial joint step (rad).
    pub optimizer_step_joint_rad: f64,
    /// Step multiplier per iteration.
    pub optimizer_decay: f64,
    /// Surface samples of the object for the energy and the closing (count; synthesis 4096).
    pub surface_samples: usize,
    /// The penetration-resolution stage (synthesis `[resolve]`; here the palm may back off up
    /// to `backoff_steps × backoff_step_m` = 4 cm, since samples penetrate ~2 cm).
    pub resolve: ResolveParams,
    /// The closing stage (synthesis `[close]`, same defaults).
    pub close: CloseParams,
    /// The object rests on a table: its lowest point (object frame z = −`rest_z`) is a
    /// support plane the optimiser's energy and the closing keep the hand above, as the
    /// table-aware synthesis does (`[surface] support_plane`). Off: free space (the refined
    /// fingers may close through the table; docs/decisions.md "table-aware refinement").
    pub support_plane: bool,
}

impl Default for RefineConfig {
    fn default() -> Self {
        RefineConfig {
            enabled: false,
            optimizer_iterations: 20,
            optimizer_step_pos_m: 0.001,
            optimizer_step_rot_rad: 0.01,
            optimizer_step_joint_rad: 0.02,
            optimizer_decay: 0.97,
            surface_samples: 4096,
            resolve: ResolveParams {
                backoff_steps: 40,
                ..ResolveParams::default()
            },
            close: CloseParams::default(),
            support_plane: true,
        }
    }
}

impl RefineConfig {
    /// Check ranges; the error names the key.
    pub fn validate(&self) -> Result<()> {
        for (k, v) in [
            ("refine.optimizer_step_pos_m", self.optimizer_step_pos_m),
            ("refine.optimizer_step_rot_rad", self.optimizer_step_rot_rad),
            (
                "refine.optimizer_step_joint_rad",
                self.optimizer_step_joint_rad,
            ),
            ("refine.optimizer_decay", self.optimizer_decay),
            ("refine.resolve.target_m", self.resolve.target_m),
            ("refine.resolve.backoff_step_m", self.resolve.backoff_step_m),
            ("refine.resolve.damping_m", self.resolve.damping_m),
            ("refine.close.step_m", self.close.step_m),
            ("refine.close.palm_step_m", self.close.palm_step_m),
            ("refine.close.damping_m", self.close.damping_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(CvaeError::config(k, "must be a finite number >= 0"));
            }
        }
        if self.surface_samples < 64 {
            return Err(CvaeError::config(
                "refine.surface_samples",
                "must be at least 64",
            ));
        }
        Ok(())
    }
}

/// How the guidance is chosen among the `top_k` refined candidates (`[pipeline.select.refine]
/// choose`, `cvae eval --refine-choose`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RefinedChoice {
    /// Run the §IV-C selection (filters + ES) again on the refined grasps.
    #[default]
    Es,
    /// The refined grasp with the lowest synthesis energy ([`Refiner::energy`]; ties: the
    /// better-ranked candidate), DexGraspNet's ranking of optimised grasps.
    Energy,
}

impl RefinedChoice {
    /// Parse `es` / `energy`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "es" => Some(RefinedChoice::Es),
            "energy" => Some(RefinedChoice::Energy),
            _ => None,
        }
    }
}

/// Index of the lowest energy (first on ties; 0 for an empty or all-∞ list).
pub fn lowest_energy(energies: &[f64]) -> usize {
    energies
        .iter()
        .enumerate()
        .fold(
            (0, f64::INFINITY),
            |b, (i, &e)| if e < b.1 { (i, e) } else { b },
        )
        .0
}

/// The reach-aware choice's candidates: the indices of the refined grasps that stay
/// reachable (`reachable[j]`), or all of them when none does (`[pipeline.select.refine]
/// reach_aware`).
pub fn keep_reachable(reachable: &[bool]) -> Vec<usize> {
    let kept: Vec<usize> = (0..reachable.len()).filter(|&j| reachable[j]).collect();
    if kept.is_empty() {
        (0..reachable.len()).collect()
    } else {
        kept
    }
}

/// One refined grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refined<F: Frame> {
    pub grasp: Grasp<F>,
    /// Deepest MuJoCo hand–object contact of the input grasp (m).
    pub initial_depth_m: f64,
    /// Deepest contact of the refined grasp (m).
    pub depth_m: f64,
    /// Wall time of this refinement (ms).
    pub ms: f64,
}

/// The refinement for one object: its surface, a hand model and a contact-only validation
/// scene (compiled once, reused for every grasp).
pub struct Refiner {
    cfg: RefineConfig,
    synth: SynthConfig,
    hand: HandModel,
    contacts: Validator,
    surface: ObjectSurface,
    /// The support plane in the object frame (m), with `support_plane`.
    support_z: Option<f64>,
}

fn max_depth(v: &mut Validator, g: &Grasp<ObjectFrame>) -> f64 {
    v.hand_contacts(g)
        .iter()
        .map(|c| c.depth)
        .fold(0.0, f64::max)
}

impl Refiner {
    /// Build the refinement of grasps on `object` (object frame); `validation` = the scene
    /// parameters whose contacts the stages measure (the validation's own).
    pub fn new(
        object: &ObjectModel,
        cfg: &RefineConfig,
        validation: &ValidationParams,
    ) -> Result<Refiner> {
        cfg.validate()?;
        let synth = SynthConfig {
            optimizer: OptimizerParams {
                iterations: cfg.optimizer_iterations,
                step_pos_m: cfg.optimizer_step_pos_m,
                step_rot_rad: cfg.optimizer_step_rot_rad,
                step_joint_rad: cfg.optimizer_step_joint_rad,
                decay: cfg.optimizer_decay,
                ..OptimizerParams::default()
            },
            validation: validation.clone(),
            ..SynthConfig::default()
        };
        let err = |e: fastgrasp_synth::SynthError| {
            CvaeError::Other(format!("refinement on {}: {e}", object.id))
        };
        let mut rng = seeded_rng(0, SeedStream::Misc, 0x007E_F10E);
        let surface =
            ObjectSurface::new(object, cfg.surface_samples, synth.surface.cell_m, &mut rng)
                .map_err(err)?;
        Ok(Refiner {
            cfg: cfg.clone(),
            hand: HandModel::new().map_err(err)?,
            contacts: Validator::new(object, validation).map_err(err)?,
            surface,
            synth,
            support_z: cfg.support_plane.then_some(-object.rest_z),
        })
    }

    /// The settings.
    pub fn config(&self) -> &RefineConfig {
        &self.cfg
    }

    /// Refine one grasp given in the object frame (see the module docs). Deterministic.
    pub fn refine(&mut self, g: &Grasp<ObjectFrame>) -> Refined<ObjectFrame> {
        let t0 = Instant::now();
        let initial = max_depth(&mut self.contacts, g);
        let mut cur = *g;
        if g.validate().is_err() {
            return Refined {
                grasp: cur,
                initial_depth_m: initial,
                depth_m: initial,
                ms: t0.elapsed().as_secs_f64() * 1e3,
            };
        }
        let resolve = |s: &mut Self, g: &Grasp<ObjectFrame>| {
            if s.cfg.resolve.enabled {
                let r = resolve_penetration(&mut s.hand, &mut s.contacts, g, &s.cfg.resolve);
                if r.passes > 0 {
                    return r.grasp;
                }
            }
            *g
        };
        cur = resolve(self, &cur);
        if self.cfg.optimizer_iterations > 0 {
            let eobj = EnergyObject {
                surface: &self.surface,
                sample_weight: self.surface.sample_area_cm2(),
                clearance: self.synth.surface.clearance_m,
                support_z: self.support_z,
            };
            cur = optimize_from(&mut self.hand, &eobj, &self.synth, &cur).grasp;
        }
        if self.cfg.close.enabled {
            let c = close_fingers(
                &mut self.hand,
                &mut self.contacts,
                &self.surface,
                &cur,
                &self.cfg.close,
                self.support_z,
            );
            if c.passes > 0 {
                cur = c.grasp;
            }
        }
        cur = resolve(self, &cur);
        let depth = max_depth(&mut self.contacts, &cur);
        Refined {
            grasp: cur,
            initial_depth_m: initial,
            depth_m: depth,
            ms: t0.elapsed().as_secs_f64() * 1e3,
        }
    }

    /// The synthesis energy of `g` on this object (the weighted terms of
    /// `fastgrasp_synth::energy` — contact distance, force closure, penetration,
    /// self-penetration, joint limits — the quantity the synthesis descends; dimensionless,
    /// lower is better; +∞ when not finite). One evaluation, ≈ the cost of one optimiser
    /// iteration; computed only by the `energy` choice.
    pub fn energy(&mut self, g: &Grasp<ObjectFrame>) -> f64 {
        let eobj = EnergyObject {
            surface: &self.surface,
            sample_weight: self.surface.sample_area_cm2(),
            clearance: self.synth.surface.clearance_m,
            support_z: self.support_z,
        };
        let e = grasp_terms(&mut self.hand, &eobj, g).total(&self.synth.energy);
        if e.is_finite() { e } else { f64::INFINITY }
    }

    /// Refine every grasp of `gs` (object frame), in order.
    pub fn refine_all(&mut self, gs: &[Grasp<ObjectFrame>]) -> Vec<Refined<ObjectFrame>> {
        gs.iter().map(|g| self.refine(g)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keep_reachable_keeps_the_reachable_or_all() {
        assert_eq!(keep_reachable(&[false, true, true]), vec![1, 2]);
        assert_eq!(keep_reachable(&[false, false]), vec![0, 1]);
        assert!(keep_reachable(&[]).is_empty());
    }

    /// The energy choice: the lowest energy wins, the better-ranked on ties, an unrefined
    /// (+∞) grasp never beats a refined one, and an all-∞ list keeps the ES choice (index 0).
    #[test]
    fn lowest_energy_takes_the_first_minimum() {
        assert_eq!(lowest_energy(&[3.0, 1.0, 2.0, 1.0]), 1);
        assert_eq!(lowest_energy(&[f64::INFINITY, 5.0]), 1);
        assert_eq!(lowest_energy(&[f64::INFINITY, f64::INFINITY]), 0);
        assert_eq!(lowest_energy(&[]), 0);
    }

    #[test]
    fn refined_choice_names() {
        assert_eq!(RefinedChoice::parse("es"), Some(RefinedChoice::Es));
        assert_eq!(RefinedChoice::parse("energy"), Some(RefinedChoice::Energy));
        assert_eq!(RefinedChoice::parse("ES"), None);
        let t: toml::Value = toml::from_str("c = \"energy\"").unwrap();
        let c: RefinedChoice = t["c"].clone().try_into().unwrap();
        assert_eq!(c, RefinedChoice::Energy);
    }
}
