//! Full object point cloud: area-weighted uniform sampling of the surface mesh, then
//! farthest-point downsampling to N points (object frame, or world frame given the pose).

use fastgrasp_core::ObjectModel;
use rand::{Rng, RngExt};

use crate::error::ObjectError;
use crate::fps::farthest_point_sample;
use crate::geometry::{M3, V3, add, mat_vec, scale};
use crate::mesh::Mesh;

/// Full-cloud parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FullCloudConfig {
    /// Points returned (the CVAE's PointNet input size).
    pub points: usize,
    /// Uniform surface samples drawn per returned point before farthest-point downsampling.
    pub oversample: usize,
}

impl Default for FullCloudConfig {
    /// 1024 points from 8 × 1024 uniform samples.
    fn default() -> Self {
        FullCloudConfig {
            points: 1024,
            oversample: 8,
        }
    }
}

/// Largest point count of a full or partial cloud (the CVAE uses 1024; farthest-point
/// sampling is quadratic in it, so millions would run for hours).
pub const MAX_CLOUD_POINTS: usize = 16_384;
/// Largest `oversample` of a full cloud.
pub const MAX_OVERSAMPLE: usize = 64;

/// `count` points uniformly distributed (by area) on `mesh`'s surface (m).
pub fn sample_surface<R: Rng>(mesh: &Mesh, count: usize, rng: &mut R) -> Vec<V3> {
    let mut cum = Vec::with_capacity(mesh.faces.len());
    let mut total = 0.0;
    for f in 0..mesh.faces.len() {
        total += mesh.face_area(f);
        cum.push(total);
    }
    if total <= 0.0 {
        return Vec::new();
    }
    (0..count)
        .map(|_| {
            let u: f64 = rng.random_range(0.0..total);
            let f = cum.partition_point(|c| *c <= u).min(cum.len() - 1);
            let [a, b, c] = mesh.tri(f);
            // Uniform barycentric sample (square-root trick).
            let (r1, r2): (f64, f64) = (rng.random(), rng.random());
            let s = r1.sqrt();
            add(
                add(scale(a, 1.0 - s), scale(b, s * (1.0 - r2))),
                scale(c, s * r2),
            )
        })
        .collect()
}

/// Full cloud of `object` in its own frame (m): `cfg.points` points, shape (N, 3).
pub fn full_cloud<R: Rng>(
    object: &ObjectModel,
    cfg: &FullCloudConfig,
    rng: &mut R,
) -> Result<Vec<V3>, ObjectError> {
    if cfg.points == 0 || cfg.points > MAX_CLOUD_POINTS {
        return Err(ObjectError::Config {
            key: "points".into(),
            msg: format!(
                "must be in [1, {MAX_CLOUD_POINTS}] (farthest-point sampling is quadratic in it), got {}",
                cfg.points
            ),
        });
    }
    if cfg.oversample > MAX_OVERSAMPLE {
        return Err(ObjectError::Config {
            key: "oversample".into(),
            msg: format!("must be at most {MAX_OVERSAMPLE}, got {}", cfg.oversample),
        });
    }
    let mesh = Mesh::new(object.vertices.clone(), object.faces.clone());
    mesh.validate().map_err(|issue| ObjectError::Mesh {
        what: format!("object `{}`", object.id),
        issue,
    })?;
    let dense = sample_surface(&mesh, cfg.points * cfg.oversample.max(1), rng);
    let start = rng.random_range(0..dense.len());
    Ok(farthest_point_sample(&dense, cfg.points, start))
}

/// Points from the object frame to the world: `pos + rot · p` (object pose: position m,
/// rotation matrix row-major as MuJoCo's `xmat`).
pub fn to_world(points: &[V3], pos: V3, rot: &M3) -> Vec<V3> {
    points.iter().map(|p| add(pos, mat_vec(rot, *p))).collect()
}

/// Points from the world to the object frame: `rotᵀ · (p - pos)`.
pub fn to_object(points: &[V3], pos: V3, rot: &M3) -> Vec<V3> {
    points
        .iter()
        .map(|p| crate::geometry::mat_t_vec(rot, crate::geometry::sub(*p, pos)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tessellate::box_mesh;
    use fastgrasp_core::{SeedStream, seeded_rng};

    #[test]
    fn samples_of_a_cube_are_spread_over_all_six_faces() {
        let m = box_mesh([0.05; 3]);
        let mut rng = seeded_rng(0, SeedStream::Misc, 0);
        let pts = sample_surface(&m, 6000, &mut rng);
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let n = pts
                    .iter()
                    .filter(|p| (p[axis] * sign - 0.05).abs() < 1e-12)
                    .count();
                assert!(
                    (800..1200).contains(&n),
                    "about 1000 of 6000 points on face {axis}{sign}: {n}"
                );
            }
        }
    }

    #[test]
    fn world_and_object_frames_round_trip() {
        let r = crate::geometry::rot_z(0.4);
        let p = vec![[0.01, 0.02, 0.03]];
        let back = to_object(&to_world(&p, [1.0, 2.0, 3.0], &r), [1.0, 2.0, 3.0], &r);
        assert!(crate::geometry::norm(crate::geometry::sub(back[0], p[0])) < 1e-15);
    }
}
