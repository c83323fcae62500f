//! The policy observation O_t = (q_t, v_t, o_t, c_t, g) of paper §IV-D "Observation": what is
//! measured ([`Measurements`], read from MuJoCo by [`measure`] or from a robot), the pure step
//! from measurements + guidance to [`ObsParts`] ([`observation_parts`]) and the concatenation
//! ([`assemble_observation`]). The simulator env and the deployment runtime call the same three
//! functions, so there is no train/deploy skew.

use fastgrasp_core::HAND_DOF;
use fastgrasp_core::{euler_from_matrix, matrix_from_euler};
use fastgrasp_sim::RobotLayout;
use fastgrasp_sim::mujoco_rs::prelude::*;
use fastgrasp_sim::mujoco_rs::wrappers::mj_model::traits::ModelType;
use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::contacts::touch_bits;
use crate::guidance::Guidance;

/// Observation size: q_arm 5 + q_hand 16 + (v_f, v_y) 2 + object position in the wrist-camera
/// frame 3 + object–palm distance 1 + contacts 9 + guidance (pos 3 + Euler rot 3 + qpos 16) 22.
pub const OBS_DIM: usize = 58;

/// Entries the optional reach plan appends (`observation.reach_plan`): pre-grasp arm joints
/// (5, rad), grasp arm joints (5, rad), base x still to go to the pre-grasp and to the grasp
/// solution (2, m, along the path), and 1 when g is reachable (all 13 are 0 when it is not).
pub const PLAN_DIM: usize = 13;

/// g's whole-body reach solution, solved once per episode at reset.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ReachPlan {
    pub q_pre: [f64; 5],
    pub q_grasp: [f64; 5],
    /// Base x of the pre-grasp and grasp solutions (world, m).
    pub x_pre: f64,
    pub x_grasp: f64,
}

/// Write the plan block (length [`PLAN_DIM`]) for the base at world x `base_x`.
pub fn assemble_plan(plan: Option<&ReachPlan>, base_x: f64, out: &mut [f32]) {
    debug_assert_eq!(out.len(), PLAN_DIM);
    match plan {
        None => out.iter_mut().for_each(|o| *o = 0.0),
        Some(p) => {
            for (o, v) in out.iter_mut().zip(p.q_pre.iter().chain(&p.q_grasp)) {
                *o = *v as f32;
            }
            out[10] = (p.x_pre - base_x) as f32;
            out[11] = (p.x_grasp - base_x) as f32;
            out[12] = 1.0;
        }
    }
}

/// Named offsets of each block in the observation vector.
pub mod idx {
    pub const Q_ARM: usize = 0; // 5
    pub const Q_HAND: usize = 5; // 16
    pub const V_BASE: usize = 21; // 2: v_f (m/s), v_y (rad/s)
    pub const OBJ_CAM: usize = 23; // 3 (m)
    pub const OBJ_DIST: usize = 26; // 1 (m)
    pub const CONTACTS: usize = 27; // 9 (0/1)
    pub const G_POS: usize = 36; // 3 (m, robot base frame)
    pub const G_ROT: usize = 39; // 3 (rad, robot base frame)
    pub const G_QPOS: usize = 42; // 16 (rad)
}

/// The quantities the observation is assembled from (already noised where configured).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ObsParts {
    pub q_arm: [f64; 5],
    pub q_hand: [f64; HAND_DOF],
    pub v_f: f64,
    pub v_y: f64,
    /// Object position in the wrist-camera frame (m).
    pub obj_cam: [f64; 3],
    /// Distance object – palm centre (m).
    pub obj_palm_dist: f64,
    pub contacts: [bool; 9],
    /// Guidance palm position and Euler rotation in the current robot base frame.
    pub g_pos: [f64; 3],
    pub g_rot: [f64; 3],
    pub g_qpos: [f64; HAND_DOF],
}

/// What the robot measures at one control step, before any observation noise (paper §IV-D
/// Observation). On the simulator [`measure`] fills it from MuJoCo; on a robot it comes from
/// the joint-state, base-velocity, object-tracker, tactile and odometry streams.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Measurements {
    /// Arm joint positions (rad), j1 j2 j3 j5 j6.
    pub q_arm: [f64; 5],
    /// Hand joint positions (rad), LEAP order.
    pub q_hand: [f64; HAND_DOF],
    /// Measured base forward velocity (m/s) and yaw rate (rad/s).
    pub v_f: f64,
    pub v_y: f64,
    /// Object position in the wrist-camera frame (m).
    pub obj_cam: [f64; 3],
    /// Distance object – palm centre (m).
    pub obj_palm_dist: f64,
    /// The 9 binary touch bits (palm first).
    pub contacts: [bool; 9],
    /// Base pose in the frame the guidance is expressed in (world / odometry at episode start):
    /// x, y (m), yaw (rad).
    pub base_pose: [f64; 3],
}

