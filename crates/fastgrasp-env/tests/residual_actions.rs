//! The residual pass-through inverts the action decoding at the measured joints: an action
//! built from the observation alone (a = gain · q + bias) decodes to the observed arm and hand
//! joint positions, to float precision (rad), for every object-and-seed reset tried.

mod common;

use fastgrasp_core::VecEnv;
use fastgrasp_env::actions::decode_action;
use fastgrasp_env::*;

#[test]
fn hold_actions_decode_to_the_measured_joints() {
    let mut v = common::primitives_vec_env(3, 1, 9);
    let mut obs = vec![0f32; 3 * OBS_DIM];
    v.reset(9, &mut obs, &mut []);
    let env = &v.envs()[0];
    let (cfg, layout) = (env.robot_limits(), env.layout());
    let obs_cfg = env.config().observation.clone();
    assert!(residual_maps(ResidualActions::None, cfg, &obs_cfg, layout).is_empty());
    assert_eq!(
        residual_maps(ResidualActions::Arm, cfg, &obs_cfg, layout).len(),
        5
    );
    let maps = residual_maps(ResidualActions::ArmHand, cfg, &obs_cfg, layout);
    assert_eq!(maps.len(), 21);
    for o in obs.chunks(OBS_DIM) {
        let mut a = vec![0f32; ACT_DIM];
        for m in &maps {
            a[m.action] = (m.gain * o[m.obs] as f64 + m.bias) as f32;
        }
        let c = decode_action(&a, cfg, layout);
        for (i, (&arm, &q)) in c.arm.iter().zip(&o[..5]).enumerate() {
            assert!((arm - q as f64).abs() < 1e-5, "arm {i}: {arm} vs {q}");
        }
        for (i, (&hand, &q)) in c.hand.iter().zip(&o[5..21]).enumerate() {
            assert!((hand - q as f64).abs() < 1e-5, "hand {i}: {hand} vs {q}");
        }
    }
}

/// `arm_plan`: an action built from the observation's reach-plan block alone decodes to g's
/// planned grasp joints (rad), whatever the measured joints are.
#[test]
fn plan_actions_decode_to_the_planned_grasp_joints() {
    use fastgrasp_env::observation::{PLAN_DIM, ReachPlan, assemble_plan};
    let mut v = common::primitives_vec_env(1, 1, 9);
    let mut obs0 = vec![0f32; OBS_DIM];
    v.reset(9, &mut obs0, &mut []);
    let env = &v.envs()[0];
    let (cfg, layout) = (env.robot_limits(), env.layout());
    let obs_cfg = env.config().observation.clone();
    let maps = residual_maps(ResidualActions::ArmPlan, cfg, &obs_cfg, layout);
    assert_eq!(maps.len(), 5);
    let plan = ReachPlan {
        q_pre: [3.0, 0.2, -1.4, 0.5, 1.9],
        q_grasp: [2.9, 0.6, -1.9, 1.1, 2.2],
        x_pre: 1.7,
        x_grasp: 1.8,
    };
    let mut obs = obs0.clone();
    obs.resize(OBS_DIM + PLAN_DIM, 0.0);
    assemble_plan(Some(&plan), 0.4, &mut obs[OBS_DIM..]);
    let mut a = vec![0f32; ACT_DIM];
    for m in &maps {
        assert!(
            m.obs >= OBS_DIM,
            "reads the plan block, not the measured joints"
        );
        a[m.action] = (m.gain * obs[m.obs] as f64 + m.bias) as f32;
    }
    let c = decode_action(&a, cfg, layout);
    for i in 0..5 {
        assert!(
            (c.arm[i] - plan.q_grasp[i]).abs() < 1e-5,
            "arm {i}: {} vs {}",
            c.arm[i],
            plan.q_grasp[i]
        );
    }
}
