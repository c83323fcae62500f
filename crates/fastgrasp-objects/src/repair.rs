//! Shape-preserving mesh repair for imported scans: weld, drop degenerate triangles, drop
//! coincident back-to-back pairs and duplicates, make each shell's winding consistent and
//! outward. Nothing here moves a vertex or changes the enclosed solid.

use std::collections::HashMap;

use crate::geometry::{V3, cross, dot, norm, sub};
use crate::mesh::Mesh;

/// What [`repair_mesh`] changed (counts; all zero for a clean mesh).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RepairReport {
    /// Vertices merged into another one closer than the weld tolerance (STL corner copies
    /// included: a clean binary STL of `n` triangles welds about `3n - n/2` of them).
    pub welded_vertices: usize,
    /// Triangles with a repeated corner or (near) zero area, dropped.
    pub degenerate_faces: usize,
    /// Pairs of coincident triangles with opposite winding (a zero-thickness fin or an
    /// internal wall between two touching shells), both dropped: they enclose no volume.
    pub back_to_back_pairs: usize,
    /// Extra copies of a triangle with the same corners and winding, dropped.
    pub duplicate_faces: usize,
    /// Triangles whose winding was reversed to agree with their neighbours and face outward.
    pub reoriented_faces: usize,
    /// Connected shells (edge-connected triangle sets) after the repair.
    pub shells: usize,
}

impl RepairReport {
    /// Whether anything beyond welding STL corner copies was changed.
    pub fn changed_shape_data(&self) -> bool {
        self.degenerate_faces
            + self.back_to_back_pairs
            + self.duplicate_faces
            + self.reoriented_faces
            > 0
    }

    /// One line for humans, e.g. `dropped 2 back-to-back triangle pairs`; empty when clean.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if self.degenerate_faces > 0 {
            parts.push(format!(
                "dropped {} degenerate triangles",
                self.degenerate_faces
            ));
        }
        if self.back_to_back_pairs > 0 {
            parts.push(format!(
                "dropped {} coincident back-to-back triangle pairs",
                self.back_to_back_pairs
            ));
        }
        if self.duplicate_faces > 0 {
            parts.push(format!(
                "dropped {} duplicate triangles",
                self.duplicate_faces
            ));
        }
        if self.reoriented_faces > 0 {
            parts.push(format!(
                "reversed {} triangles' winding",
                self.reoriented_faces
            ));
        }
        parts.join(", ")
    }
}

/// Repair `mesh` in place without changing its shape (paper §V-A objects come from real
/// scans; this is what such files need before MuJoCo and the samplers can use them):
///
/// 1. weld vertices closer than `weld_tol` (m) and drop unused ones;
/// 2. drop triangles with a repeated corner or area ≤ `1e-12 · diagonal²`;
/// 3. among triangles on the same three corners, cancel opposite-winding pairs (both dropped)
///    and keep one of any same-winding copies;
/// 4. per shell (triangles connected through edges shared by exactly two triangles), reverse
///    windings so neighbours agree; then a closed shell gets a positive signed volume, or a
///    negative one when nested inside an odd number of other closed shells (an inner cavity),
///    and an open shell keeps the winding most of its triangles had.
pub fn repair_mesh(mesh: &mut Mesh, weld_tol: f64) -> RepairReport {
    let mut r = RepairReport::default();
    let before = mesh.vertices.len();
    mesh.weld(weld_tol);
    r.welded_vertices = before.saturating_sub(mesh.vertices.len());
    r.degenerate_faces = mesh.drop_degenerate_faces();
    let (pairs, dups) = drop_coincident_faces(mesh);
    r.back_to_back_pairs = pairs;
    r.duplicate_faces = dups;
    let (flipped, shells) = orient_shells(mesh);
    r.reoriented_faces = flipped;
    r.shells = shells;
    r
}

