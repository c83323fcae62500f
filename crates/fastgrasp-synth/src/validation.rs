//! MuJoCo validation of a grasp, the DexGraspNet / DexGraspBench protocol: the hand fixed in
//! space (palm welded at the world origin, `fastgrasp_sim::robot_mjcf::fixed_hand_scene_xml`),
//! the object free, the LEAP position actuators driven to the squeeze targets
//! ([`crate::squeeze`]); after a settling period an external force `m·a` (a = 9.81 m/s², equal to
//! gravity) acts on the object along +x, −x, +y, −y, +z, −z of the object frame in turn, each
//! from the same initial state. Valid if the object's frame origin ends less than
//! `max_displacement_m` from its start in all six tests and the initial hand–object
//! penetration (MuJoCo contact depth) and self-penetration are below `max_penetration_m`.
//! Physics = the FastGrasp env's (`<option>` of `fastgrasp_robot.xml`, LEAP actuators and geoms,
//! object geoms with `OBJECT_GEOM_ATTRS`).

use std::sync::Arc;

use fastgrasp_core::{ObjectModel, SeedStream, seeded_rng};
use fastgrasp_grasp::{Grasp, HAND_DOF, HAND_JOINT_NAMES, ObjectFrame};
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::MjtObjBase;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::SynthError;
use crate::hand::{HAND_GEOMS, HandModel};
use crate::squeeze::squeeze_targets;
use crate::surface::ObjectSurface;

/// Validation thresholds and timings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ValidationParams {
    /// Largest object displacement at the end of each of the six tests (m; DexGraspNet 2 cm).
    pub max_displacement_m: f64,
    /// Largest initial hand–object penetration and self-penetration (m).
    pub max_penetration_m: f64,
    /// Squeeze depth: pad targets this far inside the object (m).
    pub squeeze_m: f64,
    /// Damping of the squeeze least squares (m).
    pub squeeze_damping_m: f64,
    /// Settling time under the squeeze, before the force (s).
    pub settle_s: f64,
    /// Time the force acts (s).
    pub hold_s: f64,
    /// Acceleration of the test force `m·a` (m/s²; 9.81 = gravity).
    pub accel_m_s2: f64,
}

impl Default for ValidationParams {
    fn default() -> Self {
        ValidationParams {
            max_displacement_m: 0.02,
            max_penetration_m: 0.002,
            squeeze_m: 0.01,
            squeeze_damping_m: 0.01,
            settle_s: 0.2,
            hold_s: 0.8,
            accel_m_s2: 9.81,
        }
    }
}

impl ValidationParams {
    /// Reject values MuJoCo or the test cannot use.
    pub fn validate(&self) -> Result<(), SynthError> {
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        for (k, v) in [
            ("validation.max_displacement_m", self.max_displacement_m),
            ("validation.max_penetration_m", self.max_penetration_m),
            ("validation.squeeze_m", self.squeeze_m),
            ("validation.squeeze_damping_m", self.squeeze_damping_m),
            ("validation.settle_s", self.settle_s),
            ("validation.accel_m_s2", self.accel_m_s2),
        ] {
            if !ok(v) {
                return Err(SynthError::config(k, "must be finite and >= 0"));
            }
        }
        if !(self.hold_s.is_finite() && self.hold_s > 0.0 && self.hold_s + self.settle_s <= 60.0) {
            return Err(SynthError::config(
                "validation.hold_s",
                "must be > 0 s with settle_s + hold_s <= 60 s",
            ));
        }
        Ok(())
    }
}

/// Why a grasp failed (or `Valid`); codes are stored in the dataset (`fail_reason`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum FailReason {
    /// Passed every test.
    Valid,
    /// NaN / infinite pose or joints.
    InvalidInput,
    /// Initial hand–object penetration above the bound.
    Penetration,
    /// Hand self-penetration above the bound.
    SelfPenetration,
    /// The simulation produced non-finite or exploding state.
    Diverged,
    /// The object moved more than the threshold under the force along this direction
    /// (0..6 = +x, −x, +y, −y, +z, −z of the object frame): the first failing test.
    Slip(u8),
}

