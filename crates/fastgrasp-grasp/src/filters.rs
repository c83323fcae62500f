//! The two filters of §IV-C before scoring: executability (forward grasps only) and collision (the
//! hand must not go below the object's lowest point).
//!
//! Both work in the frame the candidates and the cloud share (usually the world frame, z up).
//! **Executability** — the approach direction (palm normal `n`) must lie within a cone of half-angle
//! `cone_half_angle_rad` around `−robot_dir`, where `robot_dir` is the unit normal pointing from the
//! object towards the robot (a forward grasp pushes its palm towards the object, away from the
//! robot); and the whole end-effector rotation from the forward reference orientation must not
//! exceed `max_rotation_rad` (90° in the paper). The forward reference has its palm normal on
//! `−robot_dir` and its thumb (palm +y) as close as possible to `reference_thumb_dir` (default up:
//! with the object on the robot's left, fingers then point along the driving direction).
//! **Collision** — with `up` the vertical, reject when `min(up·k) < min(up·p) − margin_m` over the
//! hand's lowest-point set `k` (4 fingertips + palm centre, plus the 8 palm-box corners when
//! `include_palm_corners`) and the object points `p`.

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use crate::grasp::Frame;
use crate::hand_kinematics::HandKeypoints;
use crate::point_cloud::PointCloud;

/// Executability filter parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExecutabilityParams {
    /// Half-angle of the forward cone around `−robot_dir` that the palm normal must lie in (rad).
    /// Default 60° (the paper gives no number; 60° keeps side grasps that tilt up to ±60°).
    pub cone_half_angle_rad: f64,
    /// Largest geodesic rotation (rad) between the grasp orientation and the forward reference.
    /// Default 90° (§IV-C: "end-effector rotations exceeding 90 degrees are filtered").
    pub max_rotation_rad: f64,
    /// Preferred thumb direction of the forward reference orientation (any length, not parallel
    /// to `robot_dir`). Default world up `(0, 0, 1)`.
    pub reference_thumb_dir: Vector3<f64>,
}

impl Default for ExecutabilityParams {
    fn default() -> Self {
        Self {
            cone_half_angle_rad: 60f64.to_radians(),
            max_rotation_rad: 90f64.to_radians(),
            reference_thumb_dir: Vector3::new(0.0, 0.0, 1.0),
        }
    }
}

/// Collision (lowest point) filter parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionParams {
    /// The vertical (any length), default `(0, 0, 1)`.
    pub up: Vector3<f64>,
    /// Tolerance (m): the hand may go this far below the object's lowest point. Default 0.
    pub margin_m: f64,
    /// Also test the 8 palm-box corners (not only 4 tips + palm centre). Default false.
    pub include_palm_corners: bool,
}

impl Default for CollisionParams {
    fn default() -> Self {
        Self {
            up: Vector3::new(0.0, 0.0, 1.0),
            margin_m: 0.0,
            include_palm_corners: false,
        }
    }
}

/// Both filters' parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FilterParams {
    /// Executability (forward cone, rotation bound).
    pub executability: ExecutabilityParams,
    /// Collision (lowest point).
    pub collision: CollisionParams,
}

/// Outcome of the executability filter for one grasp.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ExecutabilityCheck {
    /// Angle between the palm normal and `−robot_dir` (rad).
    pub approach_angle_rad: f64,
    /// Geodesic angle between the grasp orientation and the forward reference (rad).
    pub rotation_angle_rad: f64,
    /// Both bounds hold.
    pub pass: bool,
}

/// Outcome of the collision filter for one grasp.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CollisionCheck {
    /// Lowest hand keypoint along `up` (m).
    pub hand_lowest_m: f64,
    /// Lowest object point along `up` (m).
    pub object_lowest_m: f64,
    /// `hand_lowest ≥ object_lowest − margin`.
    pub pass: bool,
}

/// Angle between two vectors (rad), 0 when either is zero.
fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let (na, nb) = (a.norm(), b.norm());
    if na < 1e-15 || nb < 1e-15 {
        return 0.0;
    }
    (a.dot(b) / (na * nb)).clamp(-1.0, 1.0).acos()
}

