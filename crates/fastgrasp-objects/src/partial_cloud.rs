//! Partial point cloud seen by the wrist depth camera (RealSense D435i, FACTS.md §4): a ray
//! grid over the depth field of view cast with `mj_multiRay`, the stereo depth-noise model,
//! ground-truth segmentation by geom id and farthest-point downsampling.
//!
//! Camera convention (MuJoCo): the camera looks along its local −z, local +y is up in the
//! image and +x to the right. Depth is the z-depth (distance along the optical axis), as a
//! D435i reports it.

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use rand::{Rng, RngExt};

use crate::depth_noise::{depth_sigma, focal_px};
use crate::fps::farthest_point_sample;
use crate::geometry::{
    M3, V3, add, cross, mat_from_xmat, mat_t_vec, mat_vec, normalize, scale, sub,
};

/// Camera and cloud parameters; defaults follow the D435i depth stream.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PartialCloudConfig {
    /// Horizontal depth field of view (deg); D435i: 87.
    pub hfov_deg: f64,
    /// Vertical depth field of view (deg); D435i: 58.
    pub vfov_deg: f64,
    /// Ray grid width (rays); a subsample of the sensor image, modest for speed.
    pub width: usize,
    /// Ray grid height (rays).
    pub height: usize,
    /// Closest valid depth (m); nearer returns are invalid (D435i min-Z ≈ 0.11 m).
    pub min_depth_m: f64,
    /// Farthest valid depth (m) (D435i ideal range ends near 3 m).
    pub max_depth_m: f64,
    /// Add the stereo depth noise `σ_z(Z) = Z² σ_d / (f_px B)` along each ray.
    pub noise: bool,
    /// Subpixel disparity noise σ_d (px); FACTS §4 uses 0.08.
    pub sigma_disparity_px: f64,
    /// Stereo baseline B (m); D435i: 0.050.
    pub baseline_m: f64,
    /// Width (px) of the real depth stream whose focal length sets the noise
    /// (`f_px = 0.5 · width / tan(HFOV/2)`); 848 (Intel's recommended D435 mode), independent
    /// of the ray-grid resolution.
    pub noise_width_px: f64,
    /// Points returned after farthest-point downsampling.
    pub points: usize,
    /// Fewer object hits than this is reported as [`CloudError::TooFew`].
    pub min_points: usize,
    /// When the object got between `min_points` and `points` hits, repeat them cyclically to
    /// return exactly `points` points (the CVAE needs a fixed N); else return the hits.
    pub pad_to_points: bool,
    /// Cast only the grid rays whose pixels fall inside the image rectangle of the object
    /// geoms' bounding spheres (MuJoCo `geom_rbound`): the same object hits as casting the
    /// whole grid, for a fraction of the rays. Off: every ray is cast.
    pub roi: bool,
}

impl Default for PartialCloudConfig {
    /// 87° × 58°, 160 × 96 rays, 0.11–3 m, noise on (σ_d 0.08 px, B 50 mm, 848 px stream),
    /// 1024 points, at least 32 hits, padded, region-of-interest casting on.
    fn default() -> Self {
        PartialCloudConfig {
            hfov_deg: 87.0,
            vfov_deg: 58.0,
            width: 160,
            height: 96,
            min_depth_m: 0.11,
            max_depth_m: 3.0,
            noise: true,
            sigma_disparity_px: 0.08,
            baseline_m: 0.05,
            noise_width_px: 848.0,
            points: 1024,
            min_points: 32,
            pad_to_points: true,
            roi: true,
        }
    }
}

/// Where the camera is: optical centre (m, world) and orientation (row-major, columns =
/// camera x right, y up, z backward in world; MuJoCo's `cam_xmat`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraPose {
    pub pos: V3,
    pub rot: M3,
    /// Body the camera is mounted on: its geoms are ignored by the rays (`bodyexclude`).
    pub mount_body: Option<usize>,
}

