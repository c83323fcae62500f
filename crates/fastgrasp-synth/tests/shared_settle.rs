//! The validation runs the settling phase once and starts the six directional tests from a copy
//! of its end state (`mj_copyData`). That must equal re-simulating the settling before every
//! test, which `Validator::diagnose` still does: each test's end displacement (m) and the
//! settling displacement must agree bit for bit, on valid and on slipping grasps.

mod common;

use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_synth::energy::EnergyObject;
use fastgrasp_synth::hand::HandModel;
use fastgrasp_synth::optimize::optimize;
use fastgrasp_synth::{FailReason, SynthConfig, Validator};

#[test]
fn six_tests_from_one_settling_equal_six_settlings() {
    let (obj, surf) = common::cylinder6(77);
    let cfg = SynthConfig::default();
    let eo = EnergyObject::new(&surf, cfg.surface.clearance_m, None);
    let mut hand = HandModel::new().unwrap();
    let mut validator = Validator::new(&obj, &cfg.validation).unwrap();
    let (mut valid, mut slipped) = (0, 0);
    for k in 0..16 {
        let p = optimize(
            &mut hand,
            &eo,
            &cfg,
            &mut seeded_rng(1, SeedStream::Misc, k),
        );
        let v = validator.validate(&p.grasp);
        let last = match v.fail_reason {
            FailReason::Valid => 5,
            FailReason::Slip(d) => d as usize,
            _ => continue,
        };
        let d = validator.diagnose(&p.grasp);
        let max = d.displacement_m[..=last]
            .iter()
            .fold(0.0f64, |a, &b| a.max(b));
        assert_eq!(
            v.max_displacement_mm.to_bits(),
            (max * 1e3).to_bits(),
            "proposal {k}: {:?} vs six settlings {:?}",
            v.max_displacement_mm,
            d.displacement_m
        );
        assert_eq!(
            v.settle_displacement_mm.to_bits(),
            (d.settle_m * 1e3).to_bits()
        );
        if v.valid {
            valid += 1;
        } else {
            slipped += 1;
        }
    }
    assert!(
        valid >= 2 && slipped >= 1,
        "{valid} valid, {slipped} slipped of 16: need both"
    );
}
