//! FS baseline (Table I "TS+FS", after Ciocarlie & Allen's GraspIt! practice): the Ferrari–Canny
//! ε quality of the four fingertip contacts, from the point cloud alone.
//!
//! Method, per candidate:
//! 1. **Contacts** — the cloud point nearest to each fingertip (4 contacts; two tips may share one).
//! 2. **Normals** — PCA of the `normal_neighbours` nearest cloud points (the eigenvector of the
//!    smallest covariance eigenvalue), oriented outward: away from the cloud centroid (fallback when
//!    the point sits at the centroid: towards the fingertip). The contact force points inward
//!    (−normal). Normals are cached per cloud point, so repeated contacts cost nothing.
//! 3. **Friction cones** — Coulomb cone with coefficient `friction_mu`, linearised into
//!    `cone_edges` unit-length edge forces `f_j ∝ −n + μ(cos θ_j t₁ + sin θ_j t₂)`.
//! 4. **Wrenches** — `w = [f; (c − o) × f / r]`, with `o` the cloud centroid and `r` the largest
//!    point-to-centroid distance (torque made scale-free, as in GraspIt!/Dex-Net).
//! 5. **ε** — the radius of the largest origin-centred ball inside the convex hull of all primitive
//!    wrenches (Ferrari–Canny's L1 metric: the contact forces sum to at most 1), from the 6-D convex hull of
//!    [`crate::wrench_hull`]; 0 when the origin is outside or on the hull, or the wrenches do not
//!    span R⁶ — i.e. no force closure.
//!
//! Approximations: the cone linearisation under-estimates the true cone (by `cos(π/edges)`);
//! normals come from a possibly partial, noisy cloud; contacts are nearest points, not a closing
//! simulation of the fingers; the hull joggles its input by 1e-9 (relative), see
//! [`crate::wrench_hull`].

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::point_cloud::PointCloud;
use crate::wrench_hull::WrenchHull;

/// Parameters of the FS (force-closure) quality.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceClosureParams {
    /// Coulomb friction coefficient μ (dimensionless). Default 0.5.
    pub friction_mu: f64,
    /// Edges of the linearised friction cone (≥ 3). Default 8.
    pub cone_edges: usize,
    /// Neighbours (including the point) for the PCA normal (≥ 3). Default 16.
    pub normal_neighbours: usize,
}

impl Default for ForceClosureParams {
    fn default() -> Self {
        Self {
            friction_mu: 0.5,
            cone_edges: 8,
            normal_neighbours: 16,
        }
    }
}

/// FS score of one candidate.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct FsScore {
    /// Ferrari–Canny ε (dimensionless, ≥ 0; 0 = no force closure).
    pub epsilon: f64,
    /// Cloud indices of the contacts (index, middle, ring, thumb).
    pub contacts: [usize; 4],
}

/// Index of the cloud point nearest to `q`; `None` for an empty cloud.
pub fn nearest_point(cloud: &PointCloud, q: &Vector3<f64>) -> Option<usize> {
    let mut best = None;
    let mut bd = f64::INFINITY;
    for i in 0..cloud.len() {
        let (dx, dy, dz) = (cloud.x[i] - q.x, cloud.y[i] - q.y, cloud.z[i] - q.z);
        let d = dx * dx + dy * dy + dz * dz;
        if d < bd {
            bd = d;
            best = Some(i);
        }
    }
    best
}

/// Outward unit normal at cloud point `i` by PCA of its `k` nearest neighbours (see module docs);
/// `scratch` is a reusable buffer. `hint` (e.g. the fingertip) orients it when the centroid cannot.
pub fn estimate_normal(
    cloud: &PointCloud,
    i: usize,
    k: usize,
    centroid: &Vector3<f64>,
    hint: &Vector3<f64>,
    scratch: &mut Vec<(f64, usize)>,
) -> Vector3<f64> {
    let p = cloud.point(i);
    scratch.clear();
    for j in 0..cloud.len() {
        scratch.push(((cloud.point(j) - p).norm_squared(), j));
    }
    let k = k.clamp(1, scratch.len());
    if k < scratch.len() {
        scratch.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0));
    }
    let neigh = &scratch[..k];
    let mean = neigh
        .iter()
        .fold(Vector3::zeros(), |a, &(_, j)| a + cloud.point(j))
        / k as f64;
    let mut cov = Matrix3::zeros();
    for &(_, j) in neigh {
        let d = cloud.point(j) - mean;
        cov += d * d.transpose();
    }
    let outward = p - centroid;
    let toward_tip = hint - p;
    let fallback = if outward.norm() > 1e-9 {
        outward
    } else {
        toward_tip
    };
    let mut n = if k >= 3 && cov.norm() > 1e-18 {
        let e = SymmetricEigen::new(cov);
        e.eigenvectors.column(e.eigenvalues.imin()).into_owned()
    } else {
        fallback
    };
    if n.norm() < 1e-12 {
        return Vector3::z();
    }
    n.normalize_mut();
    let orient = if outward.norm() > 1e-9 && n.dot(&outward).abs() > 1e-9 {
        outward
    } else {
        fallback
    };
    if n.dot(&orient) < 0.0 {
        n = -n;
    }
    n
}

