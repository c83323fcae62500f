//! The penetration-resolution stage (`resolve.rs`): a validated grasp pushed into the object is
//! brought back below the validation's bound (and below the stage's target); a grasp already
//! clear of the object is returned unchanged and still validates.

mod common;

use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_grasp::{Grasp, ObjectFrame};
use fastgrasp_synth::energy::EnergyObject;
use fastgrasp_synth::hand::HandModel;
use fastgrasp_synth::optimize::optimize;
use fastgrasp_synth::resolve::{ResolveParams, resolve_penetration};
use fastgrasp_synth::{FailReason, SynthConfig, Validator};
use nalgebra::Vector3;

fn max_depth(v: &mut Validator, g: &Grasp<ObjectFrame>) -> f64 {
    v.hand_contacts(g)
        .iter()
        .map(|c| c.depth)
        .fold(0.0, f64::max)
}

/// A validated, resolved grasp on a 6 cm cylinder, with its validator and hand model.
fn validated_grasp() -> (Grasp<ObjectFrame>, Validator, HandModel, SynthConfig) {
    let (obj, surf) = common::cylinder6(77);
    let cfg = SynthConfig::default();
    let eo = EnergyObject::new(&surf, cfg.surface.clearance_m, None);
    let mut hand = HandModel::new().unwrap();
    let mut validator = Validator::new(&obj, &cfg.validation).unwrap();
    for k in 0..30 {
        let mut prng = seeded_rng(1, SeedStream::Misc, k);
        let p = optimize(&mut hand, &eo, &cfg, &mut prng);
        let g = resolve_penetration(&mut hand, &mut validator, &p.grasp, &cfg.resolve).grasp;
        if max_depth(&mut validator, &g) <= cfg.resolve.target_m && validator.validate(&g).valid {
            return (g, validator, hand, cfg);
        }
    }
    panic!("no validated grasp on a 6 cm cylinder in 30 proposals");
}

#[test]
fn a_penetrating_posture_is_brought_below_the_bound() {
    let (g, mut validator, mut hand, cfg) = validated_grasp();
    // Push the palm 6 mm further in along its approach axis (palm −z faces the object).
    let r = g.rotation_matrix();
    let sunk = Grasp::from_matrix(g.pos + r * Vector3::new(0.0, 0.0, -0.006), &r, g.qpos);
    let before = max_depth(&mut validator, &sunk);
    assert!(
        before > cfg.validation.max_penetration_m,
        "the pushed-in grasp should penetrate > 2 mm, got {:.2} mm",
        before * 1e3
    );
    assert_eq!(
        validator.validate(&sunk).fail_reason,
        FailReason::Penetration
    );
    let res = resolve_penetration(&mut hand, &mut validator, &sunk, &cfg.resolve);
    let after = max_depth(&mut validator, &res.grasp);
    println!(
        "penetration {:.2} mm → {:.2} mm in {} passes",
        before * 1e3,
        after * 1e3,
        res.passes
    );
    assert!((res.initial_depth_m - before).abs() < 1e-12);
    assert!((res.depth_m - after).abs() < 1e-12);
    assert!(
        after <= cfg.resolve.target_m + 1e-9,
        "resolved depth {:.2} mm above the stage target {:.2} mm",
        after * 1e3,
        cfg.resolve.target_m * 1e3
    );
    let v = validator.validate(&res.grasp);
    assert!(
        v.penetration_mm <= cfg.validation.max_penetration_m * 1e3,
        "validation still measures {:.2} mm",
        v.penetration_mm
    );
    assert_ne!(v.fail_reason, FailReason::Penetration);
}

#[test]
fn a_clear_grasp_is_left_unchanged_and_still_validates() {
    let (g, mut validator, mut hand, _) = validated_grasp();
    let p = ResolveParams::default();
    let res = resolve_penetration(&mut hand, &mut validator, &g, &p);
    assert_eq!(res.passes, 0, "a grasp within the target needs no pass");
    assert_eq!(res.grasp, g);
    assert!(validator.validate(&res.grasp).valid);
}
