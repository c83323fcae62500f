//! The Burgess et al. baseline (paper Table I row 1; Burgess-Limerick et al. 2023, reactive
//! on-the-move grasping, after NEO / Haviland 2022): each control step solves the velocity QP
//! of [`super::qp`] over the base (v_f, ω) and the 5 arm joints, tracking the palm centre
//! towards the object *as a single point* (no shape, no point cloud) while the base keeps
//! driving forward, with joint position/velocity limits, a table clearance damper and a
//! manipulability term. The hand holds a fixed open pre-shape and switches to a fixed closing
//! posture when the palm is close to the object point or a touch sensor fires; then the palm
//! lifts. No learning. The arm joint velocities are integrated into the joint position targets
//! the env action expects.

use fastgrasp_core::HAND_DOF;
use nalgebra::{Matrix3, Rotation3, SMatrix, Vector3};

use fastgrasp_env::ACT_DIM;
use fastgrasp_env::hand_posture::GRASP_CENTER_IN_PALM;

use super::manipulability::{NA, manipulability_gradient};
use super::params::BurgessParams;
use super::qp::{NT, NU, VelocityQp};
use crate::controller::{
    ControlError, Controller, ControllerFactory, EpisodeContext, StateView, require_state,
};

/// Phases of one grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Palm to the pre-grasp point beside the object (robot side), hand open.
    Approach,
    /// Palm to the grasp point next to the object, hand open.
    Grasp,
    /// Hand closing while the palm keeps tracking the object.
    Closing,
    /// Hand closed, palm rising.
    Lift,
}

/// One episode's controller state.
pub struct BurgessController {
    p: BurgessParams,
    phase: Phase,
    /// Integrated arm joint targets (rad).
    q_cmd: [f64; NA],
    /// Palm orientation kept during the grasp (world, captured at reset; g's in guided mode).
    r_home: Matrix3<f64>,
    /// Guided mode: the grasp point at g (world, m), g's palm normal (unit, world) and the
    /// closing posture g's joints + squeeze (rad).
    guided: Option<(Vector3<f64>, Vector3<f64>, [f64; HAND_DOF])>,
    /// Time since reset (s).
    t: f64,
    t_trigger: f64,
    z_trigger: f64,
    y_trigger: f64,
    /// QP solves that failed (the fallback drove on with the arm still).
    pub qp_failures: u32,
}

