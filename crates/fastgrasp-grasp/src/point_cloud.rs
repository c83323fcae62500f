//! Object point cloud in structure-of-arrays layout (x, y, z columns), reused between calls.
//!
//! The envelopment scores only need, per candidate, the extent of the cloud projected onto four
//! directions; SoA keeps that loop streaming and lets one buffer serve every call.

use nalgebra::Vector3;

/// Why a point cloud is not usable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CloudError {
    /// Zero points.
    #[error("the object point cloud is empty; pass at least one point (N×3, m)")]
    Empty,
    /// A coordinate is NaN or infinite.
    #[error(
        "object point {index} has a non-finite coordinate ({value}); remove or fix it (N×3 finite, m)"
    )]
    NotFinite {
        /// Row of the offending point.
        index: usize,
        /// The offending value.
        value: f64,
    },
}

/// A point cloud (m) in SoA layout. `x[i], y[i], z[i]` is point `i`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointCloud {
    /// x coordinates (N, m).
    pub x: Vec<f64>,
    /// y coordinates (N, m).
    pub y: Vec<f64>,
    /// z coordinates (N, m).
    pub z: Vec<f64>,
}

impl PointCloud {
    /// A cloud from rows `[x, y, z]` (m). Does not validate; see [`Self::validate`].
    pub fn from_rows(points: &[[f64; 3]]) -> Self {
        let mut c = Self::default();
        c.set_rows(points);
        c
    }

    /// Replace the contents with `points`, reusing the buffers (no allocation once large enough).
    pub fn set_rows(&mut self, points: &[[f64; 3]]) {
        self.x.clear();
        self.y.clear();
        self.z.clear();
        for p in points {
            self.x.push(p[0]);
            self.y.push(p[1]);
            self.z.push(p[2]);
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when the cloud holds no point.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Point `i`.
    pub fn point(&self, i: usize) -> Vector3<f64> {
        Vector3::new(self.x[i], self.y[i], self.z[i])
    }

    /// Error unless the cloud is non-empty and every coordinate is finite.
    pub fn validate(&self) -> Result<(), CloudError> {
        if self.is_empty() {
            return Err(CloudError::Empty);
        }
        for i in 0..self.len() {
            for v in [self.x[i], self.y[i], self.z[i]] {
                if !v.is_finite() {
                    return Err(CloudError::NotFinite { index: i, value: v });
                }
            }
        }
        Ok(())
    }

    /// Mean of the points (zero for an empty cloud).
    pub fn centroid(&self) -> Vector3<f64> {
        if self.is_empty() {
            return Vector3::zeros();
        }
        let n = self.len() as f64;
        Vector3::new(
            self.x.iter().sum::<f64>() / n,
            self.y.iter().sum::<f64>() / n,
            self.z.iter().sum::<f64>() / n,
        )
    }

    /// `(min, max)` of `d·p` over the points; `None` for an empty cloud.
    pub fn extent_along(&self, d: &Vector3<f64>) -> Option<(f64, f64)> {
        let e = self.extents_along(&[*d; 4])?;
        Some(e[0])
    }

    /// `(min, max)` of `d_j·p` over the points for four directions at once (one pass); `None` when empty.
    pub fn extents_along(&self, d: &[Vector3<f64>; 4]) -> Option<[(f64, f64); 4]> {
        let n = self.len();
        if n == 0 {
            return None;
        }
        // Four independent lanes of points per direction so the compiler can keep them in SIMD
        // registers; `if v < m { v } else { m }` maps onto min/max instructions.
        const L: usize = 4;
        let mut lo = [[f64::INFINITY; L]; 4];
        let mut hi = [[f64::NEG_INFINITY; L]; 4];
        let (xs, ys, zs) = (&self.x[..n], &self.y[..n], &self.z[..n]);
        let blocks = n / L;
        for c in 0..blocks {
            let b = c * L;
            let (x, y, z) = (&xs[b..b + L], &ys[b..b + L], &zs[b..b + L]);
            for (j, dj) in d.iter().enumerate() {
                let (dx, dy, dz) = (dj.x, dj.y, dj.z);
                for l in 0..L {
                    let v = dx * x[l] + dy * y[l] + dz * z[l];
                    lo[j][l] = if v < lo[j][l] { v } else { lo[j][l] };
                    hi[j][l] = if v > hi[j][l] { v } else { hi[j][l] };
                }
            }
        }
        for i in blocks * L..n {
            for (j, dj) in d.iter().enumerate() {
                let v = dj.x * xs[i] + dj.y * ys[i] + dj.z * zs[i];
                lo[j][0] = lo[j][0].min(v);
                hi[j][0] = hi[j][0].max(v);
            }
        }
        let lo = lo.map(|l| l.iter().copied().fold(f64::INFINITY, f64::min));
        let hi = hi.map(|h| h.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        Some([
            (lo[0], hi[0]),
            (lo[1], hi[1]),
            (lo[2], hi[2]),
            (lo[3], hi[3]),
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extents_of_a_unit_box_along_axes_and_diagonal() {
        let c = PointCloud::from_rows(&[[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [0.5, -1.0, 1.0]]);
        let e = c
            .extents_along(&[
                Vector3::x(),
                Vector3::y(),
                Vector3::z(),
                Vector3::new(1.0, 1.0, 1.0),
            ])
            .unwrap();
        assert_eq!(e, [(0.0, 1.0), (-1.0, 2.0), (0.0, 3.0), (0.0, 6.0)]);
        assert!(PointCloud::default().extent_along(&Vector3::x()).is_none());
    }

    #[test]
    fn validate_rejects_empty_and_nan_clouds() {
        assert_eq!(PointCloud::default().validate(), Err(CloudError::Empty));
        let c = PointCloud::from_rows(&[[0.0, 0.0, 0.0], [0.0, f64::NAN, 0.0]]);
        assert!(matches!(
            c.validate(),
            Err(CloudError::NotFinite { index: 1, .. })
        ));
    }
}
