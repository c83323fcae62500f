//! Initial hand poses (DexGraspNet §IV-B, BODex §IV-A): the palm faces a random surface point
//! from outside along its jittered inward normal, at a jittered distance, with a random roll
//! about the approach axis and jittered open joints.

use fastgrasp_grasp::HAND_DOF;
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use rand::{Rng, RngExt};

use crate::config::InitParams;
use crate::hand::HandModel;
use crate::surface::ObjectSurface;

/// The point of the palm frame placed over the chosen surface point: under the proximal
/// phalanges between index and ring, on the palm face (m; = `fastgrasp_env::hand_posture::
/// GRASP_CENTER_IN_PALM`).
pub const GRASP_CENTER_IN_PALM: [f64; 3] = [0.01, -0.0225, -0.035];

/// A surface sample whose outward normal lies in the approach cone (`approach_cone_deg` around
/// `approach_axis`): up to 256 uniform draws, then the sample closest to the axis (so a cone no
/// sample meets still yields a proposal). 180° draws uniformly, as without a cone.
fn pick_in_cone<R: Rng>(surf: &ObjectSurface, p: &InitParams, rng: &mut R) -> usize {
    let n = surf.points.len();
    if p.approach_cone_deg >= 180.0 {
        return rng.random_range(0..n);
    }
    let axis = Vector3::from(p.approach_axis).normalize();
    let cos_max = p.approach_cone_deg.to_radians().cos();
    for _ in 0..256 {
        let i = rng.random_range(0..n);
        if surf.normals[i].dot(&axis) >= cos_max {
            return i;
        }
    }
    (0..n)
        .max_by(|&a, &b| {
            surf.normals[a]
                .dot(&axis)
                .total_cmp(&surf.normals[b].dot(&axis))
        })
        .unwrap_or(0)
}

/// An initial palm pose (`r`, `t`: palm → object) and joints.
pub fn initial_pose<R: Rng>(
    surf: &ObjectSurface,
    hand: &HandModel,
    p: &InitParams,
    rng: &mut R,
) -> (Matrix3<f64>, Vector3<f64>, [f64; HAND_DOF]) {
    let i = pick_in_cone(surf, p, rng);
    let (s, n) = (surf.points[i], surf.normals[i]);
    // Jitter the outward normal uniformly inside a cone of half-angle normal_jitter_rad.
    let cos_max = p.normal_jitter_rad.cos();
    let cz: f64 = 1.0 - rng.random::<f64>() * (1.0 - cos_max);
    let phi: f64 = rng.random::<f64>() * std::f64::consts::TAU;
    let sz = (1.0 - cz * cz).max(0.0).sqrt();
    let frame = Rotation3::rotation_between(&Vector3::z(), &n)
        .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
    let out = frame * Vector3::new(sz * phi.cos(), sz * phi.sin(), cz);
    // Palm z axis = outward direction (the palm normal −z points into the object).
    let roll: f64 = rng.random::<f64>() * std::f64::consts::TAU;
    let align = Rotation3::rotation_between(&Vector3::z(), &out)
        .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
    let r =
        (align * Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::z()), roll)).into_inner();
    let d = rng.random_range(p.distance_m[0]..=p.distance_m[1]);
    let centre = s + out * d;
    let t = centre - r * Vector3::from(GRASP_CENTER_IN_PALM);
    let mut q = p.preshape;
    for v in q.iter_mut() {
        *v += rng.random_range(-1.0..=1.0) * p.joint_jitter_rad;
    }
    hand.clamp(&mut q);
    (r, t, q)
}
