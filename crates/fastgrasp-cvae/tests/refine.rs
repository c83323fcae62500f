//! The test-time refinement (`refine.rs`) on box_000 of the default object library: a validated grasp pushed 15 mm
//! into the object along the palm normal (as a CVAE sample that penetrates ~2 cm) comes back
//! with its deepest MuJoCo hand–object contact depth — the quantity the validation bounds by
//! 2 mm (`ValidationParams::max_penetration_m`) — below that bound, without failing on
//! penetration, and still touching the object (not simply backed away).

use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_cvae::{RefineConfig, Refiner};
use fastgrasp_grasp::{Grasp, ObjectFrame};
use fastgrasp_objects::{LibraryConfig, library};
use fastgrasp_synth::energy::EnergyObject;
use fastgrasp_synth::hand::HandModel;
use fastgrasp_synth::optimize::optimize;
use fastgrasp_synth::resolve::resolve_penetration;
use fastgrasp_synth::surface::ObjectSurface;
use fastgrasp_synth::{FailReason, SynthConfig, Validator};
use nalgebra::Vector3;

fn max_depth(v: &mut Validator, g: &Grasp<ObjectFrame>) -> f64 {
    v.hand_contacts(g)
        .iter()
        .map(|c| c.depth)
        .fold(0.0, f64::max)
}

#[test]
fn a_grasp_pushed_15_mm_in_comes_back_below_the_2_mm_bound() {
    let lib = LibraryConfig::default();
    let entry = library::plan(&lib)
        .unwrap()
        .into_iter()
        .find(|e| e.id == "box_000")
        .unwrap();
    let obj = library::build(&lib, &entry).unwrap();
    let cfg = SynthConfig::default();
    let mut rng = seeded_rng(0, SeedStream::Misc, 77);
    let surf = ObjectSurface::new(&obj, 4096, 0.01, &mut rng).unwrap();
    let eo = EnergyObject {
        surface: &surf,
        sample_weight: surf.sample_area_cm2(),
        clearance: cfg.surface.clearance_m,
        support_z: None,
    };
    let mut hand = HandModel::new().unwrap();
    let mut validator = Validator::new(&obj, &cfg.validation).unwrap();
    let g = (0..30)
        .find_map(|k| {
            let mut prng = seeded_rng(1, SeedStream::Misc, k);
            let p = optimize(&mut hand, &eo, &cfg, &mut prng);
            let g = resolve_penetration(&mut hand, &mut validator, &p.grasp, &cfg.resolve).grasp;
            validator.validate(&g).valid.then_some(g)
        })
        .expect("a validated grasp on box_000 in 30 proposals");
    let bound_mm = cfg.validation.max_penetration_m * 1e3;
    // Push the palm 15 mm further in along its normal (palm −z faces the object).
    let r = g.rotation_matrix();
    let sunk = Grasp::from_matrix(g.pos + r * Vector3::new(0.0, 0.0, -0.015), &r, g.qpos);
    let before = validator.validate(&sunk);
    assert_eq!(before.fail_reason, FailReason::Penetration);
    assert!(
        before.penetration_mm > 10.0,
        "the pushed-in grasp should penetrate > 10 mm, got {:.2} mm",
        before.penetration_mm
    );
    for iterations in [0, 20] {
        let rc = RefineConfig {
            optimizer_iterations: iterations,
            ..RefineConfig::default()
        };
        let mut refiner = Refiner::new(&obj, &rc, &cfg.validation).unwrap();
        let out = refiner.refine(&sunk);
        let after = validator.validate(&out.grasp);
        println!(
            "{iterations} optimiser iterations: penetration {:.2} mm -> {:.2} mm ({:?}), {:.1} ms, palm moved {:.1} mm",
            before.penetration_mm,
            after.penetration_mm,
            after.fail_reason,
            out.ms,
            (out.grasp.pos - sunk.pos).norm() * 1e3
        );
        assert!((out.initial_depth_m * 1e3 - before.penetration_mm).abs() < 1.0);
        assert!(
            after.penetration_mm <= bound_mm,
            "refined grasp still penetrates {:.2} mm (bound {bound_mm} mm)",
            after.penetration_mm
        );
        assert_ne!(after.fail_reason, FailReason::Penetration);
        // Still in contact with the object: the closing stage brought it back to touch.
        let touching = validator
            .hand_contacts(&out.grasp)
            .iter()
            .any(|c| c.depth > 0.0);
        assert!(touching, "the refined hand no longer touches the object");
        assert!(max_depth(&mut validator, &out.grasp) <= cfg.validation.max_penetration_m);
        // Deterministic.
        assert_eq!(refiner.refine(&sunk).grasp, out.grasp);
    }
}

#[test]
fn bad_refine_settings_name_their_key() {
    let e =
        fastgrasp_cvae::CvaeConfig::from_toml_str("[refine]\noptimizer_step_pos_m = -1.0\n", "x")
            .unwrap_err();
    assert!(e.to_string().contains("refine.optimizer_step_pos_m"), "{e}");
    let e = fastgrasp_cvae::CvaeConfig::from_toml_str("[refine.resolve]\nbackof = 3\n", "x")
        .unwrap_err();
    assert!(e.to_string().contains("backof"), "{e}");
}