impl FailReason {
    /// Every reason in code order.
    pub const ALL: [FailReason; 10] = [
        FailReason::Valid,
        FailReason::InvalidInput,
        FailReason::Penetration,
        FailReason::SelfPenetration,
        FailReason::Diverged,
        FailReason::Slip(0),
        FailReason::Slip(1),
        FailReason::Slip(2),
        FailReason::Slip(3),
        FailReason::Slip(4),
    ];

    /// All reasons including the last slip direction, in code order.
    pub fn all() -> Vec<FailReason> {
        let mut v = Self::ALL.to_vec();
        v.push(FailReason::Slip(5));
        v
    }

    /// Integer code (0 = valid).
    pub fn code(&self) -> i32 {
        match self {
            FailReason::Valid => 0,
            FailReason::InvalidInput => 1,
            FailReason::Penetration => 2,
            FailReason::SelfPenetration => 3,
            FailReason::Diverged => 4,
            FailReason::Slip(d) => 5 + *d as i32,
        }
    }

    /// Name in the manifest.
    pub fn name(&self) -> &'static str {
        match self {
            FailReason::Valid => "valid",
            FailReason::InvalidInput => "invalid_input",
            FailReason::Penetration => "penetration",
            FailReason::SelfPenetration => "self_penetration",
            FailReason::Diverged => "diverged",
            FailReason::Slip(0) => "slip_+x",
            FailReason::Slip(1) => "slip_-x",
            FailReason::Slip(2) => "slip_+y",
            FailReason::Slip(3) => "slip_-y",
            FailReason::Slip(4) => "slip_+z",
            FailReason::Slip(_) => "slip_-z",
        }
    }

    /// The reason of a code, if any.
    pub fn from_code(code: i32) -> Option<FailReason> {
        Self::all().into_iter().find(|r| r.code() == code)
    }
}

/// The outcome of one validation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValidationResult {
    /// Passed all six tests and the penetration bounds.
    pub valid: bool,
    /// Why not (or `Valid`).
    pub fail_reason: FailReason,
    /// Deepest initial hand–object penetration (mm), MuJoCo contact depth.
    pub penetration_mm: f64,
    /// Largest end-of-test displacement over the tests run (mm); NaN when none ran.
    pub max_displacement_mm: f64,
    /// Largest displacement at the end of the settling phase over the tests run (mm):
    /// how far the squeeze alone moved the object (diagnostic).
    pub settle_displacement_mm: f64,
    /// Deepest self-penetration of the sphere proxies (mm).
    pub self_penetration_mm: f64,
    /// The squeeze targets used (rad).
    pub squeeze: [f64; HAND_DOF],
}

/// Diagnostic outcome of [`Validator::diagnose`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnosis {
    /// End displacement of each test +x, −x, +y, −y, +z, −z (m; NaN = diverged).
    pub displacement_m: [f64; 6],
    /// Displacement after the settling phase alone (m).
    pub settle_m: f64,
    /// Contacts per finger (index, middle, ring, thumb, palm) at the grasp under the squeeze
    /// targets, before any step.
    pub contacts_start: [usize; 5],
    /// Contacts per finger at the end of the settling phase.
    pub contacts_settled: [usize; 5],
}

/// One hand–object contact of the validation scene at a grasp (palm frame = the scene's world).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandContact {
    /// Index of the hand geom in [`HAND_GEOMS`].
    pub geom: usize,
    /// Contact point (m, palm frame).
    pub pos: Vector3<f64>,
    /// Unit direction the hand geom must move to separate from the object (palm frame).
    pub out: Vector3<f64>,
    /// Penetration depth (m, > 0 when penetrating).
    pub depth: f64,
}