/// Step 3 of [`repair_mesh`]: returns (back-to-back pairs dropped, duplicates dropped).
fn drop_coincident_faces(mesh: &mut Mesh) -> (usize, usize) {
    // Sorted corner triple -> (faces with the canonical winding, faces with the other one).
    let mut groups: HashMap<[u32; 3], (Vec<usize>, Vec<usize>)> = HashMap::new();
    for (i, f) in mesh.faces.iter().enumerate() {
        let mut key = *f;
        key.sort_unstable();
        let g = groups.entry(key).or_default();
        if same_winding(*f, key) {
            g.0.push(i);
        } else {
            g.1.push(i);
        }
    }
    let mut keep = vec![true; mesh.faces.len()];
    let (mut pairs, mut dups) = (0, 0);
    for (pos, neg) in groups.values() {
        if pos.len() + neg.len() < 2 {
            continue;
        }
        let cancel = pos.len().min(neg.len());
        pairs += cancel;
        let rest = if pos.len() > neg.len() { pos } else { neg };
        let left = rest.len() - cancel;
        for &i in pos.iter().chain(neg.iter()) {
            keep[i] = false;
        }
        if left > 0 {
            keep[rest[0]] = true;
            dups += left - 1;
        }
    }
    let mut k = 0;
    mesh.faces.retain(|_| {
        k += 1;
        keep[k - 1]
    });
    (pairs, dups)
}

/// Whether triangle `f` is an even permutation of `key` (same winding).
fn same_winding(f: [u32; 3], key: [u32; 3]) -> bool {
    let rot = |t: [u32; 3], k: usize| [t[k], t[(k + 1) % 3], t[(k + 2) % 3]];
    (0..3).any(|k| rot(f, k) == key)
}

/// Step 4 of [`repair_mesh`]: returns (faces whose winding changed, shells).
fn orient_shells(mesh: &mut Mesh) -> (usize, usize) {
    let n = mesh.faces.len();
    let mut edge_faces: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (i, f) in mesh.faces.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            edge_faces.entry((a.min(b), a.max(b))).or_default().push(i);
        }
    }
    let original = mesh.faces.clone();
    let mut shell = vec![usize::MAX; n];
    let mut shells: Vec<Vec<usize>> = Vec::new();
    for seed in 0..n {
        if shell[seed] != usize::MAX {
            continue;
        }
        let id = shells.len();
        shell[seed] = id;
        let mut members = vec![seed];
        let mut stack = vec![seed];
        while let Some(fi) = stack.pop() {
            let f = mesh.faces[fi];
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                let adj = &edge_faces[&(a.min(b), a.max(b))];
                if adj.len() != 2 {
                    continue; // boundary or non-manifold: do not orient across it
                }
                let g = if adj[0] == fi { adj[1] } else { adj[0] };
                if shell[g] != usize::MAX {
                    continue;
                }
                // A consistent neighbour runs the shared edge as b -> a.
                if has_directed_edge(mesh.faces[g], a, b) {
                    mesh.faces[g].swap(1, 2);
                }
                shell[g] = id;
                members.push(g);
                stack.push(g);
            }
        }
        shells.push(members);
    }
    // A shell is closed when each of its edges has exactly two of its triangles.
    let closed: Vec<bool> = shells
        .iter()
        .map(|m| {
            m.iter().all(|&fi| {
                let f = mesh.faces[fi];
                (0..3).all(|k| {
                    let (a, b) = (f[k], f[(k + 1) % 3]);
                    edge_faces[&(a.min(b), a.max(b))].len() == 2
                })
            })
        })
        .collect();
    // Closed shells face outward: positive volume, negative for a shell nested inside an odd
    // number of other closed shells. An open shell has no inside: it keeps the winding most
    // of its triangles had.
    let volumes: Vec<f64> = shells
        .iter()
        .map(|m| m.iter().map(|&f| tri_volume(mesh, f)).sum())
        .collect();
    for (s, members) in shells.iter().enumerate() {
        let flip = if closed[s] {
            let p = mesh.vertices[mesh.faces[members[0]][0] as usize];
            let depth = (0..shells.len())
                .filter(|&o| o != s && closed[o] && inside_shell(mesh, &shells[o], p))
                .count();
            (volumes[s] >= 0.0) != (depth % 2 == 0)
        } else {
            let changed = members
                .iter()
                .filter(|&&f| mesh.faces[f] != original[f])
                .count();
            2 * changed > members.len()
        };
        if flip {
            for &f in members {
                mesh.faces[f].swap(1, 2);
            }
        }
    }
    let flipped = mesh
        .faces
        .iter()
        .zip(&original)
        .filter(|(a, b)| a != b)
        .count();
    (flipped, shells.len())
}

fn has_directed_edge(f: [u32; 3], a: u32, b: u32) -> bool {
    (0..3).any(|k| f[k] == a && f[(k + 1) % 3] == b)
}