impl CameraPose {
    /// A camera at `eye` looking at `target` with `up` roughly up in the image (m, world).
    /// `None` when `eye == target` or `up` is parallel to the view direction.
    pub fn look_at(eye: V3, target: V3, up: V3) -> Option<CameraPose> {
        let z = normalize(sub(eye, target))?; // camera looks along -z
        let x = normalize(cross(up, z))?;
        let y = cross(z, x);
        Some(CameraPose {
            pos: eye,
            rot: [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]],
            mount_body: None,
        })
    }

    /// From MuJoCo's `cam_xpos` / `cam_xmat` (or a site's `site_xpos` / `site_xmat`).
    pub fn from_xmat(pos: [f64; 3], xmat: &[f64; 9]) -> CameraPose {
        CameraPose {
            pos,
            rot: mat_from_xmat(xmat),
            mount_body: None,
        }
    }

    /// World point to camera frame (m).
    pub fn to_camera(&self, p: V3) -> V3 {
        mat_t_vec(&self.rot, sub(p, self.pos))
    }
}

/// A captured partial cloud.
#[derive(Debug, Clone, PartialEq)]
pub struct PartialCloud {
    /// Points in the world frame (m), shape (N, 3): N = `points` (padded or downsampled), or the
    /// hit count when padding is off and there are fewer hits.
    pub points: Vec<V3>,
    /// Rays cast: `width × height`, or the region of interest's share of them with `roi`.
    pub rays: usize,
    /// Rays that hit the object within the depth range.
    pub hits: usize,
    /// Rays that hit something else within the depth range (table, robot).
    pub other_hits: usize,
}

/// Why no usable cloud came back.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CloudError {
    #[error("no object geoms given: pass the object's geom ids (e.g. the geoms of body `object`)")]
    NoObjectGeoms,
    #[error("geom id {id} is out of range (model has {ngeom} geoms)")]
    BadGeom { id: usize, ngeom: usize },
    #[error("camera pose is not finite or its rotation is not orthonormal")]
    BadPose,
    #[error(
        "empty partial cloud: the object is outside the camera's {hfov:.0}°×{vfov:.0}° field of view \
         ({rays} rays cast, none hit it); point the camera at the object"
    )]
    OutsideFov { rays: usize, hfov: f64, vfov: f64 },
    #[error(
        "empty partial cloud: the object is in the field of view but no ray reached it ({rays} rays, \
         {other_hits} hit other geoms); it is occluded, outside the {min:.2}–{max:.2} m depth range, or \
         smaller than the ray spacing (raise the resolution)"
    )]
    NotVisible {
        rays: usize,
        other_hits: usize,
        min: f64,
        max: f64,
    },
    #[error(
        "partial cloud too small: {hits} object hits of {rays} rays, fewer than min_points = {min_points}; \
         move the camera closer or raise the ray-grid resolution"
    )]
    TooFew {
        hits: usize,
        rays: usize,
        min_points: usize,
    },
}

/// A depth camera with its precomputed ray grid (reuse it across captures).
#[derive(Debug, Clone)]
pub struct DepthCamera {
    pub cfg: PartialCloudConfig,
    /// Unnormalised camera-frame directions `(x, y, -1)`: multiplying by a z-depth gives the
    /// point.
    grid: Vec<V3>,
    /// Their norms (ray length per unit z-depth).
    lens: Vec<f64>,
}

/// Largest ray grid `width × height` of a depth camera (1024 × 1024).
pub const MAX_RAYS: usize = 1 << 20;

