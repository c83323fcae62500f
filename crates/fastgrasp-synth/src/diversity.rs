//! The diversity filter: keep up to K valid grasps per object, lowest energy first, skipping
//! near-duplicates (palm position, rotation and joints all within [`DiversityParams`]).

use fastgrasp_grasp::{Grasp, ObjectFrame};

use crate::config::DiversityParams;

/// Whether `a` and `b` are near-duplicates.
pub fn near_duplicate(a: &Grasp<ObjectFrame>, b: &Grasp<ObjectFrame>, p: &DiversityParams) -> bool {
    if (a.pos - b.pos).norm() >= p.pos_m {
        return false;
    }
    let rel = a.rotation_matrix().transpose() * b.rotation_matrix();
    let angle = ((rel.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
    if angle >= p.rot_rad {
        return false;
    }
    let dq: f64 = a
        .qpos
        .iter()
        .zip(&b.qpos)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt();
    dq < p.joints_rad
}

/// Indices of the kept grasps among `candidates` (`(grasp, energy, valid)`), at most `k`:
/// valid ones in increasing energy (ties by index), each not a near-duplicate of one kept.
pub fn select_diverse(
    candidates: &[(Grasp<ObjectFrame>, f64, bool)],
    k: usize,
    p: &DiversityParams,
) -> Vec<usize> {
    let mut order: Vec<usize> = (0..candidates.len()).filter(|&i| candidates[i].2).collect();
    order.sort_by(|&a, &b| candidates[a].1.total_cmp(&candidates[b].1).then(a.cmp(&b)));
    let mut kept: Vec<usize> = Vec::new();
    for i in order {
        if kept.len() >= k {
            break;
        }
        if kept
            .iter()
            .all(|&j| !near_duplicate(&candidates[i].0, &candidates[j].0, p))
        {
            kept.push(i);
        }
    }
    kept.sort_unstable();
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use fastgrasp_core::HAND_DOF;
    use nalgebra::Vector3;

    #[test]
    fn duplicates_are_dropped_and_distinct_grasps_kept() {
        let p = DiversityParams::default();
        let g = |x: f64| {
            Grasp::<ObjectFrame>::new(Vector3::new(x, 0.0, 0.0), [0.0; 3], [0.0; HAND_DOF])
        };
        // 0 and 1 are 2 mm apart (duplicates), 2 is 5 cm away.
        let c = vec![
            (g(0.0), 1.0, true),
            (g(0.002), 0.5, true),
            (g(0.05), 2.0, true),
            (g(0.1), 0.1, false),
        ];
        let kept = select_diverse(&c, 10, &p);
        assert_eq!(
            kept,
            vec![1, 2],
            "keeps the lower-energy duplicate and the distinct grasp, never the invalid one"
        );
        assert_eq!(select_diverse(&c, 1, &p), vec![1]);
    }
}
