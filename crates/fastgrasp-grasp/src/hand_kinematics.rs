//! LEAP hand keypoints (4 fingertips, palm centre, palm normal) from a grasp, by MuJoCo forward
//! kinematics (`mj_kinematics`) on the project's LEAP MJCF, reusing one `MjData`.
//!
//! The model is `assets/robot/leap_right_hand.xml` (the same blocks the whole-body robot splices), so
//! the keypoints share one source of truth with the simulator. Only the joint angles go through
//! MuJoCo: keypoints are read in the `palm` body frame and then placed with the grasp's palm pose
//! (`x_F = R(rot)·x_palm + pos`), which is exact because the palm is the hand's root body.

use std::sync::Arc;

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::MjtObjBase;
use nalgebra::{Matrix3, Vector3};

use crate::grasp::{Frame, Grasp, GraspError, HAND_DOF, HAND_JOINT_NAMES, PalmFrame};

/// The project's LEAP hand MJCF, embedded at compile time (one source of truth with the simulator).
pub const LEAP_HAND_MJCF: &str = include_str!("../../../assets/robot/leap_right_hand.xml");

/// Fingertip site names in keypoint order: index, middle, ring, thumb.
pub const TIP_SITES: [&str; 4] = ["if_tip", "mf_tip", "rf_tip", "th_tip"];
/// Palm centre site (centre of the palm's grasp-side face).
pub const PALM_CENTER_SITE: &str = "palm_center";
/// Palm body whose frame is the grasp frame.
pub const PALM_BODY: &str = "palm";
/// Palm collision box whose 8 corners [`HandKeypoints::palm_corners`] holds.
pub const PALM_GEOM: &str = "palm_col";

/// Errors of the kinematics layer.
#[derive(Debug, thiserror::Error)]
pub enum KinematicsError {
    /// The MJCF did not compile.
    #[error("the LEAP hand MJCF did not load: {0}")]
    Model(String),
    /// A site, body, geom or joint the keypoints need is missing from the MJCF.
    #[error(
        "the LEAP hand MJCF has no {kind} named `{name}`; use assets/robot/leap_right_hand.xml"
    )]
    Missing {
        /// `site`, `body`, `geom` or `joint`.
        kind: &'static str,
        /// The missing name.
        name: &'static str,
    },
    /// The grasp holds NaN/inf.
    #[error(transparent)]
    Grasp(#[from] GraspError),
}

/// Hand keypoints in frame `F`.
///
/// # Shapes and units
/// Every point is a 3-vector in m; `palm_normal` is a unit vector (palm frame −z, pointing out of
/// the palm into the grasp). `palm_corners` are the 8 corners of the palm collision box `palm_col`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandKeypoints<F: Frame> {
    /// Fingertip sites, order index, middle, ring (`if_tip`, `mf_tip`, `rf_tip`).
    pub fingers: [Vector3<f64>; 3],
    /// Thumb tip site `th_tip`.
    pub thumb: Vector3<f64>,
    /// Palm centre site `palm_center`.
    pub palm_center: Vector3<f64>,
    /// Unit palm normal (approach direction).
    pub palm_normal: Vector3<f64>,
    /// Corners of the palm collision box (m).
    pub palm_corners: [Vector3<f64>; 8],
    _frame: std::marker::PhantomData<F>,
}

impl<F: Frame> HandKeypoints<F> {
    /// Keypoints from their parts.
    pub fn new(
        fingers: [Vector3<f64>; 3],
        thumb: Vector3<f64>,
        palm_center: Vector3<f64>,
        palm_normal: Vector3<f64>,
        palm_corners: [Vector3<f64>; 8],
    ) -> Self {
        Self {
            fingers,
            thumb,
            palm_center,
            palm_normal,
            palm_corners,
            _frame: std::marker::PhantomData,
        }
    }

    /// The four fingertips, order index, middle, ring, thumb.
    pub fn tips(&self) -> [Vector3<f64>; 4] {
        [
            self.fingers[0],
            self.fingers[1],
            self.fingers[2],
            self.thumb,
        ]
    }

    /// Rigidly move palm-frame keypoints with `x = r·x_palm + t` into frame `G`.
    fn placed<G: Frame>(&self, r: &Matrix3<f64>, t: &Vector3<f64>) -> HandKeypoints<G> {
        let p = |v: &Vector3<f64>| r * v + t;
        HandKeypoints::new(
            self.fingers.map(|v| p(&v)),
            p(&self.thumb),
            p(&self.palm_center),
            r * self.palm_normal,
            self.palm_corners.map(|v| p(&v)),
        )
    }
}

/// Forward kinematics of the LEAP hand through MuJoCo; owns one `MjData` reused for every call.
pub struct HandKinematics {
    data: MjData<Arc<MjModel>>,
    qpos_adr: [usize; HAND_DOF],
    tip_sites: [usize; 4],
    palm_center_site: usize,
    palm_body: usize,
    palm_corners: [Vector3<f64>; 8],
}