impl BurgessController {
    pub fn new(p: BurgessParams) -> Self {
        BurgessController {
            p,
            phase: Phase::Approach,
            q_cmd: [0.0; NA],
            r_home: Matrix3::identity(),
            guided: None,
            t: 0.0,
            t_trigger: 0.0,
            z_trigger: 0.0,
            y_trigger: 0.0,
            qp_failures: 0,
        }
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The QP of the current state (exposed for tests and diagnostics).
    pub fn build_qp(&self, s: &StateView<'_>) -> VelocityQp {
        let p = &self.p;
        let cfg = s.config();
        let l = s.layout();
        let d = s.data();
        let yaw = s.base_pose()[2];
        let palm = grasp_point(s);
        let obj = Vector3::from(s.object_point());
        let r_palm = Matrix3::from_row_slice(&d.xmat()[l.body_palm]);
        let v_max = cfg.robot.max_forward_speed;
        let v_nom = p.base_speed_fraction * v_max;
        let (palm_clear, tip_clear) = self.table_clearances();
        let target = match self.phase {
            Phase::Lift => Vector3::new(palm.x, self.y_trigger, self.z_trigger + p.lift_height),
            phase => self.reach_target(phase, obj, s.table_top()),
        };
        let e = target - palm;
        let mut nu = [0.0; NT];
        // x: the base carries the palm forward; the arm covers the remaining error.
        nu[0] = match self.phase {
            Phase::Lift => v_nom * yaw.cos(),
            // No forward reach ahead of the base (it would dip the fingers towards the
            // table edge): at most the base's nominal speed.
            _ => (p.k_pos * e.x).clamp(-p.max_ee_speed, v_nom),
        };
        let lat = Vector3::new(0.0, e.y, e.z) * p.k_pos;
        let lat = if lat.norm() > p.max_ee_speed {
            lat * (p.max_ee_speed / lat.norm())
        } else {
            lat
        };
        nu[1] = lat.y;
        nu[2] = lat.z;
        let r_err = Rotation3::from_matrix_unchecked(self.r_home * r_palm.transpose())
            .scaled_axis()
            * p.k_rot;
        let r_err = if r_err.norm() > p.max_ee_rot_speed {
            r_err * (p.max_ee_rot_speed / r_err.norm())
        } else {
            r_err
        };
        nu[3..6].copy_from_slice(r_err.as_slice());

        // Jacobian of the grasp point (fixed in the palm) over (v_f, ω, q̇_arm).
        let (jp, jr) = d.jac(true, true, &[palm.x, palm.y, palm.z], l.body_palm);
        let nv = d.qvel().len();
        let at = |m: &Vec<f64>, r: usize, c: usize| m[r * nv + c];
        let mut jac = [[0.0; NU]; NT];
        for r in 0..3 {
            for (rows, m) in [(r, &jp), (r + 3, &jr)] {
                jac[rows][0] =
                    at(m, r, l.base_qvel[0]) * yaw.cos() + at(m, r, l.base_qvel[1]) * yaw.sin();
                jac[rows][1] = at(m, r, l.base_qvel[2]);
                for i in 0..NA {
                    jac[rows][2 + i] = at(m, r, l.arm_qvel[i]);
                }
            }
        }
        let mut jpa = SMatrix::<f64, 3, NA>::zeros();
        let mut axes = [Vector3::zeros(); NA];
        for i in 0..NA {
            jpa.set_column(
                i,
                &Vector3::new(jac[0][2 + i], jac[1][2 + i], jac[2][2 + i]),
            );
            axes[i] = Vector3::new(jac[3][2 + i], jac[4][2 + i], jac[5][2 + i]);
        }
        let (_m, grad) = manipulability_gradient(&jpa, &axes);

        let mut w_u = [p.w_joint; NU];
        w_u[0] = p.w_base_speed;
        w_u[1] = p.w_yaw;
        let mut c_u = [0.0; NU];
        c_u[0] = -p.w_base_speed * v_nom;
        for i in 0..NA {
            c_u[2 + i] = -p.manipulability_gain * grad[i];
        }
        let qd_max = p.joint_speed_fraction * cfg.robot.arm_max_deg_s.to_radians();
        let mut lo = [0.0; NU];
        let mut hi = [0.0; NU];
        lo[0] = p.base_min_fraction * v_max;
        hi[0] = v_max;
        lo[1] = -cfg.robot.max_yaw_rate;
        hi[1] = cfg.robot.max_yaw_rate;
        let q = s.arm_q();
        for i in 0..NA {
            // Joint-limit velocity dampers (NEO eq. 12), on the tighter of the joint range and
            // the action's reachable range home ± half_range.
            let r = l.arm_range[i];
            let home = cfg.robot.arm_home[i];
            let half = cfg.robot.arm_action_half_range[i];
            let (q_lo, q_hi) = (r[0].max(home - half), r[1].min(home + half));
            let damp = |dist: f64| {
                if dist < p.damper_influence {
                    p.damper_gain * (dist - p.damper_stop) / (p.damper_influence - p.damper_stop)
                } else {
                    f64::INFINITY
                }
            };
            hi[2 + i] = qd_max.min(damp(q_hi - q[i]));
            lo[2 + i] = (-qd_max).max(-damp(q[i] - q_lo));
            if lo[2 + i] > hi[2 + i] {
                let mid = 0.5 * (lo[2 + i] + hi[2 + i]);
                lo[2 + i] = mid;
                hi[2 + i] = mid;
            }
        }
        // Palm centre above the table: ż ≥ −ξ (z − z_min), as aᵀu ≤ b with a = −J_z. Only
        // while the palm is over the table (y beyond the near edge minus a margin).
        let mut ineq = Vec::new();
        let table_edge_y = cfg.scene.table_near_edge_y;
        if palm.y > table_edge_y - 0.1 {
            let z_min = s.table_top() + palm_clear;
            let mut a = [0.0; NU];
            for (c, ac) in a.iter_mut().enumerate() {
                *ac = -jac[2][c];
            }
            ineq.push((
                a,
                (p.table_damper_gain * (palm.z - z_min)).max(-p.max_recovery_speed),
            ));
        }
        // The lower fingertips (middle, ring) above the table too: the QP may pitch the hand
        // (cheap orientation slack) to bring the grasp point lower for small objects.
        if palm.y > table_edge_y - 0.1 {
            for &site in &l.site_tips[1..3] {
                let (tj, _) = d.jac_site(true, false, site);
                let tz = d.site_xpos()[site][2];
                let mut a = [0.0; NU];
                a[0] = -(at(&tj, 2, l.base_qvel[0]) * yaw.cos()
                    + at(&tj, 2, l.base_qvel[1]) * yaw.sin());
                a[1] = -at(&tj, 2, l.base_qvel[2]);
                for i in 0..NA {
                    a[2 + i] = -at(&tj, 2, l.arm_qvel[i]);
                }
                let margin = tz - (s.table_top() + tip_clear);
                ineq.push((a, (p.table_damper_gain * margin).max(-p.max_recovery_speed)));
            }
        }
        let mut w_slack = [p.w_slack_pos; NT];
        for w in w_slack.iter_mut().skip(3) {
            *w = p.w_slack_rot;
        }
        VelocityQp {
            jac,
            nu,
            w_u,
            c_u,
            w_slack,
            lo,
            hi,
            ineq,
        }
    }

    /// The grasp-point target of the approach phases (world, m): beside the object point
    /// (baseline) or at g (guided), the pre-grasp one `pregrasp_standoff` back.
    fn reach_target(&self, phase: Phase, obj: Vector3<f64>, table_top: f64) -> Vector3<f64> {
        let p = &self.p;
        let (palm_clear, _) = self.table_clearances();
        let mut t = match (self.guided, phase) {
            (Some((gp, n, _)), Phase::Approach) => gp - n * p.pregrasp_standoff,
            (Some((gp, _, _)), _) => gp,
            (None, Phase::Approach) => Vector3::new(obj.x, obj.y - p.pregrasp_standoff, obj.z),
            (None, _) => Vector3::new(obj.x, obj.y - p.grasp_offset, obj.z),
        };
        t.z = t.z.max(table_top + palm_clear + 0.01);
        t
    }

    /// Grasp-point and fingertip clearances above the table (m) of the current mode.
    fn table_clearances(&self) -> (f64, f64) {
        if self.guided.is_some() {
            (
                self.p.guided_palm_table_clearance,
                self.p.guided_tip_table_clearance,
            )
        } else {
            (self.p.palm_table_clearance, self.p.tip_table_clearance)
        }
    }

    /// Distance that triggers closing: to the object point (baseline) or to g's grasp point.
    fn close_error(&self, palm: Vector3<f64>, obj: Vector3<f64>) -> f64 {
        match self.guided {
            Some((gp, _, _)) => (palm - gp).norm(),
            None => (palm - obj).norm(),
        }
    }

    fn update_phase(&mut self, s: &StateView<'_>) {
        let p = &self.p;
        let palm = grasp_point(s);
        let obj = Vector3::from(s.object_point());
        let touched = s.touch().iter().any(|&b| b);
        match self.phase {
            Phase::Approach => {
                let pre = self.reach_target(Phase::Approach, obj, s.table_top());
                let d = if self.guided.is_some() {
                    (palm - pre).norm()
                } else {
                    ((palm.x - pre.x).powi(2) + (palm.z - pre.z).powi(2)).sqrt()
                };
                if d < p.pregrasp_switch || touched {
                    self.phase = Phase::Grasp;
                }
            }
            Phase::Grasp => {
                if self.close_error(palm, obj) < p.close_distance || touched {
                    self.phase = Phase::Closing;
                    self.t_trigger = self.t;
                    self.z_trigger = palm.z;
                    self.y_trigger = palm.y;
                }
            }
            Phase::Closing => {
                if self.t - self.t_trigger >= p.close_track_s {
                    self.phase = Phase::Lift;
                    self.z_trigger = palm.z;
                    self.y_trigger = palm.y;
                }
            }
            Phase::Lift => {}
        }
        if self.phase == Phase::Grasp && self.close_error(palm, obj) < p.close_distance {
            self.phase = Phase::Closing;
            self.t_trigger = self.t;
            self.z_trigger = palm.z;
            self.y_trigger = palm.y;
        }
    }
}

impl Controller for BurgessController {
    fn name(&self) -> &str {
        if self.p.follow_guidance {
            "burgess-guided"
        } else {
            "burgess"
        }
    }

