//! Grasps that pass the synthesis validation (fixed hand, six 1 g loads) also hold in the
//! FastGrasp env: the arm holds the palm still, the hand is set to the grasp, the object placed
//! at the grasp's pose, the table removed, the LEAP targets set to the same squeeze posture;
//! under real gravity (9.81 m/s², same physics settings) a grasp holds when the object moves less
//! than 2 cm in the palm frame over 2 s and stays above 2 cm below its start. Not every one
//! does: the validation applies its loads after 0.2 s of squeezing without gravity, the env
//! has gravity from the first step while the squeeze targets arrive through the hand's rate
//! limit, so a grasp that needs the squeeze to hold can drop first (measured: 19 of the 23
//! validated grasps of 30 proposals on a 6 cm cylinder hold; two fall out of the hand, two
//! slide 2.6 and 5.2 cm). The test requires at least three in four.

mod common;

use std::sync::Arc;

use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_env::actions::CommandFilter;
use fastgrasp_env::hand_posture::{object_in_palm, palm_frame, run_physics};
use fastgrasp_env::randomization::RandomizationConfig;
use fastgrasp_env::*;
use fastgrasp_synth::energy::EnergyObject;
use fastgrasp_synth::hand::HandModel;
use fastgrasp_synth::optimize::optimize;
use fastgrasp_synth::{SynthConfig, Validator};
use nalgebra::UnitQuaternion;

#[test]
fn three_in_four_validated_grasps_hold_in_the_fastgrasp_env() {
    let (obj, surf) = common::cylinder6(77);
    let cfg = SynthConfig::default();
    let eo = EnergyObject::new(&surf, cfg.surface.clearance_m, None);
    let mut hand = HandModel::new().unwrap();
    let mut validator = Validator::new(&obj, &cfg.validation).unwrap();
    let mut found = Vec::new();
    for k in 0..30 {
        let mut prng = seeded_rng(1, SeedStream::Misc, k);
        let p = optimize(&mut hand, &eo, &cfg, &mut prng);
        let v = validator.validate(&p.grasp);
        if v.valid {
            found.push((p.grasp, v));
        }
    }
    assert!(
        !found.is_empty(),
        "no validated grasp on a 6 cm cylinder in 30 proposals"
    );
    let mut held = 0;
    for (g, v) in &found {
        let (slip, dz) = env_hold(&obj, g, &v.squeeze);
        println!(
            "validated: penetration {:.2} mm, max displacement {:.1} mm -> env: {:.1} mm in the palm frame over 2 s, height change {:.1} mm",
            v.penetration_mm,
            v.max_displacement_mm,
            slip * 1e3,
            dz * 1e3
        );
        if slip < 0.02 && dz > -0.02 {
            held += 1;
        }
    }
    println!("{held} of {} validated grasps hold in the env", found.len());
    assert!(
        found.len() >= 8,
        "only {} validated grasps of 30 proposals: too few to measure a share",
        found.len()
    );
    assert!(
        4 * held >= 3 * found.len(),
        "only {held} of {} validated grasps hold in the env (need three in four)",
        found.len()
    );
}

/// Hold grasp `g` (squeeze targets `squeeze`) in the FastGrasp env under gravity for 2 s; the
/// object's motion in the palm frame and its height change (m).
fn env_hold(
    obj: &fastgrasp_core::ObjectModel,
    g: &fastgrasp_grasp::Grasp<fastgrasp_grasp::ObjectFrame>,
    squeeze: &[f64; 16],
) -> (f64, f64) {
    let obj = obj.clone();
    let bank = Arc::new(ModelBank::new(vec![obj], Default::default()).unwrap());
    let ecfg = EnvConfig {
        randomization: RandomizationConfig::none(),
        ..Default::default()
    };
    let mut env = FastGraspEnv::new(
        Arc::new(ecfg),
        bank,
        Arc::new(HeuristicGuidance),
        0,
        7,
        ObjectSchedule::Fixed(0),
    );
    let mut obs = vec![0f32; OBS_DIM];
    env.reset(&mut obs).unwrap();
    let l = env.layout().clone();
    env.data_mut().mocap_pos_mut()[l.mocap_table] = [2.2, 0.7, -5.0];
    env.data_mut().forward();
    let (pp, r) = palm_frame(&env);
    // Object pose in the world: palm ∘ grasp⁻¹.
    let r_obj = r * g.rotation_matrix().transpose();
    let p_obj = pp - r_obj * g.pos;
    let quat = UnitQuaternion::from_matrix(&r_obj);
    {
        let d = env.data_mut();
        for (i, &a) in l.hand_qpos.iter().enumerate() {
            d.qpos_mut()[a] = g.qpos[i];
        }
        for &a in &l.hand_qvel {
            d.qvel_mut()[a] = 0.0;
        }
        let o = l.object_qpos;
        d.qpos_mut()[o..o + 7]
            .copy_from_slice(&[p_obj.x, p_obj.y, p_obj.z, quat.w, quat.i, quat.j, quat.k]);
        d.qvel_mut()[l.object_qvel..l.object_qvel + 6]
            .iter_mut()
            .for_each(|x| *x = 0.0);
        d.forward();
    }
    let mut filter = CommandFilter {
        sent: *env.sent_commands(),
    };
    filter.sent.hand = g.qpos;
    let mut desired = filter.sent;
    desired.hand = *squeeze;
    let start = object_in_palm(&env);
    let z0 = env.data().xipos()[l.body_object][2];
    run_physics(&mut env, &mut filter, &desired, 2.0, None);
    let end = object_in_palm(&env);
    let z1 = env.data().xipos()[l.body_object][2];
    ((end - start).norm(), z1 - z0)
}