impl HandKinematics {
    /// Load the embedded project MJCF ([`LEAP_HAND_MJCF`]).
    pub fn new() -> Result<Self, KinematicsError> {
        Self::from_xml(LEAP_HAND_MJCF)
    }

    /// Load a LEAP hand MJCF from a string (it must have the sites/joints named in this module).
    pub fn from_xml(xml: &str) -> Result<Self, KinematicsError> {
        let model =
            MjModel::from_xml_string(xml).map_err(|e| KinematicsError::Model(format!("{e}")))?;
        let model = Arc::new(model);
        let id = |kind: MjtObjBase, kname: &'static str, name: &'static str| {
            model
                .name_to_id(kind, name)
                .ok_or(KinematicsError::Missing { kind: kname, name })
        };
        let mut qpos_adr = [0usize; HAND_DOF];
        for (i, name) in HAND_JOINT_NAMES.iter().enumerate() {
            let j = id(MjtObjBase::mjOBJ_JOINT, "joint", name)?;
            qpos_adr[i] = model.jnt_qposadr()[j] as usize;
        }
        let mut tip_sites = [0usize; 4];
        for (i, name) in TIP_SITES.iter().enumerate() {
            tip_sites[i] = id(MjtObjBase::mjOBJ_SITE, "site", name)?;
        }
        let palm_center_site = id(MjtObjBase::mjOBJ_SITE, "site", PALM_CENTER_SITE)?;
        let palm_body = id(MjtObjBase::mjOBJ_BODY, "body", PALM_BODY)?;
        let palm_geom = id(MjtObjBase::mjOBJ_GEOM, "geom", PALM_GEOM)?;
        let half = model.geom_size()[palm_geom];
        let mut data = MjData::new(model.clone());
        data.kinematics();
        // Palm box corners in the palm frame, from the geom's world pose at the reference pose.
        let (pp, pr) = (
            Vector3::from(data.xpos()[palm_body]),
            Matrix3::from_row_slice(&data.xmat()[palm_body]),
        );
        let gp = Vector3::from(data.geom_xpos()[palm_geom]);
        let gr = Matrix3::from_row_slice(&data.geom_xmat()[palm_geom]);
        let mut palm_corners = [Vector3::zeros(); 8];
        for (c, corner) in palm_corners.iter_mut().enumerate() {
            let s = |b: usize| if c & (1 << b) == 0 { -1.0 } else { 1.0 };
            let local = Vector3::new(s(0) * half[0], s(1) * half[1], s(2) * half[2]);
            *corner = pr.transpose() * (gp + gr * local - pp);
        }
        Ok(Self {
            data,
            qpos_adr,
            tip_sites,
            palm_center_site,
            palm_body,
            palm_corners,
        })
    }

