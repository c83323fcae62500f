//! Surface-patch decomposition for thin-walled shells (bowls, plates, cups): the surface's
//! triangles clustered into spatially compact, nearly flat patches (k-means on centroid and
//! sign-free normal axis, then a few rounds against best-fit planes), each patch collided as
//! the convex hull of its vertices, neighbouring patches merged by least added volume down to
//! the part budget.
//!
//! A wall thinner than the patches puts its outer and inner surface into the same patch, so a
//! patch's hull is a slab of about the wall's thickness (plus the sagitta of its curvature):
//! the cavity stays open, where VHACD's voxels (coarser than a 1–2 mm wall) bridge it. Every
//! triangle lies in the hull of its patch, so the parts cover the whole surface by construction.
//! The k-means seeds come from farthest-point sampling started at a fixed triangle: no
//! randomness, the same mesh always gives the same parts.

use std::collections::{BTreeSet, HashMap};

use crate::geometry::{Aabb, V3, add, cross, dot, scale, sub};
use crate::hull::convex_hull;
use crate::mesh::Mesh;

/// Settings of the surface-patch decomposition and of the rule that chooses it over VHACD.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShellConfig {
    /// Try the patch decomposition only when the mesh's solidity (mesh volume / hull volume,
    /// dimensionless) is below this: thin shells are far from convex (ycb-dev bowl 0.05,
    /// plate 0.06, cups 0.15–0.19). 0 turns it off (VHACD only, the behaviour before it).
    pub max_solidity: f64,
    /// Patches clustered from the triangles (k-means on triangle centroids) before merging
    /// down to `max_hulls` (count); more is finer and slower.
    pub seeds: usize,
    /// Lloyd iterations of the k-means clustering (count).
    pub iterations: usize,
    /// Weight of a triangle's normal axis against its position in the clustering
    /// (dimensionless, in units of the patch size): 0 clusters by position only.
    pub normal_weight: f64,
    /// Rounds of plane-proxy refinement of the clusters (count; 0: none).
    pub plane_rounds: usize,
    /// Weight of a triangle's squared distance to its cluster's centre against its squared
    /// distance to the cluster's plane in that refinement (dimensionless).
    pub compactness: f64,
    /// The patch parts are used only when they leave at most this fraction of the mesh's
    /// volume outside every part (dimensionless): a solid's surface patches leave its core
    /// empty, so solids keep VHACD.
    pub max_uncovered_fraction: f64,
    /// When the patch parts' collision volume is at most this many times the mesh volume
    /// (dimensionless), VHACD is not run at all (it would not be kept: on thin walls it fills
    /// 2–6×); above it both run and the smaller union volume is kept.
    pub accept_ratio: f64,
    /// Vertical lines along the longer horizontal extent for the volume measurements (count),
    /// the same 128 as the importer's `collision_ratio`.
    pub cells: usize,
}

impl Default for ShellConfig {
    /// Solidity below 0.5; 16 seeds, 8 k-means iterations, normal weight 0.5, 5 plane rounds
    /// at compactness 0.1 (the best of a sweep on the ycb-dev bowl, plate and cups, 0.06 s per
    /// 16k-triangle scan); at most 2 % of the volume uncovered; VHACD skipped at or below 1.5×
    /// the mesh volume; 128 lines.
    fn default() -> Self {
        ShellConfig {
            max_solidity: 0.5,
            seeds: 16,
            iterations: 8,
            normal_weight: 0.5,
            plane_rounds: 5,
            compactness: 0.1,
            max_uncovered_fraction: 0.02,
            accept_ratio: 1.5,
            cells: 128,
        }
    }
}

/// One patch during merging: hull points (m), hull volume (m³, 0 when flat) and neighbours.
struct Patch {
    points: Vec<V3>,
    hull: Option<Mesh>,
    volume: f64,
    neighbours: BTreeSet<usize>,
}

