//! Training augmentation (§IV-B): the cloud paired with a training grasp is the object's cloud
//! rotated by a uniform yaw about the vertical axis (through the centroid, the grasp rotated with
//! it, `grasp_vec::rotate_yaw`) plus Gaussian jitter on every point.
//!
//! Partial clouds (option `augment.cloud = "partial"`, Table I evaluates both): a single-view
//! visibility approximation of the wrist depth camera without MuJoCo: a view direction with
//! uniform azimuth and elevation in `partial_elevation_deg` is drawn; the full cloud is projected
//! onto the image plane, binned in `partial_cell_m` cells, and a point is kept when its depth is
//! within `partial_depth_tol_m` of the nearest point of its cell (a z-buffer over points). The
//! kept points are resampled to N like any cloud (FPS or cyclic repetition). The real camera
//! model (`fastgrasp_objects::DepthCamera`) is what evaluation and the policy use.

use crate::config::AugmentConfig;
use rand::RngExt;
use std::collections::HashMap;

/// A standard normal draw (Box–Muller).
pub fn normal<R: rand::Rng>(rng: &mut R) -> f64 {
    let u1: f64 = rng.random_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Rotate `points` about the vertical axis through `centre` by `yaw` (rad) and add jitter
/// N(0, jitter_std²) to each coordinate; in place.
pub fn yaw_and_jitter<R: rand::Rng>(
    points: &mut [[f64; 3]],
    centre: &[f64; 3],
    yaw: f64,
    jitter_std: f64,
    rng: &mut R,
) {
    let (s, c) = yaw.sin_cos();
    for p in points.iter_mut() {
        let (x, y) = (p[0] - centre[0], p[1] - centre[1]);
        p[0] = c * x - s * y + centre[0];
        p[1] = s * x + c * y + centre[1];
        if jitter_std > 0.0 {
            for v in p.iter_mut() {
                *v += jitter_std * normal(rng);
            }
        }
    }
}

/// The points of `cloud` visible from a random view (see the module doc); at least the nearest
/// point of every occupied cell, so the result is never empty for a non-empty cloud.
pub fn partial_view<R: rand::Rng>(
    cloud: &[[f64; 3]],
    cfg: &AugmentConfig,
    rng: &mut R,
) -> Vec<[f64; 3]> {
    let az: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let [e0, e1] = cfg.partial_elevation_deg;
    let el = if e1 > e0 {
        rng.random_range(e0..e1)
    } else {
        e0
    }
    .to_radians();
    // Viewing direction from the camera towards the object (downward for positive elevation).
    let d = [-el.cos() * az.cos(), -el.cos() * az.sin(), -el.sin()];
    // Image-plane basis orthogonal to d.
    let u = [-az.sin(), az.cos(), 0.0];
    let v = [
        d[1] * u[2] - d[2] * u[1],
        d[2] * u[0] - d[0] * u[2],
        d[0] * u[1] - d[1] * u[0],
    ];
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cell = cfg.partial_cell_m;
    let mut nearest: HashMap<(i64, i64), f64> = HashMap::new();
    let keys: Vec<((i64, i64), f64)> = cloud
        .iter()
        .map(|p| {
            let k = (
                (dot(p, &u) / cell).floor() as i64,
                (dot(p, &v) / cell).floor() as i64,
            );
            (k, dot(p, &d))
        })
        .collect();
    for (k, depth) in &keys {
        let e = nearest.entry(*k).or_insert(f64::INFINITY);
        *e = e.min(*depth);
    }
    cloud
        .iter()
        .zip(&keys)
        .filter(|(_, (k, depth))| *depth <= nearest[k] + cfg.partial_depth_tol_m)
        .map(|(p, _)| *p)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use fastgrasp_core::{SeedStream, seeded_rng};

    fn sphere(n: usize) -> Vec<[f64; 3]> {
        // Fibonacci sphere of radius 5 cm.
        (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let phi = i as f64 * 2.399_963_229_728_653;
                [0.05 * r * phi.cos(), 0.05 * r * phi.sin(), 0.05 * z]
            })
            .collect()
    }

    #[test]
    fn partial_view_keeps_about_one_hemisphere() {
        let c = sphere(2048);
        let mut rng = seeded_rng(1, SeedStream::Misc, 0);
        let p = partial_view(&c, &AugmentConfig::default(), &mut rng);
        let frac = p.len() as f64 / c.len() as f64;
        assert!(frac > 0.3 && frac < 0.7, "visible fraction {frac}");
    }

    #[test]
    fn yaw_preserves_distance_to_the_axis() {
        let mut c = sphere(64);
        let before: Vec<f64> = c.iter().map(|p| p[0].hypot(p[1])).collect();
        let mut rng = seeded_rng(1, SeedStream::Misc, 0);
        yaw_and_jitter(&mut c, &[0.0; 3], 1.0, 0.0, &mut rng);
        for (p, r) in c.iter().zip(before) {
            assert!((p[0].hypot(p[1]) - r).abs() < 1e-12);
        }
    }
}
