//! The object point cloud an episode's grasp pipeline sees (paper §IV-B; Table I compares the
//! full cloud with the partial one from the wrist camera).
//!
//! * **full**: `points` surface points of the whole object (area-uniform samples, then
//!   farthest-point downsampling), in the world at the object's reset pose.
//! * **partial**: only the surface visible from the wrist camera's position at reset. The
//!   visibility test is a z-buffer over viewing directions ([`visible_from`]); the documented
//!   approximation (docs/decisions.md, "Partial clouds in training"): self-occlusion is
//!   modelled, the camera's pixel resolution at 2 m is not — the visible side is resampled to
//!   `points` points so the generator always gets its input size — and Gaussian depth noise
//!   is added along the viewing ray.

use fastgrasp_core::ObjectModel;
use fastgrasp_objects::fps::farthest_point_sample;
use fastgrasp_objects::{Mesh, sample_surface};
use nalgebra::{Matrix3, Vector3};
use rand::{Rng, RngExt};
use std::collections::HashMap;

use crate::error::{PipelineError, Result};

/// Which cloud the pipeline uses (one enum for every crate, `fastgrasp_core::CloudKind`).
pub use fastgrasp_core::CloudKind;

/// Cloud parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CloudConfig {
    /// Points handed to the grasp generator (its PointNet input, paper: 1024).
    pub points: usize,
    /// Uniform surface samples per object (the dense set both kinds are cut from).
    pub dense_samples: usize,
    /// Partial: z-buffer bin width in multiples of the dense sample spacing (√(area/n)).
    /// Bins must be wider than the spacing or hidden points leak through.
    pub bin_spacings: f64,
    /// Partial: points within this many bin widths behind the nearest one of their bin count
    /// as visible (surfaces slanted up to ≈ 45° stay whole).
    pub depth_tolerance_bins: f64,
    /// Partial: depth noise σ along the viewing ray (m); D435i-like at short range.
    pub depth_noise_m: f64,
}

impl Default for CloudConfig {
    fn default() -> Self {
        CloudConfig {
            points: 1024,
            dense_samples: 8192,
            bin_spacings: 2.5,
            depth_tolerance_bins: 1.0,
            depth_noise_m: 0.001,
        }
    }
}

/// Dense area-uniform surface samples of `object` in its own frame (m), `n` points.
/// Errors name the object when its mesh cannot be sampled.
pub fn dense_surface<R: Rng>(object: &ObjectModel, n: usize, rng: &mut R) -> Result<Vec<[f64; 3]>> {
    let mesh = Mesh::new(object.vertices.clone(), object.faces.clone());
    mesh.validate().map_err(|issue| PipelineError::Object {
        id: object.id.clone(),
        msg: format!(
            "its surface mesh is unusable ({issue:?}); re-import or regenerate the object"
        ),
    })?;
    let pts = sample_surface(&mesh, n, rng);
    if pts.is_empty() {
        return Err(PipelineError::Object {
            id: object.id.clone(),
            msg: "its surface mesh has zero area; re-import or regenerate the object".into(),
        });
    }
    Ok(pts)
}

/// Object-frame points to the world: `pos + R·p`.
pub fn to_world(points: &[[f64; 3]], pos: [f64; 3], rot: &Matrix3<f64>) -> Vec<[f64; 3]> {
    let t = Vector3::from(pos);
    points
        .iter()
        .map(|p| {
            let w = rot * Vector3::from(*p) + t;
            [w.x, w.y, w.z]
        })
        .collect()
}

/// Mean spacing of `n` points spread uniformly over area `area` (m).
fn spacing(area: f64, n: usize) -> f64 {
    (area / n.max(1) as f64).sqrt()
}

/// The points of `world` (a dense, uniform surface sample of total area `area`, m²) that a
/// camera at `eye` sees: a z-buffer over viewing directions with bins
/// `cfg.bin_spacings` sample spacings wide at the cloud's distance; a point is visible when it
/// lies within `cfg.depth_tolerance_bins` bin widths of its bin's nearest point.
pub fn visible_from(
    world: &[[f64; 3]],
    area: f64,
    eye: [f64; 3],
    cfg: &CloudConfig,
) -> Vec<[f64; 3]> {
    if world.is_empty() {
        return Vec::new();
    }
    let e = Vector3::from(eye);
    let centroid = world
        .iter()
        .fold(Vector3::zeros(), |a, p| a + Vector3::from(*p))
        / world.len() as f64;
    let dist = (centroid - e).norm().max(1e-3);
    let bin_m = cfg.bin_spacings * spacing(area, world.len());
    let res = bin_m / dist; // rad per bin
    let key = |d: &Vector3<f64>| {
        let az = d.y.atan2(d.x);
        let el = (d.z / d.norm()).clamp(-1.0, 1.0).asin();
        ((az / res).floor() as i64, (el / res).floor() as i64)
    };
    let mut near: HashMap<(i64, i64), f64> = HashMap::with_capacity(world.len());
    for p in world {
        let d = Vector3::from(*p) - e;
        let r = d.norm();
        near.entry(key(&d))
            .and_modify(|m| *m = m.min(r))
            .or_insert(r);
    }
    let tol = cfg.depth_tolerance_bins * bin_m;
    world
        .iter()
        .filter(|p| {
            let d = Vector3::from(**p) - e;
            d.norm() <= near[&key(&d)] + tol
        })
        .copied()
        .collect()
}