fn patch_of(points: Vec<V3>) -> Patch {
    match convex_hull(&points) {
        Ok(h) => Patch {
            points: h.vertices.clone(),
            volume: h.signed_volume(),
            hull: Some(h),
            neighbours: BTreeSet::new(),
        },
        Err(_) => Patch {
            points,
            hull: None,
            volume: 0.0,
            neighbours: BTreeSet::new(),
        },
    }
}

/// Feature of a triangle for clustering: its centroid (m) and, scaled by `w` (m), the
/// sign-free normal axis `n nᵀ` (6 entries; opposite normals, the two sides of a wall, are the
/// same axis): patches come out compact and nearly flat.
type Feature = [f64; 9];

fn feature(mesh: &Mesh, f: usize, w: f64) -> Feature {
    let [a, b, c] = mesh.tri(f);
    let p = scale(add(add(a, b), c), 1.0 / 3.0);
    let n = crate::geometry::normalize(cross(sub(b, a), sub(c, a))).unwrap_or([0.0; 3]);
    let r = std::f64::consts::SQRT_2;
    [
        p[0],
        p[1],
        p[2],
        w * n[0] * n[0],
        w * n[1] * n[1],
        w * n[2] * n[2],
        w * r * n[0] * n[1],
        w * r * n[0] * n[2],
        w * r * n[1] * n[2],
    ]
}

fn d2(a: &Feature, b: &Feature) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Area-weighted k-means of the triangles' features into at most `k` clusters, seeded by
/// farthest-point sampling from the triangle farthest from the area-weighted mean; returns
/// each triangle's cluster (0..number of non-empty clusters).
fn cluster_triangles(mesh: &Mesh, k: usize, cfg: &ShellConfig) -> Vec<usize> {
    let n = mesh.faces.len();
    let areas: Vec<f64> = (0..n).map(|f| mesh.face_area(f).max(1e-30)).collect();
    let total: f64 = areas.iter().sum();
    // A patch's side: half the area (one side of a wall) over k patches.
    let w = cfg.normal_weight * (0.5 * total / k.max(1) as f64).sqrt();
    let feats: Vec<Feature> = (0..n).map(|f| feature(mesh, f, w)).collect();
    let mut mean = [0.0; 9];
    for (x, a) in feats.iter().zip(&areas) {
        for d in 0..9 {
            mean[d] += x[d] * a / total;
        }
    }
    let start = (0..n)
        .max_by(|&i, &j| {
            d2(&feats[i], &mean)
                .total_cmp(&d2(&feats[j], &mean))
                .then(j.cmp(&i))
        })
        .unwrap_or(0);
    // Farthest-point seeds.
    let k = k.min(n).max(1);
    let mut centres: Vec<Feature> = Vec::with_capacity(k);
    let mut near = vec![f64::INFINITY; n];
    let mut cur = start;
    for _ in 0..k {
        centres.push(feats[cur]);
        let mut best = (cur, -1.0);
        for (i, x) in feats.iter().enumerate() {
            near[i] = near[i].min(d2(x, &feats[cur]));
            if near[i] > best.1 {
                best = (i, near[i]);
            }
        }
        cur = best.0;
    }
    let mut label = vec![0usize; n];
    for it in 0..=cfg.iterations {
        for (f, x) in feats.iter().enumerate() {
            let mut best = (0usize, f64::INFINITY);
            for (j, m) in centres.iter().enumerate() {
                let d = d2(x, m);
                if d < best.1 {
                    best = (j, d);
                }
            }
            label[f] = best.0;
        }
        if it == cfg.iterations {
            break;
        }
        let mut sum = vec![[0.0; 9]; centres.len()];
        let mut weight = vec![0.0; centres.len()];
        for f in 0..n {
            for d in 0..9 {
                sum[label[f]][d] += feats[f][d] * areas[f];
            }
            weight[label[f]] += areas[f];
        }
        for j in 0..centres.len() {
            if weight[j] > 0.0 {
                for d in 0..9 {
                    centres[j][d] = sum[j][d] / weight[j];
                }
            }
        }
    }
    // Renumber the non-empty clusters densely.
    let mut dense = vec![usize::MAX; centres.len()];
    let mut next = 0;
    for l in &mut label {
        if dense[*l] == usize::MAX {
            dense[*l] = next;
            next += 1;
        }
        *l = dense[*l];
    }
    label
}

