//! Whole-body reachability of a grasp (paper §IV-C executability: "grasps requiring the arm to
//! circumvent the object" are filtered): is there an arm configuration, with the base on its
//! straight driving path, at which the palm reaches the pre-grasp and the grasp pose without an
//! unintended contact?
//!
//! The robot is the env's own compiled scene (same MJCF, same joint-4 lock, the table where the
//! env puts it). The base drives along world +x at y = 0, yaw 0, so its x is free and its y and
//! yaw are fixed; the arm joints j1 j2 j3 j5 j6 are limited to the action box
//! `arm_home ± arm_action_half_range` intersected with the joint ranges (what the policy and the
//! demonstrators can command). Six unknowns (base x + 5 joints) meet the six-dimensional palm
//! pose: damped least-squares IK over MuJoCo's palm Jacobian from several starts, first at the
//! pre-grasp (palm `pregrasp_standoff_m` back along the palm normal, hand open or pre-shaped,
//! `pregrasp_hand_fraction`), then at the grasp from that solution (hand at the grasp's
//! joints), then optionally along the descent between them (`descent_checks`). At each pose the contacts of the
//! robot are checked with MuJoCo's collision detection: arm, base and palm must not touch the
//! table, the floor or themselves; a finger may touch the table by at most
//! `finger_table_depth_m` at the grasp (docs/decisions.md "reach"). The object is moved out of
//! the scene: touching it is what a grasp does.

use fastgrasp_core::HAND_DOF;
use fastgrasp_sim::mujoco_rs::prelude::*;
use fastgrasp_sim::mujoco_rs::wrappers::mj_model::MjtObjBase;
use fastgrasp_sim::{Part, RobotLayout};
use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};
use serde::Serialize;

use crate::config::EnvConfig;
use crate::model_bank::CompiledScene;

/// Reachability parameters (m, rad).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReachParams {
    /// Pre-grasp stand-off: the palm this far back along its normal from the grasp (m); the
    /// guided demonstrator's `pregrasp_standoff` (0.12 m).
    pub pregrasp_standoff_m: f64,
    /// Largest palm position error of an accepted IK solution (m).
    pub pos_tol_m: f64,
    /// Largest palm rotation error of an accepted IK solution (rad).
    pub rot_tol_rad: f64,
    /// IK iterations per start (a start also stops when its residual stops falling).
    pub max_iters: u32,
    /// IK starts tried per pose: the candidate starts (home posture and its j1, elbow and
    /// wrist variants) ranked by their initial residual, best first.
    pub starts: usize,
    /// Damping λ of the least-squares step (m-equivalent; rotation rows weighted by
    /// `rot_weight_m`).
    pub damping: f64,
    /// Length that converts a rotation error to a position-like error in the IK rows (m/rad).
    pub rot_weight_m: f64,
    /// Largest change of one unknown per iteration (m or rad).
    pub max_step: f64,
    /// Deepest finger–table penetration accepted at the grasp (m): fingertips brushing the
    /// table under a top-down grasp of a thin object (decisions.md "reach").
    pub finger_table_depth_m: f64,
    /// Hand posture at the pre-grasp and along the descent, as a fraction of the grasp's
    /// joints (0 = open). The reach follower comes in pre-shaped (its `preshape_fraction`), so
    /// its check uses the same posture: an open hand clears the table where a half-closed
    /// thumb does not (docs/decisions.md "reach").
    pub pregrasp_hand_fraction: f64,
    /// Intermediate poses checked on the straight descent from the pre-grasp to the grasp
    /// (hand pre-shaped, no finger–table contact; the last one is the grasp pose itself with
    /// the pre-shaped hand, fingers at most `finger_table_depth_m` into the table); 0 = the
    /// pre-grasp and the grasp only.
    pub descent_checks: u32,
}

impl Default for ReachParams {
    fn default() -> Self {
        ReachParams {
            pregrasp_standoff_m: 0.12,
            pos_tol_m: 0.005,
            rot_tol_rad: 0.05,
            max_iters: 60,
            starts: 8,
            damping: 0.01,
            rot_weight_m: 0.1,
            max_step: 0.25,
            finger_table_depth_m: 0.002,
            pregrasp_hand_fraction: 0.0,
            descent_checks: 0,
        }
    }
}

