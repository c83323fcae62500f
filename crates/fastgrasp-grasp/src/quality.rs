//! Envelopment quality of §IV-C (Grasp Guidance Selection): Grasp Width Coverage (eq. 2), Grasp
//! Depth Coverage (eq. 3) and their combination (eq. 4).
//!
//! Every score is an interval-coverage ratio `|I_hand ∩ I_obj| / |I_obj|` in 1-D projected space.
//! Degenerate inputs have defined values, never NaN:
//! - empty cloud → every GWC/GDC and the quality are 0;
//! - zero-length object interval (`|I_obj| ≤ DEGENERATE_LEN`, e.g. one point or a flat cloud seen
//!   edge-on) → coverage is 1 if the hand interval contains that single value, else 0 (the limit of
//!   covering a vanishing interval);
//! - coincident finger and thumb tips (`|f_thumb − f_k| ≤ DEGENERATE_LEN`) → no grasp axis, GWC_k = 0;
//! - reversed depth interval (`d_k < d_palm`, tip behind the palm plane) → `[d_palm, d_k]` is empty,
//!   GDC = 0; zero-length palm normal → every GDC is 0.

use nalgebra::Vector3;
use serde::Serialize;

use crate::grasp::Frame;
use crate::hand_kinematics::HandKeypoints;
use crate::point_cloud::PointCloud;

/// Lengths at or below this (m) count as zero in the degenerate rules above.
pub const DEGENERATE_LEN: f64 = 1e-9;

/// `|[a, b] ∩ [lo, hi]| / |[lo, hi]|` with the degenerate rules of this module (`[a, b]` empty when
/// `b < a`). Result in [0, 1].
pub fn interval_coverage(a: f64, b: f64, lo: f64, hi: f64) -> f64 {
    if b < a {
        return 0.0;
    }
    let len = hi - lo;
    if len <= DEGENERATE_LEN {
        let c = 0.5 * (lo + hi);
        return if a <= c && c <= b { 1.0 } else { 0.0 };
    }
    let overlap = (b.min(hi) - a.max(lo)).max(0.0);
    (overlap / len).clamp(0.0, 1.0)
}

/// Eq. (2), §IV-C: `GWC_k = |[f_k^w, f_thumb^w] ∩ [p_min, p_max]| / |[p_min, p_max]|`.
///
/// Inputs are scalar projections on the unit grasp axis `w_k` (from finger k's tip to the thumb tip,
/// so `f_k^w ≤ f_thumb^w`); `[p_min, p_max]` is the extent of the object cloud on `w_k` (m).
pub fn gwc(f_k_w: f64, f_thumb_w: f64, p_min: f64, p_max: f64) -> f64 {
    interval_coverage(f_k_w.min(f_thumb_w), f_k_w.max(f_thumb_w), p_min, p_max)
}

/// Eq. (3), §IV-C: `GDC_k = |[d_palm, d_k] ∩ [d_min, d_max]| / |[d_min, d_max]|`.
///
/// Depths are scalar projections on the unit palm normal `n_palm`: `d_palm = n·palm_center`,
/// `d_k = n·f_k`, `[d_min, d_max]` the object cloud's extent on `n` (m). `d_k < d_palm` is the empty
/// interval (GDC = 0). Also used for `GDC_thumb` with the thumb tip.
pub fn gdc(d_palm: f64, d_k: f64, d_min: f64, d_max: f64) -> f64 {
    interval_coverage(d_palm, d_k, d_min, d_max)
}

/// Eq. (4), §IV-C: `Quality = (Σ_{k=1..3} GWC_k · GDC_k) · GDC_thumb`, in [0, 3].
pub fn quality(gwc: &[f64; 3], gdc: &[f64; 3], gdc_thumb: f64) -> f64 {
    (gwc[0] * gdc[0] + gwc[1] * gdc[1] + gwc[2] * gdc[2]) * gdc_thumb
}

