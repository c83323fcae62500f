//! Translational manipulability m = √det(J_p J_pᵀ) of the arm (Yoshikawa) and its gradient
//! ∂m/∂q from the geometric Jacobian alone (Haviland & Corke's manipulator Hessian for
//! revolute joints), for NEO's manipulability cost term.

use nalgebra::{Matrix3, SMatrix, Vector3};

/// Arm joints in the chain (j1 j2 j3 j5 j6).
pub const NA: usize = 5;

/// m and ∂m/∂q for a revolute chain: `jp` columns are ∂p/∂q_i (world), `axes` the joint
/// axes z_i (world), both in chain order. Column i of ∂J_p/∂q_j is z_j × J_p,i for j ≤ i and
/// z_i × J_p,j for j > i; ∂m/∂q_j = m·tr((J_p J_pᵀ)⁻¹ (∂J_p/∂q_j) J_pᵀ).
pub fn manipulability_gradient(
    jp: &SMatrix<f64, 3, NA>,
    axes: &[Vector3<f64>; NA],
) -> (f64, [f64; NA]) {
    let a: Matrix3<f64> = jp * jp.transpose();
    let det = a.determinant();
    if det <= 1e-12 {
        return (0.0, [0.0; NA]);
    }
    let m = det.sqrt();
    let ainv = a.try_inverse().unwrap_or_else(Matrix3::zeros);
    let mut g = [0.0; NA];
    for (j, gj) in g.iter_mut().enumerate() {
        let mut h = SMatrix::<f64, 3, NA>::zeros();
        for i in 0..NA {
            let col = if j <= i {
                axes[j].cross(&jp.column(i).into_owned())
            } else {
                axes[i].cross(&jp.column(j).into_owned())
            };
            h.set_column(i, &col);
        }
        *gj = m * (ainv * h * jp.transpose()).trace();
    }
    (m, g)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A planar-ish 5R chain with explicit forward kinematics, to check the gradient by
    /// finite differences.
    fn chain(q: &[f64; NA]) -> (SMatrix<f64, 3, NA>, [Vector3<f64>; NA]) {
        use nalgebra::Rotation3;
        let axes_local = [
            Vector3::z(),
            Vector3::y(),
            Vector3::y(),
            Vector3::x(),
            Vector3::y(),
        ];
        let links = [0.1, 0.4, 0.35, 0.1, 0.08];
        let mut r = Rotation3::identity();
        let mut p = Vector3::zeros();
        let mut joints = Vec::new();
        for i in 0..NA {
            let axis = r * axes_local[i];
            joints.push((p, axis));
            r *= Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axes_local[i]), q[i]);
            p += r * Vector3::new(links[i], 0.0, 0.02);
        }
        let mut jp = SMatrix::<f64, 3, NA>::zeros();
        let mut axes = [Vector3::zeros(); NA];
        for i in 0..NA {
            let (pi, zi) = joints[i];
            jp.set_column(i, &zi.cross(&(p - pi)));
            axes[i] = zi;
        }
        (jp, axes)
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let q = [0.3, -0.7, 1.1, 0.4, -0.5];
        let (jp, axes) = chain(&q);
        let (m, g) = manipulability_gradient(&jp, &axes);
        assert!(m > 1e-3);
        for j in 0..NA {
            let h = 1e-6;
            let mut qp = q;
            qp[j] += h;
            let mut qm = q;
            qm[j] -= h;
            let mp = manipulability_gradient(&chain(&qp).0, &chain(&qp).1).0;
            let mm = manipulability_gradient(&chain(&qm).0, &chain(&qm).1).0;
            let fd = (mp - mm) / (2.0 * h);
            assert!(
                (fd - g[j]).abs() < 1e-5 + 1e-4 * fd.abs(),
                "joint {j}: analytic {} vs finite difference {fd}",
                g[j]
            );
        }
    }
}