    fn reset(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), ControlError> {
        let s = require_state(self.name(), ctx.state.as_ref())?;
        self.phase = Phase::Approach;
        self.q_cmd = s.sent().arm;
        self.r_home = level_side_grasp(s.base_pose()[2]);
        self.guided = None;
        if self.p.follow_guidance {
            let g = ctx.guidance;
            let r = fastgrasp_core::matrix_from_euler(g.rot);
            let gp = Vector3::from(g.pos) + r * Vector3::from(GRASP_CENTER_IN_PALM);
            let normal = -r.column(2).into_owned();
            let mut close = g.qpos;
            for (i, q) in close.iter_mut().enumerate() {
                // Abductions (if/mf/rf_rot) and the thumb's axial joint keep g's value.
                if !matches!(i, 1 | 5 | 9 | 13) {
                    *q += self.p.guided_squeeze;
                }
            }
            self.r_home = r;
            self.guided = Some((gp, normal, close));
        }
        self.t = 0.0;
        self.qp_failures = 0;
        Ok(())
    }

    fn act(
        &mut self,
        _obs: &[f32],
        state: Option<&StateView<'_>>,
    ) -> Result<[f32; ACT_DIM], ControlError> {
        let s = require_state(self.name(), state)?;
        let cfg = s.config();
        let dt = cfg.control.policy_dt();
        self.update_phase(s);
        let qp = self.build_qp(s);
        let v_nom = self.p.base_speed_fraction * cfg.robot.max_forward_speed;
        let u = match qp.solve() {
            Ok(u) => u,
            Err(_) => {
                self.qp_failures += 1;
                let mut u = [0.0; NU];
                u[0] = v_nom;
                u
            }
        };
        let l = s.layout();
        let q = s.arm_q();
        for i in 0..NA {
            // Integrate q̇ into the position target; keep the target near the measured joint
            // so a blocked joint cannot wind the target up.
            self.q_cmd[i] = (self.q_cmd[i] + u[2 + i] * dt).clamp(q[i] - 0.3, q[i] + 0.3);
        }
        let hand = match (self.phase, &self.guided) {
            (Phase::Approach | Phase::Grasp, _) => &self.p.preshape,
            (Phase::Closing | Phase::Lift, Some((_, _, close))) => close,
            (Phase::Closing | Phase::Lift, None) => &self.p.close_posture,
        };
        let c = fastgrasp_env::actions::Commands {
            v_f: u[0],
            v_y: u[1],
            arm: self.q_cmd,
            hand: *hand,
        };
        let a = fastgrasp_env::actions::encode_action(&c, &cfg.robot, l);
        self.t += dt;
        Ok(a)
    }

