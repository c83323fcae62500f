//! Easy objects (paper §V-A "easy-to-grasp"): boxes, cylinders, spheres, capsules, ellipsoids,
//! cans and bottles a LEAP hand can wrap: 4–10 cm across the grasp, at most ~25 cm tall,
//! 50–500 g.

use rand::{Rng, RngExt};

use crate::geometry::frame_from_z;
use crate::piece::{Piece, Shape};
use crate::tessellate::{SEGMENTS, frustum_mesh};

/// Easy categories, in library order.
pub const EASY_CATEGORIES: [&str; 7] = [
    "box",
    "cylinder",
    "sphere",
    "capsule",
    "ellipsoid",
    "can",
    "bottle",
];

/// Mass range of easy objects (kg).
pub const EASY_MASS_KG: (f64, f64) = (0.05, 0.5);

/// Uniform in `[lo, hi)` centimetres, returned in metres.
pub(crate) fn cm<R: Rng>(rng: &mut R, lo: f64, hi: f64) -> f64 {
    rng.random_range(lo..hi) * 0.01
}

/// Pieces of an easy object of `category` (construction frame, z up); `None` for an unknown
/// category.
pub fn easy_pieces<R: Rng>(category: &str, rng: &mut R) -> Option<Vec<Piece>> {
    let o = [0.0; 3];
    let pieces = match category {
        "box" => {
            let half = [
                cm(rng, 4.0, 10.0) / 2.0,
                cm(rng, 4.0, 10.0) / 2.0,
                cm(rng, 4.0, 22.0) / 2.0,
            ];
            vec![Piece::at(Shape::Box { half }, o)]
        }
        "cylinder" => vec![Piece::at(
            Shape::Cylinder {
                r: cm(rng, 2.0, 5.0),
                hh: cm(rng, 5.0, 22.0) / 2.0,
            },
            o,
        )],
        "sphere" => vec![Piece::at(
            Shape::Sphere {
                r: cm(rng, 2.5, 5.0),
            },
            o,
        )],
        "capsule" => {
            // Lying along x (an upright capsule balances on a hemisphere).
            let (r, hl) = (cm(rng, 2.0, 4.0), cm(rng, 2.0, 7.0));
            vec![Piece {
                shape: Shape::Capsule { r, hl },
                pos: o,
                rot: frame_from_z([1.0, 0.0, 0.0]),
            }]
        }
        "ellipsoid" => {
            // Shortest semi-axis vertical: the stable resting pose.
            let mut d = [cm(rng, 5.0, 10.0), cm(rng, 4.0, 9.0), cm(rng, 4.0, 8.0)];
            d.sort_by(|a, b| b.total_cmp(a));
            vec![Piece::at(
                Shape::Ellipsoid {
                    radii: [d[0] / 2.0, d[1] / 2.0, d[2] / 2.0],
                },
                o,
            )]
        }
        "can" => {
            // Body plus a slightly narrower rim on top.
            let (r, h, rim) = (cm(rng, 2.75, 4.25), cm(rng, 8.0, 16.0), cm(rng, 0.5, 1.0));
            vec![
                Piece::at(Shape::Cylinder { r, hh: h / 2.0 }, [0.0, 0.0, h / 2.0]),
                Piece::at(
                    Shape::Convex {
                        mesh: frustum_mesh(r, h, 0.88 * r, h + rim, SEGMENTS),
                    },
                    o,
                ),
            ]
        }
        "bottle" => {
            let (r, hb) = (cm(rng, 2.5, 4.5), cm(rng, 10.0, 16.0));
            let (rn, hs, hn) = (cm(rng, 1.0, 1.5), cm(rng, 2.0, 4.0), cm(rng, 2.0, 5.0));
            vec![
                Piece::at(Shape::Cylinder { r, hh: hb / 2.0 }, [0.0, 0.0, hb / 2.0]),
                Piece::at(
                    Shape::Convex {
                        mesh: frustum_mesh(r, hb, rn, hb + hs, SEGMENTS),
                    },
                    o,
                ),
                Piece::at(
                    Shape::Cylinder {
                        r: rn,
                        hh: hn / 2.0,
                    },
                    [0.0, 0.0, hb + hs + hn / 2.0],
                ),
            ]
        }
        _ => return None,
    };
    Some(pieces)
}
