//! Turn a list of convex pieces into an [`ObjectModel`]: recentre on the bounding box, split
//! the mass over the pieces by volume, write the MJCF and the outer surface mesh.

use fastgrasp_core::{Difficulty, ObjectModel, Split};

use crate::geometry::{scale, sub};
use crate::mesh::{Mesh, MeshIssue};
use crate::piece::{Piece, Shape};
use crate::union::union_surface;

/// What an object is made of, in any construction frame (z up, resting orientation).
#[derive(Debug, Clone)]
pub struct ObjectSpec {
    pub id: String,
    pub category: String,
    pub difficulty: Difficulty,
    pub split: Split,
    /// Convex pieces; their union is the object.
    pub pieces: Vec<Piece>,
    /// Total mass (kg), shared by the pieces in proportion to their volumes.
    pub mass_kg: f64,
}

/// Build the object: origin at the centre of its bounding box, `rest_z` = half height.
///
/// Errors when the outer surface fails [`Mesh::validate`].
pub fn assemble(spec: ObjectSpec) -> Result<ObjectModel, MeshIssue> {
    let mut pieces = spec.pieces;
    let mut surface: Mesh = union_surface(&pieces);
    surface.validate()?;
    let aabb = surface.aabb().ok_or(MeshIssue::Empty)?;
    let c = aabb.center();
    surface.translate(scale(c, -1.0));
    for p in &mut pieces {
        p.pos = sub(p.pos, c);
        if let Shape::Convex { mesh } = &mut p.shape {
            // Convex pieces keep object-frame vertices with an identity pose.
            let world = Piece {
                shape: Shape::Convex { mesh: mesh.clone() },
                pos: p.pos,
                rot: p.rot,
            }
            .mesh();
            *mesh = world;
            p.pos = [0.0; 3];
            p.rot = crate::geometry::IDENTITY;
        }
    }
    let dims = aabb.size();
    let volumes: Vec<f64> = pieces.iter().map(|p| p.volume().max(0.0)).collect();
    let total: f64 = volumes.iter().sum();
    let mut asset_xml = String::new();
    let mut geoms_xml = String::new();
    for (k, p) in pieces.iter().enumerate() {
        let mesh_name = format!("{}_m{k}", spec.id);
        if let Some(a) = p.asset_xml(&mesh_name) {
            asset_xml.push_str(&a);
            asset_xml.push('\n');
        }
        let mass = spec.mass_kg * volumes[k] / total;
        geoms_xml.push_str(&p.geom_xml(&format!("obj_{}_{k}", spec.id), &mesh_name, mass, k));
        geoms_xml.push('\n');
    }
    Ok(ObjectModel {
        id: spec.id,
        category: spec.category,
        difficulty: spec.difficulty,
        split: spec.split,
        mass_kg: spec.mass_kg,
        dims_m: dims,
        asset_xml,
        geoms_xml,
        rest_z: dims[2] / 2.0,
        vertices: surface.vertices,
        faces: surface.faces,
    })
}

/// The surface mesh of an object.
pub fn object_mesh(o: &ObjectModel) -> Mesh {
    Mesh::new(o.vertices.clone(), o.faces.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_offset_box_is_recentred_with_half_height_rest() {
        let spec = ObjectSpec {
            id: "t".into(),
            category: "box".into(),
            difficulty: Difficulty::Easy,
            split: Split::Train,
            pieces: vec![Piece::at(
                Shape::Box {
                    half: [0.02, 0.03, 0.04],
                },
                [1.0, 2.0, 3.0],
            )],
            mass_kg: 0.2,
        };
        let o = assemble(spec).unwrap();
        assert_eq!(
            o.dims_m.map(|d| (d * 1e6).round()),
            [40000.0, 60000.0, 80000.0]
        );
        assert!(
            (o.rest_z - 0.04).abs() < 1e-12,
            "rest 4 cm above the lowest point"
        );
        assert!(o.geoms_xml.contains(r#"pos="0 0 0""#), "{}", o.geoms_xml);
        assert!(o.geoms_xml.contains(r#"mass="0.2""#));
    }
}