/// All envelopment scores of one grasp (dimensionless).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct EnvelopmentScores {
    /// GWC_k for index, middle, ring (each in [0, 1]).
    pub gwc: [f64; 3],
    /// GDC_k for index, middle, ring (each in [0, 1]).
    pub gdc: [f64; 3],
    /// GDC of the thumb tip (in [0, 1]).
    pub gdc_thumb: f64,
    /// Eq. (4) (in [0, 3]).
    pub quality: f64,
}

/// Scores from raw keypoints (any frame, as long as the cloud is in the same one), one pass over
/// the cloud: projections on `w_1..w_3` and `n_palm` together.
///
/// # Shapes and units
/// `fingers` (3 points: index, middle, ring), `thumb`, `palm_center` in m; `palm_normal` any length
/// (normalised here).
pub fn envelopment_from_parts(
    cloud: &PointCloud,
    fingers: &[Vector3<f64>; 3],
    thumb: &Vector3<f64>,
    palm_center: &Vector3<f64>,
    palm_normal: &Vector3<f64>,
) -> EnvelopmentScores {
    let mut dirs = [Vector3::zeros(); 4];
    let mut axis_ok = [false; 3];
    for k in 0..3 {
        let d = thumb - fingers[k];
        let len = d.norm();
        if len > DEGENERATE_LEN {
            dirs[k] = d / len;
            axis_ok[k] = true;
        }
    }
    let nlen = palm_normal.norm();
    let normal_ok = nlen > 1e-12;
    if normal_ok {
        dirs[3] = palm_normal / nlen;
    }
    let Some(ext) = cloud.extents_along(&dirs) else {
        return EnvelopmentScores::default();
    };
    let mut s = EnvelopmentScores::default();
    for k in 0..3 {
        if axis_ok[k] {
            s.gwc[k] = gwc(
                dirs[k].dot(&fingers[k]),
                dirs[k].dot(thumb),
                ext[k].0,
                ext[k].1,
            );
        }
    }
    if normal_ok {
        let n = dirs[3];
        let (d_min, d_max) = ext[3];
        let d_palm = n.dot(palm_center);
        for (g, f) in s.gdc.iter_mut().zip(fingers) {
            *g = gdc(d_palm, n.dot(f), d_min, d_max);
        }
        s.gdc_thumb = gdc(d_palm, n.dot(thumb), d_min, d_max);
    }
    s.quality = quality(&s.gwc, &s.gdc, s.gdc_thumb);
    s
}

