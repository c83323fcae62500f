//! The object's surface for the energy: area-weighted samples with outward face normals in the
//! object frame and a bucket grid for nearest-sample queries, giving a signed distance
//! `d(x) = sign((x − s)·n_s)·‖x − s‖` to the nearest sample `s` (negative inside). This is the
//! point-cloud signed distance DexGraspNet uses for its contact and penetration terms.

use fastgrasp_core::ObjectModel;
use nalgebra::Vector3;
use rand::{Rng, RngExt};

use crate::error::SynthError;

/// Nearest-sample answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceHit {
    /// Signed distance (m, < 0 inside).
    pub dist: f64,
    /// Index of the nearest sample.
    pub index: usize,
}

/// Surface samples + normals + a uniform bucket grid (object frame, m).
#[derive(Debug, Clone)]
pub struct ObjectSurface {
    /// Sample points (m).
    pub points: Vec<Vector3<f64>>,
    /// Outward unit normals of the samples' faces.
    pub normals: Vec<Vector3<f64>>,
    /// Half the largest object extent (m): the torque scale of the force-closure term.
    pub radius: f64,
    /// Total surface area (m²; 0 when built from bare samples).
    pub area: f64,
    /// Bounding box of the samples (m).
    pub aabb: [Vector3<f64>; 2],
    lo: Vector3<f64>,
    cell: f64,
    dims: [usize; 3],
    /// Bucket start offsets (len = cells + 1) into `order`.
    starts: Vec<u32>,
    order: Vec<u32>,
}

/// Check an object's mesh before anything uses it: non-empty, finite, indices in range,
/// non-zero area.
pub fn check_mesh(object: &ObjectModel) -> Result<(), SynthError> {
    let bad = |msg: String| Err(SynthError::object(&object.id, msg));
    if object.vertices.is_empty() || object.faces.is_empty() {
        return bad("the surface mesh is empty (no vertices or faces); give the object a triangle mesh (ObjectModel::vertices/faces)".into());
    }
    if let Some((i, v)) = object
        .vertices
        .iter()
        .enumerate()
        .find(|(_, v)| v.iter().any(|c| !c.is_finite()))
    {
        return bad(format!(
            "vertex {i} is not finite ({v:?}); fix the mesh (NaN/inf coordinates)"
        ));
    }
    let n = object.vertices.len() as u32;
    if let Some((i, f)) = object
        .faces
        .iter()
        .enumerate()
        .find(|(_, f)| f.iter().any(|&k| k >= n))
    {
        return bad(format!(
            "face {i} {f:?} indexes past the {n} vertices; fix the mesh"
        ));
    }
    if object.dims_m.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
        return bad(format!(
            "dims_m {:?} must be finite and > 0 (m)",
            object.dims_m
        ));
    }
    Ok(())
}

impl ObjectSurface {
    /// `samples` area-weighted samples of `object`'s mesh; normals oriented outward by the
    /// sign of the mesh's volume.
    pub fn new<R: Rng>(
        object: &ObjectModel,
        samples: usize,
        cell: f64,
        rng: &mut R,
    ) -> Result<Self, SynthError> {
        check_mesh(object)?;
        let v: Vec<Vector3<f64>> = object.vertices.iter().map(|p| Vector3::from(*p)).collect();
        let mut areas = Vec::with_capacity(object.faces.len());
        let mut volume = 0.0;
        for f in &object.faces {
            let (a, b, c) = (v[f[0] as usize], v[f[1] as usize], v[f[2] as usize]);
            areas.push((b - a).cross(&(c - a)).norm() / 2.0);
            volume += a.dot(&b.cross(&c)) / 6.0;
        }
        let total: f64 = areas.iter().sum();
        if !(total.is_finite() && total > 0.0) {
            return Err(SynthError::object(
                &object.id,
                "the surface mesh has zero area; fix the mesh",
            ));
        }
        let flip = if volume < 0.0 { -1.0 } else { 1.0 };
        let mut cdf = Vec::with_capacity(areas.len());
        let mut acc = 0.0;
        for a in &areas {
            acc += a / total;
            cdf.push(acc);
        }
        let mut points = Vec::with_capacity(samples);
        let mut normals = Vec::with_capacity(samples);
        for _ in 0..samples {
            let u: f64 = rng.random();
            let fi = cdf.partition_point(|c| *c < u).min(areas.len() - 1);
            let f = object.faces[fi];
            let (a, b, c) = (v[f[0] as usize], v[f[1] as usize], v[f[2] as usize]);
            let (mut r1, mut r2): (f64, f64) = (rng.random(), rng.random());
            if r1 + r2 > 1.0 {
                r1 = 1.0 - r1;
                r2 = 1.0 - r2;
            }
            points.push(a + (b - a) * r1 + (c - a) * r2);
            let n = (b - a).cross(&(c - a));
            let nn = n.norm();
            normals.push(if nn > 0.0 {
                n * (flip / nn)
            } else {
                Vector3::z()
            });
        }
        let radius = object.dims_m.iter().cloned().fold(0.0, f64::max) / 2.0;
        let mut s = Self::from_samples(points, normals, radius, cell);
        s.area = total;
        Ok(s)
    }