/// A compiled fixed-hand scene for one object, reused for every grasp on it.
pub struct Validator {
    params: ValidationParams,
    data: MjData<Arc<MjModel>>,
    /// The state at the end of the settling phase, shared by the six directional tests.
    settled: MjData<Arc<MjModel>>,
    hand: HandModel,
    surface: ObjectSurface,
    hand_qpos: [usize; HAND_DOF],
    hand_ctrl: [usize; HAND_DOF],
    object_body: usize,
    object_qpos: usize,
    object_qvel: usize,
    object_geoms: Vec<bool>,
    hand_geoms: Vec<bool>,
    /// Model geom id → index in [`HAND_GEOMS`].
    hand_geom_index: Vec<Option<usize>>,
    mass: f64,
}

impl Validator {
    /// Compile the fixed-hand scene for `object` (its mesh is checked first; MuJoCo never sees
    /// invalid input).
    pub fn new(object: &ObjectModel, params: &ValidationParams) -> Result<Validator, SynthError> {
        params.validate()?;
        let mut rng = seeded_rng(0, SeedStream::Misc, 0x5EED_0BAD);
        let surface = ObjectSurface::new(object, 4096, 0.01, &mut rng)?;
        let xml = fastgrasp_sim::robot_mjcf::fixed_hand_scene_xml(object)
            .map_err(|e| SynthError::object(&object.id, e.to_string()))?;
        let model = MjModel::from_xml_string(&xml).map_err(|e| SynthError::Model {
            name: format!("fixed hand + {}", object.id),
            msg: format!("{e}"),
        })?;
        let model = Arc::new(model);
        let missing = |kind: &str, name: &str| SynthError::Model {
            name: format!("fixed hand + {}", object.id),
            msg: format!("no {kind} `{name}`"),
        };
        let mut hand_qpos = [0; HAND_DOF];
        let mut hand_ctrl = [0; HAND_DOF];
        for (i, n) in HAND_JOINT_NAMES.iter().enumerate() {
            let j = model
                .name_to_id(MjtObjBase::mjOBJ_JOINT, n)
                .ok_or_else(|| missing("joint", n))?;
            hand_qpos[i] = model.jnt_qposadr()[j] as usize;
            let an = format!("a_{n}");
            hand_ctrl[i] = model
                .name_to_id(MjtObjBase::mjOBJ_ACTUATOR, &an)
                .ok_or_else(|| missing("actuator", &an))?;
        }
        let object_body = model
            .name_to_id(MjtObjBase::mjOBJ_BODY, "object")
            .ok_or_else(|| missing("body", "object"))?;
        let fj = model
            .name_to_id(MjtObjBase::mjOBJ_JOINT, "object_free")
            .ok_or_else(|| missing("joint", "object_free"))?;
        let object_qpos = model.jnt_qposadr()[fj] as usize;
        let object_qvel = model.jnt_dofadr()[fj] as usize;
        let ngeom = model.geom_bodyid().len();
        let object_geoms: Vec<bool> = (0..ngeom)
            .map(|g| model.geom_bodyid()[g] as usize == object_body)
            .collect();
        let hand_geoms: Vec<bool> = (0..ngeom)
            .map(|g| !object_geoms[g] && model.geom_contype()[g] != 0)
            .collect();
        let hand_geom_index: Vec<Option<usize>> = (0..ngeom)
            .map(|g| {
                let name = model.id_to_name(MjtObjBase::mjOBJ_GEOM, g)?;
                HAND_GEOMS.iter().position(|(n, _)| *n == name)
            })
            .collect();
        let mass = model.body_subtreemass()[object_body];
        if !(mass.is_finite() && mass > 0.0) {
            return Err(SynthError::object(
                &object.id,
                "compiled object mass is not > 0; give its geoms mass or density",
            ));
        }
        let data = MjData::new(model.clone());
        let settled = MjData::new(model.clone());
        Ok(Validator {
            params: params.clone(),
            data,
            settled,
            hand: HandModel::new()?,
            surface,
            hand_qpos,
            hand_ctrl,
            object_body,
            object_qpos,
            object_qvel,
            object_geoms,
            hand_geoms,
            hand_geom_index,
            mass,
        })
    }

