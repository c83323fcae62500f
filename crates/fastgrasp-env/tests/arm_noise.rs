//! Arm action noise in radians (`randomization.arm_noise_units = "rad"`): the std of the arm's
//! joint-target noise is `arm_action_noise_rad` (0.005 rad) on every joint whatever the action
//! box, while the normalised rule gives `action_noise × arm_action_half_range` (rad), which
//! doubles when the box doubles.

use std::sync::Arc;

use fastgrasp_env::actions::decode_action;
use fastgrasp_env::randomization::ArmNoiseUnits;
use fastgrasp_env::*;

/// Per-joint std (rad) of the decoded arm targets around the noiseless decode of a zero
/// action, over `steps` control steps of one env.
fn arm_target_std(units: ArmNoiseUnits, box_scale: f64, steps: usize) -> [f64; 5] {
    let mut cfg = EnvConfig::default();
    cfg.randomization.arm_noise_units = units;
    cfg.randomization.action_noise = 0.02;
    cfg.randomization.arm_action_noise_rad = 0.005;
    for h in cfg.robot.arm_action_half_range.iter_mut() {
        *h *= box_scale;
    }
    let bank = Arc::new(
        ModelBank::new(
            fastgrasp_sim::primitives::default_primitives(),
            Default::default(),
        )
        .unwrap(),
    );
    let mut env = FastGraspEnv::new(
        Arc::new(cfg),
        bank,
        Arc::new(HeuristicGuidance),
        0,
        3,
        ObjectSchedule::Fixed(0),
    );
    let mut obs = vec![0f32; OBS_DIM];
    env.reset(&mut obs).unwrap();
    let zero = [0f32; ACT_DIM];
    let clean = decode_action(&zero, env.robot_limits(), env.layout());
    let mut sq = [0f64; 5];
    for _ in 0..steps {
        let r = env.step(&zero, &mut obs);
        for (i, s) in sq.iter_mut().enumerate() {
            *s += (env.desired_commands().arm[i] - clean.arm[i]).powi(2);
        }
        if r.end.is_some() {
            env.reset(&mut obs).unwrap();
        }
    }
    sq.map(|s| (s / steps as f64).sqrt())
}

#[test]
fn radian_arm_noise_does_not_scale_with_the_action_box() {
    let steps = 400;
    for scale in [1.0, 2.0] {
        let std = arm_target_std(ArmNoiseUnits::Rad, scale, steps);
        for (i, s) in std.iter().enumerate() {
            // 400 draws: the sample std is within ~±7 % (2σ) of 0.005 rad.
            assert!(
                (s - 0.005).abs() < 0.0006,
                "box ×{scale}, j{i}: std {s} rad"
            );
        }
    }
    let h = EnvConfig::default().robot.arm_action_half_range;
    let one = arm_target_std(ArmNoiseUnits::Normalized, 1.0, steps);
    let two = arm_target_std(ArmNoiseUnits::Normalized, 2.0, steps);
    for i in 0..5 {
        let want = 0.02 * h[i];
        assert!(
            (one[i] - want).abs() < 0.15 * want,
            "j{i}: {} vs {want} rad",
            one[i]
        );
        assert!(
            (two[i] - 2.0 * want).abs() < 0.3 * want,
            "j{i}: {} vs {} rad",
            two[i],
            2.0 * want
        );
    }
}
