//! The grasp vector g the CVAE models (§IV-B): `[pos (3, m, relative to the cloud centroid),
//! rot6d (6, first two columns of R), qpos (16, rad)]` = 25 numbers, and its conversion to and
//! from [`fastgrasp_grasp::Grasp`].

use fastgrasp_grasp::{Frame, Grasp, HAND_DOF};
use nalgebra::Vector3;

/// Size of g.
pub const GRASP_DIM: usize = 3 + 6 + HAND_DOF;
/// Range of the position in g.
pub const POS: std::ops::Range<usize> = 0..3;
/// Range of the 6-D rotation in g.
pub const ROT: std::ops::Range<usize> = 3..9;
/// Range of the joints in g.
pub const JOINTS: std::ops::Range<usize> = 9..GRASP_DIM;

/// g of a grasp whose position is taken relative to `centroid` (same frame, m).
pub fn encode<F: Frame>(g: &Grasp<F>, centroid: &Vector3<f64>) -> [f64; GRASP_DIM] {
    let mut v = [0.0; GRASP_DIM];
    let p = g.pos - centroid;
    v[POS].copy_from_slice(p.as_slice());
    v[ROT].copy_from_slice(&g.rot6d());
    v[JOINTS].copy_from_slice(&g.qpos);
    v
}

/// The grasp of a vector g (6-D rotation by Gram–Schmidt), translated back by `centroid`.
pub fn decode<F: Frame>(v: &[f64], centroid: &Vector3<f64>) -> Grasp<F> {
    let pos = Vector3::new(v[0], v[1], v[2]) + centroid;
    let mut r6 = [0.0; 6];
    r6.copy_from_slice(&v[ROT]);
    let mut q = [0.0; HAND_DOF];
    q.copy_from_slice(&v[JOINTS]);
    Grasp::from_rot6d(pos, r6, q)
}

/// Rotate g (centred position and 6-D rotation) about the vertical axis by `yaw` (rad): the
/// grasp that goes with a cloud rotated the same way. Joints are unchanged.
pub fn rotate_yaw(v: &mut [f64; GRASP_DIM], yaw: f64) {
    let (s, c) = yaw.sin_cos();
    for base in [0, 3, 6] {
        let (x, y) = (v[base], v[base + 1]);
        v[base] = c * x - s * y;
        v[base + 1] = s * x + c * y;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fastgrasp_grasp::ObjectFrame;

    #[test]
    fn encode_decode_round_trip_and_yaw_matches_frame_rotation() {
        let g: Grasp<ObjectFrame> = Grasp::new(
            Vector3::new(0.1, -0.05, 0.02),
            [0.3, -0.4, 1.2],
            [0.1; HAND_DOF],
        );
        let c = Vector3::new(0.01, 0.02, 0.03);
        let v = encode(&g, &c);
        let back: Grasp<ObjectFrame> = decode(&v, &c);
        assert!((back.pos - g.pos).norm() < 1e-12);
        assert!((back.rotation_matrix() - g.rotation_matrix()).norm() < 1e-9);
        // Yaw rotation of g equals rotating the grasp's pose about z through the centroid.
        let yaw = 0.7;
        let mut w = v;
        rotate_yaw(&mut w, yaw);
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).into_inner();
        let want_p = rz * (g.pos - c);
        let want_r = rz * g.rotation_matrix();
        let got: Grasp<ObjectFrame> = decode(&w, &Vector3::zeros());
        assert!((got.pos - want_p).norm() < 1e-12);
        assert!((got.rotation_matrix() - want_r).norm() < 1e-9);
    }
}
