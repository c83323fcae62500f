//! The squeeze posture (DexGraspNet / DexGraspBench validation): joint position targets that
//! would move each fingertip pad `depth` m into the object along the inward surface normal at
//! its nearest surface point, by damped least squares on the pad Jacobian (MuJoCo FK, forward
//! differences), clamped to the joint ranges. The position actuators then press.

use fastgrasp_grasp::{Grasp, HAND_DOF, ObjectFrame};
use nalgebra::{Matrix3, Vector3};

use crate::hand::HandModel;
use crate::surface::ObjectSurface;

/// Joints of each finger chain (index, middle, ring, thumb), LEAP order.
const CHAINS: [[usize; 4]; 4] = [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9, 10, 11], [12, 13, 14, 15]];

/// Squeeze targets (rad) for grasp `g`: `q + J⁺·Δx` per finger, `Δx = −depth·n` (palm frame),
/// `J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹` with damping `lambda` (m).
pub fn squeeze_targets(
    hand: &mut HandModel,
    surf: &ObjectSurface,
    g: &Grasp<ObjectFrame>,
    depth: f64,
    lambda: f64,
) -> [f64; HAND_DOF] {
    let r = g.rotation_matrix();
    let shape = hand.shape(&g.qpos);
    let pads = hand.pad_points(&shape);
    let jac = hand.pad_jacobian(&g.qpos, 1e-5);
    let mut out = g.qpos;
    for (f, chain) in CHAINS.iter().enumerate() {
        let x = r * pads[f].0 + g.pos;
        let hit = surf.nearest(&x);
        let n_palm = r.transpose() * surf.normals[hit.index];
        // Target: the surface point, then depth further inside.
        let dx: Vector3<f64> =
            r.transpose() * (surf.points[hit.index] - x) - n_palm * depth.max(0.0);
        let mut jjt = Matrix3::identity() * (lambda * lambda);
        for &j in chain {
            jjt += jac[f][j] * jac[f][j].transpose();
        }
        let Some(inv) = jjt.try_inverse() else {
            continue;
        };
        let y = inv * dx;
        for &j in chain {
            let dq = jac[f][j].dot(&y);
            if dq.is_finite() {
                out[j] += dq;
            }
        }
    }
    hand.clamp(&mut out);
    out
}