    /// The object's mass in the compiled model (kg).
    pub fn object_mass_kg(&self) -> f64 {
        self.mass
    }

    /// Put the hand at `q` (targets `ctrl`) and the object at the inverse grasp pose, at rest.
    fn set_state(&mut self, g: &Grasp<ObjectFrame>, ctrl: &[f64; HAND_DOF]) {
        self.data.reset();
        let r_o = g.rotation_matrix().transpose();
        let p_o = -(r_o * g.pos);
        let quat = UnitQuaternion::from_matrix(&r_o);
        {
            let qp = self.data.qpos_mut();
            for (i, &a) in self.hand_qpos.iter().enumerate() {
                qp[a] = g.qpos[i];
            }
            let o = self.object_qpos;
            qp[o..o + 3].copy_from_slice(p_o.as_slice());
            qp[o + 3] = quat.w;
            qp[o + 4] = quat.i;
            qp[o + 5] = quat.j;
            qp[o + 6] = quat.k;
        }
        {
            let c = self.data.ctrl_mut();
            for (i, &a) in self.hand_ctrl.iter().enumerate() {
                c[a] = ctrl[i];
            }
        }
        self.data.forward();
    }

    /// Deepest hand–object contact penetration in the current state (m, ≥ 0).
    fn penetration(&self) -> f64 {
        let mut pen: f64 = 0.0;
        for c in self.data.contact() {
            let (a, b) = (c.geom1 as usize, c.geom2 as usize);
            let ho = (self.object_geoms[a] && self.hand_geoms[b])
                || (self.object_geoms[b] && self.hand_geoms[a]);
            if ho {
                pen = pen.max(-c.dist);
            }
        }
        pen
    }

    /// Hand–object contacts at grasp `g` (joints as given): `(hand geom id, depth m)`, for
    /// diagnostics.
    pub fn contacts_at(&mut self, g: &Grasp<ObjectFrame>) -> Vec<(String, f64)> {
        self.set_state(g, &g.qpos);
        let m = self.data.model().clone();
        self.data
            .contact()
            .iter()
            .filter_map(|c| {
                let (a, b) = (c.geom1 as usize, c.geom2 as usize);
                let h = if self.object_geoms[a] { b } else { a };
                let name = m
                    .id_to_name(MjtObjBase::mjOBJ_GEOM, h)
                    .unwrap_or("?")
                    .to_string();
                (self.object_geoms[a] || self.object_geoms[b]).then_some((name, -c.dist))
            })
            .collect()
    }

    /// Hand–object contacts of the validation scene at grasp `g` (hand at `g.qpos`): the same
    /// collision geometry and depths as the validation's penetration check, used by the
    /// penetration-resolution stage ([`crate::resolve`]).
    pub fn hand_contacts(&mut self, g: &Grasp<ObjectFrame>) -> Vec<HandContact> {
        self.set_state(g, &g.qpos);
        let mut out = Vec::new();
        for c in self.data.contact() {
            let (a, b) = (c.geom1 as usize, c.geom2 as usize);
            // MuJoCo's contact normal points from geom1 to geom2.
            let n = Vector3::new(c.frame[0], c.frame[1], c.frame[2]);
            let (h, dir) = if self.object_geoms[a] && self.hand_geoms[b] {
                (b, n)
            } else if self.object_geoms[b] && self.hand_geoms[a] {
                (a, -n)
            } else {
                continue;
            };
            let Some(geom) = self.hand_geom_index[h] else {
                continue;
            };
            out.push(HandContact {
                geom,
                pos: Vector3::from(c.pos),
                out: dir,
                depth: -c.dist,
            });
        }
        out
    }