/// Unit eigenvector of the smallest eigenvalue of the symmetric 3×3 matrix `a` (cyclic
/// Jacobi rotations).
fn smallest_eigenvector(mut a: [[f64; 3]; 3]) -> V3 {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..32 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        if off <= 1e-30 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q].abs() <= 1e-300 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for row in &mut a {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            for k in 0..3 {
                a[p][k] = c * rp[k] - s * rq[k];
                a[q][k] = s * rp[k] + c * rq[k];
            }
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let k = (0..3)
        .min_by(|&i, &j| a[i][i].total_cmp(&a[j][j]))
        .unwrap_or(0);
    [v[0][k], v[1][k], v[2][k]]
}

/// Refine triangle clusters against plane proxies (variational shape approximation with a
/// sign-free plane): each cluster's proxy is the area-weighted best-fit plane of its
/// triangles' centroids, and each triangle goes to the proxy minimising its squared plane
/// distance plus `compactness` × its squared distance to the cluster's centre (m²).
fn refine_planes(mesh: &Mesh, label: &mut [usize], rounds: usize, compactness: f64) {
    let n = mesh.faces.len();
    let k = label.iter().max().map_or(0, |m| m + 1);
    let cen: Vec<V3> = (0..n)
        .map(|f| {
            let [a, b, c] = mesh.tri(f);
            scale(add(add(a, b), c), 1.0 / 3.0)
        })
        .collect();
    let area: Vec<f64> = (0..n).map(|f| mesh.face_area(f).max(1e-30)).collect();
    for _ in 0..rounds {
        let mut w = vec![0.0; k];
        let mut m = vec![[0.0; 3]; k];
        for f in 0..n {
            w[label[f]] += area[f];
            m[label[f]] = add(m[label[f]], scale(cen[f], area[f]));
        }
        let mut cov = vec![[[0.0; 3]; 3]; k];
        for j in 0..k {
            if w[j] > 0.0 {
                m[j] = scale(m[j], 1.0 / w[j]);
            }
        }
        for f in 0..n {
            let d = sub(cen[f], m[label[f]]);
            for r in 0..3 {
                for c in 0..3 {
                    cov[label[f]][r][c] += area[f] * d[r] * d[c];
                }
            }
        }
        let normals: Vec<V3> = cov.into_iter().map(smallest_eigenvector).collect();
        for f in 0..n {
            let mut best = (label[f], f64::INFINITY);
            for j in 0..k {
                if w[j] <= 0.0 {
                    continue;
                }
                let d = sub(cen[f], m[j]);
                let e = dot(normals[j], d).powi(2) + compactness * dot(d, d);
                if e < best.1 {
                    best = (j, e);
                }
            }
            label[f] = best.0;
        }
    }
    // Renumber the non-empty clusters densely.
    let mut dense = vec![usize::MAX; k];
    let mut next = 0;
    for l in label.iter_mut() {
        if dense[*l] == usize::MAX {
            dense[*l] = next;
            next += 1;
        }
        *l = dense[*l];
    }
}

