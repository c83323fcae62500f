//! Convex hulls of point sets (parry3d-f64's quickhull), returned as outward-wound meshes.

use parry3d_f64::math::Vector;

use crate::geometry::V3;
use crate::mesh::{Mesh, MeshIssue};

/// Convex hull of `points` (m) as a closed outward mesh; errors for fewer than 4 points, a
/// flat or degenerate set, or a failed hull.
pub fn convex_hull(points: &[V3]) -> Result<Mesh, MeshIssue> {
    if points.len() < 4 {
        return Err(MeshIssue::TooFewVertices(points.len()));
    }
    if let Some(i) = points.iter().position(|p| p.iter().any(|x| !x.is_finite())) {
        return Err(MeshIssue::NonFinite(i));
    }
    let pts: Vec<Vector> = points
        .iter()
        .map(|p| Vector::new(p[0], p[1], p[2]))
        .collect();
    let (v, f) =
        parry3d_f64::transformation::try_convex_hull(&pts).map_err(|_| MeshIssue::NoVolume(0.0))?;
    let mut m = Mesh::new(v.iter().map(|p| [p.x, p.y, p.z]).collect(), f);
    if m.signed_volume() < 0.0 {
        m.flip();
    }
    m.drop_degenerate_faces();
    m.validate()?;
    Ok(m)
}

/// Volume of the convex hull of `mesh`'s vertices (m³); 0 when no hull exists.
pub fn hull_volume(mesh: &Mesh) -> f64 {
    convex_hull(&mesh.vertices)
        .map(|h| h.signed_volume())
        .unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_cube_corners_and_centre_is_the_cube() {
        let mut pts = crate::tessellate::box_mesh([0.01; 3]).vertices;
        pts.push([0.0; 3]);
        let h = convex_hull(&pts).unwrap();
        assert!((h.signed_volume() - 8e-6).abs() < 1e-15, "8 cm^3");
        assert!(h.watertightness().is_watertight());
    }

    #[test]
    fn coplanar_points_have_no_hull() {
        let pts = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        assert!(convex_hull(&pts).is_err());
    }
}