    /// Run one directional test from the initial state; returns the end displacement (m) or
    /// `None` when the state diverged.
    fn shake(
        &mut self,
        g: &Grasp<ObjectFrame>,
        ctrl: &[f64; HAND_DOF],
        dir_world: &Vector3<f64>,
    ) -> Option<(f64, f64)> {
        let (start, settled) = self.settle(g, ctrl)?;
        self.hold(&start, dir_world).map(|d| (d, settled))
    }

    /// Physics steps of the settling and of the force phase.
    fn phase_steps(&self) -> (usize, usize) {
        let dt = self.data.model().opt().timestep;
        (
            (self.params.settle_s / dt).round() as usize,
            (self.params.hold_s / dt).round() as usize,
        )
    }

    /// Whether the object's velocity is still finite and below 50 (m/s, rad/s).
    fn sane(&self) -> bool {
        let v = &self.data.qvel()[self.object_qvel..self.object_qvel + 6];
        !v.iter().any(|x| !x.is_finite() || x.abs() > 50.0)
    }

    /// The settling phase of every directional test (it is the same for all six): the grasp's
    /// initial state, `settle_s` under the squeeze targets `ctrl`, the end state kept in
    /// `self.settled`. Returns the object's start position (world, m) and how far it moved
    /// (m), or `None` when the state diverged.
    fn settle(
        &mut self,
        g: &Grasp<ObjectFrame>,
        ctrl: &[f64; HAND_DOF],
    ) -> Option<(Vector3<f64>, f64)> {
        self.set_state(g, ctrl);
        let start = Vector3::from(self.data.xpos()[self.object_body]);
        let (settle, _) = self.phase_steps();
        for k in 0..settle {
            self.data.step();
            if k % 48 == 0 && !self.sane() {
                return None;
            }
        }
        let settled = (Vector3::from(self.data.xpos()[self.object_body]) - start).norm();
        self.data
            .copy_to(&mut self.settled)
            .expect("validator data of one model");
        Some((start, settled))
    }

    /// The force phase of one directional test from the settled state: `hold_s` with the
    /// external force m·a along `dir_world`; the object's end displacement from `start` (m) or
    /// `None` when the state diverged. Bit for bit the same as running the settling again
    /// (`mj_copyData` copies the whole state, warm start included).
    fn hold(&mut self, start: &Vector3<f64>, dir_world: &Vector3<f64>) -> Option<f64> {
        self.settled
            .copy_to(&mut self.data)
            .expect("validator data of one model");
        let (settle, hold) = self.phase_steps();
        let f = dir_world * (self.mass * self.params.accel_m_s2);
        self.data.xfrc_applied_mut()[self.object_body] = [f.x, f.y, f.z, 0.0, 0.0, 0.0];
        for k in settle..settle + hold {
            self.data.step();
            if k % 48 == 0 && !self.sane() {
                return None;
            }
        }
        let end = Vector3::from(self.data.xpos()[self.object_body]);
        let d = (end - start).norm();
        d.is_finite().then_some(d)
    }

    /// Fingers (0 index, 1 middle, 2 ring, 3 thumb, 4 palm) touching the object in the
    /// current state, as a count of contacts per finger (diagnostic).
    fn finger_contacts(&self) -> [usize; 5] {
        let mut n = [0usize; 5];
        for c in self.data.contact() {
            let (a, b) = (c.geom1 as usize, c.geom2 as usize);
            let h = if self.object_geoms[a] && self.hand_geoms[b] {
                b
            } else if self.object_geoms[b] && self.hand_geoms[a] {
                a
            } else {
                continue;
            };
            if let Some(k) = self.hand_geom_index[h] {
                n[HAND_GEOMS[k].1] += 1;
            }
        }
        n
    }