/// The forward reference orientation (palm axes as columns): palm normal (−z) on `−robot_dir`,
/// palm +y (thumb) = `thumb_dir` made orthogonal to it (if parallel, the world axis least aligned
/// with `robot_dir` is used instead), palm +x = y × z.
pub fn forward_reference(robot_dir: &Vector3<f64>, thumb_dir: &Vector3<f64>) -> Matrix3<f64> {
    let z = robot_dir
        .try_normalize(1e-15)
        .unwrap_or(Vector3::new(0.0, -1.0, 0.0));
    let mut y = thumb_dir - z * z.dot(thumb_dir);
    if y.norm() < 1e-9 {
        let i = z.iamin();
        let mut e = Vector3::zeros();
        e[i] = 1.0;
        y = e - z * z.dot(&e);
    }
    let y = y.normalize();
    let x = y.cross(&z);
    Matrix3::from_columns(&[x, y, z])
}

/// Executability of a grasp with palm orientation `rotation` (columns = palm axes in the frame)
/// given the unit object→robot normal `robot_dir` and the precomputed [`forward_reference`].
pub fn executability(
    rotation: &Matrix3<f64>,
    robot_dir: &Vector3<f64>,
    reference: &Matrix3<f64>,
    p: &ExecutabilityParams,
) -> ExecutabilityCheck {
    let normal = -rotation.column(2).into_owned();
    let approach = angle_between(&normal, &(-robot_dir));
    let rel = reference.transpose() * rotation;
    let rotation_angle = ((rel.trace() - 1.0) * 0.5).clamp(-1.0, 1.0).acos();
    ExecutabilityCheck {
        approach_angle_rad: approach,
        rotation_angle_rad: rotation_angle,
        pass: approach <= p.cone_half_angle_rad && rotation_angle <= p.max_rotation_rad,
    }
}

/// Lowest object point along the unit `up` (m); `None` for an empty cloud.
pub fn object_lowest(cloud: &PointCloud, up: &Vector3<f64>) -> Option<f64> {
    cloud.extent_along(up).map(|e| e.0)
}

