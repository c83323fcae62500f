//! The policy observation O_t = (q_t, v_t, o_t, c_t, g) of paper §IV-D "Observation".

/// Observation size: q_arm 5 + q_hand 16 + (v_f, v_y) 2 + object position in the wrist-camera
/// frame 3 + object–palm distance 1 + contacts 9 + guidance (pos 3 + Euler rot 3 + qpos 16) 22.
pub const OBS_DIM: usize = 58;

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
    pub q_hand: [f64; 16],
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
    pub g_qpos: [f64; 16],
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
