//! Convex decomposition for collision (MuJoCo collides each mesh as its convex hull):
//! a convexity test, parry3d-f64's VHACD for non-convex meshes and, for thin-walled shells
//! far from convex, a surface-patch decomposition ([`shell`]) kept when it measures better.

pub mod merge;
pub mod shell;

use parry3d_f64::math::Vector;
use parry3d_f64::transformation::vhacd::{VHACD, VHACDParameters};

pub use merge::merge_parts;
pub use shell::{ShellConfig, VolumeFit, shell_parts, uncovered_distance, volume_fit};

use crate::error::ObjectError;
use crate::hull::convex_hull;
use crate::mesh::Mesh;

/// Decomposition settings: VHACD's (see parry's `VHACDParameters`) and the shell rule's.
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
    /// Surface-patch decomposition for thin-walled shells and when it replaces VHACD.
    #[serde(default)]
    pub shell: ShellConfig,
}

impl Default for DecompositionConfig {
    /// Resolution 64, concavity 0.01, at most 16 parts, 1 % convexity tolerance, the shell
    /// rule's defaults ([`ShellConfig::default`]).
    fn default() -> Self {
        DecompositionConfig {
            resolution: 64,
            concavity: 0.01,
            max_hulls: 16,
            convex_tolerance: 0.01,
            shell: ShellConfig::default(),
        }
    }
}

/// Whether a closed solid of `volume` is convex within `tol` against its hull's volume (both
/// m³): the relative volume deficit to the hull is at most `tol`.
pub fn convex_within(volume: f64, hull_volume: f64, tol: f64) -> bool {
    volume >= (1.0 - tol) * hull_volume
}

/// Whether a closed outward mesh is convex within `tol` (relative volume deficit to its hull).
pub fn is_convex(mesh: &Mesh, tol: f64) -> bool {
    match convex_hull(&mesh.vertices) {
        Ok(h) => convex_within(mesh.signed_volume(), h.signed_volume(), tol),
        Err(_) => false,
    }
}

/// Which decomposition produced the parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Method {
    /// The mesh is convex: its hull.
    Hull,
    /// VHACD, merged down to the budget.
    Vhacd,
    /// Surface patches ([`shell_parts`]).
    Shell,
}

/// A decomposition and what the choice measured (volumes as multiples of the mesh volume, on
/// the importer's 128-line grid; `None` where that candidate was not run or failed).
#[derive(Debug, Clone)]
pub struct Decomposition {
    /// The convex parts (m), at most `max_hulls`.
    pub parts: Vec<Mesh>,
    pub method: Method,
    /// Collision volume / mesh volume of the surface-patch parts.
    pub shell_ratio: Option<f64>,
    /// Fraction of the mesh volume outside every surface-patch part.
    pub shell_uncovered: Option<f64>,
    /// Collision volume / mesh volume of VHACD's parts.
    pub vhacd_ratio: Option<f64>,
}

impl Decomposition {
    /// Collision volume / mesh volume of the chosen parts where the choice measured it (the
    /// patches' or VHACD's figure); `None` for a convex mesh's hull.
    pub fn collision_ratio(&self) -> Option<f64> {
        match self.method {
            Method::Hull => None,
            Method::Shell => self.shell_ratio,
            Method::Vhacd => self.vhacd_ratio,
        }
    }
}

