//! Greedy merging of convex parts down to a budget, least added hull volume first, with a
//! branch-and-bound search that builds the exact joint hull of few pairs.

use std::collections::HashMap;

use crate::geometry::{V3, dot};
use crate::hull::convex_hull;
use crate::mesh::Mesh;

/// Directions of the support points that stand for a part in the lower bound (count).
const SAMPLE_DIRECTIONS: usize = 48;

/// A live part: its hull, volume (m³) and a few of its vertices (its support points in
/// [`SAMPLE_DIRECTIONS`] fixed directions), whose joint hull with another part's gives a lower
/// bound on the pair's joint hull volume.
struct Part {
    mesh: Mesh,
    volume: f64,
    sample: Vec<V3>,
}

impl Part {
    fn new(mesh: Mesh, dirs: &[V3]) -> Part {
        let mut idx: Vec<usize> = dirs
            .iter()
            .map(|d| {
                (0..mesh.vertices.len())
                    .max_by(|&a, &b| {
                        dot(mesh.vertices[a], *d).total_cmp(&dot(mesh.vertices[b], *d))
                    })
                    .unwrap_or(0)
            })
            .collect();
        idx.sort_unstable();
        idx.dedup();
        let sample = idx
            .iter()
            .filter_map(|&i| mesh.vertices.get(i).copied())
            .collect();
        Part {
            volume: mesh.signed_volume(),
            mesh,
            sample,
        }
    }
}

/// What is known of a pair: a lower bound on the volume its joint hull adds (m³), and once
/// built, the joint hull and the exact added volume (`None` inside: no hull exists).
struct Pair {
    lower: f64,
    exact: Option<Option<(Mesh, f64)>>,
}

/// `n` roughly even directions on the unit sphere (a Fibonacci lattice).
fn sphere_directions(n: usize) -> Vec<V3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let t = golden * k as f64;
            [r * t.cos(), r * t.sin(), z]
        })
        .collect()
}

/// The joint hull of two parts and the volume it adds, `vol(hull(A ∪ B)) − vol(A) − vol(B)`
/// (m³); `None` when no hull can be built.
fn joint(a: &Part, b: &Part) -> Option<(Mesh, f64)> {
    let mut pts = a.mesh.vertices.clone();
    pts.extend_from_slice(&b.mesh.vertices);
    let h = convex_hull(&pts).ok()?;
    let cost = h.signed_volume() - a.volume - b.volume;
    Some((h, cost))
}

/// A lower bound on [`joint`]'s added volume (m³): the hull of a subset of the points lies
/// inside the hull of all of them, and the joint hull holds each part, so
/// `vol(hull(A ∪ B)) ≥ max(vol(hull(S_A ∪ S_B)), vol(A), vol(B))`. Shrunk by a relative 1e-9
/// so rounding cannot make it exceed the exact figure.
fn lower_bound(a: &Part, b: &Part) -> f64 {
    let mut pts = a.sample.clone();
    pts.extend_from_slice(&b.sample);
    let sub = convex_hull(&pts).map(|h| h.signed_volume()).unwrap_or(0.0);
    let inner = sub.max(a.volume).max(b.volume);
    inner * (1.0 - 1e-9) - a.volume - b.volume
}

