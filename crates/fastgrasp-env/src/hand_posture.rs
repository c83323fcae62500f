//! A reference power-grasp posture of the LEAP hand and a helper that closes it on an object
//! held against the palm: used by the physical sanity tests and the snapshot picture.
//!
//! The posture was chosen by a grid search over thumb joints, finger flexion and object
//! placement (`cargo test -p fastgrasp-env --test physics_sanity search_grasp -- --ignored`),
//! minimising the worst in-palm slip of a 5 cm cube and a 6 cm cylinder over a 2 s hold.

use fastgrasp_core::HAND_DOF;
use nalgebra::{Matrix3, Vector3};

use crate::actions::{CommandFilter, Commands};
use crate::env::FastGraspEnv;

/// Closed power grasp (rad, LEAP order): fingers mcp = pip = 1.1, dip = 0.77, no abduction;
/// thumb cmc 2.0, axl 0.0, mcp 1.0, ipl 0.0.
pub const POWER_GRASP: [f64; HAND_DOF] = [
    1.1, 0.0, 1.1, 0.77, 1.1, 0.0, 1.1, 0.77, 1.1, 0.0, 1.1, 0.77, 2.0, 0.0, 1.0, 0.0,
];

/// Where a held object's centre sits in the palm frame, before its half-width offset along
/// the palm normal: under the proximal phalanges, between index and ring, on the palm face (m).
pub const GRASP_CENTER_IN_PALM: [f64; 3] = [0.01, -0.0225, -0.035];

/// Palm frame origin (world) and rotation (palm → world).
pub fn palm_frame(env: &FastGraspEnv) -> (Vector3<f64>, Matrix3<f64>) {
    let l = env.layout();
    let d = env.data();
    (
        Vector3::from(d.xpos()[l.body_palm]),
        Matrix3::from_row_slice(&d.xmat()[l.body_palm]),
    )
}

/// Object centre in the palm frame (m).
pub fn object_in_palm(env: &FastGraspEnv) -> Vector3<f64> {
    let (p, r) = palm_frame(env);
    let o = Vector3::from(env.data().xipos()[env.layout().body_object]);
    r.transpose() * (o - p)
}

/// Advance the env's MuJoCo data for `seconds` with rate-limited commands (no task logic);
/// `pin` holds the object at that free-joint pose at every MuJoCo step (a support).
pub fn run_physics(
    env: &mut FastGraspEnv,
    filter: &mut CommandFilter,
    desired: &Commands,
    seconds: f64,
    pin: Option<[f64; 7]>,
) {
    let cfg = env.config().clone();
    let l = env.layout().clone();
    let dt = cfg.control.mj_dt();
    let n = (seconds / dt).round() as usize;
    let d = env.data_mut();
    for _ in 0..n {
        filter.advance(desired, &cfg.robot, dt);
        filter.write_ctrl(d.ctrl_mut(), &l);
        if let Some(p) = pin {
            d.qpos_mut()[l.object_qpos..l.object_qpos + 7].copy_from_slice(&p);
            d.qvel_mut()[l.object_qvel..l.object_qvel + 6]
                .iter_mut()
                .for_each(|v| *v = 0.0);
        }
        d.step();
    }
}

/// Move the table away, hold the object (half-width `half`, m) against the palm, close
/// `posture` around it for `close_s` seconds while it is supported, then release the support.
/// Returns the filter and desired commands to continue with.
pub fn close_on_object(
    env: &mut FastGraspEnv,
    half: f64,
    posture: [f64; HAND_DOF],
    close_s: f64,
) -> (CommandFilter, Commands) {
    let l = env.layout().clone();
    env.data_mut().mocap_pos_mut()[l.mocap_table] = [2.2, 0.7, -5.0];
    env.data_mut().forward();
    let (pp, r) = palm_frame(env);
    let normal = -r.column(2).into_owned();
    let p = pp + r * Vector3::from(GRASP_CENTER_IN_PALM) + normal * (half + 0.005);
    let pin = [p.x, p.y, p.z, 1.0, 0.0, 0.0, 0.0];
    let mut filter = CommandFilter {
        sent: *env.sent_commands(),
    };
    let mut desired = *env.sent_commands();
    desired.hand = posture;
    run_physics(env, &mut filter, &desired, close_s, Some(pin));
    (filter, desired)
}