/// The decomposition and how it was chosen. A convex mesh is its hull. Otherwise, when the
/// solidity (mesh / hull volume) is below `cfg.shell.max_solidity`, the surface patches are
/// built first; they are a candidate when they leave at most `max_uncovered_fraction` of the
/// mesh volume outside every part (a solid's patches leave its core empty), and are kept
/// without running VHACD when their collision volume is at most `accept_ratio` × the mesh's.
/// Else VHACD runs and, of the candidates, the one with the smaller union volume is kept
/// (VHACD on a tie), so solids keep VHACD's parts.
pub fn decompose(
    mesh: &Mesh,
    hull: Mesh,
    cfg: &DecompositionConfig,
) -> Result<Decomposition, ObjectError> {
    let volume = mesh.signed_volume();
    let hull_volume = hull.signed_volume();
    if convex_within(volume, hull_volume, cfg.convex_tolerance) {
        return Ok(Decomposition {
            parts: vec![hull],
            method: Method::Hull,
            shell_ratio: None,
            shell_uncovered: None,
            vhacd_ratio: None,
        });
    }
    let max_hulls = cfg.max_hulls.max(1) as usize;
    let sc = &cfg.shell;
    let mut shell = None;
    let (mut shell_ratio, mut shell_uncovered) = (None, None);
    if volume < sc.max_solidity * hull_volume
        && let Some(parts) = shell_parts(mesh, max_hulls, sc)
    {
        let ratio = union_volume(&parts, 128) / volume;
        let uncovered = volume_fit(&parts, mesh, sc.cells).uncovered_fraction();
        shell_ratio = Some(ratio);
        shell_uncovered = Some(uncovered);
        if uncovered <= sc.max_uncovered_fraction {
            if ratio <= sc.accept_ratio {
                return Ok(Decomposition {
                    parts,
                    method: Method::Shell,
                    shell_ratio,
                    shell_uncovered,
                    vhacd_ratio: None,
                });
            }
            shell = Some((parts, ratio));
        }
    }
    let vhacd = vhacd_parts(mesh, cfg);
    match (vhacd, shell) {
        (Ok(parts), shell) => {
            let ratio = union_volume(&parts, 128) / volume;
            match shell {
                Some((sp, sr)) if sr < ratio => Ok(Decomposition {
                    parts: sp,
                    method: Method::Shell,
                    shell_ratio,
                    shell_uncovered,
                    vhacd_ratio: Some(ratio),
                }),
                _ => Ok(Decomposition {
                    parts,
                    method: Method::Vhacd,
                    shell_ratio,
                    shell_uncovered,
                    vhacd_ratio: Some(ratio),
                }),
            }
        }
        (Err(_), Some((parts, _))) => Ok(Decomposition {
            parts,
            method: Method::Shell,
            shell_ratio,
            shell_uncovered,
            vhacd_ratio: None,
        }),
        (Err(e), None) => Err(e),
    }
}

/// VHACD's exact hulls, parts below 0.1 % of the mesh volume dropped, merged down to
/// `max_hulls` by [`merge_parts`].
pub fn vhacd_parts(mesh: &Mesh, cfg: &DecompositionConfig) -> Result<Vec<Mesh>, ObjectError> {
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
        ObjectError::Decomposition(format!(
            "VHACD failed ({}); try another decomposition resolution",
            msg.unwrap_or_default()
        ))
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
        return Err(ObjectError::Decomposition(
            "VHACD produced no part above 0.1 % of the volume; try a higher decomposition \
             resolution"
                .into(),
        ));
    }
    Ok(merge_parts(parts, cfg.max_hulls.max(1) as usize))
}

/// Volume of the union of convex `parts` (m³), what MuJoCo collides with: on a grid of
/// vertical lines (`cells` along the longer horizontal extent), each part's exact z-interval on
/// a line (its upward faces give the top, its downward faces the bottom, found by rasterising
/// the faces), the intervals' union length summed times the cell area. Overlaps count once;
/// the error is about one cell row of the outline.
pub fn union_volume(parts: &[Mesh], cells: usize) -> f64 {
    let all: Vec<[f64; 3]> = parts
        .iter()
        .flat_map(|p| p.vertices.iter().copied())
        .collect();
    let Some((origin, h, dims)) = shell::line_grid(&all, cells) else {
        return 0.0;
    };
    let length: f64 = shell::part_spans(parts, origin, h, dims)
        .iter_mut()
        .map(|line| shell::merged(line).iter().map(|(a, b)| b - a).sum::<f64>())
        .sum();
    length * h * h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tessellate::box_mesh;

    fn shifted_box(half: [f64; 3], at: [f64; 3]) -> Mesh {
        let mut m = box_mesh(half);
        m.translate(at);
        m
    }

    #[test]
    fn union_volume_counts_an_overlap_once() {
        // Two 2 cm cubes overlapping by half: 8 + 8 - 4 = 12 cm^3.
        let a = shifted_box([0.01; 3], [0.0, 0.0, 0.0]);
        let b = shifted_box([0.01; 3], [0.01, 0.0, 0.0]);
        let v = union_volume(&[a, b], 60);
        assert!((v - 12e-6).abs() < 0.03 * 12e-6, "{v:e} m^3");
    }

    #[test]
    fn merging_respects_the_budget_and_joins_neighbours_before_far_parts() {
        // Four 1 cm cubes in a row with a 10 cm gap after the second: to 2 parts, the gap stays.
        let parts = vec![
            shifted_box([0.005; 3], [0.0, 0.0, 0.0]),
            shifted_box([0.005; 3], [0.01, 0.0, 0.0]),
            shifted_box([0.005; 3], [0.12, 0.0, 0.0]),
            shifted_box([0.005; 3], [0.13, 0.0, 0.0]),
        ];
        let merged = merge_parts(parts, 2);
        assert_eq!(merged.len(), 2);
        // Each merged pair is a 2 x 1 x 1 cm box: 2 cm^3 each, nothing added across the gap.
        for m in &merged {
            assert!(
                (m.signed_volume() - 2e-6).abs() < 1e-12,
                "{:e}",
                m.signed_volume()
            );
        }
    }
}