/// A standard normal draw (Box–Muller).
fn gaussian<R: Rng>(rng: &mut R) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// The episode's cloud in the world (N×3, m): from the object's dense object-frame sample
/// `dense` (area `area`, m²) at pose (`pos`, `rot`), full or as seen from `eye`.
/// Always `cfg.points` points (farthest-point downsampled, or repeated when fewer are visible);
/// errors when nothing is visible.
pub fn episode_cloud<R: Rng>(
    dense: &[[f64; 3]],
    area: f64,
    pos: [f64; 3],
    rot: &Matrix3<f64>,
    kind: CloudKind,
    eye: [f64; 3],
    cfg: &CloudConfig,
    rng: &mut R,
) -> Result<Vec<[f64; 3]>> {
    let world = to_world(dense, pos, rot);
    let mut pts = match kind {
        CloudKind::Full => world,
        CloudKind::Partial => {
            let mut v = visible_from(&world, area, eye, cfg);
            if cfg.depth_noise_m > 0.0 {
                let e = Vector3::from(eye);
                for p in &mut v {
                    let q = Vector3::from(*p);
                    let ray = (q - e).normalize();
                    let q = q + ray * (cfg.depth_noise_m * gaussian(rng));
                    *p = [q.x, q.y, q.z];
                }
            }
            v
        }
    };
    if pts.is_empty() {
        return Err(PipelineError::NothingVisible { eye });
    }
    if pts.len() > cfg.points {
        let start = rng.random_range(0..pts.len());
        pts = farthest_point_sample(&pts, cfg.points, start);
    } else {
        let n = pts.len();
        for i in 0..(cfg.points - n) {
            pts.push(pts[i % n]);
        }
    }
    Ok(pts)
}

/// Total surface area of `object`'s mesh (m²).
pub fn surface_area(object: &ObjectModel) -> f64 {
    Mesh::new(object.vertices.clone(), object.faces.clone()).area()
}

#[cfg(test)]
mod tests {
    use super::*;
    use fastgrasp_core::{SeedStream, seeded_rng};

    fn cube() -> ObjectModel {
        fastgrasp_sim::primitives::default_primitives()
            .into_iter()
            .find(|o| o.category == "box" || o.id.contains("cube"))
            .expect("a box primitive")
    }

    #[test]
    fn partial_cloud_of_a_cube_is_its_camera_side() {
        let o = cube();
        let mut rng = seeded_rng(1, SeedStream::Misc, 0);
        let dense = dense_surface(&o, 8192, &mut rng).unwrap();
        let area = surface_area(&o);
        let cfg = CloudConfig {
            depth_noise_m: 0.0,
            ..Default::default()
        };
        // Camera 2 m away along −y (the robot side), level with the object.
        let eye = [0.0, -2.0, 0.0];
        let world = to_world(&dense, [0.0; 3], &Matrix3::identity());
        let vis = visible_from(&world, area, eye, &cfg);
        let half_y = 0.5 * o.dims_m[1];
        // The visible points lie on the near face (y ≈ −half_y); hidden ones leak through only
        // at the silhouette, where a bin holds no near-face sample (< 2 % of the cloud).
        let far = vis.iter().filter(|p| p[1] > 0.5 * half_y).count();
        // Within the depth tolerance (one 3.4 mm bin) of the near face.
        let near = vis.iter().filter(|p| p[1] < -half_y + 0.005).count();
        assert!(
            (far as f64) < 0.02 * vis.len() as f64,
            "{far} of {} visible points are on the far half",
            vis.len()
        );
        assert!(
            near as f64 > 0.95 * vis.len() as f64,
            "only {near} of {} visible points on the near face",
            vis.len()
        );
        // About one sixth of a cube's surface faces the camera (the side faces are edge-on).
        let frac = vis.len() as f64 / world.len() as f64;
        assert!((0.12..0.30).contains(&frac), "visible fraction {frac:.3}");
    }

    #[test]
    fn episode_clouds_have_the_generator_input_size() {
        let o = cube();
        let mut rng = seeded_rng(2, SeedStream::Misc, 0);
        let dense = dense_surface(&o, 4096, &mut rng).unwrap();
        let area = surface_area(&o);
        let cfg = CloudConfig::default();
        for kind in [CloudKind::Full, CloudKind::Partial] {
            let c = episode_cloud(
                &dense,
                area,
                [2.0, 0.6, 0.7],
                &Matrix3::identity(),
                kind,
                [0.3, 0.0, 1.0],
                &cfg,
                &mut rng,
            )
            .unwrap();
            assert_eq!(c.len(), 1024, "{kind:?}");
            // Centred on the object's pose within its size (m).
            let cx = c.iter().map(|p| p[0]).sum::<f64>() / c.len() as f64;
            assert!((cx - 2.0).abs() < 0.05, "{kind:?}: centroid x {cx}");
        }
    }
}
