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
        let mut lo = [f64::INFINITY; 4];
        let mut hi = [f64::NEG_INFINITY; 4];
        let (xs, ys, zs) = (&self.x[..n], &self.y[..n], &self.z[..n]);
        for i in 0..n {
            let (x, y, z) = (xs[i], ys[i], zs[i]);
            for j in 0..4 {
                let v = d[j].x * x + d[j].y * y + d[j].z * z;
                lo[j] = if v < lo[j] { v } else { lo[j] };
                hi[j] = if v > hi[j] { v } else { hi[j] };
            }
        }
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
