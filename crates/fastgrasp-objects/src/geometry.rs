//! Small 3-vector / 3×3-matrix helpers on plain arrays (m, row-major like MuJoCo's `xmat`).

/// A point or direction (m).
pub type V3 = [f64; 3];
/// A rotation matrix, row-major: `r[i][j]`; columns are the rotated frame's axes.
pub type M3 = [[f64; 3]; 3];

/// Identity rotation.
pub const IDENTITY: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}
/// `a / |a|`, or `None` for a (near) zero vector.
pub fn normalize(a: V3) -> Option<V3> {
    let n = norm(a);
    (n > 1e-300 && n.is_finite()).then(|| scale(a, 1.0 / n))
}
/// Linear interpolation `a + t (b - a)`.
pub fn lerp(a: V3, b: V3, t: f64) -> V3 {
    add(a, scale(sub(b, a), t))
}
/// `r · v`.
pub fn mat_vec(r: &M3, v: V3) -> V3 {
    [dot(r[0], v), dot(r[1], v), dot(r[2], v)]
}
/// `rᵀ · v`.
pub fn mat_t_vec(r: &M3, v: V3) -> V3 {
    [
        r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
        r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
        r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
    ]
}
/// `a · b`.
pub fn mat_mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}
/// Rotation about world z by `yaw` (rad).
pub fn rot_z(yaw: f64) -> M3 {
    let (s, c) = yaw.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}
/// A rotation whose third column (local z) is the unit vector `z` (for cylinders/capsules).
pub fn frame_from_z(z: V3) -> M3 {
    let z = normalize(z).unwrap_or([0.0, 0.0, 1.0]);
    let helper = if z[2].abs() < 0.9 {
        [0.0, 0.0, 1.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    let x = normalize(cross(helper, z)).unwrap_or([1.0, 0.0, 0.0]);
    let y = cross(z, x);
    [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
}
/// The rotation taking unit vector `a` onto unit vector `b` (Rodrigues).
pub fn rotation_between(a: V3, b: V3) -> M3 {
    let (a, b) = (
        normalize(a).unwrap_or([0.0, 0.0, 1.0]),
        normalize(b).unwrap_or([0.0, 0.0, 1.0]),
    );
    let c = dot(a, b);
    let axis = cross(a, b);
    let s = norm(axis);
    let (k, angle) = if s < 1e-12 {
        if c > 0.0 {
            return IDENTITY;
        }
        // Opposite: any axis perpendicular to a, angle pi.
        let helper = if a[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        (
            normalize(cross(a, helper)).unwrap_or([0.0, 0.0, 1.0]),
            std::f64::consts::PI,
        )
    } else {
        (scale(axis, 1.0 / s), s.atan2(c))
    };
    let (sn, cs) = angle.sin_cos();
    let kx = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]];
    let mut r = IDENTITY;
    for i in 0..3 {
        for j in 0..3 {
            let kk: f64 = (0..3).map(|m| kx[i][m] * kx[m][j]).sum();
            r[i][j] += sn * kx[i][j] + (1.0 - cs) * kk;
        }
    }
    r
}

/// Unit quaternion `(w, x, y, z)` of a rotation matrix (MJCF `quat` order).
pub fn quat_from_mat(r: &M3) -> [f64; 4] {
    let t = r[0][0] + r[1][1] + r[2][2];
    let q = if t > 0.0 {
        let s = (t + 1.0).sqrt() * 2.0;
        [
            0.25 * s,
            (r[2][1] - r[1][2]) / s,
            (r[0][2] - r[2][0]) / s,
            (r[1][0] - r[0][1]) / s,
        ]
    } else if r[0][0] > r[1][1] && r[0][0] > r[2][2] {
        let s = (1.0 + r[0][0] - r[1][1] - r[2][2]).sqrt() * 2.0;
        [
            (r[2][1] - r[1][2]) / s,
            0.25 * s,
            (r[0][1] + r[1][0]) / s,
            (r[0][2] + r[2][0]) / s,
        ]
    } else if r[1][1] > r[2][2] {
        let s = (1.0 + r[1][1] - r[0][0] - r[2][2]).sqrt() * 2.0;
        [
            (r[0][2] - r[2][0]) / s,
            (r[0][1] + r[1][0]) / s,
            0.25 * s,
            (r[1][2] + r[2][1]) / s,
        ]
    } else {
        let s = (1.0 + r[2][2] - r[0][0] - r[1][1]).sqrt() * 2.0;
        [
            (r[1][0] - r[0][1]) / s,
            (r[0][2] + r[2][0]) / s,
            (r[1][2] + r[2][1]) / s,
            0.25 * s,
        ]
    };
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
}
/// Rotation matrix of a unit quaternion `(w, x, y, z)`.
pub fn mat_from_quat(q: [f64; 4]) -> M3 {
    let [w, x, y, z] = q;
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}
/// Row-major 9-array (MuJoCo `xmat`) to [`M3`].
pub fn mat_from_xmat(x: &[f64; 9]) -> M3 {
    [[x[0], x[1], x[2]], [x[3], x[4], x[5]], [x[6], x[7], x[8]]]
}

/// Axis-aligned bounding box (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub min: V3,
    pub max: V3,
}

impl Aabb {
    /// The box around `points`; `None` when empty.
    pub fn of(points: &[V3]) -> Option<Aabb> {
        let first = *points.first()?;
        let mut b = Aabb {
            min: first,
            max: first,
        };
        for p in points {
            for (k, x) in p.iter().enumerate() {
                b.min[k] = b.min[k].min(*x);
                b.max[k] = b.max[k].max(*x);
            }
        }
        Some(b)
    }
    /// Centre (m).
    pub fn center(&self) -> V3 {
        scale(add(self.min, self.max), 0.5)
    }
    /// Extent along x, y, z (m).
    pub fn size(&self) -> V3 {
        sub(self.max, self.min)
    }
    /// Whether the two boxes overlap after growing both by `eps` (m).
    pub fn overlaps(&self, o: &Aabb, eps: f64) -> bool {
        (0..3).all(|k| self.min[k] <= o.max[k] + eps && o.min[k] <= self.max[k] + eps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_round_trip_recovers_the_rotation() {
        let r = mat_mul(&rot_z(0.7), &frame_from_z([1.0, 0.2, 0.3]));
        let back = mat_from_quat(quat_from_mat(&r));
        for i in 0..3 {
            for j in 0..3 {
                assert!((r[i][j] - back[i][j]).abs() < 1e-12, "entry {i}{j}");
            }
        }
    }

    #[test]
    fn rotation_between_maps_a_onto_b() {
        for (a, b) in [
            ([0.3, -0.5, 0.8], [0.0, 0.0, -1.0]),
            ([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]),
            ([1.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ] {
            let r = rotation_between(a, b);
            let got = mat_vec(&r, normalize(a).unwrap());
            assert!(
                norm(sub(got, normalize(b).unwrap())) < 1e-12,
                "{a:?} -> {b:?}"
            );
        }
    }

    #[test]
    fn frame_from_z_puts_the_axis_in_the_third_column() {
        let r = frame_from_z([0.0, 1.0, 0.0]);
        assert!((r[1][2] - 1.0).abs() < 1e-12);
        assert!(dot([r[0][0], r[1][0], r[2][0]], [r[0][1], r[1][1], r[2][1]]).abs() < 1e-12);
    }
}