/// Convex parts of a closed outward `mesh` from surface patches (see the module text): at most
/// `max_hulls` hulls (m), each containing every triangle of its patch; `None` when no valid
/// hull comes out (a mesh too small or flat to cluster).
pub fn shell_parts(mesh: &Mesh, max_hulls: usize, cfg: &ShellConfig) -> Option<Vec<Mesh>> {
    let max_hulls = max_hulls.max(1);
    if mesh.faces.is_empty() {
        return None;
    }
    let mut label = cluster_triangles(mesh, cfg.seeds.max(max_hulls), cfg);
    if cfg.plane_rounds > 0 {
        refine_planes(mesh, &mut label, cfg.plane_rounds, cfg.compactness);
    }
    let count = label.iter().max().map_or(0, |m| m + 1);
    // Each patch's vertices and the patch graph (patches sharing a mesh edge are neighbours).
    let mut members: Vec<BTreeSet<u32>> = vec![BTreeSet::new(); count];
    for (f, face) in mesh.faces.iter().enumerate() {
        members[label[f]].extend(face.iter().copied());
    }
    let mut patches: Vec<Patch> = members
        .iter()
        .map(|vs| patch_of(vs.iter().map(|&i| mesh.vertices[i as usize]).collect()))
        .collect();
    let mut edge_face: HashMap<(u32, u32), usize> = HashMap::with_capacity(3 * mesh.faces.len());
    for (f, face) in mesh.faces.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (face[k], face[(k + 1) % 3]);
            let key = (a.min(b), a.max(b));
            if let Some(&g) = edge_face.get(&key) {
                let (p, q) = (label[f], label[g]);
                if p != q {
                    patches[p].neighbours.insert(q);
                    patches[q].neighbours.insert(p);
                }
            } else {
                edge_face.insert(key, f);
            }
        }
    }
    merge_patches(&mut patches, max_hulls);
    let parts: Vec<Mesh> = patches.into_iter().filter_map(|p| p.hull).collect();
    (!parts.is_empty() && parts.len() <= max_hulls).then_some(parts)
}

