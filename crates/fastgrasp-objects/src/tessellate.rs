//! Triangle meshes of primitives (m), outward-wound: boxes, solids of revolution (cylinder,
//! frustum, sphere, capsule) and ellipsoids. Vertices lie exactly on the true surface, and
//! every revolution has vertices at ±x and ±y so its bounding box is exact.

use std::f64::consts::PI;

use crate::mesh::Mesh;

/// Default segments around an axis (a multiple of 4); chord error of a 5 cm radius: 0.3 mm.
pub const SEGMENTS: usize = 32;
/// Default latitude rings from pole to pole for spheres (even); a hemisphere gets half.
pub const RINGS: usize = 16;

/// Box of half extents `h` (m) centred at the origin: 8 vertices, 12 triangles.
pub fn box_mesh(h: [f64; 3]) -> Mesh {
    let mut v = Vec::with_capacity(8);
    for i in 0..8 {
        v.push([
            if i & 1 == 0 { -h[0] } else { h[0] },
            if i & 2 == 0 { -h[1] } else { h[1] },
            if i & 4 == 0 { -h[2] } else { h[2] },
        ]);
    }
    let faces = vec![
        [0, 2, 3],
        [0, 3, 1], // -z
        [4, 5, 7],
        [4, 7, 6], // +z
        [0, 1, 5],
        [0, 5, 4], // -y
        [2, 6, 7],
        [2, 7, 3], // +y
        [0, 4, 6],
        [0, 6, 2], // -x
        [1, 3, 7],
        [1, 7, 5], // +x
    ];
    Mesh::new(v, faces)
}

/// Solid of revolution about z of `profile` = `(radius, z)` pairs from bottom to top (m).
/// A radius of 0 is a pole (one vertex); the first and last entries must be poles for a closed
/// mesh. `segments` ≥ 3 around the axis.
pub fn revolve(profile: &[(f64, f64)], segments: usize) -> Mesh {
    let n = segments.max(3);
    let mut vertices = Vec::new();
    // ring start index and whether it is a pole
    let mut rings: Vec<(u32, bool)> = Vec::new();
    for &(r, z) in profile {
        let start = vertices.len() as u32;
        if r <= 0.0 {
            vertices.push([0.0, 0.0, z]);
            rings.push((start, true));
        } else {
            for k in 0..n {
                let t = 2.0 * PI * k as f64 / n as f64;
                vertices.push([r * t.cos(), r * t.sin(), z]);
            }
            rings.push((start, false));
        }
    }
    let mut faces = Vec::new();
    for w in rings.windows(2) {
        let ((s0, p0), (s1, p1)) = (w[0], w[1]);
        for k in 0..n as u32 {
            let k1 = (k + 1) % n as u32;
            let a = if p0 { s0 } else { s0 + k };
            let b = if p0 { s0 } else { s0 + k1 };
            let c = if p1 { s1 } else { s1 + k1 };
            let d = if p1 { s1 } else { s1 + k };
            match (p0, p1) {
                (true, true) => {}
                (true, false) => faces.push([a, c, d]),
                (false, true) => faces.push([a, b, c]),
                (false, false) => {
                    faces.push([a, b, c]);
                    faces.push([a, c, d]);
                }
            }
        }
    }
    Mesh::new(vertices, faces)
}

/// Cylinder of radius `r` and half height `hh` along z (m).
pub fn cylinder_mesh(r: f64, hh: f64, segments: usize) -> Mesh {
    revolve(&[(0.0, -hh), (r, -hh), (r, hh), (0.0, hh)], segments)
}

/// Truncated cone from radius `r0` at `z0` to `r1` at `z1` (m), closed at both ends.
pub fn frustum_mesh(r0: f64, z0: f64, r1: f64, z1: f64, segments: usize) -> Mesh {
    revolve(&[(0.0, z0), (r0, z0), (r1, z1), (0.0, z1)], segments)
}

/// Sphere of radius `r` (m) with `rings` latitude bands (even) and `segments` around z.
pub fn sphere_mesh(r: f64, rings: usize, segments: usize) -> Mesh {
    let rings = rings.max(2) & !1;
    let profile: Vec<(f64, f64)> = (0..=rings)
        .map(|i| {
            let phi = -PI / 2.0 + PI * i as f64 / rings as f64;
            if i == 0 || i == rings {
                (0.0, r * phi.sin())
            } else {
                (r * phi.cos(), r * phi.sin())
            }
        })
        .collect();
    revolve(&profile, segments)
}

/// Ellipsoid of semi-axes `radii` (m): a sphere scaled per axis.
pub fn ellipsoid_mesh(radii: [f64; 3], rings: usize, segments: usize) -> Mesh {
    let mut m = sphere_mesh(1.0, rings, segments);
    for v in &mut m.vertices {
        for k in 0..3 {
            v[k] *= radii[k];
        }
    }
    m
}

/// Capsule of radius `r` and cylinder half length `hl` along z (m); total length 2(hl + r).
pub fn capsule_mesh(r: f64, hl: f64, rings: usize, segments: usize) -> Mesh {
    let half = (rings.max(2) / 2).max(1);
    let mut profile = Vec::new();
    for i in 0..=half {
        let phi = -PI / 2.0 + PI / 2.0 * i as f64 / half as f64;
        let rr = if i == 0 { 0.0 } else { r * phi.cos() };
        profile.push((rr, -hl + r * phi.sin()));
    }
    for i in 0..=half {
        let phi = PI / 2.0 * i as f64 / half as f64;
        let rr = if i == half { 0.0 } else { r * phi.cos() };
        profile.push((rr, hl + r * phi.sin()));
    }
    revolve(&profile, segments)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn closed_and_outward(m: &Mesh) {
        m.validate().unwrap();
        assert!(
            m.watertightness().is_watertight(),
            "{:?}",
            m.watertightness()
        );
        assert!(
            m.signed_volume() > 0.0,
            "outward winding gives positive volume"
        );
    }

    #[test]
    fn cylinder_volume_approaches_pi_r2_h() {
        let m = cylinder_mesh(0.05, 0.1, 128);
        closed_and_outward(&m);
        let exact = PI * 0.05 * 0.05 * 0.2;
        assert!(
            (m.signed_volume() / exact - 1.0).abs() < 1e-3,
            "within 0.1 % of pi r^2 h"
        );
    }

    #[test]
    fn sphere_capsule_frustum_ellipsoid_are_closed() {
        closed_and_outward(&sphere_mesh(0.04, RINGS, SEGMENTS));
        closed_and_outward(&capsule_mesh(0.02, 0.05, RINGS, SEGMENTS));
        closed_and_outward(&frustum_mesh(0.04, 0.0, 0.015, 0.03, SEGMENTS));
        closed_and_outward(&ellipsoid_mesh([0.05, 0.03, 0.02], RINGS, SEGMENTS));
        let s = sphere_mesh(1.0, 64, 128);
        assert!(
            (s.signed_volume() / (4.0 / 3.0 * PI) - 1.0).abs() < 5e-3,
            "sphere volume 4/3 pi"
        );
    }

    #[test]
    fn box_mesh_is_closed_with_exact_volume() {
        let m = box_mesh([0.01, 0.02, 0.03]);
        closed_and_outward(&m);
        assert!((m.signed_volume() - 0.02 * 0.04 * 0.06).abs() < 1e-15);
    }
}
