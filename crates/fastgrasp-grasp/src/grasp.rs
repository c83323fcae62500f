//! Grasp representation g = (pos, rot, qpos) of the LEAP hand, with the frame it is expressed in
//! carried in the type.
//!
//! A grasp is the pose of the `palm` body frame (URDF `palm_lower`; fingers along +x, thumb along
//! +y, palm normal −z at q = 0) in some frame `F`, plus the 16 hand joint angles.
//! Euler angles follow the project convention of [`fastgrasp_core::rotation`]
//! (fixed-axis XYZ = URDF rpy, `R = Rz(yaw)·Ry(pitch)·Rx(roll)`), 6-D = first two columns of `R`.

use std::fmt::Debug;
use std::marker::PhantomData;

use fastgrasp_core::rotation::{
    euler_from_matrix, matrix_from_euler, matrix_from_rot6d, rot6d_from_matrix,
};
use nalgebra::{Matrix3, Vector3};

/// Number of LEAP hand joints (defined in `fastgrasp_core`, re-exported here).
pub use fastgrasp_core::HAND_DOF;

/// The hand joint names in qpos order (the MJCF's joint names).
pub const HAND_JOINT_NAMES: [&str; HAND_DOF] = [
    "if_mcp", "if_rot", "if_pip", "if_dip", "mf_mcp", "mf_rot", "mf_pip", "mf_dip", "rf_mcp",
    "rf_rot", "rf_pip", "rf_dip", "th_cmc", "th_axl", "th_mcp", "th_ipl",
];

/// A coordinate frame marker (zero-sized); the name is used in error messages and docs.
pub trait Frame: Copy + Clone + Debug + Default + PartialEq + Send + Sync + 'static {
    /// Human-readable frame name.
    const NAME: &'static str;
}

/// The object frame (the CVAE's frame: the point cloud the candidates were sampled for).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ObjectFrame;
/// The MuJoCo world frame (z up; the robot drives along +x).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WorldFrame;
/// The robot (mobile base) frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RobotFrame;
/// The LEAP `palm` body frame itself (keypoints of [`crate::HandKinematics::palm_keypoints`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PalmFrame;

impl Frame for ObjectFrame {
    const NAME: &'static str = "object";
}
impl Frame for WorldFrame {
    const NAME: &'static str = "world";
}
impl Frame for RobotFrame {
    const NAME: &'static str = "robot";
}
impl Frame for PalmFrame {
    const NAME: &'static str = "palm";
}

/// Why a grasp is not usable (non-finite numbers).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraspError {
    /// A component is NaN or infinite.
    #[error(
        "grasp {field}[{index}] is not finite ({value}); every pos/rot/qpos entry must be a finite number"
    )]
    NotFinite {
        /// `pos`, `rot` or `qpos`.
        field: &'static str,
        /// Index inside that field.
        index: usize,
        /// The offending value.
        value: f64,
    },
}

/// A rigid transform taking coordinates in frame `A` to frame `B`: `x_B = rotation · x_A + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameTransform<A: Frame, B: Frame> {
    /// Rotation matrix (orientation of `A`'s axes expressed in `B`).
    pub rotation: Matrix3<f64>,
    /// Origin of `A` expressed in `B` (m).
    pub translation: Vector3<f64>,
    _frames: PhantomData<(A, B)>,
}

impl<A: Frame, B: Frame> FrameTransform<A, B> {
    /// Transform from a rotation matrix and a translation (m).
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
            _frames: PhantomData,
        }
    }

    /// The identity (the two frames coincide).
    pub fn identity() -> Self {
        Self::new(Matrix3::identity(), Vector3::zeros())
    }

    /// Map a point of `A` into `B`.
    pub fn point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// Map a free vector (direction) of `A` into `B` (rotation only).
    pub fn vector(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * v
    }

    /// The inverse transform `B → A`.
    pub fn inverse(&self) -> FrameTransform<B, A> {
        let rt = self.rotation.transpose();
        FrameTransform::new(rt, -(rt * self.translation))
    }

    /// `self` after `first`: `(C → A) then (A → B)` gives `C → B`.
    pub fn after<C: Frame>(&self, first: &FrameTransform<C, A>) -> FrameTransform<C, B> {
        FrameTransform::new(
            self.rotation * first.rotation,
            self.rotation * first.translation + self.translation,
        )
    }
}

/// A LEAP grasp in frame `F`: palm-frame pose plus joint angles.
///
/// # Shapes and units
/// `pos` (3, m) = origin of the `palm` body frame in `F`; `rot` (3, rad) = Euler (roll, pitch, yaw) of
/// the palm frame in `F`; `qpos` (16, rad) = hand joints in the documented order ([`HAND_JOINT_NAMES`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grasp<F: Frame> {
    /// Palm frame origin in `F` (m).
    pub pos: Vector3<f64>,
    /// Palm frame orientation in `F`, fixed-axis XYZ Euler (rad).
    pub rot: [f64; 3],
    /// Hand joint angles (rad), qpos order.
    pub qpos: [f64; HAND_DOF],
    _frame: PhantomData<F>,
}

impl<F: Frame> Grasp<F> {
    /// A grasp from position (m), Euler angles (rad) and joint angles (rad).
    pub fn new(pos: Vector3<f64>, rot: [f64; 3], qpos: [f64; HAND_DOF]) -> Self {
        Self {
            pos,
            rot,
            qpos,
            _frame: PhantomData,
        }
    }

