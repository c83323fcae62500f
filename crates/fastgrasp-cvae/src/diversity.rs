//! Diversity metrics of sampled grasps (§IV-B "diverse grasp candidates"): the pose distance
//! `d(g, h) = ‖p_g − p_h‖ + r·θ(R_g, R_h)` (m; θ the geodesic angle, r = [`ROT_LENGTH_M`] so
//! 1 rad weighs like 10 cm), its mean over all pairs, and the coverage of reference grasps: the
//! fraction of reference grasps with a sample within [`COVER_POS_M`] and [`COVER_ROT_RAD`].

use fastgrasp_grasp::{Frame, Grasp};
use nalgebra::Matrix3;

/// Length that converts rotation angle to distance in [`pose_distance`] (m/rad).
pub const ROT_LENGTH_M: f64 = 0.1;
/// Coverage: position tolerance (m).
pub const COVER_POS_M: f64 = 0.02;
/// Coverage: rotation tolerance (rad, 30°).
pub const COVER_ROT_RAD: f64 = std::f64::consts::FRAC_PI_6;

/// Geodesic angle between two rotations (rad, [0, π]).
pub fn geodesic(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    let c = (((a.transpose() * b).trace() - 1.0) / 2.0).clamp(-1.0, 1.0);
    c.acos()
}

/// Position distance (m) and rotation angle (rad) of two grasps.
pub fn pose_parts<F: Frame>(g: &Grasp<F>, h: &Grasp<F>) -> (f64, f64) {
    (
        (g.pos - h.pos).norm(),
        geodesic(&g.rotation_matrix(), &h.rotation_matrix()),
    )
}

/// `d(g, h)` of the module doc (m).
pub fn pose_distance<F: Frame>(g: &Grasp<F>, h: &Grasp<F>) -> f64 {
    let (p, r) = pose_parts(g, h);
    p + ROT_LENGTH_M * r
}

/// Mean pairwise (distance, position part, rotation part) over all pairs; zeros for < 2 grasps.
pub fn mean_pairwise<F: Frame>(gs: &[Grasp<F>]) -> (f64, f64, f64) {
    let rots: Vec<Matrix3<f64>> = gs.iter().map(|g| g.rotation_matrix()).collect();
    let (mut d, mut p, mut r, mut n) = (0.0, 0.0, 0.0, 0usize);
    for i in 0..gs.len() {
        for j in i + 1..gs.len() {
            let dp = (gs[i].pos - gs[j].pos).norm();
            let dr = geodesic(&rots[i], &rots[j]);
            d += dp + ROT_LENGTH_M * dr;
            p += dp;
            r += dr;
            n += 1;
        }
    }
    if n == 0 {
        return (0.0, 0.0, 0.0);
    }
    let k = n as f64;
    (d / k, p / k, r / k)
}

/// Fraction of `reference` grasps with a sample within the coverage tolerances.
pub fn coverage<F: Frame>(samples: &[Grasp<F>], reference: &[Grasp<F>]) -> f64 {
    if reference.is_empty() {
        return 0.0;
    }
    let srots: Vec<Matrix3<f64>> = samples.iter().map(|g| g.rotation_matrix()).collect();
    let covered = reference
        .iter()
        .filter(|h| {
            let rh = h.rotation_matrix();
            samples.iter().zip(&srots).any(|(g, rg)| {
                (g.pos - h.pos).norm() <= COVER_POS_M && geodesic(rg, &rh) <= COVER_ROT_RAD
            })
        })
        .count();
    covered as f64 / reference.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use fastgrasp_core::HAND_DOF;
    use fastgrasp_grasp::ObjectFrame;
    use nalgebra::Vector3;

    #[test]
    fn distances_and_coverage() {
        let a: Grasp<ObjectFrame> = Grasp::new(Vector3::zeros(), [0.0; 3], [0.0; HAND_DOF]);
        let b: Grasp<ObjectFrame> = Grasp::new(
            Vector3::new(0.03, 0.04, 0.0),
            [0.0, 0.0, 1.0],
            [0.0; HAND_DOF],
        );
        let (p, r) = pose_parts(&a, &b);
        assert!((p - 0.05).abs() < 1e-12 && (r - 1.0).abs() < 1e-9);
        assert!((pose_distance(&a, &b) - 0.15).abs() < 1e-9);
        assert!((mean_pairwise(&[a, b]).0 - 0.15).abs() < 1e-9);
        assert_eq!(coverage(&[a], &[a, b]), 0.5);
    }
}
