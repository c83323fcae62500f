//! Farthest-point sampling: pick `n` points that spread over a cloud (each new point is the one
//! farthest from those already picked).

use crate::geometry::{V3, dot, sub};

/// Indices of `n` farthest-point samples of `points`, starting at `start`; all indices when
/// `n >= points.len()`. O(n · len) time.
pub fn farthest_point_indices(points: &[V3], n: usize, start: usize) -> Vec<usize> {
    if n >= points.len() {
        return (0..points.len()).collect();
    }
    if n == 0 {
        return Vec::new();
    }
    let mut picked = Vec::with_capacity(n);
    let mut d2 = vec![f64::INFINITY; points.len()];
    let mut cur = start.min(points.len() - 1);
    for _ in 0..n {
        picked.push(cur);
        let c = points[cur];
        let mut best = (0usize, -1.0f64);
        for (i, p) in points.iter().enumerate() {
            let e = sub(*p, c);
            let d = dot(e, e).min(d2[i]);
            d2[i] = d;
            if d > best.1 {
                best = (i, d);
            }
        }
        cur = best.0;
    }
    picked
}

/// The `n` farthest-point samples of `points` themselves.
pub fn farthest_point_sample(points: &[V3], n: usize, start: usize) -> Vec<V3> {
    farthest_point_indices(points, n, start)
        .into_iter()
        .map(|i| points[i])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_the_two_ends_of_a_segment_first() {
        let pts: Vec<V3> = (0..=10).map(|i| [i as f64 * 0.01, 0.0, 0.0]).collect();
        let idx = farthest_point_indices(&pts, 3, 0);
        assert_eq!(idx, vec![0, 10, 5], "ends, then the midpoint (5 cm)");
    }

    #[test]
    fn returns_everything_when_asked_for_more_points_than_exist() {
        let pts = vec![[0.0; 3], [1.0, 0.0, 0.0]];
        assert_eq!(farthest_point_indices(&pts, 5, 0).len(), 2);
    }
}