    /// Keypoints in the palm frame for hand joint angles `qpos` (rad, documented order).
    ///
    /// Runs `mj_kinematics` once; rejects non-finite input before MuJoCo sees it.
    pub fn palm_keypoints(
        &mut self,
        qpos: &[f64; HAND_DOF],
    ) -> Result<HandKeypoints<PalmFrame>, KinematicsError> {
        if let Some((index, &value)) = qpos.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(GraspError::NotFinite {
                field: "qpos",
                index,
                value,
            }
            .into());
        }
        {
            let q = self.data.qpos_mut();
            for (i, &adr) in self.qpos_adr.iter().enumerate() {
                q[adr] = qpos[i];
            }
        }
        self.data.kinematics();
        let pp = Vector3::from(self.data.xpos()[self.palm_body]);
        let prt = Matrix3::from_row_slice(&self.data.xmat()[self.palm_body]).transpose();
        let site = |s: usize| prt * (Vector3::from(self.data.site_xpos()[s]) - pp);
        Ok(HandKeypoints::new(
            [
                site(self.tip_sites[0]),
                site(self.tip_sites[1]),
                site(self.tip_sites[2]),
            ],
            site(self.tip_sites[3]),
            site(self.palm_center_site),
            Vector3::new(0.0, 0.0, -1.0),
            self.palm_corners,
        ))
    }

    /// Keypoints of grasp `g` in the grasp's frame `F`.
    pub fn keypoints<F: Frame>(
        &mut self,
        g: &Grasp<F>,
    ) -> Result<HandKeypoints<F>, KinematicsError> {
        g.validate()?;
        let local = self.palm_keypoints(&g.qpos)?;
        Ok(local.placed(&g.rotation_matrix(), &g.pos))
    }

    /// Keypoints of many grasps; `out` is cleared and refilled (no allocation once it has capacity).
    /// Stops at the first invalid grasp and returns its error (with `out` holding the ones before).
    pub fn keypoints_batch<F: Frame>(
        &mut self,
        grasps: &[Grasp<F>],
        out: &mut Vec<HandKeypoints<F>>,
    ) -> Result<(), KinematicsError> {
        out.clear();
        out.reserve(grasps.len());
        for g in grasps {
            out.push(self.keypoints(g)?);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grasp::ObjectFrame;

    /// FACTS §2.5, q = 0, palm frame (m).
    const FACTS_Q0: [[f64; 3]; 4] = [
        [0.1322, 0.0076, -0.0195],
        [0.1321, -0.0378, -0.0195],
        [0.1321, -0.0832, -0.0195],
        [-0.0823, 0.1367, -0.0219],
    ];

    #[test]
    fn q0_fingertips_match_facts_within_2mm() {
        let mut k = HandKinematics::new().unwrap();
        let kp = k.palm_keypoints(&[0.0; HAND_DOF]).unwrap();
        for (i, tip) in kp.tips().iter().enumerate() {
            let err = (tip - Vector3::from(FACTS_Q0[i])).norm();
            assert!(
                err < 2e-3,
                "tip {} at {:?} is {:.4} m from FACTS {:?}",
                TIP_SITES[i],
                tip,
                err,
                FACTS_Q0[i]
            );
        }
        assert!((kp.palm_center - Vector3::new(-0.049, -0.0355, -0.035)).norm() < 1e-9);
    }

    #[test]
    fn home_key_fingertips_match_facts_within_2mm() {
        // FACTS §2.5 "home" key: fingers (0.8, 0, 0.8, 0.8), thumb (0.8, 0.8, 0.8, 0).
        let mut q = [0.0; HAND_DOF];
        for f in 0..3 {
            q[4 * f] = 0.8;
            q[4 * f + 2] = 0.8;
            q[4 * f + 3] = 0.8;
        }
        q[12] = 0.8;
        q[13] = 0.8;
        q[14] = 0.8;
        let facts = [
            [-0.0085, 0.0076, -0.1272],
            [-0.0086, -0.0378, -0.1272],
            [-0.0086, -0.0832, -0.1272],
            [-0.0292, 0.0328, -0.1357],
        ];
        let mut k = HandKinematics::new().unwrap();
        let kp = k.palm_keypoints(&q).unwrap();
        for (i, tip) in kp.tips().iter().enumerate() {
            let err = (tip - Vector3::from(facts[i])).norm();
            assert!(
                err < 2e-3,
                "home tip {} at {:?} is {:.4} m from FACTS",
                TIP_SITES[i],
                tip,
                err
            );
        }
    }

    #[test]
    fn grasp_pose_places_the_palm_frame_keypoints() {
        let mut k = HandKinematics::new().unwrap();
        let local = k.palm_keypoints(&[0.0; HAND_DOF]).unwrap();
        // yaw = π/2: palm x → world y. Index tip (0.1322, 0.0076, ..) → (−0.0076, 0.1322, ..) + pos.
        let g = Grasp::<ObjectFrame>::new(
            Vector3::new(1.0, 2.0, 3.0),
            [0.0, 0.0, std::f64::consts::FRAC_PI_2],
            [0.0; HAND_DOF],
        );
        let kp = k.keypoints(&g).unwrap();
        let expect = Vector3::new(
            1.0 - local.fingers[0].y,
            2.0 + local.fingers[0].x,
            3.0 + local.fingers[0].z,
        );
        assert!(
            (kp.fingers[0] - expect).norm() < 1e-12,
            "index tip {:?} expected {:?}",
            kp.fingers[0],
            expect
        );
        assert!((kp.palm_normal - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12);
    }

    #[test]
    fn flexion_curls_tips_toward_the_grasp_side_and_nan_is_rejected() {
        let mut k = HandKinematics::new().unwrap();
        let mut q = [0.0; HAND_DOF];
        q[0] = 1.0; // index mcp flexion
        let kp = k.palm_keypoints(&q).unwrap();
        assert!(
            kp.fingers[0].z < -0.05,
            "flexed index tip z = {} m, expected well below the palm",
            kp.fingers[0].z
        );
        q[3] = f64::NAN;
        assert!(k.palm_keypoints(&q).is_err());
    }

    #[test]
    fn palm_box_corners_span_the_palm_collision_box() {
        let mut k = HandKinematics::new().unwrap();
        let kp = k.palm_keypoints(&[0.0; HAND_DOF]).unwrap();
        let zmin = kp
            .palm_corners
            .iter()
            .map(|c| c.z)
            .fold(f64::INFINITY, f64::min);
        let xmin = kp
            .palm_corners
            .iter()
            .map(|c| c.x)
            .fold(f64::INFINITY, f64::min);
        // palm_col: pos (−0.049, −0.0355, −0.0115), half (0.051, 0.0605, 0.0235).
        assert!(
            (zmin + 0.035).abs() < 1e-9 && (xmin + 0.100).abs() < 1e-9,
            "zmin {zmin} xmin {xmin}"
        );
    }
}
