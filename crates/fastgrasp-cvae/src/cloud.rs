//! Point-cloud preparation for PointNet (§IV-B): resample to N points (farthest-point sampling
//! when there are more, cyclic repetition when fewer), centroid, and the centred, scaled f32
//! input rows. Buffers are reused so a warm sampler does not allocate here.

use crate::error::{CvaeError, Result};

/// Reusable buffers for [`resample_into`].
#[derive(Debug, Default, Clone)]
pub struct CloudScratch {
    d2: Vec<f64>,
    picked: Vec<usize>,
}

/// Check a caller's cloud: non-empty, every coordinate finite. `what` names the input.
pub fn validate_cloud(cloud: &[[f64; 3]], what: &str) -> Result<()> {
    if cloud.is_empty() {
        return Err(CvaeError::input(
            what,
            "point cloud is empty; pass at least one (N, 3) point in m",
        ));
    }
    if let Some((i, p)) = cloud
        .iter()
        .enumerate()
        .find(|(_, p)| p.iter().any(|v| !v.is_finite()))
    {
        return Err(CvaeError::input(
            what,
            format!("point {i} is {p:?}; every coordinate must be finite (remove NaN/inf rows)"),
        ));
    }
    Ok(())
}

/// Pick `n` points of `cloud` into `out`: farthest-point sampling from index `start` when the
/// cloud has more than `n` points, the cloud repeated cyclically otherwise. Deterministic.
pub fn resample_into(
    cloud: &[[f64; 3]],
    n: usize,
    start: usize,
    scratch: &mut CloudScratch,
    out: &mut Vec<[f64; 3]>,
) {
    out.clear();
    let m = cloud.len();
    if m == 0 || n == 0 {
        return;
    }
    if m <= n {
        out.extend((0..n).map(|i| cloud[i % m]));
        return;
    }
    scratch.d2.clear();
    scratch.d2.resize(m, f64::INFINITY);
    scratch.picked.clear();
    let mut cur = start % m;
    for _ in 0..n {
        scratch.picked.push(cur);
        let c = cloud[cur];
        let mut best = (0usize, -1.0f64);
        for (i, p) in cloud.iter().enumerate() {
            let (dx, dy, dz) = (p[0] - c[0], p[1] - c[1], p[2] - c[2]);
            let d = (dx * dx + dy * dy + dz * dz).min(scratch.d2[i]);
            scratch.d2[i] = d;
            if d > best.1 {
                best = (i, d);
            }
        }
        cur = best.0;
    }
    out.extend(scratch.picked.iter().map(|&i| cloud[i]));
}

/// Mean of the points (m).
pub fn centroid(points: &[[f64; 3]]) -> [f64; 3] {
    let n = points.len().max(1) as f64;
    let mut c = [0.0; 3];
    for p in points {
        for k in 0..3 {
            c[k] += p[k];
        }
    }
    c.map(|v| v / n)
}

/// Append `(p − centroid) / scale` of every point as f32 rows to `out` (the PointNet input).
pub fn push_network_input(
    points: &[[f64; 3]],
    centroid: &[f64; 3],
    scale: f64,
    out: &mut Vec<f32>,
) {
    for p in points {
        for k in 0..3 {
            out.push(((p[k] - centroid[k]) / scale) as f32);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resample_fps_spreads_and_pads_cyclically() {
        let line: Vec<[f64; 3]> = (0..101).map(|i| [i as f64 * 0.01, 0.0, 0.0]).collect();
        let mut s = CloudScratch::default();
        let mut out = Vec::new();
        resample_into(&line, 3, 0, &mut s, &mut out);
        assert_eq!(out, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.0, 0.0]]);
        resample_into(&line[..2], 5, 0, &mut s, &mut out);
        assert_eq!(out.len(), 5);
        assert_eq!(out[4], line[0]);
        assert!(validate_cloud(&[], "cloud").is_err());
        let e = validate_cloud(&[[0.0, f64::NAN, 0.0]], "cloud").unwrap_err();
        assert!(e.to_string().contains("cloud") && e.to_string().contains("point 0"));
    }
}
