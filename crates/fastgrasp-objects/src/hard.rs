//! Hard objects (paper §V-A "hard-to-grasp", by geometric complexity): thin plates, flat
//! discs, long thin rods, small items (< 3 cm), irregular convex hulls of random points and
//! non-convex compounds (L and T shapes, a mug with a handle, a curved banana-like chain).

use std::f64::consts::PI;

use rand::{Rng, RngExt};

use crate::easy::cm;
use crate::geometry::{V3, dot, frame_from_z, mat_vec, norm, rotation_between, sub};
use crate::hull::convex_hull;
use crate::mesh::Mesh;
use crate::piece::{Piece, Shape};
use crate::tessellate::cylinder_mesh;

/// Hard categories, in library order.
pub const HARD_CATEGORIES: [&str; 9] = [
    "plate", "disc", "rod", "small", "hull", "l_shape", "t_shape", "mug", "banana",
];

/// Mass range of hard objects (kg): small items may be light.
pub const HARD_MASS_KG: (f64, f64) = (0.01, 0.5);

/// Pieces of a hard object of `category` (construction frame, z up); `None` for an unknown
/// category.
pub fn hard_pieces<R: Rng>(category: &str, rng: &mut R) -> Option<Vec<Piece>> {
    let o = [0.0; 3];
    let along_x = frame_from_z([1.0, 0.0, 0.0]);
    let pieces = match category {
        "plate" => {
            let half = [
                cm(rng, 8.0, 18.0) / 2.0,
                cm(rng, 6.0, 14.0) / 2.0,
                cm(rng, 0.3, 0.8) / 2.0,
            ];
            vec![Piece::at(Shape::Box { half }, o)]
        }
        "disc" => vec![Piece::at(
            Shape::Cylinder {
                r: cm(rng, 3.0, 8.0),
                hh: cm(rng, 0.3, 1.0) / 2.0,
            },
            o,
        )],
        "rod" => {
            // A hexagonal rod (pencil, hex key) lying on a flat face along x: 15–30 cm long,
            // 0.8–2 cm across corners. A round rod lying on a table is neutrally stable and
            // rolls away in MuJoCo at the slightest asymmetry.
            let (r, hh) = (cm(rng, 0.4, 1.0), cm(rng, 7.5, 15.0));
            // Local z (axis) -> world x, local x -> world y, local y -> world z: the face whose
            // normal is local -y lies on the table.
            let rot = [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
            vec![Piece {
                shape: Shape::Convex {
                    mesh: cylinder_mesh(r, hh, 6),
                },
                pos: o,
                rot,
            }]
        }
        "small" => {
            // Every extent below 3 cm.
            match rng.random_range(0..4) {
                0 => vec![Piece::at(
                    Shape::Box {
                        half: [
                            cm(rng, 1.0, 2.8) / 2.0,
                            cm(rng, 1.0, 2.8) / 2.0,
                            cm(rng, 1.0, 2.8) / 2.0,
                        ],
                    },
                    o,
                )],
                1 => vec![Piece::at(
                    Shape::Sphere {
                        r: cm(rng, 0.5, 1.4),
                    },
                    o,
                )],
                2 => vec![Piece::at(
                    Shape::Cylinder {
                        r: cm(rng, 0.5, 1.4),
                        hh: cm(rng, 1.0, 2.8) / 2.0,
                    },
                    o,
                )],
                _ => {
                    let r = cm(rng, 0.4, 0.8);
                    let hl = rng.random_range(0.0..(0.014 - r - 0.001));
                    vec![Piece {
                        shape: Shape::Capsule {
                            r,
                            hl: hl.max(0.002),
                        },
                        pos: o,
                        rot: along_x,
                    }]
                }
            }
        }
        "hull" => vec![Piece::at(
            Shape::Convex {
                mesh: random_hull(rng),
            },
            o,
        )],
        "l_shape" | "t_shape" => {
            // Lying flat: a bar along x and a stem along +y abutting it.
            let (l1, l2, w, t) = (
                cm(rng, 8.0, 15.0),
                cm(rng, 6.0, 12.0),
                cm(rng, 2.5, 4.0),
                cm(rng, 2.5, 5.0),
            );
            let stem_x = if category == "l_shape" {
                w / 2.0
            } else {
                l1 / 2.0
            };
            vec![
                Piece::at(
                    Shape::Box {
                        half: [l1 / 2.0, w / 2.0, t / 2.0],
                    },
                    [l1 / 2.0, w / 2.0, t / 2.0],
                ),
                Piece::at(
                    Shape::Box {
                        half: [w / 2.0, l2 / 2.0, t / 2.0],
                    },
                    [stem_x, w + l2 / 2.0, t / 2.0],
                ),
            ]
        }
        "mug" => mug(rng),
        "banana" => banana(rng),
        _ => return None,
    };
    Some(pieces)
}

/// A hollow mug: 16 wall slabs round a bottom disc, and a C-shaped handle on +x.
fn mug<R: Rng>(rng: &mut R) -> Vec<Piece> {
    let (r, h) = (cm(rng, 3.5, 4.5), cm(rng, 8.0, 11.0));
    let (wall, base) = (0.005, 0.006);
    let n = 16;
    let chord = 2.0 * r * (PI / n as f64).tan();
    let mut pieces = Vec::new();
    for k in 0..n {
        let a = 2.0 * PI * k as f64 / n as f64 + PI / n as f64;
        let radial = [a.cos(), a.sin(), 0.0];
        // Slab frame: local x radial, local y tangential, local z up.
        let rot = [
            [radial[0], -radial[1], 0.0],
            [radial[1], radial[0], 0.0],
            [0.0, 0.0, 1.0],
        ];
        let c = r - wall / 2.0;
        pieces.push(Piece {
            shape: Shape::Box {
                half: [wall / 2.0, chord / 2.0, h / 2.0],
            },
            pos: [c * a.cos(), c * a.sin(), h / 2.0],
            rot,
        });
    }
    pieces.push(Piece::at(
        Shape::Cylinder {
            r: r - wall * 0.5,
            hh: base / 2.0,
        },
        [0.0, 0.0, base / 2.0],
    ));
    // Handle: two arms from inside the wall out to `reach`, joined by an upright bar.
    let (reach, th, tw) = (cm(rng, 2.0, 3.0), 0.008, 0.012);
    let (z_lo, z_hi) = (0.3 * h, 0.8 * h);
    let x0 = r - wall;
    let arm_len = reach + wall;
    for z in [z_lo, z_hi] {
        pieces.push(Piece::at(
            Shape::Box {
                half: [arm_len / 2.0, tw / 2.0, th / 2.0],
            },
            [x0 + arm_len / 2.0, 0.0, z],
        ));
    }
    let bar_h = z_hi - z_lo + th;
    pieces.push(Piece::at(
        Shape::Box {
            half: [th / 2.0, tw / 2.0, bar_h / 2.0],
        },
        [r + reach + th / 2.0, 0.0, (z_lo + z_hi) / 2.0],
    ));
    pieces
}

/// A curved chain of 6 capsules along a circular arc in the table plane, thicker in the middle,
/// every capsule touching the table.
fn banana<R: Rng>(rng: &mut R) -> Vec<Piece> {
    let n = 6;
    let (arc_r, arc) = (
        cm(rng, 8.0, 14.0),
        rng.random_range(60.0f64..110.0).to_radians(),
    );
    let r_mid = cm(rng, 1.4, 2.0);
    let pts: Vec<V3> = (0..=n)
        .map(|i| {
            let t = -arc / 2.0 + arc * i as f64 / n as f64;
            [arc_r * t.sin(), arc_r * (1.0 - t.cos()), 0.0]
        })
        .collect();
    (0..n)
        .map(|i| {
            let u = (i as f64 + 0.5) / n as f64;
            let r = r_mid * (0.65 + 0.35 * (PI * u).sin());
            let (a, b) = (pts[i], pts[i + 1]);
            let axis = sub(b, a);
            Piece {
                shape: Shape::Capsule {
                    r,
                    hl: norm(axis) / 2.0,
                },
                pos: [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, r],
                rot: frame_from_z(axis),
            }
        })
        .collect()
}

/// Hull of 10–24 random points in an ellipsoid (semi-axes 2.5–5.5 cm), turned to rest on its
/// stable face: the face whose plane is nearest the centroid (the centroid's projection falls
/// inside that face, so the hull cannot tip over).
fn random_hull<R: Rng>(rng: &mut R) -> Mesh {
    loop {
        let radii = [cm(rng, 2.5, 5.5), cm(rng, 2.5, 5.5), cm(rng, 2.5, 5.5)];
        let n = rng.random_range(10..25);
        let pts: Vec<V3> = (0..n)
            .map(|_| {
                let u: f64 = rng.random_range(-1.0..1.0);
                let phi: f64 = rng.random_range(0.0..2.0 * PI);
                let s = (1.0 - u * u).sqrt();
                let rad: f64 = rng.random_range(0.6f64..1.0);
                [
                    radii[0] * rad * s * phi.cos(),
                    radii[1] * rad * s * phi.sin(),
                    radii[2] * rad * u,
                ]
            })
            .collect();
        let Ok(hull) = convex_hull(&pts) else {
            continue;
        };
        let Some(c) = hull.volume_centroid() else {
            continue;
        };
        // Nearest face plane to the centroid.
        let mut best = (f64::INFINITY, [0.0, 0.0, -1.0]);
        for f in 0..hull.faces.len() {
            let [a, b, cc] = hull.tri(f);
            let Some(nrm) =
                crate::geometry::normalize(crate::geometry::cross(sub(b, a), sub(cc, a)))
            else {
                continue;
            };
            let d = dot(nrm, sub(a, c));
            if d < best.0 {
                best = (d, nrm);
            }
        }
        let rot = rotation_between(best.1, [0.0, 0.0, -1.0]);
        let mut m = hull.clone();
        for v in &mut m.vertices {
            *v = mat_vec(&rot, *v);
        }
        let size = m.aabb().map(|b| b.size()).unwrap_or([0.0; 3]);
        if size.iter().all(|s| *s >= 0.02) && m.validate().is_ok() {
            return m;
        }
    }
}