/// Merge convex parts until at most `max_parts` remain, each time the pair whose joint hull
/// adds the least volume (`vol(hull(A ∪ B)) − vol(A) − vol(B)`, m³): parts on either side of a
/// cavity are merged last, so a cup keeps its inside as long as the budget allows.
///
/// The choice is the same as trying every pair (the first pair in index order on a tie), but
/// pairs are tried in the order of a cheap lower bound ([`lower_bound`]) and the search stops
/// once no untried pair's bound is below the best added volume found, so most far-apart pairs
/// never have their joint hull built (on the ycb-dev cups, 21 VHACD parts to 16).
pub fn merge_parts(parts: Vec<Mesh>, max_parts: usize) -> Vec<Mesh> {
    let max_parts = max_parts.max(1);
    if parts.len() <= max_parts {
        return parts;
    }
    let dirs = sphere_directions(SAMPLE_DIRECTIONS);
    let mut alive: Vec<Option<Part>> = parts
        .into_iter()
        .map(|m| Some(Part::new(m, &dirs)))
        .collect();
    let mut pairs: HashMap<(usize, usize), Pair> = HashMap::new();
    let mut count = alive.len();
    while count > max_parts {
        let ids: Vec<usize> = (0..alive.len()).filter(|&i| alive[i].is_some()).collect();
        let mut order: Vec<(f64, usize, usize)> = Vec::new();
        for (x, &i) in ids.iter().enumerate() {
            for &j in &ids[x + 1..] {
                let pair = pairs.entry((i, j)).or_insert_with(|| Pair {
                    lower: lower_bound(alive[i].as_ref().unwrap(), alive[j].as_ref().unwrap()),
                    exact: None,
                });
                order.push((pair.lower, i, j));
            }
        }
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
        let mut best: Option<(usize, usize, f64)> = None;
        for &(lower, i, j) in &order {
            if best.is_some_and(|(_, _, c)| lower > c) {
                break;
            }
            let pair = pairs.get_mut(&(i, j)).expect("listed pair");
            let exact = pair.exact.get_or_insert_with(|| {
                joint(alive[i].as_ref().unwrap(), alive[j].as_ref().unwrap())
            });
            if let Some((_, cost)) = exact {
                let better = match best {
                    None => true,
                    Some((bi, bj, c)) => *cost < c || (*cost == c && (i, j) < (bi, bj)),
                };
                if better {
                    best = Some((i, j, *cost));
                }
            }
        }
        let Some((i, j, _)) = best else { break };
        let (hull, _) = pairs
            .remove(&(i, j))
            .and_then(|p| p.exact.flatten())
            .expect("built pair");
        alive[i] = None;
        alive[j] = None;
        pairs.retain(|&(a, b), _| a != i && a != j && b != i && b != j);
        alive.push(Some(Part::new(hull, &dirs)));
        count -= 1;
    }
    alive.into_iter().flatten().map(|p| p.mesh).collect()
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng, rngs::StdRng};

    use super::*;

    /// The merge before the bound: every pair's joint hull each round, the first least-cost
    /// pair in index order (the reference the search must agree with).
    fn merge_every_pair(parts: Vec<Mesh>, max_parts: usize) -> Vec<Mesh> {
        let dirs = sphere_directions(SAMPLE_DIRECTIONS);
        let mut alive: Vec<Option<Part>> = parts
            .into_iter()
            .map(|m| Some(Part::new(m, &dirs)))
            .collect();
        while alive.iter().flatten().count() > max_parts {
            let ids: Vec<usize> = (0..alive.len()).filter(|&i| alive[i].is_some()).collect();
            let mut best: Option<(usize, usize, Mesh, f64)> = None;
            for (x, &i) in ids.iter().enumerate() {
                for &j in &ids[x + 1..] {
                    if let Some((h, c)) =
                        joint(alive[i].as_ref().unwrap(), alive[j].as_ref().unwrap())
                        && best.as_ref().is_none_or(|b| c < b.3)
                    {
                        best = Some((i, j, h, c));
                    }
                }
            }
            let (i, j, h, _) = best.expect("a pair");
            alive[i] = None;
            alive[j] = None;
            alive.push(Some(Part::new(h, &dirs)));
        }
        alive.into_iter().flatten().map(|p| p.mesh).collect()
    }

    /// `n` random convex blobs (hulls of 40 points within 1–2 cm of a centre in a 20 cm box).
    fn blobs(n: usize, seed: u64) -> Vec<Mesh> {
        let mut rng = StdRng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let c: V3 = [(); 3].map(|_| rng.random_range(-0.1..0.1));
                let r = rng.random_range(0.01..0.02);
                let pts: Vec<V3> = (0..40)
                    .map(|_| [0, 1, 2].map(|k| c[k] + rng.random_range(-r..r)))
                    .collect();
                convex_hull(&pts).unwrap()
            })
            .collect()
    }

    #[test]
    fn the_bounded_search_merges_the_same_pairs_as_trying_every_pair() {
        // 18 blobs to 6 parts on five seeds: the same parts, vertex for vertex.
        for seed in 0..5 {
            let parts = blobs(18, seed);
            let fast = merge_parts(parts.clone(), 6);
            let every = merge_every_pair(parts, 6);
            assert_eq!(fast.len(), 6);
            assert_eq!(fast, every, "seed {seed}");
        }
    }

    #[test]
    fn the_lower_bound_never_exceeds_the_added_volume() {
        let dirs = sphere_directions(SAMPLE_DIRECTIONS);
        let parts: Vec<Part> = blobs(12, 7)
            .into_iter()
            .map(|m| Part::new(m, &dirs))
            .collect();
        for (i, a) in parts.iter().enumerate() {
            for b in &parts[i + 1..] {
                let (_, cost) = joint(a, b).unwrap();
                let lower = lower_bound(a, b);
                assert!(
                    lower <= cost,
                    "bound {lower:e} above the added {cost:e} m^3"
                );
            }
        }
    }
}