impl DepthCamera {
    /// Build the ray grid; errors for a non-positive resolution, FOV or depth range.
    pub fn new(cfg: PartialCloudConfig) -> Result<DepthCamera, crate::error::ObjectError> {
        let bad = |key: &str, msg: &str| {
            Err(crate::error::ObjectError::Config {
                key: key.into(),
                msg: msg.into(),
            })
        };
        if cfg.width == 0 || cfg.height == 0 {
            return bad("width/height", "the ray grid needs at least 1 × 1 rays");
        }
        if cfg.width.saturating_mul(cfg.height) > MAX_RAYS {
            return bad(
                "width/height",
                &format!(
                    "the ray grid {} × {} exceeds {MAX_RAYS} rays (default 160 × 96)",
                    cfg.width, cfg.height
                ),
            );
        }
        if cfg.points > crate::full_cloud::MAX_CLOUD_POINTS {
            return bad(
                "points",
                &format!(
                    "must be in [1, {}], got {}",
                    crate::full_cloud::MAX_CLOUD_POINTS,
                    cfg.points
                ),
            );
        }
        if !(cfg.hfov_deg > 0.0
            && cfg.hfov_deg < 179.0
            && cfg.vfov_deg > 0.0
            && cfg.vfov_deg < 179.0)
        {
            return bad("hfov_deg/vfov_deg", "fields of view must lie in (0°, 179°)");
        }
        if !(cfg.min_depth_m >= 0.0 && cfg.max_depth_m > cfg.min_depth_m) {
            return bad(
                "min_depth_m/max_depth_m",
                "need 0 <= min_depth_m < max_depth_m",
            );
        }
        if cfg.points == 0 {
            return bad("points", "must be at least 1");
        }
        let (tx, ty) = (
            (cfg.hfov_deg.to_radians() / 2.0).tan(),
            (cfg.vfov_deg.to_radians() / 2.0).tan(),
        );
        let mut grid = Vec::with_capacity(cfg.width * cfg.height);
        for v in 0..cfg.height {
            let yn = ty * (1.0 - 2.0 * (v as f64 + 0.5) / cfg.height as f64);
            for u in 0..cfg.width {
                let xn = tx * (2.0 * (u as f64 + 0.5) / cfg.width as f64 - 1.0);
                grid.push([xn, yn, -1.0]);
            }
        }
        let lens = grid.iter().map(|d| crate::geometry::norm(*d)).collect();
        Ok(DepthCamera { cfg, grid, lens })
    }

    /// Number of rays per capture.
    pub fn rays(&self) -> usize {
        self.grid.len()
    }

    /// Capture the object's partial cloud from `pose` in the current state of `data`
    /// (kinematics must be up to date, e.g. after `forward()` or `step()`).
    ///
    /// Only rays whose first hit is one of `object_geoms` and whose z-depth lies in
    /// `[min_depth_m, max_depth_m]` count; everything else in the scene occludes.
    pub fn capture<M: ModelType, R: Rng>(
        &self,
        data: &mut MjData<M>,
        pose: &CameraPose,
        object_geoms: &[usize],
        rng: &mut R,
    ) -> Result<PartialCloud, CloudError> {
        let cfg = &self.cfg;
        if object_geoms.is_empty() {
            return Err(CloudError::NoObjectGeoms);
        }
        let ngeom = data.model().ffi().ngeom as usize;
        if let Some(&id) = object_geoms.iter().find(|g| **g >= ngeom) {
            return Err(CloudError::BadGeom { id, ngeom });
        }
        check_pose(pose)?;
        // Rays to cast (grid indices, in grid order): every ray, or only those whose pixels can
        // see the object's bounding spheres. Either way the object hits are the same.
        let selected: Vec<usize> = match cfg
            .roi
            .then(|| self.roi(data, pose, object_geoms))
            .flatten()
        {
            Some((u0, u1, v0, v1)) => (v0..v1)
                .flat_map(|v| (u0..u1).map(move |u| v * cfg.width + u))
                .collect(),
            None if cfg.roi && self.roi_is_empty(data, pose, object_geoms) => Vec::new(),
            None => (0..self.grid.len()).collect(),
        };
        let dirs: Vec<V3> = selected
            .iter()
            .map(|&i| scale(mat_vec(&pose.rot, self.grid[i]), 1.0 / self.lens[i]))
            .collect();
        let max_len = self.lens.iter().cloned().fold(0.0, f64::max);
        let (geoms, dist) = if dirs.is_empty() {
            (Vec::new(), Vec::new())
        } else {
            data.multi_ray(
                &pose.pos,
                &dirs,
                None,
                true,
                pose.mount_body,
                cfg.max_depth_m * max_len * 1.001,
                None,
            )
        };
        let f_px = focal_px(cfg.noise_width_px, cfg.hfov_deg.to_radians());
        let mut hits = Vec::new();
        let mut other_hits = 0;
        for (k, (g, d)) in geoms.iter().zip(&dist).enumerate() {
            let Some(g) = g else { continue };
            if *d < 0.0 {
                continue;
            }
            let i = selected[k];
            let z = d / self.lens[i];
            if z < cfg.min_depth_m || z > cfg.max_depth_m {
                continue;
            }
            if !object_geoms.contains(g) {
                other_hits += 1;
                continue;
            }
            let z = if cfg.noise {
                z + depth_sigma(z, cfg.sigma_disparity_px, f_px, cfg.baseline_m) * gaussian(rng)
            } else {
                z
            };
            hits.push(add(pose.pos, scale(dirs[k], z * self.lens[i])));
        }
        let rays = selected.len();
        if hits.is_empty() {
            let in_view = object_geoms
                .iter()
                .any(|g| self.in_fov(pose, data.geom_xpos()[*g]));
            return Err(if in_view {
                CloudError::NotVisible {
                    rays,
                    other_hits,
                    min: cfg.min_depth_m,
                    max: cfg.max_depth_m,
                }
            } else {
                CloudError::OutsideFov {
                    rays,
                    hfov: cfg.hfov_deg,
                    vfov: cfg.vfov_deg,
                }
            });
        }
        if hits.len() < cfg.min_points {
            return Err(CloudError::TooFew {
                hits: hits.len(),
                rays,
                min_points: cfg.min_points,
            });
        }
        let n_hits = hits.len();
        let points = if n_hits >= cfg.points {
            let start = rng.random_range(0..n_hits);
            farthest_point_sample(&hits, cfg.points, start)
        } else if cfg.pad_to_points {
            (0..cfg.points).map(|k| hits[k % n_hits]).collect()
        } else {
            hits
        };
        Ok(PartialCloud {
            points,
            rays,
            hits: n_hits,
            other_hits,
        })
    }

