//! Outer surface of a union of convex pieces: each piece's triangles minus the parts inside
//! (or on the boundary of) any other piece, by exact convex clipping.
//!
//! A triangle minus a convex polytope `P = ∩ {n·x <= d}` is cut plane by plane: the part
//! outside plane k is kept, the part inside goes on to plane k + 1, and what is inside every
//! plane lies in `P` and is dropped. Faces shared by two abutting pieces are inside both and
//! vanish, so sampling the result never yields interior points.

use crate::geometry::{Aabb, V3, cross, dot, lerp, norm, sub};
use crate::mesh::Mesh;
use crate::piece::{Piece, Plane, planes_of};

/// Tolerance (m) within which a point counts as on a plane (and so inside it).
const ON_PLANE: f64 = 1e-7;

/// The outer surface of the union of `pieces` (object frame, m), welded at 1 nm.
pub fn union_surface(pieces: &[Piece]) -> Mesh {
    let meshes: Vec<Mesh> = pieces.iter().map(|p| p.mesh()).collect();
    if meshes.len() == 1 {
        return meshes[0].clone();
    }
    let planes: Vec<Vec<Plane>> = meshes.iter().map(planes_of).collect();
    let boxes: Vec<Aabb> = meshes
        .iter()
        .map(|m| m.aabb().expect("piece mesh is not empty"))
        .collect();
    let mut out = Mesh::default();
    for (i, m) in meshes.iter().enumerate() {
        for f in 0..m.faces.len() {
            let tri = m.tri(f);
            let tri_box = Aabb::of(&tri).expect("three corners");
            let mut polys: Vec<Vec<V3>> = vec![tri.to_vec()];
            for j in 0..meshes.len() {
                if j == i || !tri_box.overlaps(&boxes[j], ON_PLANE) {
                    continue;
                }
                // Coplanar faces facing the same way: the lower-index piece keeps them.
                polys = polys
                    .into_iter()
                    .flat_map(|p| subtract_convex(p, &planes[j], j > i))
                    .collect();
                if polys.is_empty() {
                    break;
                }
            }
            for p in polys {
                push_fan(&mut out, &p);
            }
        }
    }
    out.weld(1e-9);
    out.drop_degenerate_faces();
    out
}

/// `poly` minus the convex polytope `planes`, as convex polygons (same winding as `poly`).
///
/// A polygon lying on one of the planes with the same outward normal counts as outside that
/// plane when `keep_same_coplanar` (so one of two overlapping coplanar faces survives).
fn subtract_convex(poly: Vec<V3>, planes: &[Plane], keep_same_coplanar: bool) -> Vec<Vec<V3>> {
    // A plane with the whole polygon outside separates it from the polytope: keep it whole
    // (cutting plane by plane first would shatter it into needless fragments).
    if planes
        .iter()
        .any(|pl| poly.iter().all(|p| dot(pl.n, *p) - pl.d > ON_PLANE))
    {
        return vec![poly];
    }
    let mut outside = Vec::new();
    let normal = crate::geometry::normalize(cross(sub(poly[1], poly[0]), sub(poly[2], poly[0])));
    let mut rest = poly;
    for pl in planes {
        let coplanar_same = keep_same_coplanar
            && normal.is_some_and(|n| dot(n, pl.n) > 1.0 - 1e-9)
            && rest
                .iter()
                .all(|p| (dot(pl.n, *p) - pl.d).abs() <= ON_PLANE);
        if coplanar_same {
            outside.push(rest);
            return outside;
        }
        let (inside, out) = split(&rest, pl);
        if out.len() >= 3 && poly_area(&out) > 1e-14 {
            outside.push(out);
        }
        if inside.len() < 3 || poly_area(&inside) <= 1e-14 {
            return outside;
        }
        rest = inside;
    }
    outside // `rest` is inside every plane: dropped
}

/// Split a convex polygon by a plane into (inside `n·x - d <= ON_PLANE`, outside) parts.
fn split(poly: &[V3], pl: &Plane) -> (Vec<V3>, Vec<V3>) {
    // Classify with the tolerance, cut at the exact plane.
    let s: Vec<f64> = poly.iter().map(|p| dot(pl.n, *p) - pl.d).collect();
    let inside_of = |x: f64| x <= ON_PLANE;
    if s.iter().all(|x| inside_of(*x)) {
        return (poly.to_vec(), Vec::new());
    }
    if s.iter().all(|x| !inside_of(*x)) {
        return (Vec::new(), poly.to_vec());
    }
    let (mut inside, mut outside) = (Vec::new(), Vec::new());
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        let (sa, sb) = (s[k], s[(k + 1) % poly.len()]);
        if inside_of(sa) {
            inside.push(a)
        } else {
            outside.push(a)
        }
        if inside_of(sa) != inside_of(sb) {
            let t = if sa == sb {
                0.5
            } else {
                (sa / (sa - sb)).clamp(0.0, 1.0)
            };
            let x = lerp(a, b, t);
            inside.push(x);
            outside.push(x);
        }
    }
    (inside, outside)
}

fn poly_area(p: &[V3]) -> f64 {
    let mut a = 0.0;
    for k in 1..p.len().saturating_sub(1) {
        a += 0.5 * norm(cross(sub(p[k], p[0]), sub(p[k + 1], p[0])));
    }
    a
}

fn push_fan(out: &mut Mesh, p: &[V3]) {
    let base = out.vertices.len() as u32;
    out.vertices.extend_from_slice(p);
    for k in 1..p.len() as u32 - 1 {
        out.faces.push([base, base + k, base + k + 1]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::piece::Shape;

    #[test]
    fn two_abutting_cubes_lose_their_shared_face() {
        // Two 2 cm cubes side by side along x: union is a 4 x 2 x 2 cm box.
        let a = Piece::at(Shape::Box { half: [0.01; 3] }, [-0.01, 0.0, 0.0]);
        let b = Piece::at(Shape::Box { half: [0.01; 3] }, [0.01, 0.0, 0.0]);
        let u = union_surface(&[a, b]);
        let expected_area = 2.0 * (0.04 * 0.02) * 2.0 + 2.0 * 0.02 * 0.02;
        assert!(
            (u.area() - expected_area).abs() < 1e-10,
            "outer area {} m^2 vs {expected_area}",
            u.area()
        );
        assert!(
            (u.signed_volume() - 0.04 * 0.02 * 0.02).abs() < 1e-12,
            "volume 16 cm^3"
        );
    }

    #[test]
    fn overlapping_cubes_give_the_union_volume() {
        // Cubes of 2 cm overlapping by 1 cm along x: union 3 x 2 x 2 cm.
        let a = Piece::at(Shape::Box { half: [0.01; 3] }, [0.0, 0.0, 0.0]);
        let b = Piece::at(Shape::Box { half: [0.01; 3] }, [0.01, 0.0, 0.0]);
        let u = union_surface(&[a, b]);
        assert!(
            (u.signed_volume() - 0.03 * 0.02 * 0.02).abs() < 1e-12,
            "volume 12 cm^3"
        );
    }
}