/// Read [`Measurements`] from the simulator state (kinematics up to date): joint positions,
/// base velocity in the heading direction, the object's centre (`xipos`) in the wrist camera
/// frame and its distance to the palm centre site, touch bits over `touch_threshold_n` (N), and
/// the base pose from its planar joints.
pub fn measure<M: ModelType>(
    data: &MjData<M>,
    layout: &RobotLayout,
    touch_threshold_n: f64,
) -> Measurements {
    let q = data.qpos();
    let qv = data.qvel();
    let mut m = Measurements::default();
    for i in 0..5 {
        m.q_arm[i] = q[layout.arm_qpos[i]];
    }
    for i in 0..HAND_DOF {
        m.q_hand[i] = q[layout.hand_qpos[i]];
    }
    let yaw = q[layout.base_qpos[2]];
    m.v_f = qv[layout.base_qvel[0]] * yaw.cos() + qv[layout.base_qvel[1]] * yaw.sin();
    m.v_y = qv[layout.base_qvel[2]];
    let obj = Vector3::from(data.xipos()[layout.body_object]);
    let cam_p = Vector3::from(data.cam_xpos()[layout.camera_wrist]);
    let cam_r = Matrix3::from_row_slice(&data.cam_xmat()[layout.camera_wrist]);
    m.obj_cam = (cam_r.transpose() * (obj - cam_p)).into();
    let pc = Vector3::from(data.site_xpos()[layout.site_palm_center]);
    m.obj_palm_dist = (obj - pc).norm();
    m.contacts = touch_bits(data.sensordata(), layout, touch_threshold_n);
    m.base_pose = [q[layout.base_qpos[0]], q[layout.base_qpos[1]], yaw];
    m
}

/// Observation noise (domain randomization, paper §V-A); zero on the robot.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ObsNoise {
    /// Joint position noise σ (rad).
    pub joint: f64,
    /// Object position noise σ (m).
    pub object: f64,
}

/// From measurements and the episode's guidance (world / odometry frame) to the observation
/// parts (paper §IV-D Observation): noise `noise(σ)` is added to the joints (5 + 16 draws, in
/// that order) and to the object position (3 draws); the guidance pose is expressed in the
/// current robot base frame (docs/decisions.md: guidance frame). `noise` returns a sample of
/// N(0, σ²) (the env draws from its noise stream; the robot passes `|_| 0.0`).
pub fn observation_parts(
    m: &Measurements,
    guidance: &Guidance,
    sigma: ObsNoise,
    mut noise: impl FnMut(f64) -> f64,
) -> ObsParts {
    let mut p = ObsParts::default();
    for i in 0..5 {
        p.q_arm[i] = m.q_arm[i] + noise(sigma.joint);
    }
    for i in 0..HAND_DOF {
        p.q_hand[i] = m.q_hand[i] + noise(sigma.joint);
    }
    p.v_f = m.v_f;
    p.v_y = m.v_y;
    for i in 0..3 {
        p.obj_cam[i] = m.obj_cam[i] + noise(sigma.object);
    }
    p.obj_palm_dist = m.obj_palm_dist;
    p.contacts = m.contacts;
    let [bx, by, yaw] = m.base_pose;
    let base = Vector3::new(bx, by, 0.0);
    let rb = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).into_inner();
    let gp = rb.transpose() * (Vector3::from(guidance.pos) - base);
    p.g_pos = gp.into();
    p.g_rot = euler_from_matrix(&(rb.transpose() * matrix_from_euler(guidance.rot)));
    p.g_qpos = guidance.qpos;
    p
}

/// Assemble O_t (paper §IV-D Observation) into `out` (length [`OBS_DIM`]). `tactile = false`
/// zeros c_t (the Table II "w/o Tactile_obs" ablation), `guidance = false` zeros g.
pub fn assemble_observation(p: &ObsParts, tactile: bool, guidance: bool, out: &mut [f32]) {
    debug_assert_eq!(out.len(), OBS_DIM);
    let mut k = 0;
    let mut put = |v: f64| {
        out[k] = v as f32;
        k += 1;
    };
    p.q_arm.iter().for_each(|&v| put(v)); // 5
    p.q_hand.iter().for_each(|&v| put(v)); // 16
    put(p.v_f); // 1
    put(p.v_y); // 1
    p.obj_cam.iter().for_each(|&v| put(v)); // 3
    put(p.obj_palm_dist); // 1
    p.contacts
        .iter()
        .for_each(|&c| put(if tactile && c { 1.0 } else { 0.0 })); // 9
    let gs = if guidance { 1.0 } else { 0.0 };
    p.g_pos.iter().for_each(|&v| put(gs * v)); // 3
    p.g_rot.iter().for_each(|&v| put(gs * v)); // 3
    p.g_qpos.iter().for_each(|&v| put(gs * v)); // 16
    debug_assert_eq!(k, OBS_DIM);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_land_at_their_offsets() {
        let mut p = ObsParts::default();
        p.q_arm[0] = 1.0;
        p.v_y = 2.0;
        p.obj_palm_dist = 3.0;
        p.contacts[8] = true;
        p.g_qpos[15] = 4.0;
        let mut o = vec![0.0f32; OBS_DIM];
        assemble_observation(&p, true, true, &mut o);
        assert_eq!(o[idx::Q_ARM], 1.0);
        assert_eq!(o[idx::V_BASE + 1], 2.0);
        assert_eq!(o[idx::OBJ_DIST], 3.0);
        assert_eq!(o[idx::CONTACTS + 8], 1.0);
        assert_eq!(o[idx::G_QPOS + 15], 4.0);
        assemble_observation(&p, false, false, &mut o);
        assert_eq!(o[idx::CONTACTS + 8], 0.0);
        assert_eq!(o[idx::G_QPOS + 15], 0.0);
    }
}