impl ReachParams {
    /// Ranges: every length finite and ≥ 0, tolerances > 0, at least one iteration.
    pub fn validate(&self) -> fastgrasp_core::Result<()> {
        use fastgrasp_core::Error;
        for (k, v) in [
            ("reach.pregrasp_standoff_m", self.pregrasp_standoff_m),
            ("reach.finger_table_depth_m", self.finger_table_depth_m),
            ("reach.pregrasp_hand_fraction", self.pregrasp_hand_fraction),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::config(
                    k,
                    format!("must be finite and >= 0, got {v}"),
                ));
            }
        }
        for (k, v) in [
            ("reach.pos_tol_m", self.pos_tol_m),
            ("reach.rot_tol_rad", self.rot_tol_rad),
            ("reach.damping", self.damping),
            ("reach.rot_weight_m", self.rot_weight_m),
            ("reach.max_step", self.max_step),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::config(k, format!("must be finite and > 0, got {v}")));
            }
        }
        if self.max_iters == 0 || self.max_iters > 10_000 {
            return Err(Error::config("reach.max_iters", "must be in 1..=10000"));
        }
        if self.pregrasp_hand_fraction > 1.0 {
            return Err(Error::config(
                "reach.pregrasp_hand_fraction",
                format!("must be in [0, 1], got {}", self.pregrasp_hand_fraction),
            ));
        }
        if self.descent_checks > 64 {
            return Err(Error::config("reach.descent_checks", "must be in 0..=64"));
        }
        if self.starts == 0 || self.starts > 64 {
            return Err(Error::config("reach.starts", "must be in 1..=64"));
        }
        Ok(())
    }
}

/// A grasp pose to reach, world frame: palm-frame origin (m), palm → world rotation, hand
/// joints (rad, LEAP order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspPose {
    pub pos: Vector3<f64>,
    pub rot: Matrix3<f64>,
    pub qpos: [f64; HAND_DOF],
}

/// Why a grasp is not reachable (or that it is).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReachVerdict {
    Reachable,
    /// No arm configuration inside the action box puts the palm at the pre-grasp pose.
    PregraspOutOfReach,
    /// The pre-grasp is reached but not the grasp.
    GraspOutOfReach,
    /// An unintended contact at the pre-grasp pose.
    PregraspCollision,
    /// An unintended contact at the grasp pose.
    GraspCollision,
}

impl ReachVerdict {
    pub fn as_str(&self) -> &'static str {
        match self {
            ReachVerdict::Reachable => "reachable",
            ReachVerdict::PregraspOutOfReach => "pregrasp_out_of_reach",
            ReachVerdict::GraspOutOfReach => "grasp_out_of_reach",
            ReachVerdict::PregraspCollision => "pregrasp_collision",
            ReachVerdict::GraspCollision => "grasp_collision",
        }
    }
}

/// One IK solution: base x on the path (m), arm joints j1 j2 j3 j5 j6 (rad), residuals.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ArmSolution {
    pub base_x: f64,
    pub q_arm: [f64; 5],
    pub pos_err_m: f64,
    pub rot_err_rad: f64,
}

/// The answer for one grasp.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReachResult {
    pub verdict: ReachVerdict,
    pub reachable: bool,
    pub pregrasp: Option<ArmSolution>,
    pub grasp: Option<ArmSolution>,
    /// The first unintended contact (`"arm-table"`, `"palm-table"`, `"finger-table 4.1 mm"` …).
    pub contact: Option<String>,
}

/// Reachability checker over one compiled scene (one `MjData`; reuse it for many grasps).
pub struct Reacher {
    data: MjData<Box<MjModel>>,
    layout: RobotLayout,
    /// Lower/upper bounds of base x and the 5 arm joints.
    lo: [f64; 6],
    hi: [f64; 6],
    home: [f64; 5],
    params: ReachParams,
    /// Body id of each geom (classifies hand geoms into palm / finger).
    geom_body: Vec<usize>,
}

