//! Convex decomposition for collision (MuJoCo collides each mesh as its convex hull):
//! a convexity test and parry3d-f64's VHACD for non-convex meshes.

use parry3d_f64::math::Vector;
use parry3d_f64::transformation::vhacd::{VHACD, VHACDParameters};

use crate::hull::convex_hull;
use crate::mesh::Mesh;

/// VHACD settings (see parry's `VHACDParameters`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DecompositionConfig {
    /// Voxel grid resolution along the longest axis (voxels); higher is finer and slower.
    pub resolution: u32,
    /// Largest accepted concavity of a part (fraction of the mesh's bounding-box diagonal).
    pub concavity: f64,
    /// Upper bound on the number of convex parts.
    pub max_hulls: u32,
    /// A mesh whose volume is at least `(1 - convex_tolerance)` × its hull's volume counts as
    /// convex and is used as a single hull.
    pub convex_tolerance: f64,
}

impl Default for DecompositionConfig {
    /// Resolution 64, concavity 0.01, at most 16 parts, 1 % convexity tolerance.
    fn default() -> Self {
        DecompositionConfig {
            resolution: 64,
            concavity: 0.01,
            max_hulls: 16,
            convex_tolerance: 0.01,
        }
    }
}

/// Whether a closed outward mesh is convex within `tol` (relative volume deficit to its hull).
pub fn is_convex(mesh: &Mesh, tol: f64) -> bool {
    match convex_hull(&mesh.vertices) {
        Ok(h) => mesh.signed_volume() >= (1.0 - tol) * h.signed_volume(),
        Err(_) => false,
    }
}

/// Convex parts of `mesh` (each a validated hull, m): the hull itself for a convex mesh, else
/// VHACD's exact hulls; parts below 0.1 % of the mesh volume are dropped. `Err` says why no
/// decomposition came out (no hull, VHACD failure or no usable part).
pub fn convex_parts(mesh: &Mesh, cfg: &DecompositionConfig) -> Result<Vec<Mesh>, String> {
    let hull = convex_hull(&mesh.vertices).map_err(|e| format!("no convex hull ({e})"))?;
    if mesh.signed_volume() >= (1.0 - cfg.convex_tolerance) * hull.signed_volume() {
        return Ok(vec![hull]);
    }
    let pts: Vec<Vector> = mesh
        .vertices
        .iter()
        .map(|p| Vector::new(p[0], p[1], p[2]))
        .collect();
    let params = VHACDParameters {
        resolution: cfg.resolution,
        concavity: cfg.concavity,
        max_convex_hulls: cfg.max_hulls,
        ..Default::default()
    };
    // VHACD asserts on some inputs: turn a panic into an error instead of ending the caller.
    let raw = std::panic::catch_unwind(|| {
        VHACD::decompose(&params, &pts, &mesh.faces, true)
            .compute_exact_convex_hulls(&pts, &mesh.faces)
    })
    .map_err(|p| {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()));
        format!(
            "VHACD failed ({}); try another decomposition resolution",
            msg.unwrap_or_default()
        )
    })?;
    let min_volume = 1e-3 * mesh.signed_volume().abs();
    let parts: Vec<Mesh> = raw
        .into_iter()
        .filter_map(|(vs, _)| {
            let ps: Vec<[f64; 3]> = vs.iter().map(|p| [p.x, p.y, p.z]).collect();
            convex_hull(&ps)
                .ok()
                .filter(|h| h.signed_volume() > min_volume)
        })
        .collect();
    if parts.is_empty() {
        return Err("VHACD produced no part above 0.1 % of the volume; try a higher decomposition resolution".into());
    }
    Ok(parts)
}
