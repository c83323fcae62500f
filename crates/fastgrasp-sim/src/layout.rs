//! Robot layout: the MuJoCo ids and addresses of every joint, actuator, sensor, site and
//! geom group the task uses, resolved once per model by name (no magic indices elsewhere).

use fastgrasp_core::HAND_DOF;
use fastgrasp_core::{Error, Result};
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::MjtObjBase;

/// Arm joints that are actuated (CR5 joint 4 is locked, paper §III Robot Setup).
pub const ARM_JOINTS: [&str; 5] = ["j1", "j2", "j3", "j5", "j6"];
/// LEAP joints in qpos/actuator order (FACTS §2.1).
pub const HAND_JOINTS: [&str; HAND_DOF] = [
    "if_mcp", "if_rot", "if_pip", "if_dip", "mf_mcp", "mf_rot", "mf_pip", "mf_dip", "rf_mcp",
    "rf_rot", "rf_pip", "rf_dip", "th_cmc", "th_axl", "th_mcp", "th_ipl",
];
/// The 9 touch sensors: palm first, then (middle, distal) segments of index, middle, ring, thumb.
pub const TOUCH_SENSORS: [&str; 9] = [
    "t_palm", "t_if_md", "t_if_ds", "t_mf_md", "t_mf_ds", "t_rf_md", "t_rf_ds", "t_th_px",
    "t_th_ds",
];
/// Fingertip sites (index, middle, ring, thumb).
pub const TIP_SITES: [&str; 4] = ["if_tip", "mf_tip", "rf_tip", "th_tip"];

/// Which part of the scene a geom belongs to (for contact classification).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Part {
    Floor,
    Table,
    Object,
    Base,
    Arm,
    Hand,
}

/// Resolved ids/addresses of one compiled scene model.
#[derive(Debug, Clone)]
pub struct RobotLayout {
    /// qpos addresses of base x, y, yaw.
    pub base_qpos: [usize; 3],
    /// qvel addresses of base x, y, yaw.
    pub base_qvel: [usize; 3],
    pub arm_qpos: [usize; 5],
    pub arm_qvel: [usize; 5],
    pub hand_qpos: [usize; HAND_DOF],
    pub hand_qvel: [usize; HAND_DOF],
    /// Joint ranges (rad) of the arm and hand joints, in the order above.
    pub arm_range: [[f64; 2]; 5],
    pub hand_range: [[f64; 2]; HAND_DOF],
    /// Actuator ids: base forward, lateral, yaw rate.
    pub act_base: [usize; 3],
    pub act_arm: [usize; 5],
    pub act_hand: [usize; HAND_DOF],
    /// sensordata addresses of the 9 touch sensors.
    pub touch_adr: [usize; 9],
    pub site_tips: [usize; 4],
    pub site_palm_center: usize,
    pub site_flange: usize,
    pub camera_wrist: usize,
    pub body_base: usize,
    pub body_arm_base: usize,
    /// Shoulder (link2 origin): the arm-base point of the paper's arm radius r_arm.
    pub body_shoulder: usize,
    pub body_palm: usize,
    pub body_object: usize,
    pub body_table: usize,
    /// Mocap index of the table.
    pub mocap_table: usize,
    /// qpos/qvel addresses of the object's free joint (7 / 6 entries).
    pub object_qpos: usize,
    pub object_qvel: usize,
    /// Part of each geom (indexed by geom id).
    pub geom_part: Vec<Part>,
    /// Geom ids of the object.
    pub object_geoms: Vec<usize>,
    /// Per geom: a hand geom that is not on a finger (the palm, the mount); the fingers' geoms
    /// are `Part::Hand` with `false` here.
    pub geom_on_palm: Vec<bool>,
}

fn id(m: &MjModel, ty: MjtObjBase, name: &str) -> Result<usize> {
    m.name_to_id(ty, name).ok_or_else(|| Error::Model {
        name: "scene".into(),
        msg: format!("missing {ty:?} `{name}`"),
    })
}

fn joint_adr(m: &MjModel, name: &str) -> Result<(usize, usize, [f64; 2])> {
    let j = id(m, MjtObjBase::mjOBJ_JOINT, name)?;
    let f = m.ffi();
    // SAFETY: j < njnt (name_to_id succeeded); the arrays have njnt (resp. 2·njnt) entries.
    unsafe {
        let qa = *f.jnt_qposadr.add(j) as usize;
        let va = *f.jnt_dofadr.add(j) as usize;
        let r = [*f.jnt_range.add(2 * j), *f.jnt_range.add(2 * j + 1)];
        Ok((qa, va, r))
    }
}