/// Collision check of a grasp's keypoints against the object's lowest point (unit `up`).
pub fn collision<F: Frame>(
    kp: &HandKeypoints<F>,
    object_lowest_m: f64,
    up: &Vector3<f64>,
    p: &CollisionParams,
) -> CollisionCheck {
    let mut lowest = up.dot(&kp.palm_center);
    for t in kp.tips() {
        lowest = lowest.min(up.dot(&t));
    }
    if p.include_palm_corners {
        for c in &kp.palm_corners {
            lowest = lowest.min(up.dot(c));
        }
    }
    CollisionCheck {
        hand_lowest_m: lowest,
        object_lowest_m,
        pass: lowest >= object_lowest_m - p.margin_m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grasp::{Grasp, WorldFrame};
    use crate::hand_kinematics::HandKinematics;
    use fastgrasp_core::HAND_DOF;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn robot_dir() -> Vector3<f64> {
        Vector3::new(0.0, -1.0, 0.0)
    }

    #[test]
    fn forward_reference_is_a_thumb_up_side_grasp() {
        let r = forward_reference(&robot_dir(), &Vector3::z());
        assert!(
            (r.column(0) - Vector3::x()).norm() < 1e-12,
            "fingers along +x (driving direction)"
        );
        assert!((r.column(1) - Vector3::z()).norm() < 1e-12, "thumb up");
        assert!(
            (-r.column(2) - Vector3::y()).norm() < 1e-12,
            "palm normal +y, toward the object"
        );
        assert!((r.determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn forward_grasp_passes_rear_and_upside_down_grasps_fail() {
        let p = ExecutabilityParams::default();
        let reference = forward_reference(&robot_dir(), &p.reference_thumb_dir);
        // The reference itself: 0° approach, 0° rotation.
        let c = executability(&reference, &robot_dir(), &reference, &p);
        assert!(c.pass && c.approach_angle_rad < 1e-9 && c.rotation_angle_rad < 1e-6);
        // Rear grasp: the hand on the far side, palm normal −y (toward the robot) → 180° approach.
        let rear = reference * Matrix3::from_columns(&[-Vector3::x(), Vector3::y(), -Vector3::z()]);
        let c = executability(&rear, &robot_dir(), &reference, &p);
        assert!(
            !c.pass && (c.approach_angle_rad - PI).abs() < 1e-9,
            "rear approach {} rad",
            c.approach_angle_rad
        );
        // Same approach but rolled 180° about it (thumb down): approach 0°, rotation 180° → rejected.
        let flipped =
            reference * Matrix3::from_columns(&[-Vector3::x(), -Vector3::y(), Vector3::z()]);
        let c = executability(&flipped, &robot_dir(), &reference, &p);
        assert!(!c.pass && c.approach_angle_rad < 1e-9 && (c.rotation_angle_rad - PI).abs() < 1e-6);
        // Rolled 80° about the approach: inside both bounds.
        let rolled = reference
            * nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 80f64.to_radians())
                .into_inner();
        assert!(executability(&rolled, &robot_dir(), &reference, &p).pass);
        // Tilted 70° off the approach (outside the 60° cone).
        let tilted = reference
            * nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), 70f64.to_radians())
                .into_inner();
        let c = executability(&tilted, &robot_dir(), &reference, &p);
        assert!(!c.pass && (c.approach_angle_rad - 70f64.to_radians()).abs() < 1e-9);
    }

    #[test]
    fn grasp_below_the_object_is_rejected_and_above_passes() {
        let mut k = HandKinematics::new().unwrap();
        // Object: a 4 cm cube resting on z = 0.75 (table height).
        let cloud = PointCloud::from_rows(&[
            [0.0, 0.5, 0.75],
            [0.04, 0.54, 0.79],
            [0.0, 0.54, 0.75],
            [0.04, 0.5, 0.79],
        ]);
        let up = Vector3::z();
        let low = object_lowest(&cloud, &up).unwrap();
        assert_eq!(low, 0.75);
        let p = CollisionParams::default();
        // Top-down grasp (palm normal −z) with the palm centre 2 cm above the top face: rot = 0.
        // The q = 0 tips are 1.95–2.2 cm below the palm origin, palm centre 3.5 cm below.
        let above = Grasp::<WorldFrame>::new(
            Vector3::new(0.02, 0.52, 0.79 + 0.055),
            [0.0; 3],
            [0.0; HAND_DOF],
        );
        let c = collision(&k.keypoints(&above).unwrap(), low, &up, &p);
        assert!(
            c.pass,
            "hand lowest {} m vs object lowest {} m",
            c.hand_lowest_m, low
        );
        // Same hand 10 cm lower: its palm centre is at 0.79 + 0.055 − 0.10 − 0.035 = 0.71 m < 0.75 m.
        let below = Grasp::<WorldFrame>::new(
            Vector3::new(0.02, 0.52, 0.79 + 0.055 - 0.10),
            [0.0; 3],
            [0.0; HAND_DOF],
        );
        let c = collision(&k.keypoints(&below).unwrap(), low, &up, &p);
        assert!(
            !c.pass && (c.hand_lowest_m - 0.71).abs() < 1e-9,
            "hand lowest {} m",
            c.hand_lowest_m
        );
        // A thumb-up side grasp with the palm centre at 0.77 m: the palm box reaches down to
        // 0.77 − 0.096 = 0.674 m, below the object's base → rejected with include_palm_corners.
        let side = Grasp::<WorldFrame>::new(
            Vector3::new(0.02, 0.47, 0.77),
            [FRAC_PI_2, 0.0, 0.0],
            [0.0; HAND_DOF],
        );
        let kp = k.keypoints(&side).unwrap();
        let strict = CollisionParams {
            include_palm_corners: true,
            ..Default::default()
        };
        assert!(
            !collision(&kp, low, &up, &strict).pass,
            "palm box reaches below the table"
        );
    }
}