/// Scores of a grasp from its keypoints ([`envelopment_from_parts`]).
pub fn envelopment<F: Frame>(cloud: &PointCloud, kp: &HandKeypoints<F>) -> EnvelopmentScores {
    envelopment_from_parts(
        cloud,
        &kp.fingers,
        &kp.thumb,
        &kp.palm_center,
        &kp.palm_normal,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// 8 corners of the box [x0,x1]×[y0,y1]×[z0,z1] (m).
    fn box_cloud(x: (f64, f64), y: (f64, f64), z: (f64, f64)) -> PointCloud {
        let mut rows = Vec::new();
        for &a in &[x.0, x.1] {
            for &b in &[y.0, y.1] {
                for &c in &[z.0, z.1] {
                    rows.push([a, b, c]);
                }
            }
        }
        PointCloud::from_rows(&rows)
    }

    #[test]
    fn equations_on_scalars() {
        // eq. 2: hand [0, 0.1] on object [0.02, 0.06] → overlap 0.04/0.04 = 1; [0.04, 0.1] → 0.5.
        assert_eq!(gwc(0.0, 0.1, 0.02, 0.06), 1.0);
        assert!((gwc(0.04, 0.1, 0.02, 0.06) - 0.5).abs() < 1e-12);
        assert_eq!(gwc(0.07, 0.1, 0.02, 0.06), 0.0);
        // eq. 3: depth [0, 0.03] on object depth [0.01, 0.05] → 0.02/0.04 = 0.5; reversed → 0.
        assert!((gdc(0.0, 0.03, 0.01, 0.05) - 0.5).abs() < 1e-12);
        assert_eq!(gdc(0.03, 0.0, 0.01, 0.05), 0.0);
        // eq. 4: (1·0.5 + 0.5·1 + 0·1)·0.8 = 0.8.
        assert!((quality(&[1.0, 0.5, 0.0], &[0.5, 1.0, 1.0], 0.8) - 0.8).abs() < 1e-12);
    }

    /// Hand used by the box cases: palm centre at the origin, normal +z; the three fingers at
    /// x = 0 (y = 0, ±0.02 m) and depth `tip_z`; the thumb at x = `thumb_x`, same depth.
    fn scores(cloud: &PointCloud, thumb_x: f64, tip_z: f64) -> EnvelopmentScores {
        let fingers = [
            v(0.0, 0.0, tip_z),
            v(0.0, 0.02, tip_z),
            v(0.0, -0.02, tip_z),
        ];
        let thumb = v(thumb_x, 0.0, tip_z);
        // fingers off-axis in y: their axis to the thumb is tilted, so use only the y = 0 finger
        // for exact hand numbers; the others are checked for being in [0, 1].
        envelopment_from_parts(
            cloud,
            &fingers,
            &thumb,
            &Vector3::zeros(),
            &v(0.0, 0.0, 1.0),
        )
    }

    #[test]
    fn box_fully_between_thumb_and_finger_and_inside_the_hand_depth() {
        // Box x∈[0.02,0.06], depth z∈[0.01,0.05]; thumb at x = 0.08, tips at depth 0.06.
        let c = box_cloud((0.02, 0.06), (-0.01, 0.01), (0.01, 0.05));
        let s = scores(&c, 0.08, 0.06);
        assert!(
            (s.gwc[0] - 1.0).abs() < 1e-12,
            "GWC_index = {} (expected 1: box fully spanned)",
            s.gwc[0]
        );
        assert!(
            (s.gdc[0] - 1.0).abs() < 1e-12 && (s.gdc_thumb - 1.0).abs() < 1e-12,
            "GDC = {:?}",
            s
        );
    }

    #[test]
    fn box_partially_between_thumb_and_finger_and_half_deep() {
        // Thumb at x = 0.04: covers x ∈ [0, 0.04] of the box [0.02, 0.06] → GWC = 0.5 exactly.
        // Tips at depth 0.03: covers z ∈ [0.01, 0.03] of [0.01, 0.05] → GDC = 0.5.
        let c = box_cloud((0.02, 0.06), (-0.01, 0.01), (0.01, 0.05));
        let s = scores(&c, 0.04, 0.03);
        assert!(
            (s.gwc[0] - 0.5).abs() < 1e-12,
            "GWC_index = {} (expected 0.5)",
            s.gwc[0]
        );
        assert!(
            (s.gdc[0] - 0.5).abs() < 1e-12,
            "GDC_index = {} (expected 0.5)",
            s.gdc[0]
        );
        assert!((s.gdc_thumb - 0.5).abs() < 1e-12);
        assert!(s.gwc.iter().chain(&s.gdc).all(|x| (0.0..=1.0).contains(x)));
    }

    #[test]
    fn box_outside_the_grasp_axis_and_outside_the_hand_depth_score_zero() {
        // Box x∈[0.10,0.14] beyond the thumb at 0.08 → GWC = 0; box depth [0.07, 0.09] beyond tips 0.06 → GDC = 0.
        let c = box_cloud((0.10, 0.14), (-0.01, 0.01), (0.07, 0.09));
        let s = scores(&c, 0.08, 0.06);
        assert_eq!(s.gwc[0], 0.0, "no overlap → GWC 0");
        assert_eq!(s.gdc[0], 0.0, "object deeper than the tips → GDC 0");
        assert_eq!(s.quality, 0.0);
        // Box behind the palm (depth −0.05..−0.01) → GDC 0 as well.
        let behind = box_cloud((0.02, 0.06), (-0.01, 0.01), (-0.05, -0.01));
        assert_eq!(scores(&behind, 0.08, 0.06).gdc_thumb, 0.0);
    }

    #[test]
    fn full_quality_of_a_hand_computed_grasp() {
        // All three fingers at x = 0 on the y-axis of their own thumb copies is impossible with one
        // thumb; instead place them collinear in x: fingers at x = 0, 0 and 0 (y = 0) → all GWC = 1.
        let c = box_cloud((0.02, 0.06), (-0.01, 0.01), (0.01, 0.05));
        let f = [v(0.0, 0.0, 0.03); 3];
        let s = envelopment_from_parts(
            &c,
            &f,
            &v(0.08, 0.0, 0.06),
            &Vector3::zeros(),
            &v(0.0, 0.0, 2.0),
        );
        // GWC: the axis tilts (thumb deeper); compute by hand: w = (0.08, 0, 0.03)/|..|.
        let w = v(0.08, 0.0, 0.03).normalize();
        let proj: Vec<f64> = (0..8).map(|i| w.dot(&c.point(i))).collect();
        let (lo, hi) = proj
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &p| {
                (a.0.min(p), a.1.max(p))
            });
        let hand = (w.dot(&f[0]), w.dot(&v(0.08, 0.0, 0.06)));
        let expect_gwc = ((hand.1.min(hi) - hand.0.max(lo)).max(0.0)) / (hi - lo);
        assert!((s.gwc[0] - expect_gwc).abs() < 1e-12);
        // GDC: fingers depth 0.03 → 0.5; thumb depth 0.06 → 1; quality = 3·GWC·0.5·1.
        assert!((s.gdc[0] - 0.5).abs() < 1e-12 && (s.gdc_thumb - 1.0).abs() < 1e-12);
        assert!(
            (s.quality - 1.5 * expect_gwc).abs() < 1e-12,
            "quality {} expected {}",
            s.quality,
            1.5 * expect_gwc
        );
    }

    #[test]
    fn degenerate_inputs_are_defined_and_finite() {
        let f = [v(0.0, 0.0, 0.03); 3];
        // Empty cloud → all zero.
        let e = envelopment_from_parts(
            &PointCloud::default(),
            &f,
            &v(0.08, 0.0, 0.03),
            &Vector3::zeros(),
            &Vector3::z(),
        );
        assert_eq!(e, EnvelopmentScores::default());
        // One point between thumb and finger, inside the depth: zero-length intervals → coverage 1.
        let one = PointCloud::from_rows(&[[0.04, 0.0, 0.02]]);
        let s = envelopment_from_parts(
            &one,
            &f,
            &v(0.08, 0.0, 0.03),
            &Vector3::zeros(),
            &Vector3::z(),
        );
        assert_eq!((s.gwc[0], s.gdc[0], s.gdc_thumb), (1.0, 1.0, 1.0));
        // Coincident finger and thumb tips → GWC 0, not NaN.
        let c = box_cloud((0.0, 0.1), (0.0, 0.1), (0.0, 0.1));
        let s = envelopment_from_parts(&c, &f, &f[0], &Vector3::zeros(), &Vector3::z());
        assert_eq!(s.gwc, [0.0; 3]);
        assert!(s.quality.is_finite());
        // Zero-length palm normal → GDC 0.
        let s = envelopment_from_parts(
            &c,
            &f,
            &v(0.08, 0.0, 0.03),
            &Vector3::zeros(),
            &Vector3::zeros(),
        );
        assert_eq!((s.gdc, s.gdc_thumb, s.quality), ([0.0; 3], 0.0, 0.0));
    }

    fn arb_point() -> impl Strategy<Value = [f64; 3]> {
        [-0.1f64..0.1, -0.1f64..0.1, -0.1f64..0.1]
    }

    fn arb_case() -> impl Strategy<Value = (Vec<[f64; 3]>, [[f64; 3]; 6])> {
        (
            prop::collection::vec(arb_point(), 1..60),
            [
                arb_point(),
                arb_point(),
                arb_point(),
                arb_point(),
                arb_point(),
                arb_point(),
            ],
        )
    }

    fn eval(points: &[[f64; 3]], h: &[[f64; 3]; 6]) -> EnvelopmentScores {
        let c = PointCloud::from_rows(points);
        let f = [
            Vector3::from(h[0]),
            Vector3::from(h[1]),
            Vector3::from(h[2]),
        ];
        envelopment_from_parts(
            &c,
            &f,
            &Vector3::from(h[3]),
            &Vector3::from(h[4]),
            &Vector3::from(h[5]),
        )
    }

    fn close(a: &EnvelopmentScores, b: &EnvelopmentScores, tol: f64) -> bool {
        let av = [
            a.gwc[0],
            a.gwc[1],
            a.gwc[2],
            a.gdc[0],
            a.gdc[1],
            a.gdc[2],
            a.gdc_thumb,
            a.quality,
        ];
        let bv = [
            b.gwc[0],
            b.gwc[1],
            b.gwc[2],
            b.gdc[0],
            b.gdc[1],
            b.gdc[2],
            b.gdc_thumb,
            b.quality,
        ];
        av.iter().zip(&bv).all(|(x, y)| (x - y).abs() <= tol)
    }

    proptest! {
        #[test]
        fn scores_lie_in_their_ranges((pts, h) in arb_case()) {
            let s = eval(&pts, &h);
            for x in s.gwc.iter().chain(&s.gdc).chain(std::iter::once(&s.gdc_thumb)) {
                prop_assert!((0.0..=1.0).contains(x), "coverage {} outside [0,1]", x);
            }
            prop_assert!((0.0..=3.0).contains(&s.quality), "quality {} outside [0,3]", s.quality);
        }

        #[test]
        fn invariant_to_point_order_and_duplicates((pts, h) in arb_case(), seed in 0u64..1000) {
            let base = eval(&pts, &h);
            let mut shuffled = pts.clone();
            let n = shuffled.len();
            for i in 0..n { shuffled.swap(i, (seed as usize * 31 + i * 17) % n); }
            prop_assert_eq!(eval(&shuffled, &h), base);
            let mut dup = pts.clone();
            dup.extend_from_slice(&pts[..n.div_ceil(2)]);
            prop_assert_eq!(eval(&dup, &h), base);
        }

        #[test]
        fn invariant_to_rigid_transforms((pts, h) in arb_case(), rot in [-3.0f64..3.0, -1.5f64..1.5, -3.0f64..3.0], t in arb_point()) {
            // Keep clear of the degenerate thresholds, where a 1e-16 rounding flips the rule.
            let c = PointCloud::from_rows(&pts);
            prop_assume!(c.extent_along(&Vector3::x()).map(|(a, b)| b - a > 1e-3).unwrap_or(false));
            let r = fastgrasp_core::rotation::matrix_from_euler(rot);
            let tv = Vector3::from(t);
            let mv = |p: &[f64; 3]| { let q = r * Vector3::from(*p) + tv; [q.x, q.y, q.z] };
            let pts2: Vec<[f64; 3]> = pts.iter().map(mv).collect();
            let n2 = r * Vector3::from(h[5]);
            let h2 = [mv(&h[0]), mv(&h[1]), mv(&h[2]), mv(&h[3]), mv(&h[4]), [n2.x, n2.y, n2.z]];
            prop_assert!(close(&eval(&pts2, &h2), &eval(&pts, &h), 1e-6));
        }
    }
}