    /// Build the grid over given samples (m) and normals.
    pub fn from_samples(
        points: Vec<Vector3<f64>>,
        normals: Vec<Vector3<f64>>,
        radius: f64,
        cell: f64,
    ) -> Self {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for p in &points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let aabb = [lo, hi];
        lo -= Vector3::repeat(cell);
        hi += Vector3::repeat(cell);
        let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / cell).ceil() as usize).clamp(1, 256));
        let ncell = dims[0] * dims[1] * dims[2];
        let mut s = ObjectSurface {
            points,
            normals,
            radius,
            area: 0.0,
            aabb,
            lo,
            cell,
            dims,
            starts: vec![0; ncell + 1],
            order: Vec::new(),
        };
        let keys: Vec<usize> = s.points.iter().map(|p| s.key(&s.cell_of(p))).collect();
        for &k in &keys {
            s.starts[k + 1] += 1;
        }
        for i in 0..ncell {
            s.starts[i + 1] += s.starts[i];
        }
        let mut fill = s.starts.clone();
        s.order = vec![0; keys.len()];
        for (i, &k) in keys.iter().enumerate() {
            s.order[fill[k] as usize] = i as u32;
            fill[k] += 1;
        }
        s
    }

    fn cell_of(&self, p: &Vector3<f64>) -> [usize; 3] {
        [0, 1, 2].map(|k| {
            let c = ((p[k] - self.lo[k]) / self.cell).floor();
            if c.is_finite() {
                (c.max(0.0) as usize).min(self.dims[k] - 1)
            } else {
                0
            }
        })
    }

    fn key(&self, c: &[usize; 3]) -> usize {
        (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]
    }

    /// Surface area per sample (cm²): the weight of one sample in area-summed terms.
    pub fn sample_area_cm2(&self) -> f64 {
        self.area / self.points.len().max(1) as f64 * 1e4
    }

    /// Whether `x` lies inside the samples' bounding box grown by `pad` (m).
    pub fn in_aabb(&self, x: &Vector3<f64>, pad: f64) -> bool {
        (0..3).all(|k| x[k] >= self.aabb[0][k] - pad && x[k] <= self.aabb[1][k] + pad)
    }

    /// Call `f(index)` for every sample in the buckets overlapping the axis-aligned box of half
    /// extents `half` (m) around `c`, in one fixed global order (cells lexicographically, then
    /// insertion order), so that sums over any subset visit it in the same order.
    pub fn for_each_in_box(&self, c: &Vector3<f64>, half: &Vector3<f64>, mut f: impl FnMut(u32)) {
        let lo = self.cell_of(&(c - half));
        let hi = self.cell_of(&(c + half));
        for i in lo[0]..=hi[0] {
            for j in lo[1]..=hi[1] {
                let row = self.key(&[i, j, 0]);
                let (a, b) = (
                    self.starts[row + lo[2]] as usize,
                    self.starts[row + hi[2] + 1] as usize,
                );
                // Cells (i, j, lo2..=hi2) are contiguous in `order`.
                for &pi in &self.order[a..b] {
                    f(pi);
                }
            }
        }
    }

    /// Nearest sample to `x` (exact, by expanding rings of buckets).
    pub fn nearest(&self, x: &Vector3<f64>) -> SurfaceHit {
        self.nearest_with_gap(x, 0.0).0
    }

    /// [`Self::nearest`] and a lower bound on how much farther than the nearest sample every
    /// other sample is (m), searched up to `gap_cap` (the bound is ≥ `min(gap, gap_cap)`; 0 with
    /// `gap_cap` = 0). A point moved by δ with 2δ < gap has the same nearest sample.
    pub fn nearest_with_gap(&self, x: &Vector3<f64>, gap_cap: f64) -> (SurfaceHit, f64) {
        let c = self.cell_of(x);
        // Distance from x to the clamped cell box (x may lie outside the grid).
        let mut outside = 0.0f64;
        for k in 0..3 {
            let lo = self.lo[k] + c[k] as f64 * self.cell;
            let hi = lo + self.cell;
            let d = (lo - x[k]).max(x[k] - hi).max(0.0);
            outside += d * d;
        }
        let outside = outside.sqrt();
        // Best and second-best squared distances.
        let mut best = (f64::INFINITY, 0usize);
        let mut second = f64::INFINITY;
        let maxr = self.dims.iter().copied().max().unwrap_or(1);
        let mut reach = f64::INFINITY;
        for r in 0..=maxr {
            // every point in ring r is at least (r − 1)·cell + outside away
            let ring_min = outside + (r as f64 - 1.0).max(0.0) * self.cell;
            let b = best.0.sqrt();
            if b < ring_min
                && (gap_cap <= 0.0 || b + gap_cap < ring_min || second.sqrt() < ring_min)
            {
                reach = ring_min;
                break;
            }
            let r = r as isize;
            for i in -r..=r {
                for j in -r..=r {
                    for k in -r..=r {
                        if i.abs().max(j.abs()).max(k.abs()) != r {
                            continue;
                        }
                        let cc = [c[0] as isize + i, c[1] as isize + j, c[2] as isize + k];
                        if (0..3).any(|a| cc[a] < 0 || cc[a] >= self.dims[a] as isize) {
                            continue;
                        }
                        let key = self.key(&[cc[0] as usize, cc[1] as usize, cc[2] as usize]);
                        for &pi in
                            &self.order[self.starts[key] as usize..self.starts[key + 1] as usize]
                        {
                            let d2 = (self.points[pi as usize] - x).norm_squared();
                            if d2 < best.0 {
                                second = best.0;
                                best = (d2, pi as usize);
                            } else if d2 < second {
                                second = d2;
                            }
                        }
                    }
                }
            }
        }
        let gap = if gap_cap > 0.0 {
            second.sqrt().min(reach) - best.0.sqrt()
        } else {
            0.0
        };
        (self.hit_at(x, best.1), gap.max(0.0))
    }

    /// The signed distance of `x` to sample `index` ([`Self::nearest`]'s result when `index`
    /// is the nearest sample; sign from the sample's outward normal).
    pub fn hit_at(&self, x: &Vector3<f64>, index: usize) -> SurfaceHit {
        let d2 = (self.points[index] - x).norm_squared();
        let s = (x - self.points[index]).dot(&self.normals[index]);
        let d = d2.sqrt();
        SurfaceHit {
            dist: if s < 0.0 { -d } else { d },
            index,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fastgrasp_core::{SeedStream, seeded_rng};

    #[test]
    fn cube_signed_distance_is_negative_inside_and_metric_outside() {
        let cube = fastgrasp_sim::primitives::box_object("c", [0.06; 3], 0.1);
        let mut rng = seeded_rng(0, SeedStream::Misc, 0);
        let s = ObjectSurface::new(&cube, 4096, 0.01, &mut rng).unwrap();
        let out = s.nearest(&Vector3::new(0.05, 0.0, 0.0));
        assert!(
            (out.dist - 0.02).abs() < 0.003,
            "2 cm outside the face: {} m",
            out.dist
        );
        let inside = s.nearest(&Vector3::new(0.02, 0.0, 0.0));
        assert!(
            inside.dist < -0.007,
            "1 cm inside the face: {} m",
            inside.dist
        );
        let far = s.nearest(&Vector3::new(0.5, 0.0, 0.0));
        assert!((far.dist - 0.47).abs() < 0.003, "far: {}", far.dist);
    }
}
