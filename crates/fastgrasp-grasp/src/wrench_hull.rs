//! Ferrari–Canny ε in 6-D wrench space: the radius of the largest origin-centred ball inside the
//! convex hull of a set of wrenches, from an incremental (beneath–beyond) convex hull.
//!
//! Method: the wrenches are first "joggled" (Qhull's `QJ` idea): each coordinate moves by a
//! deterministic pseudo-random amount of relative size `JOGGLES[i]`, which puts the points in general
//! position so every facet is a 6-simplex (the 8 edges of one friction cone are otherwise coplanar).
//! A start simplex of 7 points is picked greedily (each new point farthest from the affine hull of
//! the previous ones; if none is farther than [`FLAT_TOL`]·scale the set does not span R⁶ and ε = 0).
//! Each further point removes the facets it sees and adds one facet per horizon ridge (a ridge of
//! the visible facets that is not shared by two visible facets). Facet hyperplanes come from the
//! generalised cross product of the 5 edge vectors (6 determinants of 5 × 5).
//! Then `ε = min_facets b_f` (the facets' distances from the origin with outward unit normals) when
//! every `b_f > 0`, else 0 (origin on or outside the hull: no force closure). The hull is checked
//! (every point inside every facet); a failed check retries with the next, larger joggle, as Qhull's
//! `QJ` does. The joggle changes ε by about the joggle size times the largest coordinate.

#[cfg(test)]
use nalgebra::Matrix5;
use nalgebra::SVector;

/// Relative joggle sizes tried in turn: the first whose hull passes the check (every input point
/// inside every facet within `1e-9`·scale) gives ε.
pub const JOGGLES: [f64; 3] = [1e-8, 1e-6, 1e-4];
/// Relative distance below which a point counts as lying in the affine hull (flat input).
pub const FLAT_TOL: f64 = 1e-7;

type V6 = SVector<f64, 6>;

#[derive(Clone, Copy, Debug)]
struct Facet {
    v: [u16; 6],
    n: V6,
    b: f64,
}

/// Reusable buffers of the hull (no allocation once warmed up to the same input size).
#[derive(Debug, Default)]
pub struct WrenchHull {
    pts: Vec<V6>,
    facets: Vec<Facet>,
    ridges: Vec<[u16; 5]>,
    horizon: Vec<[u16; 5]>,
    used: Vec<bool>,
    order: Vec<(f64, u16)>,
    last_joggle: f64,
}

/// Unit-free null vector of the 5 × 6 matrix with rows `a` (Gaussian elimination with complete
/// pivoting; the non-pivot column is the free variable). Zero when the rows are dependent.
fn null_vector(mut a: [V6; 5]) -> V6 {
    let mut col = [0usize, 1, 2, 3, 4, 5];
    for k in 0..5 {
        // Pivot: largest |a[r][col[c]]| over r ≥ k, c ≥ k.
        let (mut br, mut bc, mut bv) = (k, k, 0.0f64);
        for (r, row) in a.iter().enumerate().skip(k) {
            for (c, &cc) in col.iter().enumerate().skip(k) {
                let v = row[cc].abs();
                if v > bv {
                    (br, bc, bv) = (r, c, v);
                }
            }
        }
        if bv == 0.0 {
            return V6::zeros();
        }
        a.swap(k, br);
        col.swap(k, bc);
        let pk = a[k];
        let piv = pk[col[k]];
        for row in a.iter_mut().skip(k + 1) {
            let f = row[col[k]] / piv;
            if f != 0.0 {
                *row -= pk * f;
            }
        }
    }
    // Back substitution with x[col[5]] = 1.
    let mut x = V6::zeros();
    x[col[5]] = 1.0;
    for k in (0..5).rev() {
        let mut acc = 0.0;
        for &cc in &col[k + 1..] {
            acc += a[k][cc] * x[cc];
        }
        x[col[k]] = -acc / a[k][col[k]];
    }
    x
}

fn hyperplane(pts: &[V6], v: &[u16; 6], interior: &V6) -> Option<(V6, f64)> {
    let p0 = pts[v[0] as usize];
    let mut rows = [V6::zeros(); 5];
    for k in 0..5 {
        rows[k] = pts[v[k + 1] as usize] - p0;
    }
    let mut n = null_vector(rows);
    let len = n.norm();
    if !len.is_finite() || len <= 1e-300 {
        return None;
    }
    n /= len;
    let mut b = n.dot(&p0);
    if n.dot(interior) > b {
        n = -n;
        b = -b;
    }
    Some((n, b))
}

