//! Rotation conventions used everywhere in FastGrasp (stated once, here).
//!
//! **Euler angles** `rot = (roll, pitch, yaw)` in radians are fixed-axis X-Y-Z, the URDF `rpy`
//! convention: `R = Rz(yaw) · Ry(pitch) · Rx(roll)`; pitch is returned in [-π/2, π/2].
//! **6-D rotation** (Zhou et al. 2019) is the first two columns of `R`, `[r11 r21 r31 r12 r22 r32]`.
//! Quaternions follow MuJoCo order `(w, x, y, z)`.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// `R = Rz(yaw)·Ry(pitch)·Rx(roll)` from `rot = [roll, pitch, yaw]` (rad).
pub fn matrix_from_euler(rot: [f64; 3]) -> Matrix3<f64> {
    Rotation3::from_euler_angles(rot[0], rot[1], rot[2]).into_inner()
}

/// Inverse of [`matrix_from_euler`]: `[roll, pitch, yaw]` (rad) of a rotation matrix.
pub fn euler_from_matrix(m: &Matrix3<f64>) -> [f64; 3] {
    let r = Rotation3::from_matrix_unchecked(*m);
    let (roll, pitch, yaw) = r.euler_angles();
    [roll, pitch, yaw]
}

/// The 6-D representation: the first two columns of `m`, column-major.
pub fn rot6d_from_matrix(m: &Matrix3<f64>) -> [f64; 6] {
    [
        m[(0, 0)],
        m[(1, 0)],
        m[(2, 0)],
        m[(0, 1)],
        m[(1, 1)],
        m[(2, 1)],
    ]
}

/// Gram–Schmidt of a 6-D representation back to a rotation matrix. A degenerate input
/// (zero or parallel columns) returns the identity rather than NaN.
pub fn matrix_from_rot6d(r: [f64; 6]) -> Matrix3<f64> {
    let a = Vector3::new(r[0], r[1], r[2]);
    let b = Vector3::new(r[3], r[4], r[5]);
    let Some(x) = a.try_normalize(1e-12) else {
        return Matrix3::identity();
    };
    let b_perp = b - x * x.dot(&b);
    let Some(y) = b_perp.try_normalize(1e-12) else {
        return Matrix3::identity();
    };
    let z = x.cross(&y);
    Matrix3::from_columns(&[x, y, z])
}

/// Rotation matrix from a MuJoCo quaternion `(w, x, y, z)`.
pub fn matrix_from_quat(q: [f64; 4]) -> Matrix3<f64> {
    let uq = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        q[0], q[1], q[2], q[3],
    ));
    uq.to_rotation_matrix().into_inner()
}

/// Row-major 3×3 as MuJoCo stores `xmat` → nalgebra matrix.
pub fn matrix_from_mj(xmat: &[f64; 9]) -> Matrix3<f64> {
    Matrix3::from_row_slice(xmat)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_round_trip_matches_urdf_rpy() {
        let rot = [0.3, -0.4, 1.2];
        let m = matrix_from_euler(rot);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), 1.2);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), -0.4);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.3);
        let expect = (rz * ry * rx).into_inner();
        assert!((m - expect).norm() < 1e-12);
        let back = euler_from_matrix(&m);
        for i in 0..3 {
            assert!((back[i] - rot[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn rot6d_round_trip_and_degenerate() {
        let m = matrix_from_euler([0.1, 0.2, 0.3]);
        assert!((matrix_from_rot6d(rot6d_from_matrix(&m)) - m).norm() < 1e-12);
        assert_eq!(matrix_from_rot6d([0.0; 6]), Matrix3::identity());
    }
}