    /// Pixel rectangle `[u0, u1) × [v0, v1)` covering the projections of the object geoms'
    /// bounding spheres, clipped to the image; `None` when it is empty or when a sphere reaches
    /// behind the image plane (then the whole grid is needed).
    fn roi<M: ModelType>(
        &self,
        data: &MjData<M>,
        pose: &CameraPose,
        geoms: &[usize],
    ) -> Option<(usize, usize, usize, usize)> {
        let cfg = &self.cfg;
        let (tx, ty) = (
            (cfg.hfov_deg.to_radians() / 2.0).tan(),
            (cfg.vfov_deg.to_radians() / 2.0).tan(),
        );
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &g in geoms {
            let c = pose.to_camera(data.geom_xpos()[g]);
            let r = data.model().geom_rbound()[g];
            let (near, far) = (-c[2] - r, -c[2] + r);
            if near <= 1e-6 {
                return None;
            }
            // Extremes of x / depth over the sphere's box, conservatively.
            let lo = |a: f64| if a < 0.0 { a / near } else { a / far };
            let hi = |a: f64| if a > 0.0 { a / near } else { a / far };
            x0 = x0.min(lo(c[0] - r));
            x1 = x1.max(hi(c[0] + r));
            y0 = y0.min(lo(c[1] - r));
            y1 = y1.max(hi(c[1] + r));
        }
        // Ray u has x = tx (2 (u + 0.5) / W - 1); ray v has y = ty (1 - 2 (v + 0.5) / H).
        let (w, h) = (cfg.width as f64, cfg.height as f64);
        let u_of = |x: f64| (x / tx + 1.0) / 2.0 * w - 0.5;
        let v_of = |y: f64| (1.0 - y / ty) / 2.0 * h - 0.5;
        let u0 = (u_of(x0).floor() - 1.0).max(0.0);
        let u1 = (u_of(x1).ceil() + 2.0).min(w);
        let v0 = (v_of(y1).floor() - 1.0).max(0.0);
        let v1 = (v_of(y0).ceil() + 2.0).min(h);
        (u1 > u0 && v1 > v0).then_some((u0 as usize, u1 as usize, v0 as usize, v1 as usize))
    }