/// Merge patches (entries set to `points.is_empty()` are dead) until at most `max_parts`
/// remain and none is flat, each time the neighbouring pair whose joint hull adds the least
/// volume (`vol(hull(A ∪ B)) − vol(A) − vol(B)`, m³); any pair when no neighbours are left
/// (separate shells). A flat patch (no hull) is merged first, with its cheapest partner.
fn merge_patches(patches: &mut Vec<Patch>, max_parts: usize) {
    let joint = |a: &Patch, b: &Patch| -> (Patch, f64) {
        let mut pts = a.points.clone();
        pts.extend_from_slice(&b.points);
        let p = patch_of(pts);
        let cost = if p.hull.is_some() {
            p.volume - a.volume - b.volume
        } else {
            0.0
        };
        (p, cost)
    };
    let mut alive: Vec<bool> = vec![true; patches.len()];
    let mut cache: HashMap<(usize, usize), (Patch, f64)> = HashMap::new();
    loop {
        let ids: Vec<usize> = (0..patches.len()).filter(|&i| alive[i]).collect();
        let flat: Vec<usize> = ids
            .iter()
            .copied()
            .filter(|&i| patches[i].hull.is_none())
            .collect();
        if ids.len() <= 1 || (ids.len() <= max_parts && flat.is_empty()) {
            break;
        }
        // Candidate pairs: neighbours (of a flat patch, when there is one), else all pairs.
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        let from: &[usize] = if flat.is_empty() { &ids } else { &flat };
        for &i in from {
            for &j in &patches[i].neighbours {
                if alive[j] {
                    pairs.push((i.min(j), i.max(j)));
                }
            }
        }
        if pairs.is_empty() {
            for &i in from {
                for &j in &ids {
                    if j != i {
                        pairs.push((i.min(j), i.max(j)));
                    }
                }
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        let mut best: Option<((usize, usize), f64)> = None;
        for &(i, j) in &pairs {
            let cost = cache
                .entry((i, j))
                .or_insert_with(|| joint(&patches[i], &patches[j]))
                .1;
            if best.is_none_or(|(_, c)| cost < c) {
                best = Some(((i, j), cost));
            }
        }
        let Some(((i, j), _)) = best else { break };
        let (mut merged, _) = cache.remove(&(i, j)).expect("cached pair");
        let id = patches.len();
        let neighbours: BTreeSet<usize> = patches[i]
            .neighbours
            .union(&patches[j].neighbours)
            .copied()
            .filter(|&k| k != i && k != j && alive[k])
            .collect();
        for &k in &neighbours {
            patches[k].neighbours.remove(&i);
            patches[k].neighbours.remove(&j);
            patches[k].neighbours.insert(id);
        }
        merged.neighbours = neighbours;
        alive[i] = false;
        alive[j] = false;
        cache.retain(|&(a, b), _| a != i && a != j && b != i && b != j);
        patches[i].points.clear();
        patches[j].points.clear();
        patches[i].hull = None;
        patches[j].hull = None;
        patches.push(merged);
        alive.push(true);
    }
    *patches = std::mem::take(patches)
        .into_iter()
        .zip(alive)
        .filter_map(|(p, a)| a.then_some(p))
        .collect();
}

/// Volumes measured on one grid of vertical lines (m³): the union of the parts, the closed
/// mesh, and their intersection. `mesh_m3 − overlap_m3` is the mesh's volume outside every
/// part, `union_m3 − overlap_m3` the collision volume outside the mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VolumeFit {
    pub union_m3: f64,
    pub mesh_m3: f64,
    pub overlap_m3: f64,
}

impl VolumeFit {
    /// Fraction of the mesh's volume outside every part (dimensionless).
    pub fn uncovered_fraction(&self) -> f64 {
        if self.mesh_m3 > 0.0 {
            ((self.mesh_m3 - self.overlap_m3) / self.mesh_m3).max(0.0)
        } else {
            0.0
        }
    }
}

/// The grid lines of [`volume_fit`] a triangle crosses: calls `hit(line, z, upward)` for each
/// line through its vertical projection (top-left fill rule: a line through an edge shared by
/// two triangles counts once).
fn rasterise(
    t: [V3; 3],
    origin: [f64; 2],
    h: f64,
    (nx, ny): (usize, usize),
    mut hit: impl FnMut(usize, f64, bool),
) {
    let n = cross(sub(t[1], t[0]), sub(t[2], t[0]));
    if n[2].abs() <= 1e-300 {
        return;
    }
    // Counter-clockwise in the xy projection.
    let (a, b, c) = if n[2] > 0.0 {
        (t[0], t[1], t[2])
    } else {
        (t[0], t[2], t[1])
    };
    let lo = |k: usize| a[k].min(b[k]).min(c[k]);
    let hi = |k: usize| a[k].max(b[k]).max(c[k]);
    let i0 = ((lo(0) - origin[0]) / h - 0.5).ceil().max(0.0) as usize;
    let i1 = ((hi(0) - origin[0]) / h - 0.5).floor() as isize;
    let j0 = ((lo(1) - origin[1]) / h - 0.5).ceil().max(0.0) as usize;
    let j1 = ((hi(1) - origin[1]) / h - 0.5).floor() as isize;
    let (i1, j1) = (i1.min(nx as isize - 1), j1.min(ny as isize - 1));
    if i1 < i0 as isize || j1 < j0 as isize {
        return;
    }
    let d = dot(n, t[0]);
    let inside = |p: V3, q: V3, x: f64, y: f64| {
        let w = (q[0] - p[0]) * (y - p[1]) - (x - p[0]) * (q[1] - p[1]);
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        w > 0.0 || (w == 0.0 && (dy < 0.0 || (dy == 0.0 && dx < 0.0)))
    };
    for i in i0..=i1 as usize {
        let x = origin[0] + (i as f64 + 0.5) * h;
        for j in j0..=j1 as usize {
            let y = origin[1] + (j as f64 + 0.5) * h;
            if inside(a, b, x, y) && inside(b, c, x, y) && inside(c, a, x, y) {
                hit(i * ny + j, (d - n[0] * x - n[1] * y) / n[2], n[2] > 0.0);
            }
        }
    }
}

/// Union, mesh and overlap volumes of `parts` (convex, m) and the closed outward `mesh` on
/// `cells` vertical lines along the longer horizontal extent of both (see [`VolumeFit`]).
pub fn volume_fit(parts: &[Mesh], mesh: &Mesh, cells: usize) -> VolumeFit {
    let all: Vec<V3> = parts
        .iter()
        .flat_map(|p| p.vertices.iter().copied())
        .chain(mesh.vertices.iter().copied())
        .collect();
    let Some((origin, h, dims)) = line_grid(&all, cells) else {
        return VolumeFit {
            union_m3: 0.0,
            mesh_m3: 0.0,
            overlap_m3: 0.0,
        };
    };
    let lines = dims.0 * dims.1;
    let mut part_spans = part_spans(parts, origin, h, dims);
    // Mesh: signed crossings (+1 entering through a downward face, -1 leaving upward).
    let mut crossings: Vec<Vec<(f64, i32)>> = vec![Vec::new(); lines];
    for f in 0..mesh.faces.len() {
        rasterise(mesh.tri(f), origin, h, dims, |k, z, up| {
            crossings[k].push((z, if up { -1 } else { 1 }))
        });
    }
    let (mut union, mut solid, mut overlap) = (0.0, 0.0, 0.0);
    for k in 0..lines {
        let u = merged(&mut part_spans[k]);
        let c = &mut crossings[k];
        c.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut m: Vec<(f64, f64)> = Vec::new();
        let (mut w, mut start) = (0, 0.0);
        for &(z, s) in c.iter() {
            let before = w;
            w += s;
            if before <= 0 && w > 0 {
                start = z;
            } else if before > 0 && w <= 0 {
                m.push((start, z));
            }
        }
        union += u.iter().map(|(a, b)| b - a).sum::<f64>();
        solid += m.iter().map(|(a, b)| b - a).sum::<f64>();
        let (mut x, mut y) = (0, 0);
        while x < u.len() && y < m.len() {
            let (a, b) = (u[x].0.max(m[y].0), u[x].1.min(m[y].1));
            if b > a {
                overlap += b - a;
            }
            if u[x].1 < m[y].1 { x += 1 } else { y += 1 }
        }
    }
    let cell = h * h;
    VolumeFit {
        union_m3: union * cell,
        mesh_m3: solid * cell,
        overlap_m3: overlap * cell,
    }
}

/// The vertical grid lines of [`volume_fit`] and [`union_volume`](super::union_volume) over the
/// points' bounding box: the xy origin (m), the spacing `h` (m: the longer horizontal extent
/// over `cells`) and the line counts; `None` for no points or a zero extent.
pub(crate) fn line_grid(points: &[V3], cells: usize) -> Option<([f64; 2], f64, (usize, usize))> {
    let bb = Aabb::of(points)?;
    let size = bb.size();
    let h = size[0].max(size[1]) / cells.max(1) as f64;
    if h <= 0.0 {
        return None;
    }
    let dims = (
        ((size[0] / h).ceil() as usize).max(1),
        ((size[1] / h).ceil() as usize).max(1),
    );
    Some(([bb.min[0], bb.min[1]], h, dims))
}

/// Every convex part's (bottom, top) on each grid line of [`line_grid`], unsorted.
pub(crate) fn part_spans(
    parts: &[Mesh],
    origin: [f64; 2],
    h: f64,
    dims: (usize, usize),
) -> Vec<Vec<(f64, f64)>> {
    let lines = dims.0 * dims.1;
    let mut spans: Vec<Vec<(f64, f64)>> = vec![Vec::new(); lines];
    let mut lo = vec![f64::NAN; lines];
    let mut hi = vec![f64::NAN; lines];
    let mut touched: Vec<usize> = Vec::new();
    for p in parts {
        for f in 0..p.faces.len() {
            rasterise(p.tri(f), origin, h, dims, |k, z, up| {
                if lo[k].is_nan() && hi[k].is_nan() {
                    touched.push(k);
                }
                if up {
                    hi[k] = if hi[k].is_nan() { z } else { hi[k].max(z) };
                } else {
                    lo[k] = if lo[k].is_nan() { z } else { lo[k].min(z) };
                }
            });
        }
        for &k in &touched {
            if lo[k] < hi[k] {
                spans[k].push((lo[k], hi[k]));
            }
            lo[k] = f64::NAN;
            hi[k] = f64::NAN;
        }
        touched.clear();
    }
    spans
}

/// Sorted, disjoint union of intervals.
pub(crate) fn merged(spans: &mut [(f64, f64)]) -> Vec<(f64, f64)> {
    spans.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, f64)> = Vec::new();
    for &(a, b) in spans.iter() {
        match out.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => out.push((a, b)),
        }
    }
    out
}

