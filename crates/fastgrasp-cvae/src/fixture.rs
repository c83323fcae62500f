//! A synthetic dataset in the `fastgrasp-grasps/1` layout for tests, benchmarks and smoke runs:
//! boxes of seeded sizes with a surface cloud and side grasps whose palm faces a box side at a
//! distance and joint curl that depend on the box size (learnable structure, not physics).

use crate::augment::normal;
use crate::dataset::ObjectGrasps;
use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_grasp::{Grasp, HAND_DOF, ObjectFrame};
use nalgebra::{Matrix3, Vector3};
use rand::RngExt;

/// `n_objects` boxes with `grasps_per_object` grasps each and `cloud_points` cloud points.
pub fn box_objects(
    n_objects: usize,
    grasps_per_object: usize,
    cloud_points: usize,
    seed: u64,
) -> Vec<ObjectGrasps> {
    (0..n_objects)
        .map(|i| {
            let mut rng = seeded_rng(seed, SeedStream::Misc, i as u64);
            let h = [
                rng.random_range(0.02..0.05),
                rng.random_range(0.02..0.05),
                rng.random_range(0.03..0.08),
            ];
            let cloud = box_surface(h, cloud_points, &mut rng);
            let mut o = ObjectGrasps {
                index: i,
                id: format!("box_{i:03}"),
                difficulty: "easy".into(),
                cloud,
                pos: Vec::new(),
                rot6d: Vec::new(),
                qpos: Vec::new(),
            };
            for _ in 0..grasps_per_object {
                let side: usize = rng.random_range(0..4);
                let (n, half) = match side {
                    0 => (Vector3::x(), h[0]),
                    1 => (-Vector3::x(), h[0]),
                    2 => (Vector3::y(), h[1]),
                    _ => (-Vector3::y(), h[1]),
                };
                // Palm normal (palm −z) points into the box: palm z axis = n; thumb (y) up.
                let z = n;
                let y = Vector3::z();
                let x = y.cross(&z);
                let r = Matrix3::from_columns(&[x, y, z]);
                let height = rng.random_range(-0.5..0.5) * h[2];
                let pos = n * (half + 0.03 + 0.003 * normal(&mut rng)) + Vector3::z() * height;
                let curl = 0.3 + 6.0 * (0.05 - half);
                let q: [f64; HAND_DOF] = std::array::from_fn(|j| {
                    curl * (1.0 + 0.2 * (j % 4) as f64) + 0.02 * normal(&mut rng)
                });
                let g: Grasp<ObjectFrame> = Grasp::from_matrix(pos, &r, q);
                o.pos.push([g.pos.x, g.pos.y, g.pos.z]);
                o.rot6d.push(g.rot6d());
                o.qpos.push(g.qpos);
            }
            o
        })
        .collect()
}

/// Uniform area-weighted samples on a box of half-extents `h` centred at the origin (m).
pub fn box_surface<R: rand::Rng>(h: [f64; 3], n: usize, rng: &mut R) -> Vec<[f64; 3]> {
    let areas = [h[1] * h[2], h[0] * h[2], h[0] * h[1]];
    let total: f64 = areas.iter().sum();
    (0..n)
        .map(|_| {
            let u: f64 = rng.random_range(0.0..total);
            let axis = if u < areas[0] {
                0
            } else if u < areas[0] + areas[1] {
                1
            } else {
                2
            };
            let mut p = [0.0; 3];
            for k in 0..3 {
                p[k] = rng.random_range(-h[k]..h[k]);
            }
            p[axis] = if rng.random::<bool>() {
                h[axis]
            } else {
                -h[axis]
            };
            p
        })
        .collect()
}