/// Append the `edges` primitive wrenches (6 numbers each) of a contact at `c` with outward normal
/// `n` to `out`, about centre `o` with torque scale `1/r`.
pub fn friction_cone_wrenches(
    c: &Vector3<f64>,
    n: &Vector3<f64>,
    mu: f64,
    edges: usize,
    o: &Vector3<f64>,
    r: f64,
    out: &mut Vec<f64>,
) {
    let inward = -n;
    let helper = if inward.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t1 = inward.cross(&helper).normalize();
    let t2 = inward.cross(&t1);
    let arm = (c - o) / r;
    for j in 0..edges {
        let th = std::f64::consts::TAU * j as f64 / edges as f64;
        let f = (inward + mu * (th.cos() * t1 + th.sin() * t2)).normalize();
        let tau = arm.cross(&f);
        out.extend_from_slice(&[f.x, f.y, f.z, tau.x, tau.y, tau.z]);
    }
}

/// FS scorer with buffers reused across candidates of one cloud.
#[derive(Debug, Default)]
pub struct ForceClosure {
    /// Parameters.
    pub params: ForceClosureParams,
    centroid: Vector3<f64>,
    radius: f64,
    normals: Vec<Option<Vector3<f64>>>,
    scratch: Vec<(f64, usize)>,
    wrenches: Vec<f64>,
    hull: WrenchHull,
}

impl ForceClosure {
    /// A scorer with these parameters.
    pub fn new(params: ForceClosureParams) -> Self {
        Self {
            params,
            ..Default::default()
        }
    }

    /// Prepare for a new cloud: centroid, torque radius, empty normal cache.
    pub fn prepare(&mut self, cloud: &PointCloud) {
        self.centroid = cloud.centroid();
        self.radius = (0..cloud.len())
            .map(|i| (cloud.point(i) - self.centroid).norm())
            .fold(0.0, f64::max);
        if self.radius < 1e-9 {
            self.radius = 1.0;
        }
        self.normals.clear();
        self.normals.resize(cloud.len(), None);
    }

    /// ε of a candidate with fingertips `tips` (index, middle, ring, thumb). Call
    /// [`Self::prepare`] with the same cloud first. Empty cloud → ε = 0.
    pub fn score(&mut self, cloud: &PointCloud, tips: &[Vector3<f64>; 4]) -> FsScore {
        if cloud.is_empty() || self.normals.len() != cloud.len() {
            return FsScore::default();
        }
        let p = self.params;
        let mut out = FsScore::default();
        self.wrenches.clear();
        for (t, tip) in tips.iter().enumerate() {
            let Some(i) = nearest_point(cloud, tip) else {
                return FsScore::default();
            };
            out.contacts[t] = i;
            let n = match self.normals[i] {
                Some(n) => n,
                None => {
                    let n = estimate_normal(
                        cloud,
                        i,
                        p.normal_neighbours.max(3),
                        &self.centroid,
                        tip,
                        &mut self.scratch,
                    );
                    self.normals[i] = Some(n);
                    n
                }
            };
            friction_cone_wrenches(
                &cloud.point(i),
                &n,
                p.friction_mu,
                p.cone_edges.max(3),
                &self.centroid,
                self.radius,
                &mut self.wrenches,
            );
        }
        out.epsilon = self.hull.epsilon(&self.wrenches);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sphere of radius 5 cm sampled on a Fibonacci lattice (m).
    fn sphere(n: usize) -> PointCloud {
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let rows: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let y = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - y * y).sqrt();
                let th = golden * i as f64;
                [0.05 * r * th.cos(), 0.05 * y, 0.05 * r * th.sin()]
            })
            .collect();
        PointCloud::from_rows(&rows)
    }

    #[test]
    fn pca_normals_on_a_sphere_point_radially_outward() {
        let c = sphere(400);
        let centroid = c.centroid();
        let mut buf = Vec::new();
        for i in [0, 57, 200, 399] {
            let n = estimate_normal(&c, i, 16, &centroid, &Vector3::zeros(), &mut buf);
            let radial = (c.point(i) - centroid).normalize();
            assert!(
                n.dot(&radial) > 0.99,
                "normal at {i} deviates from radial: cos = {}",
                n.dot(&radial)
            );
        }
    }

    #[test]
    fn opposing_tetrahedral_contacts_give_force_closure_and_one_sided_do_not() {
        let c = sphere(600);
        let mut fc = ForceClosure::new(ForceClosureParams::default());
        fc.prepare(&c);
        // Four tips at the vertices of a regular tetrahedron just outside the sphere.
        let s = 0.06 / 3f64.sqrt();
        let tetra = [
            Vector3::new(s, s, s),
            Vector3::new(s, -s, -s),
            Vector3::new(-s, s, -s),
            Vector3::new(-s, -s, s),
        ];
        let good = fc.score(&c, &tetra);
        assert!(
            good.epsilon > 0.05,
            "tetrahedral grasp ε = {} (expected clearly positive)",
            good.epsilon
        );
        // All four tips on one side (+x cap): the wrenches cannot resist a −x push → ε = 0.
        let cap = [
            Vector3::new(0.06, 0.01, 0.0),
            Vector3::new(0.06, -0.01, 0.0),
            Vector3::new(0.06, 0.0, 0.01),
            Vector3::new(0.06, 0.0, -0.01),
        ];
        assert_eq!(
            fc.score(&c, &cap).epsilon,
            0.0,
            "one-sided grasp has no force closure"
        );
        // More friction can only enlarge the hull: ε(μ=1) ≥ ε(μ=0.5).
        let mut hi = ForceClosure::new(ForceClosureParams {
            friction_mu: 1.0,
            ..Default::default()
        });
        hi.prepare(&c);
        assert!(hi.score(&c, &tetra).epsilon >= good.epsilon - 1e-9);
    }

    #[test]
    fn empty_cloud_gives_zero() {
        let mut fc = ForceClosure::default();
        fc.prepare(&PointCloud::default());
        assert_eq!(
            fc.score(&PointCloud::default(), &[Vector3::zeros(); 4])
                .epsilon,
            0.0
        );
    }
}