/// Largest distance (m) of any of `points` from the union of convex `parts` (0 when every
/// point lies inside or on some part): the surface-coverage check, exact (a point outside a
/// part is measured to the part's nearest triangle).
pub fn uncovered_distance(parts: &[Mesh], points: &[V3]) -> f64 {
    let planes: Vec<Vec<(V3, f64)>> = parts
        .iter()
        .map(|p| {
            (0..p.faces.len())
                .filter_map(|f| {
                    let t = p.tri(f);
                    let n = crate::geometry::normalize(cross(sub(t[1], t[0]), sub(t[2], t[0])))?;
                    Some((n, dot(n, t[0])))
                })
                .collect()
        })
        .collect();
    let mut worst: f64 = 0.0;
    for &q in points {
        // A lower bound per part: the largest plane offset (0 or less inside).
        let bounds: Vec<f64> = planes
            .iter()
            .map(|pl| {
                pl.iter()
                    .map(|(n, d)| dot(*n, q) - d)
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .collect();
        if bounds.iter().any(|b| *b <= 0.0) {
            continue;
        }
        let mut best = f64::INFINITY;
        for (k, p) in parts.iter().enumerate() {
            if bounds[k] >= best {
                continue;
            }
            for f in 0..p.faces.len() {
                best = best.min(point_triangle_distance(q, p.tri(f)));
            }
        }
        worst = worst.max(best);
    }
    worst
}

/// Distance (m) from `p` to the triangle `t` (closest point by region, Ericson §5.1.5).
fn point_triangle_distance(p: V3, t: [V3; 3]) -> f64 {
    let [a, b, c] = t;
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    let dist = |x: V3| crate::geometry::norm(sub(p, x));
    if d1 <= 0.0 && d2 <= 0.0 {
        return dist(a);
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return dist(b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return dist(add(a, scale(ab, d1 / (d1 - d3))));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return dist(c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return dist(add(a, scale(ac, d2 / (d2 - d6))));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let bc = sub(c, b);
        return dist(add(b, scale(bc, (d4 - d3) / ((d4 - d3) + (d5 - d6)))));
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    dist(add(a, add(scale(ab, v), scale(ac, w))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tessellate::box_mesh;

    #[test]
    fn a_box_fits_itself_and_a_shifted_box_half_overlaps() {
        let b = box_mesh([0.01; 3]);
        let fit = volume_fit(std::slice::from_ref(&b), &b, 64);
        assert!((fit.mesh_m3 - 8e-6).abs() < 0.03 * 8e-6, "{fit:?}");
        assert!((fit.union_m3 - 8e-6).abs() < 0.03 * 8e-6, "{fit:?}");
        assert!(fit.uncovered_fraction() < 0.01, "{fit:?}");
        let mut s = b.clone();
        s.translate([0.01, 0.0, 0.0]);
        let fit = volume_fit(&[s], &b, 64);
        assert!((fit.overlap_m3 - 4e-6).abs() < 0.05 * 4e-6, "{fit:?}");
        assert!((fit.uncovered_fraction() - 0.5).abs() < 0.05, "{fit:?}");
    }

    #[test]
    fn a_point_outside_a_cube_is_measured_to_its_nearest_corner() {
        let b = box_mesh([0.01; 3]);
        let d = uncovered_distance(std::slice::from_ref(&b), &[[0.0; 3], [0.02, 0.02, 0.01]]);
        assert!((d - 0.01 * 2f64.sqrt()).abs() < 1e-12, "{d} m");
        assert_eq!(uncovered_distance(&[b], &[[0.01, 0.0, 0.0]]), 0.0);
    }
}
