//! Properties of the rotation conventions (proptest): Euler → matrix is a proper rotation
//! (orthonormal, det +1); matrix → Euler → matrix gives the same rotation (to 1e-9, gimbal
//! lock included); the 6-D representation round-trips; any non-degenerate 6-D vector maps to a
//! proper rotation whose first column is the normalised first half; a degenerate one gives the
//! identity, never NaN; quaternions of any norm give proper rotations.

use fastgrasp_core::rotation::{matrix_from_quat, matrix_from_rot6d};
use fastgrasp_core::{euler_from_matrix, matrix_from_euler, rot6d_from_matrix};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use std::f64::consts::PI;

fn is_rotation(m: &Matrix3<f64>) -> bool {
    (m.transpose() * m - Matrix3::identity()).norm() < 1e-9 && (m.determinant() - 1.0).abs() < 1e-9
}

fn euler() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        4 => prop::array::uniform3(-PI..PI),
        // Gimbal lock: pitch at ±π/2.
        1 => (-PI..PI, prop_oneof![Just(PI / 2.0), Just(-PI / 2.0)], -PI..PI)
            .prop_map(|(r, p, y)| [r, p, y]),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn euler_round_trip_gives_the_same_rotation(e in euler()) {
        let m = matrix_from_euler(e);
        prop_assert!(is_rotation(&m));
        let back = matrix_from_euler(euler_from_matrix(&m));
        prop_assert!((back - m).norm() < 1e-9, "{e:?}: {}", (back - m).norm());
        let p = euler_from_matrix(&m)[1];
        prop_assert!((-PI / 2.0 - 1e-12..=PI / 2.0 + 1e-12).contains(&p), "pitch {p}");
    }

    #[test]
    fn rot6d_round_trips(e in euler()) {
        let m = matrix_from_euler(e);
        let back = matrix_from_rot6d(rot6d_from_matrix(&m));
        prop_assert!((back - m).norm() < 1e-9);
    }

    #[test]
    fn any_6d_vector_maps_to_a_rotation(r in prop::array::uniform6(-5.0f64..5.0)) {
        let m = matrix_from_rot6d(r);
        prop_assert!(m.iter().all(|v| v.is_finite()));
        prop_assert!(is_rotation(&m));
        let a = Vector3::new(r[0], r[1], r[2]);
        let b = Vector3::new(r[3], r[4], r[5]);
        if a.norm() > 1e-6 && a.normalize().cross(&b).norm() > 1e-6 {
            prop_assert!((m.column(0) - a.normalize()).norm() < 1e-9);
        }
    }

    #[test]
    fn degenerate_6d_vectors_give_the_identity(a in prop::array::uniform3(-5.0f64..5.0), s in -3.0f64..3.0) {
        // Second column parallel to the first, or the first zero.
        let m = matrix_from_rot6d([a[0], a[1], a[2], s * a[0], s * a[1], s * a[2]]);
        prop_assert_eq!(m, Matrix3::identity(), "a = {:?}, s = {}", a, s);
        prop_assert_eq!(matrix_from_rot6d([0.0, 0.0, 0.0, a[0], a[1], a[2]]), Matrix3::identity());
    }

    #[test]
    fn quaternions_of_any_norm_give_rotations(q in prop::array::uniform4(-3.0f64..3.0)) {
        prop_assume!(q.iter().map(|v| v * v).sum::<f64>() > 1e-6);
        prop_assert!(is_rotation(&matrix_from_quat(q)));
    }
}
