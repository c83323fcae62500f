//! The robot's state as its own sensors give it, for the scripted controllers a deployed loop
//! runs (the reach follower under a modifiers policy, docs/deploy.md "demonstrator on the
//! robot"): the kinematic model of the robot is posed at the measured joint angles and base
//! pose, so the palm, the camera and the hand's lowest point come from the same MJCF the
//! simulator uses; the object is what perception saw (the episode's cloud, the tracked centre),
//! never a simulator body. [`StateView::robot`](crate::StateView::robot) reads it.

use std::sync::Arc;

use fastgrasp_core::{HAND_DOF, Result};
use fastgrasp_sim::mujoco_rs::prelude::*;
use fastgrasp_sim::{RobotLayout, TableGeometry};
use nalgebra::{Matrix3, Vector3};

use crate::actions::Commands;
use crate::config::EnvConfig;
use crate::guidance::PerceivedCloud;
use crate::model_bank::{CompiledScene, ModelBank};
use crate::observation::Measurements;

/// Where the kinematic model parks its placeholder object (world z, m): far below the floor,
/// so nothing of the robot or the table ever touches it.
const PARKED_OBJECT_Z: f64 = -10.0;

/// The robot (arm, hand, base) and the table, posed from measurements.
pub struct RobotState {
    scene: Arc<CompiledScene>,
    data: MjData<Box<MjModel>>,
    cfg: EnvConfig,
    table_top: f64,
    touch: [bool; 9],
    sent: Commands,
    /// The episode's perceived cloud (world, m) and the camera position it was seen from.
    cloud: Option<(PerceivedCloud, [f64; 3])>,
    /// The tracked object centre (world, m), from the last measurement.
    object: [f64; 3],
}

impl RobotState {
    /// The kinematic model of the robot `cfg.robot` describes (joint-4 lock included) beside
    /// a table whose top is at `cfg.scene`'s mean height until [`Self::set_table_top`]; the
    /// robot at home, base at the origin. Errors name the robot model.
    pub fn new(cfg: &EnvConfig) -> Result<Self> {
        let probe = fastgrasp_sim::primitives::probe_object();
        let bank = ModelBank::for_robot(vec![probe], TableGeometry::default(), &cfg.robot)?;
        let scene = bank.scene(0)?;
        let data = MjData::new(Box::new(scene.model.clone()));
        let h = cfg.scene.table_height;
        let mut s = RobotState {
            scene,
            data,
            cfg: cfg.clone(),
            table_top: 0.5 * (h[0] + h[1]),
            touch: [false; 9],
            sent: Commands {
                arm: cfg.robot.arm_home,
                ..Default::default()
            },
            cloud: None,
            object: [0.0; 3],
        };
        let m = Measurements {
            q_arm: cfg.robot.arm_home,
            ..Default::default()
        };
        s.set_table_top(s.table_top);
        s.update(&m, &s.sent.clone());
        Ok(s)
    }

    /// Place the table top at `z` (world, m), where the env puts the table in x and y
    /// (`cfg.scene`: centred on the object region, near edge at `table_near_edge_y`).
    pub fn set_table_top(&mut self, z: f64) {
        self.table_top = z;
        let sc = &self.cfg.scene;
        let l = &self.scene.layout;
        let tx = 0.5 * (sc.object_x[0] + sc.object_x[1]);
        let ty = sc.table_near_edge_y + TableGeometry::default().half_y;
        self.data.mocap_pos_mut()[l.mocap_table] = [tx, ty, z];
    }

    /// The episode's perceived cloud (world, m) and the camera position it was captured from
    /// (world, m); `None` forgets it.
    pub fn set_cloud(&mut self, cloud: Option<(PerceivedCloud, [f64; 3])>) {
        self.cloud = cloud;
    }

    /// Pose the model at `m` (joint angles, base pose x, y, yaw) and keep its touch bits, the
    /// tracked object (wrist-camera frame → world) and the commands last sent; then the
    /// kinematics and the hand–table contacts the model predicts are recomputed.
    pub fn update(&mut self, m: &Measurements, sent: &Commands) {
        let l = &self.scene.layout;
        {
            let q = self.data.qpos_mut();
            for i in 0..3 {
                q[l.base_qpos[i]] = m.base_pose[i];
            }
            for i in 0..5 {
                q[l.arm_qpos[i]] = m.q_arm[i];
            }
            for i in 0..HAND_DOF {
                q[l.hand_qpos[i]] = m.q_hand[i];
            }
            let a = l.object_qpos;
            q[a..a + 7].copy_from_slice(&[0.0, 0.0, PARKED_OBJECT_Z, 1.0, 0.0, 0.0, 0.0]);
        }
        self.data.qvel_mut().fill(0.0);
        self.data.fwd_position();
        self.touch = m.contacts;
        self.sent = *sent;
        let d = &self.data;
        let cam_p = Vector3::from(d.cam_xpos()[l.camera_wrist]);
        let cam_r = Matrix3::from_row_slice(&d.cam_xmat()[l.camera_wrist]);
        self.object = (cam_p + cam_r * Vector3::from(m.obj_cam)).into();
    }

    /// The wrist camera's position now (world, m).
    pub fn camera_pos(&self) -> [f64; 3] {
        self.data.cam_xpos()[self.scene.layout.camera_wrist]
    }

    /// A view for [`crate::Controller`]s.
    pub fn view(&self) -> crate::controller::StateView<'_> {
        crate::controller::StateView::robot(self)
    }

    pub(crate) fn data(&self) -> &MjData<Box<MjModel>> {
        &self.data
    }
    pub(crate) fn layout(&self) -> &RobotLayout {
        &self.scene.layout
    }
    pub(crate) fn config(&self) -> &EnvConfig {
        &self.cfg
    }
    pub(crate) fn table_top(&self) -> f64 {
        self.table_top
    }
    pub(crate) fn touch(&self) -> [bool; 9] {
        self.touch
    }
    pub(crate) fn sent(&self) -> &Commands {
        &self.sent
    }
    pub(crate) fn object(&self) -> [f64; 3] {
        self.object
    }
    pub(crate) fn cloud(&self) -> Option<(&PerceivedCloud, [f64; 3])> {
        self.cloud.as_ref().map(|(c, e)| (c, *e))
    }
}