    /// Diagnostic of grasp `g` (not used by the validation): every one of the six tests run
    /// (no early exit), each returning the end displacement (m, NaN when diverged), and the
    /// contacts per finger ([`Self::finger_contacts`] order) at the start and at the end of
    /// the settling phase.
    pub fn diagnose(&mut self, g: &Grasp<ObjectFrame>) -> Diagnosis {
        let squeeze = squeeze_targets(
            &mut self.hand,
            &self.surface,
            g,
            self.params.squeeze_m,
            self.params.squeeze_damping_m,
        );
        self.set_state(g, &squeeze);
        let contacts_start = self.finger_contacts();
        let dt = self.data.model().opt().timestep;
        let settle = (self.params.settle_s / dt).round() as usize;
        let start = Vector3::from(self.data.xpos()[self.object_body]);
        for _ in 0..settle {
            self.data.step();
        }
        let contacts_settled = self.finger_contacts();
        let settle_m = (Vector3::from(self.data.xpos()[self.object_body]) - start).norm();
        let r_o: Matrix3<f64> = g.rotation_matrix().transpose();
        let mut disp = [f64::NAN; 6];
        for (d, out) in disp.iter_mut().enumerate() {
            let mut axis = Vector3::zeros();
            axis[d / 2] = if d % 2 == 0 { 1.0 } else { -1.0 };
            if let Some((m, _)) = self.shake(g, &squeeze, &(r_o * axis)) {
                *out = m;
            }
        }
        Diagnosis {
            displacement_m: disp,
            settle_m,
            contacts_start,
            contacts_settled,
        }
    }

    /// Validate grasp `g` (palm pose in the object frame + joints).
    pub fn validate(&mut self, g: &Grasp<ObjectFrame>) -> ValidationResult {
        let mut res = ValidationResult {
            valid: false,
            fail_reason: FailReason::InvalidInput,
            penetration_mm: f64::NAN,
            max_displacement_mm: f64::NAN,
            settle_displacement_mm: f64::NAN,
            self_penetration_mm: f64::NAN,
            squeeze: g.qpos,
        };
        if g.validate().is_err() || g.pos.norm() > 10.0 {
            return res;
        }
        let shape = self.hand.shape(&g.qpos);
        res.self_penetration_mm = self.hand.self_penetration(&shape).1 * 1e3;
        let squeeze = squeeze_targets(
            &mut self.hand,
            &self.surface,
            g,
            self.params.squeeze_m,
            self.params.squeeze_damping_m,
        );
        res.squeeze = squeeze;
        self.set_state(g, &squeeze);
        res.penetration_mm = self.penetration() * 1e3;
        let bound_mm = self.params.max_penetration_m * 1e3;
        if res.penetration_mm > bound_mm {
            res.fail_reason = FailReason::Penetration;
            return res;
        }
        if res.self_penetration_mm > bound_mm {
            res.fail_reason = FailReason::SelfPenetration;
            return res;
        }
        let r_o: Matrix3<f64> = g.rotation_matrix().transpose();
        let mut max_d: f64 = 0.0;
        // One settling phase for the six tests (each starts from its end state).
        let Some((start, settled)) = self.settle(g, &squeeze) else {
            res.fail_reason = FailReason::Diverged;
            return res;
        };
        res.settle_displacement_mm = settled * 1e3;
        for d in 0..6u8 {
            let mut axis = Vector3::zeros();
            axis[(d / 2) as usize] = if d % 2 == 0 { 1.0 } else { -1.0 };
            let dir = r_o * axis;
            match self.hold(&start, &dir) {
                None => {
                    res.fail_reason = FailReason::Diverged;
                    res.max_displacement_mm = if max_d > 0.0 { max_d * 1e3 } else { f64::NAN };
                    return res;
                }
                Some(disp) => {
                    max_d = max_d.max(disp);
                    if disp > self.params.max_displacement_m {
                        res.fail_reason = FailReason::Slip(d);
                        res.max_displacement_mm = max_d * 1e3;
                        return res;
                    }
                }
            }
        }
        res.max_displacement_mm = max_d * 1e3;
        res.valid = true;
        res.fail_reason = FailReason::Valid;
        res
    }
}
