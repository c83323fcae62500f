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
    assert!(residual_maps(ResidualActions::None, cfg, layout).is_empty());
    assert_eq!(residual_maps(ResidualActions::Arm, cfg, layout).len(), 5);
    let maps = residual_maps(ResidualActions::ArmHand, cfg, layout);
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
