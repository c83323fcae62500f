//! Triangle surface meshes (m): validation, area, volume, centroid, welding and watertightness.

use std::collections::HashMap;

use crate::geometry::{Aabb, V3, add, cross, dot, norm, scale, sub};

/// A triangle mesh: `vertices` (m) and `faces` (indices into `vertices`, counter-clockwise
/// seen from outside for a closed mesh).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<V3>,
    pub faces: Vec<[u32; 3]>,
}

/// What is wrong with a mesh (each message says what a valid mesh needs).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshIssue {
    #[error("mesh has no triangles")]
    Empty,
    #[error("mesh has {0} vertices; a solid needs at least 4")]
    TooFewVertices(usize),
    #[error("vertex {0} is not finite (NaN or infinite coordinate)")]
    NonFinite(usize),
    #[error("face {face} refers to vertex {index} but the mesh has {count} vertices")]
    IndexOutOfRange {
        face: usize,
        index: u32,
        count: usize,
    },
    #[error("face {0} is degenerate (zero area or repeated vertex)")]
    Degenerate(usize),
    #[error("mesh is flat or too small: extent {0:?} m (each axis must exceed 0.1 mm)")]
    Flat(V3),
    #[error("mesh encloses no volume ({0:e} m^3): it is open or inside-out")]
    NoVolume(f64),
}

/// Edge-manifold report of a mesh (after welding).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Watertightness {
    /// Edges used by a single triangle (holes).
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub nonmanifold_edges: usize,
    /// Edges whose two triangles run in the same direction (inconsistent orientation).
    pub misoriented_edges: usize,
}

impl Watertightness {
    /// Closed, manifold and consistently oriented.
    pub fn is_watertight(&self) -> bool {
        self.boundary_edges == 0 && self.nonmanifold_edges == 0 && self.misoriented_edges == 0
    }
}

impl Mesh {
    pub fn new(vertices: Vec<V3>, faces: Vec<[u32; 3]>) -> Mesh {
        Mesh { vertices, faces }
    }

    /// The three corners of face `f` (m).
    pub fn tri(&self, f: usize) -> [V3; 3] {
        let [a, b, c] = self.faces[f];
        [
            self.vertices[a as usize],
            self.vertices[b as usize],
            self.vertices[c as usize],
        ]
    }

    /// Area of face `f` (m²).
    pub fn face_area(&self, f: usize) -> f64 {
        let [a, b, c] = self.tri(f);
        0.5 * norm(cross(sub(b, a), sub(c, a)))
    }

    /// Total surface area (m²).
    pub fn area(&self) -> f64 {
        (0..self.faces.len()).map(|f| self.face_area(f)).sum()
    }

    /// Signed enclosed volume (m³) by the divergence theorem; positive for outward faces.
    pub fn signed_volume(&self) -> f64 {
        (0..self.faces.len())
            .map(|f| {
                let [a, b, c] = self.tri(f);
                dot(a, cross(b, c)) / 6.0
            })
            .sum()
    }

    /// Centroid of the enclosed solid (m), uniform density; `None` for zero volume.
    pub fn volume_centroid(&self) -> Option<V3> {
        let mut v = 0.0;
        let mut c = [0.0; 3];
        for f in 0..self.faces.len() {
            let [a, b, cc] = self.tri(f);
            let dv = dot(a, cross(b, cc)) / 6.0;
            v += dv;
            c = add(c, scale(add(add(a, b), cc), dv / 4.0));
        }
        (v.abs() > 1e-18).then(|| scale(c, 1.0 / v))
    }

    /// Bounding box of the vertices actually used by faces (m); `None` when empty.
    pub fn aabb(&self) -> Option<Aabb> {
        Aabb::of(&self.vertices)
    }

    /// Move every vertex by `t` (m).
    pub fn translate(&mut self, t: V3) {
        for v in &mut self.vertices {
            *v = add(*v, t);
        }
    }

    /// Scale every vertex by `s` about the origin.
    pub fn scale(&mut self, s: f64) {
        for v in &mut self.vertices {
            *v = scale(*v, s);
        }
    }

    /// Reverse every face's winding (inside-out fix).
    pub fn flip(&mut self) {
        for f in &mut self.faces {
            f.swap(1, 2);
        }
    }

    /// Append `other`'s triangles.
    pub fn append(&mut self, other: &Mesh) {
        let off = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.faces.extend(
            other
                .faces
                .iter()
                .map(|f| [f[0] + off, f[1] + off, f[2] + off]),
        );
    }

    /// Check what MuJoCo and the samplers need: finite vertices, indices in range, no
    /// degenerate face (area below `1e-12 · extent²`), a 3-D extent and a nonzero volume.
    pub fn validate(&self) -> Result<(), MeshIssue> {
        if self.faces.is_empty() {
            return Err(MeshIssue::Empty);
        }
        if self.vertices.len() < 4 {
            return Err(MeshIssue::TooFewVertices(self.vertices.len()));
        }
        if let Some(i) = self
            .vertices
            .iter()
            .position(|v| v.iter().any(|x| !x.is_finite()))
        {
            return Err(MeshIssue::NonFinite(i));
        }
        for (fi, f) in self.faces.iter().enumerate() {
            for &i in f {
                if i as usize >= self.vertices.len() {
                    return Err(MeshIssue::IndexOutOfRange {
                        face: fi,
                        index: i,
                        count: self.vertices.len(),
                    });
                }
            }
        }
        let size = self.aabb().map(|b| b.size()).unwrap_or([0.0; 3]);
        if size.iter().any(|s| *s < 1e-4) {
            return Err(MeshIssue::Flat(size));
        }
        let ext = norm(size);
        for fi in 0..self.faces.len() {
            let f = self.faces[fi];
            if f[0] == f[1]
                || f[1] == f[2]
                || f[0] == f[2]
                || self.face_area(fi) <= 1e-12 * ext * ext
            {
                return Err(MeshIssue::Degenerate(fi));
            }
        }
        let v = self.signed_volume();
        if v.abs() <= 1e-9 * ext * ext * ext {
            return Err(MeshIssue::NoVolume(v));
        }
        Ok(())
    }