    /// A grasp from a rotation matrix (orthonormal, palm axes in `F` as columns).
    pub fn from_matrix(pos: Vector3<f64>, rotation: &Matrix3<f64>, qpos: [f64; HAND_DOF]) -> Self {
        Self::new(pos, euler_from_matrix(rotation), qpos)
    }

    /// A grasp from the 6-D rotation representation (Gram–Schmidt; degenerate input → identity).
    pub fn from_rot6d(pos: Vector3<f64>, rot6d: [f64; 6], qpos: [f64; HAND_DOF]) -> Self {
        Self::from_matrix(pos, &matrix_from_rot6d(rot6d), qpos)
    }

    /// Rotation matrix of the palm frame in `F` (columns = palm x, y, z axes).
    pub fn rotation_matrix(&self) -> Matrix3<f64> {
        matrix_from_euler(self.rot)
    }

    /// 6-D rotation representation (first two columns of [`Self::rotation_matrix`]).
    pub fn rot6d(&self) -> [f64; 6] {
        rot6d_from_matrix(&self.rotation_matrix())
    }

    /// The palm → `F` transform of this grasp's hand pose.
    pub fn palm_to_frame(&self) -> FrameTransform<PalmFrame, F> {
        FrameTransform::new(self.rotation_matrix(), self.pos)
    }

    /// Unit palm normal in `F` = palm frame −z (points out of the palm into the grasp); this is the
    /// grasp's approach direction.
    pub fn palm_normal(&self) -> Vector3<f64> {
        -self.rotation_matrix().column(2).into_owned()
    }

    /// The same grasp expressed in frame `G`.
    pub fn to_frame<G: Frame>(&self, t: &FrameTransform<F, G>) -> Grasp<G> {
        let r = t.rotation * self.rotation_matrix();
        Grasp::from_matrix(t.point(&self.pos), &r, self.qpos)
    }

    /// Check that every number is finite (MuJoCo must never see NaN).
    pub fn validate(&self) -> Result<(), GraspError> {
        let fields: [(&'static str, &[f64]); 3] = [
            ("pos", self.pos.as_slice()),
            ("rot", &self.rot),
            ("qpos", &self.qpos),
        ];
        for (field, vals) in fields {
            if let Some((index, &value)) = vals.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(GraspError::NotFinite {
                    field,
                    index,
                    value,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix_and_rot6d_round_trip_preserve_the_rotation() {
        let g = Grasp::<ObjectFrame>::new(
            Vector3::new(0.1, -0.2, 0.3),
            [0.4, -0.7, 2.0],
            [0.1; HAND_DOF],
        );
        let m = g.rotation_matrix();
        let back = Grasp::<ObjectFrame>::from_matrix(g.pos, &m, g.qpos);
        assert!(
            (back.rotation_matrix() - m).norm() < 1e-12,
            "rotation drift {}",
            (back.rotation_matrix() - m).norm()
        );
        let six = Grasp::<ObjectFrame>::from_rot6d(g.pos, g.rot6d(), g.qpos);
        assert!((six.rotation_matrix() - m).norm() < 1e-12);
    }

    #[test]
    fn palm_normal_is_minus_z_of_the_palm_frame() {
        // rot = identity → normal (0,0,-1); roll π → normal (0,0,+1) (palm faces up).
        let g = Grasp::<WorldFrame>::new(Vector3::zeros(), [0.0; 3], [0.0; HAND_DOF]);
        assert!((g.palm_normal() - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
        let up = Grasp::<WorldFrame>::new(
            Vector3::zeros(),
            [std::f64::consts::PI, 0.0, 0.0],
            [0.0; HAND_DOF],
        );
        assert!((up.palm_normal() - Vector3::new(0.0, 0.0, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn frame_change_and_inverse_compose_to_identity() {
        let t = FrameTransform::<ObjectFrame, WorldFrame>::new(
            fastgrasp_core::rotation::matrix_from_euler([0.0, 0.0, 0.5]),
            Vector3::new(1.0, 2.0, 0.75),
        );
        let g = Grasp::<ObjectFrame>::new(
            Vector3::new(0.05, 0.0, 0.0),
            [0.1, 0.2, 0.3],
            [0.0; HAND_DOF],
        );
        let w = g.to_frame(&t);
        let expect = Vector3::new(1.0 + 0.05 * 0.5f64.cos(), 2.0 + 0.05 * 0.5f64.sin(), 0.75);
        assert!(
            (w.pos - expect).norm() < 1e-12,
            "world position {:?}",
            w.pos
        );
        let back = w.to_frame(&t.inverse());
        assert!((back.pos - g.pos).norm() < 1e-12);
        assert!((back.rotation_matrix() - g.rotation_matrix()).norm() < 1e-12);
        let id = t.inverse().after(&t);
        assert!(
            (id.rotation - Matrix3::identity()).norm() < 1e-12 && id.translation.norm() < 1e-12
        );
    }

    #[test]
    fn validate_names_the_non_finite_field() {
        let mut q = [0.0; HAND_DOF];
        q[5] = f64::NAN;
        let g = Grasp::<ObjectFrame>::new(Vector3::zeros(), [0.0; 3], q);
        match g.validate() {
            Err(GraspError::NotFinite { field, index, .. }) => {
                assert_eq!((field, index), ("qpos", 5))
            }
            other => panic!("expected NotFinite, got {other:?}"),
        }
    }
}