    /// Whether the object's bounding spheres lie wholly in front of the camera yet project
    /// outside the image (nothing to cast).
    fn roi_is_empty<M: ModelType>(
        &self,
        data: &MjData<M>,
        pose: &CameraPose,
        geoms: &[usize],
    ) -> bool {
        geoms.iter().all(|&g| {
            -pose.to_camera(data.geom_xpos()[g])[2] - data.model().geom_rbound()[g] > 1e-6
        }) && self.roi(data, pose, geoms).is_none()
    }

    /// Whether world point `p` projects inside the image and lies in front of the camera.
    pub fn in_fov(&self, pose: &CameraPose, p: V3) -> bool {
        let c = pose.to_camera(p);
        if c[2] >= 0.0 {
            return false;
        }
        let (tx, ty) = (
            (self.cfg.hfov_deg.to_radians() / 2.0).tan(),
            (self.cfg.vfov_deg.to_radians() / 2.0).tan(),
        );
        (c[0] / -c[2]).abs() <= tx && (c[1] / -c[2]).abs() <= ty
    }
}

/// Capture with a fresh [`DepthCamera`] (builds the ray grid each call; keep a `DepthCamera`
/// for repeated captures).
pub fn capture_partial_cloud<M: ModelType, R: Rng>(
    data: &mut MjData<M>,
    pose: &CameraPose,
    object_geoms: &[usize],
    cfg: &PartialCloudConfig,
    rng: &mut R,
) -> Result<PartialCloud, crate::error::ObjectError> {
    Ok(DepthCamera::new(*cfg)?.capture(data, pose, object_geoms, rng)?)
}

fn check_pose(pose: &CameraPose) -> Result<(), CloudError> {
    if pose
        .pos
        .iter()
        .chain(pose.rot.iter().flatten())
        .any(|x| !x.is_finite())
    {
        return Err(CloudError::BadPose);
    }
    for i in 0..3 {
        for j in 0..3 {
            let d: f64 = (0..3).map(|k| pose.rot[k][i] * pose.rot[k][j]).sum();
            if (d - if i == j { 1.0 } else { 0.0 }).abs() > 1e-6 {
                return Err(CloudError::BadPose);
            }
        }
    }
    Ok(())
}

/// A standard normal draw (Box–Muller).
fn gaussian<R: Rng>(rng: &mut R) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_at_points_the_minus_z_axis_at_the_target() {
        let p = CameraPose::look_at([1.0, 0.0, 0.5], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]).unwrap();
        let c = p.to_camera([0.0, 0.0, 0.0]);
        assert!(
            c[0].abs() < 1e-12 && c[1].abs() < 1e-12 && c[2] < 0.0,
            "target straight ahead: {c:?}"
        );
        let up = p.to_camera([1.0 - 0.1, 0.0, 0.5 + 0.2]);
        assert!(up[1] > 0.0, "world up is image up");
    }

    #[test]
    fn grid_corner_rays_span_the_d435i_field_of_view() {
        let cam = DepthCamera::new(PartialCloudConfig {
            width: 2,
            height: 2,
            ..Default::default()
        })
        .unwrap();
        assert_eq!(cam.rays(), 4);
        let d = cam.grid[0];
        // Ray centres of a 2-wide grid sit at a quarter of the half-FOV tangent... x = -tan(43.5°)/2.
        assert!((d[0] + (43.5f64.to_radians()).tan() / 2.0).abs() < 1e-12);
        assert!(d[1] > 0.0, "first row is the top of the image");
    }

    #[test]
    fn invalid_configs_are_rejected() {
        assert!(
            DepthCamera::new(PartialCloudConfig {
                width: 0,
                ..Default::default()
            })
            .is_err()
        );
        assert!(
            DepthCamera::new(PartialCloudConfig {
                max_depth_m: 0.05,
                ..Default::default()
            })
            .is_err()
        );
    }
}
