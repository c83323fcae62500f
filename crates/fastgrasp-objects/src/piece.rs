//! Convex pieces of an object: a primitive or a convex mesh at a pose in the object frame,
//! with its tessellation, exact volume, half-space form and MJCF geom.

use std::f64::consts::PI;

use crate::geometry::{IDENTITY, M3, V3, add, cross, dot, mat_vec, normalize, quat_from_mat, sub};
use crate::mesh::Mesh;
use crate::mjcf::{OBJECT_GEOM_ATTRS, PIECE_RGBA, mesh_asset, num, nums};
use crate::tessellate::{
    RINGS, SEGMENTS, box_mesh, capsule_mesh, cylinder_mesh, ellipsoid_mesh, sphere_mesh,
};

/// The shape of a piece in its own frame (m). Cylinders and capsules run along local z.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Half extents.
    Box {
        half: V3,
    },
    /// Radius and half height.
    Cylinder {
        r: f64,
        hh: f64,
    },
    Sphere {
        r: f64,
    },
    /// Radius and half length of the cylindrical part.
    Capsule {
        r: f64,
        hl: f64,
    },
    /// Semi-axes.
    Ellipsoid {
        radii: V3,
    },
    /// A convex, closed, outward-wound mesh (MuJoCo collides the hull of a mesh).
    Convex {
        mesh: Mesh,
    },
}

/// One convex piece placed in the object frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    pub shape: Shape,
    /// Position of the piece frame in the object frame (m).
    pub pos: V3,
    /// Orientation of the piece frame (columns = piece axes in the object frame).
    pub rot: M3,
}

/// A half-space `n·x <= d` (n unit, d in m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    pub n: V3,
    pub d: f64,
}

impl Piece {
    /// A piece at `pos` with the identity orientation.
    pub fn at(shape: Shape, pos: V3) -> Piece {
        Piece {
            shape,
            pos,
            rot: IDENTITY,
        }
    }

    /// Tessellation in the object frame (m).
    pub fn mesh(&self) -> Mesh {
        let mut m = match &self.shape {
            Shape::Box { half } => box_mesh(*half),
            Shape::Cylinder { r, hh } => cylinder_mesh(*r, *hh, SEGMENTS),
            Shape::Sphere { r } => sphere_mesh(*r, RINGS, SEGMENTS),
            Shape::Capsule { r, hl } => capsule_mesh(*r, *hl, RINGS, SEGMENTS),
            Shape::Ellipsoid { radii } => ellipsoid_mesh(*radii, RINGS, SEGMENTS),
            Shape::Convex { mesh } => mesh.clone(),
        };
        for v in &mut m.vertices {
            *v = add(self.pos, mat_vec(&self.rot, *v));
        }
        m
    }

    /// Exact volume of the shape (m³).
    pub fn volume(&self) -> f64 {
        match &self.shape {
            Shape::Box { half } => 8.0 * half[0] * half[1] * half[2],
            Shape::Cylinder { r, hh } => PI * r * r * 2.0 * hh,
            Shape::Sphere { r } => 4.0 / 3.0 * PI * r * r * r,
            Shape::Capsule { r, hl } => PI * r * r * 2.0 * hl + 4.0 / 3.0 * PI * r * r * r,
            Shape::Ellipsoid { radii } => 4.0 / 3.0 * PI * radii[0] * radii[1] * radii[2],
            Shape::Convex { mesh } => mesh.signed_volume(),
        }
    }

    /// Face planes of the tessellation, deduplicated (inside: `n·x <= d`).
    pub fn planes(&self) -> Vec<Plane> {
        planes_of(&self.mesh())
    }

    /// Mesh asset element for a [`Shape::Convex`] piece (vertices in the object frame), else
    /// `None`.
    pub fn asset_xml(&self, mesh_name: &str) -> Option<String> {
        match &self.shape {
            Shape::Convex { .. } => Some(mesh_asset(mesh_name, &self.mesh())),
            _ => None,
        }
    }

    /// The `<geom>` element: `name` (starts with `obj_`), its `mass` (kg) and the mesh asset
    /// name for a convex piece; `colour` picks an entry of [`PIECE_RGBA`].
    pub fn geom_xml(&self, name: &str, mesh_name: &str, mass: f64, colour: usize) -> String {
        let q = quat_from_mat(&self.rot);
        let pose = format!(r#"pos="{}" quat="{}""#, nums(&self.pos), nums(&q));
        let rgba = PIECE_RGBA[colour % PIECE_RGBA.len()];
        let body = match &self.shape {
            Shape::Box { half } => format!(r#"type="box" size="{}" {pose}"#, nums(half)),
            Shape::Cylinder { r, hh } => {
                format!(r#"type="cylinder" size="{} {}" {pose}"#, num(*r), num(*hh))
            }
            Shape::Sphere { r } => format!(r#"type="sphere" size="{}" {pose}"#, num(*r)),
            Shape::Capsule { r, hl } => {
                format!(r#"type="capsule" size="{} {}" {pose}"#, num(*r), num(*hl))
            }
            Shape::Ellipsoid { radii } => {
                format!(r#"type="ellipsoid" size="{}" {pose}"#, nums(radii))
            }
            // Vertices are already in the object frame: no pose on the geom.
            Shape::Convex { .. } => format!(r#"type="mesh" mesh="{mesh_name}""#),
        };
        format!(
            r#"<geom name="{name}" {body} mass="{}" rgba="{rgba}" {OBJECT_GEOM_ATTRS}/>"#,
            num(mass)
        )
    }
}

/// Deduplicated face planes of a closed convex mesh (inside: `n·x <= d`).
pub fn planes_of(m: &Mesh) -> Vec<Plane> {
    let mut out: Vec<Plane> = Vec::new();
    for f in 0..m.faces.len() {
        let [a, b, c] = m.tri(f);
        let Some(n) = normalize(cross(sub(b, a), sub(c, a))) else {
            continue;
        };
        let d = dot(n, a);
        if !out
            .iter()
            .any(|p| dot(p.n, n) > 1.0 - 1e-9 && (p.d - d).abs() < 1e-9)
        {
            out.push(Plane { n, d });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::frame_from_z;

    #[test]
    fn tessellated_volume_is_close_to_the_exact_volume() {
        let shapes = [
            Shape::Box {
                half: [0.02, 0.03, 0.04],
            },
            Shape::Cylinder { r: 0.03, hh: 0.05 },
            Shape::Sphere { r: 0.04 },
            Shape::Capsule { r: 0.02, hl: 0.04 },
            Shape::Ellipsoid {
                radii: [0.05, 0.03, 0.02],
            },
        ];
        for s in shapes {
            let p = Piece {
                shape: s,
                pos: [0.1, 0.0, 0.0],
                rot: frame_from_z([1.0, 1.0, 0.0]),
            };
            let ratio = p.mesh().signed_volume() / p.volume();
            assert!(
                ratio > 0.97 && ratio <= 1.0 + 1e-12,
                "inscribed tessellation keeps 97-100 % of the volume: {ratio}"
            );
        }
    }

    #[test]
    fn box_has_six_planes_and_contains_its_centre() {
        let p = Piece::at(
            Shape::Box {
                half: [0.01, 0.02, 0.03],
            },
            [0.5, 0.0, 0.0],
        );
        let planes = p.planes();
        assert_eq!(planes.len(), 6);
        assert!(planes.iter().all(|pl| dot(pl.n, [0.5, 0.0, 0.0]) < pl.d));
    }
}