    /// Drop faces with a repeated index or (near) zero area (below `1e-12 · extent²`);
    /// returns how many were dropped.
    pub fn drop_degenerate_faces(&mut self) -> usize {
        let ext = self.aabb().map(|b| norm(b.size())).unwrap_or(0.0);
        let before = self.faces.len();
        let verts = &self.vertices;
        self.faces.retain(|f| {
            let [a, b, c] = [
                verts[f[0] as usize],
                verts[f[1] as usize],
                verts[f[2] as usize],
            ];
            f[0] != f[1]
                && f[1] != f[2]
                && f[0] != f[2]
                && 0.5 * norm(cross(sub(b, a), sub(c, a))) > 1e-12 * ext * ext
        });
        before - self.faces.len()
    }

    /// Merge vertices closer than `tol` (m) (STL stores each triangle's corners separately) and
    /// drop vertices no face uses.
    pub fn weld(&mut self, tol: f64) {
        let tol = tol.max(1e-12);
        let mut map: HashMap<[i64; 3], u32> = HashMap::new();
        let mut new_vertices = Vec::new();
        let mut remap = vec![0u32; self.vertices.len()];
        let mut used = vec![false; self.vertices.len()];
        for f in &self.faces {
            for &i in f {
                if let Some(u) = used.get_mut(i as usize) {
                    *u = true;
                }
            }
        }
        for (i, v) in self.vertices.iter().enumerate() {
            if !used[i] {
                continue;
            }
            let key = [
                (v[0] / tol).round() as i64,
                (v[1] / tol).round() as i64,
                (v[2] / tol).round() as i64,
            ];
            let id = *map.entry(key).or_insert_with(|| {
                new_vertices.push(*v);
                (new_vertices.len() - 1) as u32
            });
            remap[i] = id;
        }
        for f in &mut self.faces {
            for i in f.iter_mut() {
                *i = remap[*i as usize];
            }
        }
        self.vertices = new_vertices;
    }

    /// Edge-manifold check (call after [`Mesh::weld`] for STL input).
    pub fn watertightness(&self) -> Watertightness {
        // directed edge (a, b) -> count
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for f in &self.faces {
            for k in 0..3 {
                *directed.entry((f[k], f[(k + 1) % 3])).or_default() += 1;
            }
        }
        let mut w = Watertightness {
            boundary_edges: 0,
            nonmanifold_edges: 0,
            misoriented_edges: 0,
        };
        for (&(a, b), &n_ab) in &directed {
            if a > b && directed.contains_key(&(b, a)) {
                continue; // counted from the (b, a) side
            }
            let n_ba = directed.get(&(b, a)).copied().unwrap_or(0);
            let total = n_ab + n_ba;
            if total == 1 {
                w.boundary_edges += 1;
            } else if total > 2 {
                w.nonmanifold_edges += 1;
            } else if n_ab == 2 || n_ba == 2 {
                w.misoriented_edges += 1;
            }
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tessellate::box_mesh;

    #[test]
    fn unit_box_has_volume_one_area_six_and_is_watertight() {
        let m = box_mesh([0.5, 0.5, 0.5]);
        assert!((m.signed_volume() - 1.0).abs() < 1e-12, "volume 1 m^3");
        assert!((m.area() - 6.0).abs() < 1e-12, "area 6 m^2");
        assert!(m.watertightness().is_watertight());
        m.validate().unwrap();
        let c = m.volume_centroid().unwrap();
        assert!(norm(c) < 1e-12, "centroid at the origin");
    }

    #[test]
    fn removing_a_face_opens_a_hole_and_flipping_one_misorients() {
        let mut m = box_mesh([0.5, 0.5, 0.5]);
        m.faces.pop();
        assert_eq!(m.watertightness().boundary_edges, 3);
        let mut m = box_mesh([0.5, 0.5, 0.5]);
        m.faces[0].swap(1, 2);
        assert!(m.watertightness().misoriented_edges > 0);
    }

    #[test]
    fn welding_a_triangle_soup_restores_shared_vertices() {
        let b = box_mesh([0.5, 0.5, 0.5]);
        let mut soup = Mesh::default();
        for f in 0..b.faces.len() {
            let t = b.tri(f);
            let n = soup.vertices.len() as u32;
            soup.vertices.extend_from_slice(&t);
            soup.faces.push([n, n + 1, n + 2]);
        }
        assert!(!soup.watertightness().is_watertight());
        soup.weld(1e-9);
        assert_eq!(soup.vertices.len(), 8);
        assert!(soup.watertightness().is_watertight());
    }

    #[test]
    fn nan_vertex_and_flat_mesh_are_rejected() {
        let mut m = box_mesh([0.5, 0.5, 0.5]);
        m.vertices[3][1] = f64::NAN;
        assert_eq!(m.validate(), Err(MeshIssue::NonFinite(3)));
        let mut flat = box_mesh([0.5, 0.5, 0.5]);
        for v in &mut flat.vertices {
            v[2] = 0.0;
        }
        assert!(matches!(flat.validate(), Err(MeshIssue::Flat(_))));
    }
}
