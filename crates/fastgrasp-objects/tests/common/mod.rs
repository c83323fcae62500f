//! Helpers shared by the integration tests: exact point-to-triangle distance (m) and a
//! closed, non-convex L-prism mesh.

#![allow(dead_code)]

use fastgrasp_objects::Mesh;
use fastgrasp_objects::geometry::{V3, add, cross, dot, norm, scale, sub};

/// Distance from `p` to triangle `abc` (m) (Ericson, Real-Time Collision Detection 5.1.5).
pub fn point_triangle_distance(p: V3, a: V3, b: V3, c: V3) -> f64 {
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return norm(ap);
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return norm(bp);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return norm(sub(p, add(a, scale(ab, v))));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return norm(cp);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return norm(sub(p, add(a, scale(ac, w))));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return norm(sub(p, add(b, scale(sub(c, b), w))));
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    norm(sub(p, add(a, add(scale(ab, v), scale(ac, w)))))
}

/// Distance from `p` to the mesh (m) and the outward unit normal of the nearest triangle.
pub fn nearest_on_mesh(m: &Mesh, p: V3) -> (f64, V3) {
    let mut best = (f64::INFINITY, [0.0; 3]);
    for f in 0..m.faces.len() {
        let [a, b, c] = m.tri(f);
        let d = point_triangle_distance(p, a, b, c);
        if d < best.0 {
            let n = cross(sub(b, a), sub(c, a));
            best = (d, scale(n, 1.0 / norm(n)));
        }
    }
    best
}

/// A closed L-shaped prism (arms `arm` long, `arm/2` wide, `h` tall; units as given).
pub fn l_prism(arm: f64, h: f64) -> Mesh {
    let w = arm / 2.0;
    let poly = [
        [0.0, 0.0],
        [arm, 0.0],
        [arm, w],
        [w, w],
        [w, arm],
        [0.0, arm],
    ];
    let n = poly.len() as u32;
    let mut v = Vec::new();
    for z in [0.0, h] {
        for p in poly {
            v.push([p[0], p[1], z]);
        }
    }
    let mut f = Vec::new();
    for k in 1..n - 1 {
        f.push([0, k + 1, k]); // bottom, facing -z
        f.push([n, n + k, n + k + 1]); // top, facing +z
    }
    for k in 0..n {
        let k1 = (k + 1) % n;
        f.push([k, k1, n + k1]);
        f.push([k, n + k1, n + k]);
    }
    Mesh::new(v, f)
}

/// A closed surface of revolution about z (m): the profile `(r, z)` is a closed polygon in
/// the r ≥ 0 half-plane listed counter-clockwise in the (r, z) plane; points with r = 0 lie on
/// the axis and become single poles. `segments` around.
pub fn lathe(profile: &[(f64, f64)], segments: usize) -> Mesh {
    let mut vertices: Vec<V3> = Vec::new();
    // ring[i][k]: vertex index of profile point i at angle k (a pole repeats one index).
    let mut ring: Vec<Vec<u32>> = Vec::new();
    for &(r, z) in profile {
        if r <= 0.0 {
            vertices.push([0.0, 0.0, z]);
            ring.push(vec![(vertices.len() - 1) as u32; segments]);
        } else {
            let mut idx = Vec::with_capacity(segments);
            for k in 0..segments {
                let a = std::f64::consts::TAU * k as f64 / segments as f64;
                vertices.push([r * a.cos(), r * a.sin(), z]);
                idx.push((vertices.len() - 1) as u32);
            }
            ring.push(idx);
        }
    }
    let n = profile.len();
    let mut faces = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        for k in 0..segments {
            let l = (k + 1) % segments;
            let (a, b, c, d) = (ring[i][k], ring[i][l], ring[j][l], ring[j][k]);
            // Quad a-b-c-d; outward for a counter-clockwise (r, z) profile.
            for t in [[a, d, c], [a, c, b]] {
                if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                    faces.push(t);
                }
            }
        }
    }
    let mut m = Mesh::new(vertices, faces);
    if m.signed_volume() < 0.0 {
        m.flip();
    }
    m
}

/// A closed tube of rectangular section (`half_w` across the path's plane, `half_t` in it, m)
/// swept along the arc of radius `r` (m) about `centre` in the x–z plane from angle `a0` to
/// `a1` (rad, measured from +x toward +z) in `segments` steps, capped at both ends: a mug's
/// handle. Outward.
pub fn arc_tube(
    centre: V3,
    r: f64,
    (a0, a1): (f64, f64),
    half_w: f64,
    half_t: f64,
    segments: usize,
) -> Mesh {
    let mut vertices: Vec<V3> = Vec::new();
    for k in 0..=segments {
        let a = a0 + (a1 - a0) * k as f64 / segments as f64;
        let n = [a.cos(), 0.0, a.sin()];
        let c = add(centre, scale(n, r));
        for (s, w) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            vertices.push(add(add(c, scale(n, s * half_t)), [0.0, w * half_w, 0.0]));
        }
    }
    let mut faces = Vec::new();
    for k in 0..segments as u32 {
        let (p, q) = (4 * k, 4 * (k + 1));
        for i in 0..4 {
            let j = (i + 1) % 4;
            faces.push([p + i, p + j, q + j]);
            faces.push([p + i, q + j, q + i]);
        }
    }
    let last = 4 * segments as u32;
    faces.push([0, 2, 1]);
    faces.push([0, 3, 2]);
    faces.push([last, last + 1, last + 2]);
    faces.push([last, last + 2, last + 3]);
    let mut m = Mesh::new(vertices, faces);
    if m.signed_volume() < 0.0 {
        m.flip();
    }
    m
}