impl Reacher {
    /// A checker for `scene` (compiled by a bank whose joint-4 lock is `cfg.robot`'s) with the
    /// table top at `table_top` (m) where the env puts the table.
    pub fn new(
        scene: &CompiledScene,
        cfg: &EnvConfig,
        table_top: f64,
        params: ReachParams,
    ) -> fastgrasp_core::Result<Self> {
        params.validate()?;
        if !table_top.is_finite() {
            return Err(fastgrasp_core::Error::config(
                "table_top",
                format!("must be finite, got {table_top}"),
            ));
        }
        let layout = scene.layout.clone();
        let mut data = MjData::new(Box::new(scene.model.clone()));
        let sc = &cfg.scene;
        let tx = 0.5 * (sc.object_x[0] + sc.object_x[1]);
        let half_y = {
            // The table's half width, read back from the compiled geom (m).
            let g = scene
                .layout
                .geom_part
                .iter()
                .position(|p| *p == Part::Table)
                .unwrap_or(0);
            scene.model.geom_size()[g][1]
        };
        data.mocap_pos_mut()[layout.mocap_table] = [tx, sc.table_near_edge_y + half_y, table_top];
        // Object out of the scene (grasps touch it on purpose).
        let a = layout.object_qpos;
        data.qpos_mut()[a..a + 3].copy_from_slice(&[tx, -20.0, -20.0]);
        // Base x: from 1 m behind the start to 2 m past the farthest object (m).
        let mut lo = [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let mut hi = [sc.object_x[1] + 2.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        for i in 0..5 {
            let r = layout.arm_range[i];
            let h = cfg.robot.arm_home[i];
            let w = cfg.robot.arm_action_half_range[i];
            lo[1 + i] = r[0].max(h - w);
            hi[1 + i] = r[1].min(h + w);
        }
        let nb = scene.model.ffi().ngeom as usize;
        let f = scene.model.ffi();
        // SAFETY: geom_bodyid has ngeom entries.
        let geom_body = (0..nb)
            .map(|g| unsafe { *f.geom_bodyid.add(g) as usize })
            .collect();
        Ok(Reacher {
            data,
            layout,
            lo,
            hi,
            home: cfg.robot.arm_home,
            params,
            geom_body,
        })
    }

    pub fn params(&self) -> &ReachParams {
        &self.params
    }

    /// The checker's MuJoCo data posed at `sol` with the hand at `hand` and the object back at
    /// `object_pos` (m) / `object_quat` (w x y z), after `mj_forward` (for pictures).
    pub fn posed(
        &mut self,
        sol: &ArmSolution,
        hand: &[f64; HAND_DOF],
        object_pos: [f64; 3],
        object_quat: [f64; 4],
    ) -> &mut MjData<Box<MjModel>> {
        self.set_config(sol, hand);
        let a = self.layout.object_qpos;
        let q = self.data.qpos_mut();
        q[a..a + 3].copy_from_slice(&object_pos);
        q[a + 3..a + 7].copy_from_slice(&object_quat);
        self.data.forward();
        &mut self.data
    }

    /// Render the robot at the reached grasp `sol` (hand at `pose.qpos`), the object back at
    /// `object_pos` (m) turned `yaw` (rad) about z, into a PNG of two `size`-pixel views: the
    /// whole body from behind-left and a close-up of the hand (`grasp reach --png`,
    /// `cvae eval --pictures`).
    pub fn picture(
        &mut self,
        sol: &ArmSolution,
        pose: &GraspPose,
        object_pos: Vector3<f64>,
        yaw: f64,
        size: u32,
        png: &std::path::Path,
    ) -> fastgrasp_core::Result<()> {
        let quat = [(0.5 * yaw).cos(), 0.0, 0.0, (0.5 * yaw).sin()];
        let data = self.posed(sol, &pose.qpos, object_pos.into(), quat);
        let look = [pose.pos.x, pose.pos.y, pose.pos.z - 0.05];
        let views = [
            fastgrasp_sim::snapshot::View {
                lookat: look,
                distance: 1.1,
                azimuth: 210.0,
                elevation: -20.0,
            },
            fastgrasp_sim::snapshot::View {
                lookat: look,
                distance: 0.45,
                azimuth: 300.0,
                elevation: -30.0,
            },
        ];
        fastgrasp_sim::snapshot::render_views(data, &views, size, size, png)
    }

    /// One IK solve with the base held at `base_x` (m): the arm joints (warm-started at
    /// `warm`, inside the action box) that put the palm closest to (`pos`, `rot`) with the hand
    /// at `hand`. For controllers that track a pose while the base drives on.
    pub fn track(
        &mut self,
        pos: &Vector3<f64>,
        rot: &Matrix3<f64>,
        hand: &[f64; HAND_DOF],
        base_x: f64,
        warm: [f64; 5],
    ) -> ArmSolution {
        let (lo0, hi0) = (self.lo[0], self.hi[0]);
        self.lo[0] = base_x;
        self.hi[0] = base_x;
        let s0 = ArmSolution {
            base_x,
            q_arm: warm,
            pos_err_m: f64::INFINITY,
            rot_err_rad: f64::INFINITY,
        };
        let s = self.iterate(s0, pos, rot, hand);
        self.lo[0] = lo0;
        self.hi[0] = hi0;
        s
    }

    /// Is `g` reachable (pre-grasp, then grasp)? Deterministic. IK runs from several starts
    /// (elbow and wrist variants of the home posture); each accepted pre-grasp solution without
    /// an unintended contact is tried as the warm start of the grasp, whose own solutions are
    /// tried in turn, until a collision-free pair is found.
    pub fn check(&mut self, g: &GraspPose) -> ReachResult {
        let p = self.params.clone();
        // Pre-grasp: back along the palm normal (the grasp normal is −z of the palm frame).
        let pre_pos = g.pos + g.rot.column(2) * p.pregrasp_standoff_m;
        let open: [f64; HAND_DOF] = std::array::from_fn(|i| p.pregrasp_hand_fraction * g.qpos[i]);
        let mut best_pre: Option<ArmSolution> = None;
        let mut first_contact: Option<(ReachVerdict, ArmSolution, Option<ArmSolution>, String)> =
            None;
        let mut best_grasp: Option<(ArmSolution, ArmSolution)> = None;
        for s0 in self.starts(&pre_pos, &g.rot, &open, None) {
            let pre = self.iterate(s0, &pre_pos, &g.rot, &open);
            if !self.accepts(&pre) {
                if best_pre.is_none_or(|b| self.score(&pre) < self.score(&b)) {
                    best_pre = Some(pre);
                }
                continue;
            }
            self.set_config(&pre, &open);
            if let Some(c) = self.unintended_contact(false) {
                if first_contact.is_none() {
                    first_contact = Some((ReachVerdict::PregraspCollision, pre, None, c));
                }
                continue;
            }
            best_pre = Some(pre);
            for s1 in self.starts(&g.pos, &g.rot, &g.qpos, Some(&pre)) {
                let grasp = self.iterate(s1, &g.pos, &g.rot, &g.qpos);
                if !self.accepts(&grasp) {
                    if best_grasp.is_none_or(|(_, b)| self.score(&grasp) < self.score(&b)) {
                        best_grasp = Some((pre, grasp));
                    }
                    continue;
                }
                self.set_config(&grasp, &g.qpos);
                let contact = self
                    .unintended_contact(true)
                    .or_else(|| self.descent_contact(&pre, &pre_pos, g, &open));
                match contact {
                    None => {
                        return ReachResult {
                            verdict: ReachVerdict::Reachable,
                            reachable: true,
                            pregrasp: Some(pre),
                            grasp: Some(grasp),
                            contact: None,
                        };
                    }
                    Some(c) => {
                        if first_contact
                            .as_ref()
                            .is_none_or(|f| f.0 == ReachVerdict::PregraspCollision)
                        {
                            first_contact =
                                Some((ReachVerdict::GraspCollision, pre, Some(grasp), c));
                        }
                    }
                }
            }
        }
        if let Some((verdict, pre, grasp, c)) = first_contact {
            return ReachResult {
                verdict,
                reachable: false,
                pregrasp: Some(pre),
                grasp,
                contact: Some(c),
            };
        }
        match best_grasp {
            Some((pre, grasp)) => ReachResult {
                verdict: ReachVerdict::GraspOutOfReach,
                reachable: false,
                pregrasp: Some(pre),
                grasp: Some(grasp),
                contact: None,
            },
            None => ReachResult {
                verdict: ReachVerdict::PregraspOutOfReach,
                reachable: false,
                pregrasp: best_pre,
                grasp: None,
                contact: None,
            },
        }
    }

    /// The first unintended contact (or a pose out of reach) on the descent from the pre-grasp
    /// solution `pre` to `g` with the hand at `hand`: `descent_checks` poses evenly spaced
    /// along the straight line, the last at `g` itself; each solved from the previous one.
    fn descent_contact(
        &mut self,
        pre: &ArmSolution,
        pre_pos: &Vector3<f64>,
        g: &GraspPose,
        hand: &[f64; HAND_DOF],
    ) -> Option<String> {
        let n = self.params.descent_checks;
        let mut s = *pre;
        for k in 1..=n {
            let w = k as f64 / n as f64;
            let pos = pre_pos + (g.pos - pre_pos) * w;
            s = self.iterate(s, &pos, &g.rot, hand);
            if !self.accepts(&s) {
                return Some(format!("descent {k}/{n} out of reach"));
            }
            self.set_config(&s, hand);
            // Fingers may rest on the table only where the grasp itself puts them.
            if let Some(c) = self.unintended_contact(k == n) {
                return Some(format!("descent {k}/{n}: {c}"));
            }
        }
        None
    }

    /// Weighted residual of a solution (m).
    fn score(&self, s: &ArmSolution) -> f64 {
        s.pos_err_m + self.params.rot_weight_m * s.rot_err_rad
    }

    /// IK starts: the warm start (when given), then the home posture with the base placed so
    /// the palm's x matches `pos`, and its elbow (j2/j3) and wrist (j5 pitch, j6 roll) variants.
    fn starts(
        &mut self,
        pos: &Vector3<f64>,
        rot: &Matrix3<f64>,
        hand: &[f64; HAND_DOF],
        warm: Option<&ArmSolution>,
    ) -> Vec<ArmSolution> {
        let mut starts: Vec<ArmSolution> = Vec::with_capacity(16);
        if let Some(w) = warm {
            starts.push(*w);
        }
        let mut home = ArmSolution {
            base_x: 0.0,
            q_arm: self.home,
            pos_err_m: f64::INFINITY,
            rot_err_rad: f64::INFINITY,
        };
        self.set_config(&home, hand);
        let palm_x = self.data.xpos()[self.layout.body_palm][0];
        home.base_x = (pos.x - palm_x).clamp(self.lo[0], self.hi[0]);
        let mut cands: Vec<(f64, ArmSolution)> = Vec::with_capacity(45);
        for d1 in [0.0, -0.8, 0.8, -1.57, 1.57] {
            for (d2, d3) in [(0.0, 0.0), (-0.8, 0.8), (0.5, -0.6)] {
                for d5 in [0.0, 1.2, -1.2] {
                    let mut s = home;
                    for (i, d) in [(0, d1), (1, d2), (2, d3), (3, d5)] {
                        s.q_arm[i] = (s.q_arm[i] + d).clamp(self.lo[1 + i], self.hi[1 + i]);
                    }
                    // Place the base so the palm's x matches at this start.
                    self.set_config(&s, hand);
                    let px = self.data.xpos()[self.layout.body_palm][0];
                    s.base_x = (s.base_x + pos.x - px).clamp(self.lo[0], self.hi[0]);
                    cands.push((0.0, s));
                }
            }
        }
        for c in cands.iter_mut() {
            self.set_config(&c.1, hand);
            let (e_p, e_r) = self.palm_error(pos, rot);
            c.0 = e_p.norm() + self.params.rot_weight_m * e_r.norm();
        }
        cands.sort_by(|a, b| a.0.total_cmp(&b.0));
        starts.extend(cands.into_iter().take(self.params.starts).map(|c| c.1));
        starts
    }

    fn accepts(&self, s: &ArmSolution) -> bool {
        s.pos_err_m <= self.params.pos_tol_m && s.rot_err_rad <= self.params.rot_tol_rad
    }

    /// Write base x, the arm joints and the hand joints into qpos and run the kinematics.
    fn set_config(&mut self, s: &ArmSolution, hand: &[f64; HAND_DOF]) {
        let l = &self.layout;
        let q = self.data.qpos_mut();
        q[l.base_qpos[0]] = s.base_x;
        q[l.base_qpos[1]] = 0.0;
        q[l.base_qpos[2]] = 0.0;
        for i in 0..5 {
            q[l.arm_qpos[i]] = s.q_arm[i];
        }
        for i in 0..HAND_DOF {
            let r = l.hand_range[i];
            q[l.hand_qpos[i]] = hand[i].clamp(r[0], r[1]);
        }
        self.data.kinematics();
        self.data.com_pos();
    }

    /// Palm pose error (position m, rotation axis-angle rad, world) at the current state.
    fn palm_error(&self, pos: &Vector3<f64>, rot: &Matrix3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let l = &self.layout;
        let p = Vector3::from(self.data.xpos()[l.body_palm]);
        let r = Matrix3::from_row_slice(&self.data.xmat()[l.body_palm]);
        let e_r = Rotation3::from_matrix_unchecked(rot * r.transpose()).scaled_axis();
        (pos - p, e_r)
    }

    fn iterate(
        &mut self,
        mut s: ArmSolution,
        pos: &Vector3<f64>,
        rot: &Matrix3<f64>,
        hand: &[f64; HAND_DOF],
    ) -> ArmSolution {
        let p = self.params.clone();
        // The ids this loop reads, copied once (no per-call clone of the layout's vectors).
        let body_palm = self.layout.body_palm;
        let cols = [
            self.layout.base_qvel[0],
            self.layout.arm_qvel[0],
            self.layout.arm_qvel[1],
            self.layout.arm_qvel[2],
            self.layout.arm_qvel[3],
            self.layout.arm_qvel[4],
        ];
        let nv = self.data.qvel().len();
        let mut last = f64::INFINITY;
        let mut stalled = 0;
        for _ in 0..p.max_iters {
            self.set_config(&s, hand);
            let (e_p, e_r) = self.palm_error(pos, rot);
            s.pos_err_m = e_p.norm();
            s.rot_err_rad = e_r.norm();
            if s.pos_err_m < 0.2 * p.pos_tol_m && s.rot_err_rad < 0.2 * p.rot_tol_rad {
                break;
            }
            // Stop a start whose residual no longer falls (a joint-limit or workspace edge).
            let score = s.pos_err_m + p.rot_weight_m * s.rot_err_rad;
            if score > 0.99 * last {
                stalled += 1;
                if stalled >= 5 {
                    break;
                }
            } else {
                stalled = 0;
            }
            last = last.min(score);
            let palm = self.data.xpos()[body_palm];
            let (jp, jr) = self.data.jac(true, true, &palm, body_palm);
            let mut j = Matrix6::<f64>::zeros();
            // A base held in place (`track`) contributes no column.
            let skip_base = self.lo[0] == self.hi[0];
            for (c, &v) in cols.iter().enumerate() {
                if c == 0 && skip_base {
                    continue;
                }
                for r in 0..3 {
                    j[(r, c)] = jp[r * nv + v];
                    j[(r + 3, c)] = jr[r * nv + v] * p.rot_weight_m;
                }
            }
            let e = Vector6::new(
                e_p.x,
                e_p.y,
                e_p.z,
                e_r.x * p.rot_weight_m,
                e_r.y * p.rot_weight_m,
                e_r.z * p.rot_weight_m,
            );
            let a = j * j.transpose() + Matrix6::identity() * (p.damping * p.damping);
            let Some(x) = a.cholesky().map(|c| c.solve(&e)) else {
                break;
            };
            let mut du = j.transpose() * x;
            let m = du.amax();
            if m > p.max_step {
                du *= p.max_step / m;
            }
            s.base_x = (s.base_x + du[0]).clamp(self.lo[0], self.hi[0]);
            for i in 0..5 {
                s.q_arm[i] = (s.q_arm[i] + du[1 + i]).clamp(self.lo[1 + i], self.hi[1 + i]);
            }
        }
        self.set_config(&s, hand);
        let (e_p, e_r) = self.palm_error(pos, rot);
        s.pos_err_m = e_p.norm();
        s.rot_err_rad = e_r.norm();
        s
    }

    /// The first unintended contact of the robot at the current configuration: any contact of
    /// the base or the arm with anything, of the palm with the table, floor or arm, and (at the
    /// grasp, `grasp = true`) of a finger with the table deeper than `finger_table_depth_m`
    /// (at the pre-grasp any finger–table contact counts).
    fn unintended_contact(&mut self, grasp: bool) -> Option<String> {
        self.data.collision();
        let l = &self.layout;
        let tol = if grasp {
            self.params.finger_table_depth_m
        } else {
            0.0
        };
        for c in self.data.contact() {
            if c.exclude != 0 {
                continue;
            }
            let (g1, g2) = (c.geom1 as usize, c.geom2 as usize);
            let name = |g: usize| match l.geom_part[g] {
                Part::Hand if self.geom_body[g] == l.body_palm => "palm",
                Part::Hand => "finger",
                Part::Arm => "arm",
                Part::Base => "base",
                Part::Table => "table",
                Part::Floor => "floor",
                Part::Object => "object",
            };
            let (a, b) = (name(g1), name(g2));
            let pair = |x: &str, y: &str| (a == x && b == y) || (a == y && b == x);
            if a == "object" || b == "object" {
                continue;
            }
            if pair("finger", "table") {
                let depth = -c.dist;
                if depth > tol {
                    return Some(format!("finger-table {:.1} mm", depth * 1000.0));
                }
                continue;
            }
            if pair("finger", "finger") || pair("finger", "palm") || pair("palm", "palm") {
                // The hand's own posture (synthesis checks self-penetration).
                continue;
            }
            if pair("base", "floor") {
                continue;
            }
            let gname = |g: usize| {
                self.data
                    .model()
                    .id_to_name(MjtObjBase::mjOBJ_GEOM, g)
                    .unwrap_or("?")
                    .to_string()
            };
            return Some(format!("{a}-{b} ({}, {})", gname(g1), gname(g2)));
        }
        None
    }
}

/// Reach checks for any object (scenes compiled on first use per object id, with the joint-4
/// lock of `cfg.robot`): the grasp pipeline's reach filter (`[pipeline.select.reach]`).
pub struct ReachFilter {
    cfg: EnvConfig,
    params: ReachParams,
    scenes: std::sync::Mutex<std::collections::HashMap<String, std::sync::Arc<CompiledScene>>>,
}

impl ReachFilter {
    pub fn new(cfg: EnvConfig, params: ReachParams) -> fastgrasp_core::Result<Self> {
        params.validate()?;
        cfg.validate()?;
        Ok(ReachFilter {
            cfg,
            params,
            scenes: Default::default(),
        })
    }

    pub fn params(&self) -> &ReachParams {
        &self.params
    }

    /// A checker for `object` resting on a table whose top is at `table_top` (m).
    pub fn reacher(
        &self,
        object: &fastgrasp_core::ObjectModel,
        table_top: f64,
    ) -> fastgrasp_core::Result<Reacher> {
        let cached = self
            .scenes
            .lock()
            .map_err(|e| fastgrasp_core::Error::Other(format!("reach scene cache: {e}")))?
            .get(&object.id)
            .cloned();
        let scene = match cached {
            Some(s) => s,
            None => {
                let s = std::sync::Arc::new(CompiledScene::compile(
                    object,
                    &Default::default(),
                    self.cfg.robot.q4(),
                )?);
                self.scenes
                    .lock()
                    .map_err(|e| fastgrasp_core::Error::Other(format!("reach scene cache: {e}")))?
                    .insert(object.id.clone(), s.clone());
                s
            }
        };
        Reacher::new(&scene, &self.cfg, table_top, self.params.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_params_validate_and_nan_is_refused() {
        ReachParams::default().validate().unwrap();
        let p = ReachParams {
            pos_tol_m: f64::NAN,
            ..Default::default()
        };
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("reach.pos_tol_m"), "{e}");
    }
}