impl WrenchHull {
    /// ε of `w` (row-major, `w.len()/6` wrenches of 6 numbers); 0 without force closure or for
    /// fewer than 7 wrenches, non-finite input or a set that does not span R⁶.
    pub fn epsilon(&mut self, w: &[f64]) -> f64 {
        let m = w.len() / 6;
        if m < 7
            || !w.len().is_multiple_of(6)
            || m > u16::MAX as usize
            || w.iter().any(|x| !x.is_finite())
        {
            return 0.0;
        }
        let scale = w.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1e-300);
        let mut eps = 0.0;
        for joggle in JOGGLES {
            // `None`: the set does not span R⁶ (decided on the first, smallest joggle).
            let Some(e) = self.epsilon_joggled(w, m, scale, joggle) else {
                return 0.0;
            };
            eps = e;
            self.last_joggle = joggle;
            if self.check(scale) {
                break;
            }
        }
        eps
    }

    /// Every (joggled) point lies inside every facet, within `1e-9`·scale.
    fn check(&self, scale: f64) -> bool {
        let tol = 1e-9 * scale;
        !self.facets.is_empty()
            && self
                .facets
                .iter()
                .all(|f| self.pts.iter().all(|p| f.n.dot(p) <= f.b + tol))
    }

    fn epsilon_joggled(&mut self, w: &[f64], m: usize, scale: f64, joggle: f64) -> Option<f64> {
        self.facets.clear();
        // Joggle with a fixed LCG (deterministic, thread-independent).
        self.pts.clear();
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        for r in 0..m {
            let mut p = V6::zeros();
            for c in 0..6 {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0;
                p[c] = w[r * 6 + c] + u * joggle * scale;
            }
            self.pts.push(p);
        }
        let pts = &self.pts;
        // Greedy start simplex.
        self.used.clear();
        self.used.resize(m, false);
        let mut simplex = [0u16; 7];
        let mut basis = [V6::zeros(); 6]; // orthonormal basis of the simplex's span so far
        let mut nb = 0;
        let first = (0..m)
            .max_by(|&a, &b| pts[a].norm().total_cmp(&pts[b].norm()))
            .unwrap_or(0);
        simplex[0] = first as u16;
        self.used[first] = true;
        for slot in simplex.iter_mut().skip(1) {
            let mut best = (0usize, -1.0f64);
            for i in 0..m {
                if self.used[i] {
                    continue;
                }
                let mut d = pts[i] - pts[first];
                for e in &basis[..nb] {
                    d -= *e * e.dot(&d);
                }
                let dn = d.norm();
                if dn > best.1 {
                    best = (i, dn);
                }
            }
            if best.1 <= FLAT_TOL * scale {
                return None;
            }
            let mut d = pts[best.0] - pts[first];
            for e in &basis[..nb] {
                d -= *e * e.dot(&d);
            }
            basis[nb] = d / d.norm();
            nb += 1;
            *slot = best.0 as u16;
            self.used[best.0] = true;
        }
        let interior = simplex
            .iter()
            .fold(V6::zeros(), |a, &i| a + pts[i as usize])
            / 7.0;
        self.facets.clear();
        for drop in 0..7 {
            let mut v = [0u16; 6];
            let mut j = 0;
            for (k, &i) in simplex.iter().enumerate() {
                if k != drop {
                    v[j] = i;
                    j += 1;
                }
            }
            v.sort_unstable();
            let (n, b) = hyperplane(pts, &v, &interior)?;
            self.facets.push(Facet { v, n, b });
        }
        let tol = 1e-12 * scale;
        // Farthest points first (as Quickhull): fewer facets are built and torn down again.
        self.order.clear();
        for (p, q) in pts.iter().enumerate() {
            if !self.used[p] {
                self.order.push(((q - interior).norm_squared(), p as u16));
            }
        }
        self.order.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
        for oi in 0..self.order.len() {
            let p = self.order[oi].1 as usize;
            let q = pts[p];
            self.ridges.clear();
            let mut any = false;
            for f in &self.facets {
                if f.n.dot(&q) - f.b > tol {
                    any = true;
                    for drop in 0..6 {
                        let mut r = [0u16; 5];
                        let mut j = 0;
                        for (k, &i) in f.v.iter().enumerate() {
                            if k != drop {
                                r[j] = i;
                                j += 1;
                            }
                        }
                        self.ridges.push(r);
                    }
                }
            }
            if !any {
                continue;
            }
            self.facets.retain(|f| f.n.dot(&q) - f.b <= tol);
            self.ridges.sort_unstable();
            self.horizon.clear();
            let mut i = 0;
            while i < self.ridges.len() {
                let mut j = i + 1;
                while j < self.ridges.len() && self.ridges[j] == self.ridges[i] {
                    j += 1;
                }
                if j - i == 1 {
                    self.horizon.push(self.ridges[i]);
                }
                i = j;
            }
            for r in &self.horizon {
                let mut v = [0u16; 6];
                v[..5].copy_from_slice(r);
                v[5] = p as u16;
                v.sort_unstable();
                if let Some((n, b)) = hyperplane(pts, &v, &interior) {
                    self.facets.push(Facet { v, n, b });
                }
            }
        }
        let mut eps = f64::INFINITY;
        for f in &self.facets {
            if f.b <= 0.0 {
                return Some(0.0);
            }
            eps = eps.min(f.b);
        }
        Some(if eps.is_finite() { eps } else { 0.0 })
    }

    /// Joggle (relative) of the last hull (diagnostics).
    pub fn last_joggle(&self) -> f64 {
        self.last_joggle
    }

    /// Number of facets of the last hull (diagnostics).
    pub fn n_facets(&self) -> usize {
        self.facets.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn cross_polytope_has_epsilon_one_over_sqrt6() {
        let mut w = Vec::new();
        for i in 0..6 {
            for s in [1.0, -1.0] {
                let mut r = [0.0; 6];
                r[i] = s;
                w.extend_from_slice(&r);
            }
        }
        let mut h = WrenchHull::default();
        let e = h.epsilon(&w);
        assert!(
            (e - 1.0 / 6f64.sqrt()).abs() < 1e-7,
            "ε = {e}, expected 1/√6 = {}",
            1.0 / 6f64.sqrt()
        );
        assert_eq!(h.n_facets(), 64, "the 6-D cross-polytope has 2⁶ facets");
        // Shifted so the origin is outside: ε = 0.
        let shifted: Vec<f64> = w
            .iter()
            .enumerate()
            .map(|(i, x)| if i % 6 == 0 { x + 2.0 } else { *x })
            .collect();
        assert_eq!(h.epsilon(&shifted), 0.0);
    }

    #[test]
    fn flat_and_small_inputs_give_zero() {
        let mut h = WrenchHull::default();
        assert_eq!(h.epsilon(&[0.0; 36]), 0.0, "6 wrenches cannot span R⁶");
        let flat: Vec<f64> = (0..12)
            .flat_map(|i| [(i as f64).cos(), (i as f64).sin(), 0.3, 0.0, 0.0, 0.0])
            .collect();
        assert_eq!(h.epsilon(&flat), 0.0, "wrenches in a 3-D subspace");
        assert_eq!(h.epsilon(&[f64::NAN; 42]), 0.0);
    }

    /// Brute force: min over all 6-subsets whose hyperplane supports the set.
    fn brute(w: &[[f64; 6]]) -> f64 {
        let m = w.len();
        let pts: Vec<V6> = w.iter().map(|r| V6::from_row_slice(r)).collect();
        let interior = pts.iter().fold(V6::zeros(), |a, p| a + p) / m as f64;
        let mut eps = f64::INFINITY;
        let mut idx = [0usize; 6];
        fn rec(
            start: usize,
            depth: usize,
            m: usize,
            idx: &mut [usize; 6],
            f: &mut dyn FnMut(&[usize; 6]),
        ) {
            if depth == 6 {
                f(idx);
                return;
            }
            for i in start..m {
                idx[depth] = i;
                rec(i + 1, depth + 1, m, idx, f);
            }
        }
        rec(0, 0, m, &mut idx, &mut |s| {
            let v = s.map(|i| i as u16);
            if let Some((n, b)) = hyperplane(&pts, &v, &interior)
                && raw_normal_len(&pts, &v) > 1e-10
                && pts.iter().all(|p| n.dot(p) <= b + 1e-9)
            {
                eps = eps.min(b);
            }
        });
        if eps > 0.0 && eps.is_finite() {
            eps
        } else {
            0.0
        }
    }

    /// Length of the unnormalised facet normal (volume-like; ~0 for degenerate 6-subsets).
    fn raw_normal_len(pts: &[V6], v: &[u16; 6]) -> f64 {
        let p0 = pts[v[0] as usize];
        let rows: Vec<V6> = (1..6).map(|k| pts[v[k] as usize] - p0).collect();
        (0..6)
            .map(|i| {
                Matrix5::from_fn(|r, c| rows[r][if c < i { c } else { c + 1 }])
                    .determinant()
                    .powi(2)
            })
            .sum::<f64>()
            .sqrt()
    }

    #[test]
    fn friction_cone_wrenches_with_coplanar_edges_match_brute_force() {
        // Four contacts on a 5 cm sphere at tetrahedron vertices, 4-edge cones (16 wrenches, each
        // cone's 4 edges coplanar): the joggled hull must agree with exact facet enumeration.
        let s = 1.0 / 3f64.sqrt();
        let dirs = [[s, s, s], [s, -s, -s], [-s, s, -s], [-s, -s, s]];
        let mut w = Vec::new();
        for d in dirs {
            let n = nalgebra::Vector3::from(d);
            crate::force_closure::friction_cone_wrenches(
                &(n * 0.05),
                &n,
                0.5,
                4,
                &nalgebra::Vector3::zeros(),
                0.05,
                &mut w,
            );
        }
        let rows: Vec<[f64; 6]> = w.chunks(6).map(|c| std::array::from_fn(|i| c[i])).collect();
        let e = WrenchHull::default().epsilon(&w);
        let b = brute(&rows);
        assert!(b > 0.05, "brute-force ε {b}");
        assert!((e - b).abs() < 1e-5, "hull ε {e} vs brute force {b}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn matches_brute_force_facet_enumeration(rows in prop::collection::vec([-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0], 8..12)) {
            let flat: Vec<f64> = rows.iter().flatten().copied().collect();
            let e = WrenchHull::default().epsilon(&flat);
            let b = brute(&rows);
            prop_assert!((e - b).abs() < 1e-6, "hull ε {} vs brute force {}", e, b);
        }
    }
}