    /// The arm target becomes the executed action's (action = (q − home)/half-range).
    /// The hand reopens (phase back to approach) when a closing was not followed: closed,
    /// nothing touched, grasp point beyond `relabel_reopen_distance` from the close target.
    fn executed(&mut self, action: &[f32], s: &StateView<'_>) {
        let r = &s.config().robot;
        for i in 0..NA {
            self.q_cmd[i] = r.arm_home[i] + r.arm_action_half_range[i] * action[2 + i] as f64;
        }
        if let Some(reopen) = self.p.relabel_reopen_distance
            && matches!(self.phase, Phase::Closing | Phase::Lift)
        {
            let palm = grasp_point(s);
            let obj = Vector3::from(s.object_point());
            let touched = s.touch().iter().any(|&b| b);
            if !touched && self.close_error(palm, obj) > reopen {
                self.phase = Phase::Approach;
            }
        }
    }
}

/// The grasp point: where a held object's centre projects onto the palm face
/// (`fastgrasp_env::hand_posture::GRASP_CENTER_IN_PALM`), world (m). The QP tracks this point.
pub fn grasp_point(s: &StateView<'_>) -> Vector3<f64> {
    let d = s.data();
    let l = s.layout();
    let p = Vector3::from(d.xpos()[l.body_palm]);
    let r = Matrix3::from_row_slice(&d.xmat()[l.body_palm]);
    p + r * Vector3::from(fastgrasp_env::hand_posture::GRASP_CENTER_IN_PALM)
}

/// The palm orientation held during the grasp (palm → world): fingers along the driving
/// direction (palm x = heading), palm width vertical (palm y = world up), palm facing the
/// table on the robot's left (grasp normal −z_palm = left of the heading).
pub fn level_side_grasp(yaw: f64) -> Matrix3<f64> {
    let fwd = Vector3::new(yaw.cos(), yaw.sin(), 0.0);
    let up = Vector3::z();
    Matrix3::from_columns(&[fwd, up, fwd.cross(&up)])
}

/// Factory of [`BurgessController`]s with fixed parameters.
#[derive(Debug, Clone, Default)]
pub struct BurgessFactory {
    pub params: BurgessParams,
}

impl ControllerFactory for BurgessFactory {
    fn name(&self) -> String {
        "burgess".into()
    }
    fn params(&self) -> serde_json::Value {
        serde_json::to_value(&self.params).expect("params serialize")
    }
    fn make(&self) -> Box<dyn Controller> {
        Box::new(BurgessController::new(self.params.clone()))
    }
}