impl RobotLayout {
    /// Resolve every name in a compiled scene model; errors name what is missing.
    pub fn new(m: &MjModel) -> Result<Self> {
        let f = m.ffi();
        let mut base_qpos = [0; 3];
        let mut base_qvel = [0; 3];
        for (i, n) in ["base_x", "base_y", "base_yaw"].iter().enumerate() {
            let (q, v, _) = joint_adr(m, n)?;
            base_qpos[i] = q;
            base_qvel[i] = v;
        }
        let mut arm_qpos = [0; 5];
        let mut arm_qvel = [0; 5];
        let mut arm_range = [[0.0; 2]; 5];
        let mut act_arm = [0; 5];
        for (i, n) in ARM_JOINTS.iter().enumerate() {
            let (q, v, r) = joint_adr(m, n)?;
            arm_qpos[i] = q;
            arm_qvel[i] = v;
            arm_range[i] = r;
            act_arm[i] = id(m, MjtObjBase::mjOBJ_ACTUATOR, &format!("a_{n}"))?;
        }
        let mut hand_qpos = [0; HAND_DOF];
        let mut hand_qvel = [0; HAND_DOF];
        let mut hand_range = [[0.0; 2]; HAND_DOF];
        let mut act_hand = [0; HAND_DOF];
        for (i, n) in HAND_JOINTS.iter().enumerate() {
            let (q, v, r) = joint_adr(m, n)?;
            hand_qpos[i] = q;
            hand_qvel[i] = v;
            hand_range[i] = r;
            act_hand[i] = id(m, MjtObjBase::mjOBJ_ACTUATOR, &format!("a_{n}"))?;
        }
        let act_base = [
            id(m, MjtObjBase::mjOBJ_ACTUATOR, "base_forward")?,
            id(m, MjtObjBase::mjOBJ_ACTUATOR, "base_lateral")?,
            id(m, MjtObjBase::mjOBJ_ACTUATOR, "base_yaw_rate")?,
        ];
        let mut touch_adr = [0; 9];
        for (i, n) in TOUCH_SENSORS.iter().enumerate() {
            let s = id(m, MjtObjBase::mjOBJ_SENSOR, n)?;
            // SAFETY: s < nsensor.
            touch_adr[i] = unsafe { *f.sensor_adr.add(s) } as usize;
        }
        let mut site_tips = [0; 4];
        for (i, n) in TIP_SITES.iter().enumerate() {
            site_tips[i] = id(m, MjtObjBase::mjOBJ_SITE, n)?;
        }
        let body_object = id(m, MjtObjBase::mjOBJ_BODY, "object")?;
        let body_table = id(m, MjtObjBase::mjOBJ_BODY, "table")?;
        let (object_qpos, object_qvel, _) = joint_adr(m, "object_free")?;
        // SAFETY: body ids are < nbody.
        let mocap_table = unsafe { *f.body_mocapid.add(body_table) };
        if mocap_table < 0 {
            return Err(Error::Model {
                name: "scene".into(),
                msg: "table must be a mocap body".into(),
            });
        }
        let body_base = id(m, MjtObjBase::mjOBJ_BODY, "base")?;
        let body_arm_base = id(m, MjtObjBase::mjOBJ_BODY, "cr5_base")?;
        let body_palm = id(m, MjtObjBase::mjOBJ_BODY, "palm")?;
        let body_mount = id(m, MjtObjBase::mjOBJ_BODY, "hand_mount")?;
        let ngeom = f.ngeom as usize;
        let nbody = f.nbody as usize;
        // Which bodies are in the hand subtree (hand_mount and below) / the arm / the base.
        let mut body_part = vec![Part::Floor; nbody];
        for b in 1..nbody {
            // SAFETY: b < nbody; body_parentid has nbody entries.
            let parent = unsafe { *f.body_parentid.add(b) } as usize;
            body_part[b] = if b == body_object {
                Part::Object
            } else if b == body_table {
                Part::Table
            } else if b == body_base {
                Part::Base
            } else if b == body_arm_base {
                Part::Arm
            } else if b == body_mount || b == body_palm {
                Part::Hand
            } else {
                body_part[parent]
            };
        }
        let mut geom_part = Vec::with_capacity(ngeom);
        let mut object_geoms = Vec::new();
        let mut geom_on_palm = Vec::with_capacity(ngeom);
        for g in 0..ngeom {
            // SAFETY: g < ngeom.
            let b = unsafe { *f.geom_bodyid.add(g) } as usize;
            let p = body_part[b];
            geom_on_palm.push(p == Part::Hand && (b == body_palm || b == body_mount));
            if p == Part::Object {
                object_geoms.push(g);
            }
            geom_part.push(p);
        }
        Ok(RobotLayout {
            geom_on_palm,
            base_qpos,
            base_qvel,
            arm_qpos,
            arm_qvel,
            hand_qpos,
            hand_qvel,
            arm_range,
            hand_range,
            act_base,
            act_arm,
            act_hand,
            touch_adr,
            site_tips,
            site_palm_center: id(m, MjtObjBase::mjOBJ_SITE, "palm_center")?,
            site_flange: id(m, MjtObjBase::mjOBJ_SITE, "flange")?,
            camera_wrist: id(m, MjtObjBase::mjOBJ_CAMERA, "wrist_cam")?,
            body_base,
            body_arm_base,
            body_shoulder: id(m, MjtObjBase::mjOBJ_BODY, "link2")?,
            body_palm,
            body_object,
            body_table,
            mocap_table: mocap_table as usize,
            object_qpos,
            object_qvel,
            geom_part,
            object_geoms,
        })
    }
}
