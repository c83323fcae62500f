//! Standoff correction of decoded grasps (a one-parameter test-time adaptation in the spirit of
//! GraspTTA / DexGraspNet's contact refinement; the paper's §IV-B decoder output is the input).
//!
//! The *standoff* of a grasp on a cloud is the distance along the palm normal n from the palm
//! centre c to the first cloud point met when coming along n: the smallest `t = (p − c)·n` over
//! the points p within `radius_m` of the line `c + t·n` (negative when the palm centre is inside
//! the object). Training stores the median standoff of the dataset grasps (`GraspStats::standoff_m`);
//! with `sampling.standoff_correction` every sample is translated along n so its standoff equals
//! that median. Orientation and joints are untouched; samples whose line misses the cloud are
//! left as decoded. A CVAE trained on few grasps averages modes and places the palm too close to
//! (inside) the object; this moves it back onto the data manifold along the approach direction.

use fastgrasp_grasp::{Frame, Grasp, HandKinematics};
use nalgebra::Vector3;

/// Palm centre (`palm_center` site) in the palm frame (m), from the LEAP MJCF (a site of the
/// palm body, so independent of the joints).
pub fn palm_center_in_palm() -> Option<Vector3<f64>> {
    let mut kin = HandKinematics::new().ok()?;
    kin.palm_keypoints(&[0.0; fastgrasp_grasp::HAND_DOF])
        .ok()
        .map(|k| k.palm_center)
}

/// Standoff of `g` on `cloud` (m), None when no point lies within `radius_m` of the normal line.
pub fn standoff<F: Frame>(
    g: &Grasp<F>,
    palm_center: &Vector3<f64>,
    cloud: &[[f64; 3]],
    radius_m: f64,
) -> Option<f64> {
    let r = g.rotation_matrix();
    let c = r * palm_center + g.pos;
    let n = -r.column(2).into_owned();
    let r2 = radius_m * radius_m;
    let mut best: Option<f64> = None;
    for p in cloud {
        let d = Vector3::new(p[0] - c.x, p[1] - c.y, p[2] - c.z);
        let t = d.dot(&n);
        let lateral2 = d.norm_squared() - t * t;
        if lateral2 <= r2 && best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    }
    best
}

/// Translate `g` along its palm normal so its standoff becomes `target_m`; returns whether it moved.
pub fn correct<F: Frame>(
    g: &mut Grasp<F>,
    palm_center: &Vector3<f64>,
    cloud: &[[f64; 3]],
    radius_m: f64,
    target_m: f64,
) -> bool {
    match standoff(g, palm_center, cloud, radius_m) {
        Some(s) => {
            let n = g.palm_normal();
            g.pos += n * (s - target_m);
            true
        }
        None => false,
    }
}

/// Median of the finite values (None when there are none).
pub fn median(mut v: Vec<f64>) -> Option<f64> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let m = v.len() / 2;
    Some(if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fastgrasp_grasp::ObjectFrame;
    use nalgebra::Matrix3;

    #[test]
    fn correction_puts_the_surface_at_the_target_distance() {
        // A plane of points at x = 0.05 facing a palm whose normal is +x.
        let cloud: Vec<[f64; 3]> = (0..21)
            .flat_map(|i| {
                (0..21).map(move |j| [0.05, -0.05 + 0.005 * i as f64, -0.05 + 0.005 * j as f64])
            })
            .collect();
        // Palm z axis = −x so the normal (palm −z) is +x.
        let r = Matrix3::from_columns(&[Vector3::z(), Vector3::y(), -Vector3::x()]);
        let pc = Vector3::zeros();
        let mut g: Grasp<ObjectFrame> = Grasp::from_matrix(
            Vector3::new(0.04, 0.0, 0.0),
            &r,
            [0.0; fastgrasp_grasp::HAND_DOF],
        );
        assert!((standoff(&g, &pc, &cloud, 0.01).unwrap() - 0.01).abs() < 1e-12);
        assert!(correct(&mut g, &pc, &cloud, 0.01, 0.03));
        assert!((g.pos.x - 0.02).abs() < 1e-12);
        assert_eq!(median(vec![3.0, f64::NAN, 1.0, 2.0]), Some(2.0));
    }
}