fn tri_volume(mesh: &Mesh, f: usize) -> f64 {
    let [a, b, c] = mesh.tri(f);
    dot(a, cross(b, c)) / 6.0
}

/// Whether `p` lies inside the closed shell `faces` (ray parity along a fixed generic
/// direction, so the answer is the same on every run).
fn inside_shell(mesh: &Mesh, faces: &[usize], p: V3) -> bool {
    let d = [0.529_412_37, 0.323_178_91, 0.784_351_02];
    let mut crossings = 0;
    for &f in faces {
        let [a, b, c] = mesh.tri(f);
        if ray_hits_triangle(p, d, a, b, c) {
            crossings += 1;
        }
    }
    crossings % 2 == 1
}

/// Möller–Trumbore: whether the ray `o + t d` (t > 0) crosses triangle `abc`.
fn ray_hits_triangle(o: V3, d: V3, a: V3, b: V3, c: V3) -> bool {
    let e1 = sub(b, a);
    let e2 = sub(c, a);
    let h = cross(d, e2);
    let det = dot(e1, h);
    let scale = norm(e1) * norm(e2);
    if det.abs() <= 1e-12 * scale {
        return false;
    }
    let s = sub(o, a);
    let u = dot(s, h) / det;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = cross(s, e1);
    let v = dot(d, q) / det;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    dot(e2, q) / det > 1e-12
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tessellate::box_mesh;

    #[test]
    fn a_back_to_back_pair_is_dropped_and_the_box_stays_watertight_with_its_volume() {
        let mut m = box_mesh([0.05, 0.05, 0.05]);
        let f = m.faces[0];
        // A fin: the same triangle twice more, once each way (how some scans store it).
        m.faces.push(f);
        m.faces.push([f[0], f[2], f[1]]);
        assert!(!m.watertightness().is_watertight());
        let r = repair_mesh(&mut m, 1e-9);
        assert_eq!(r.back_to_back_pairs, 1);
        assert_eq!(r.duplicate_faces, 0);
        assert!(m.watertightness().is_watertight());
        // 10 cm box: 1000 cm^3.
        assert!((m.signed_volume() - 1e-3).abs() < 1e-12);
    }

    #[test]
    fn flipped_and_inside_out_faces_are_reoriented_outward() {
        let mut m = box_mesh([0.05, 0.05, 0.05]);
        m.faces[3].swap(1, 2);
        m.faces[7].swap(1, 2);
        let r = repair_mesh(&mut m, 1e-9);
        assert_eq!(r.reoriented_faces, 2);
        assert!(m.watertightness().is_watertight());
        assert!((m.signed_volume() - 1e-3).abs() < 1e-12);
        m.flip();
        let r = repair_mesh(&mut m, 1e-9);
        assert_eq!(
            r.reoriented_faces, 12,
            "a fully inside-out box is turned outward"
        );
        assert!(m.signed_volume() > 0.0);
    }

    #[test]
    fn a_closed_inner_cavity_shell_faces_inward() {
        let mut m = box_mesh([0.05, 0.05, 0.05]);
        let inner = box_mesh([0.02, 0.02, 0.02]); // outward, as a careless export leaves it
        m.append(&inner);
        let r = repair_mesh(&mut m, 1e-9);
        assert_eq!(r.shells, 2);
        assert_eq!(r.reoriented_faces, 12);
        // 1000 cm^3 - 64 cm^3 of cavity.
        assert!((m.signed_volume() - (1e-3 - 6.4e-5)).abs() < 1e-12);
    }

    #[test]
    fn an_open_shell_keeps_its_majority_winding() {
        let mut m = box_mesh([0.05, 0.05, 0.05]);
        m.faces.pop(); // a hole: the shell has no inside
        m.faces[2].swap(1, 2);
        let r = repair_mesh(&mut m, 1e-9);
        assert_eq!(r.reoriented_faces, 1, "only the odd one out is reversed");
        assert_eq!(m.watertightness().misoriented_edges, 0);
    }

    #[test]
    fn a_clean_mesh_is_left_alone() {
        let mut m = box_mesh([0.05, 0.05, 0.05]);
        let before = m.clone();
        let r = repair_mesh(&mut m, 1e-9);
        assert!(!r.changed_shape_data(), "{r:?}");
        assert_eq!(r.describe(), "");
        assert_eq!(m, before);
    }
}
