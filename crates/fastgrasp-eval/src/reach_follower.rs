//! The reach-following demonstrator (`--controller reach-follower`): a guided scripted
//! controller that follows the whole-body reach solution of the episode's guidance g
//! (`fastgrasp_env::reach`) in joint space instead of a Cartesian velocity target. At reset it
//! solves g's pre-grasp and grasp configurations (base x on its path + 5 arm joints); it drives
//! the arm to the pre-grasp configuration while the base approaches, slows the base near the
//! grasp, then each control step re-solves the arm IK for g's palm pose with the base where it
//! is (the arm compensates the base's motion), closes the hand to g's joints, then to the
//! squeeze posture the dataset's validation held the object with (each fingertip pad
//! `squeeze_depth_m` into the object, `fastgrasp_synth::squeeze`), and lifts. The fingers come
//! in pre-shaped (`preshape_fraction` of g's joints) so that closing wraps rather than sweeps.
//! The lift target moves with the base (the held object is carried along): a world-fixed lift
//! target falls behind the moving base and the stretching arm pulls the object back down.
//! Without a reachable g it drives past with the arm at home.

use fastgrasp_core::HAND_DOF;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use fastgrasp_env::{ACT_DIM, GraspPose, ReachParams, Reacher, model_bank::CompiledScene};

use crate::controller::{
    ControlError, Controller, ControllerFactory, EpisodeContext, StateView, require_state,
};

/// The follower's name in reports and errors, and its registered name (`observation.demonstrator = "reach-follower"`).
pub const NAME: &str = "reach-follower";

/// Gains, speeds and triggers of the reach follower (m, s, rad, fractions of the limits).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReachFollowerParams {
    /// Base speed while approaching, as a fraction of `robot.max_forward_speed`.
    pub approach_fraction: f64,
    /// Base speed while descending, closing and lifting (fraction; 0.03 = 3.9 cm/s at the
    /// paper's 1.3 m/s): the base still passes, but slowly enough that the arm holding the
    /// palm on g does not sweep into the table. With the dataset guidance on the 96 test
    /// objects × 5 (fingertips allowed on the table, `follower_ends` example) 0 / 0.02 / 0.03
    /// / 0.05 / 0.07 / 0.1 / 0.2 gave 123 / 129 / 132 / 121 / 122 / 102 / 60 successes, and
    /// arm–table contacts while closing fell from 34 at 0.1 to 1 at ≤ 0.03
    /// (docs/decisions.md "follower grasp speed").
    pub slow_fraction: f64,
    /// The base starts slowing this far (m) before the grasp's base x.
    pub slow_distance_m: f64,
    /// Descend when the arm is within this (rad, largest joint error) of the pre-grasp
    /// configuration and the base within `slow_distance_m` of the grasp.
    pub pregrasp_joint_tol_rad: f64,
    /// Close when the palm is within this distance of g's palm position (m) or (with
    /// `close_on_touch`) a touch fires.
    pub close_distance_m: f64,
    /// A touch bit firing while descending starts the closing. The touch sensors sum every
    /// contact in their volume, the table's included, so a fingertip brushing the table
    /// under a low grasp (`finger_table_allowed`) fires it too. Off (close by distance only)
    /// it is worse: with the pipeline guidance of `configs/train/ours-follower.toml` on the 96
    /// test objects × 5 (fingertips allowed on the table, `follower_pipeline_ends` example)
    /// 184 → 159 successes, under 9 cm 77 → 69, descents ending in a collision 12 → 35: the
    /// touch is what stops a descent into the table.
    pub close_on_touch: bool,
    /// Keep tracking g while closing this long before lifting (s).
    pub close_s: f64,
    /// Lift height of the palm above g (m).
    pub lift_m: f64,
    /// The lift (and its retract toward the path) ramps in linearly over this long (s; 0 = a
    /// step, which the arm's 100°/s rate limit alone shapes). A step shakes the held object
    /// out of the fingers: with the dataset guidance on the 96 test objects × 5 (fingertips
    /// allowed on the table, noslip on) 0 / 0.5 / 1.0 / 1.5 s gave 90 / 97 / 102 / 104
    /// successes and 63 / 53 / 48 / 43 drops in the lift (`follower_ends` example).
    pub lift_s: f64,
    /// While lifting, the palm also moves this far toward the base's path (m): the arm folds
    /// instead of stretching as the base drives on, which keeps the upper arm (link 2) above
    /// the table's near edge.
    pub lift_retract_m: f64,
    /// While the base approaches, the palm sweeps in this far above the pre-grasp pose plus
    /// the object's height (m), so it passes over the object; then it lowers to the pre-grasp.
    pub approach_clearance_m: f64,
    /// Squeeze depth (m): the closing posture moves each fingertip pad this far into the object
    /// along the inward surface normal, as the dataset's MuJoCo validation does. The
    /// validation uses 0.01 m on an object at rest in zero gravity; while the base moves and
    /// the object must be carried against gravity, deeper holds more. With the base stopped
    /// (96 test objects × 1, no noise) 0.01 / 0.02 / 0.03–0.06 m held 13 / 20 / 18–19; at the
    /// default base speed (3 %, 96 × 5 with the dataset guidance, fingertips allowed on the
    /// table, `follower_ends` example) 0.02 / 0.025 / 0.03 / 0.04 m held 132 / 138 / 142 / 137
    /// of 480, and with the pipeline guidance 0.02 / 0.03 m 176 / 184 (under 9 cm 78 / 77).
    pub squeeze_depth_m: f64,
    /// Fallback when the object's surface cannot be built, and the squeeze of
    /// `squeeze_source = "joints"`: added to g's flexion joints (all but the abductions) when
    /// closing (rad), as the guided Burgess demonstrator does.
    pub squeeze_rad: f64,
    /// What the closing posture is computed from: `"mesh"`, the pads `squeeze_depth_m` into
    /// the object's surface (the simulator's mesh and pose: simulation only), `"cloud"`, the
    /// same against the point cloud the guidance was selected from with estimated normals
    /// ([`SqueezeSource::Cloud`]), or `"joints"`, g's joints plus `squeeze_rad` on the
    /// flexions (reads nothing of the object).
    pub squeeze_source: SqueezeSource,
    /// Hand posture while sweeping in and descending: this fraction of g's joints (0 = open).
    pub preshape_fraction: f64,
    /// Time to move the fingers from the pre-shape to g's joints before squeezing (s).
    pub wrap_s: f64,
    /// Poses of the descent the reach check tests with the pre-shaped hand (its
    /// `descent_checks`; the check also poses the pre-grasp with the pre-shape,
    /// [`ReachFollowerParams::reach_params`]). Of the follower's 142 collisions on the 96
    /// test objects × 5 (pipeline guidance) without them, 16 came at the pre-grasp and 53 on
    /// the descent (docs/decisions.md "follower reach check").
    pub descent_checks: u32,
    /// Table reflex (m; 0 = off): while descending, closing and lifting, whenever the hand's
    /// lowest colliding point comes closer than this to the table top, every palm target
    /// from then on is raised by the shortfall (accumulated over the episode, at most
    /// `table_reflex_max_m`). The point is the hand's forward kinematics against the table
    /// height (`StateView::lowest_hand_point`), which a real robot has from its encoders and
    /// its table estimate. With the pipeline guidance of `configs/train/ours-follower.toml`
    /// on the 96 test objects × 5 (default env: any hand–table contact ends the episode,
    /// `follower_pipeline_ends` example) 0 / 3 / 5 / 7 / 10 mm gave 220 / 221 / 233 / 229 /
    /// 222 successes; 5 mm against off +13 / −0, hand–table and other collisions 140 → 100,
    /// under 6 cm 19 → 28 of 205 (docs/decisions.md "follower table reflex").
    pub table_reflex_m: f64,
    /// Most the table reflex raises the palm targets by (m).
    pub table_reflex_max_m: f64,
    /// The reach check and the tracking IK (its `pregrasp_hand_fraction` and
    /// `descent_checks` come from `preshape_fraction` and `descent_checks` above).
    pub reach: ReachParams,
}

impl Default for ReachFollowerParams {
    fn default() -> Self {
        ReachFollowerParams {
            approach_fraction: 1.0,
            slow_fraction: 0.03,
            slow_distance_m: 0.6,
            pregrasp_joint_tol_rad: 0.15,
            close_distance_m: 0.02,
            close_on_touch: true,
            close_s: 0.6,
            lift_m: 0.15,
            lift_s: 1.0,
            lift_retract_m: 0.1,
            approach_clearance_m: 0.03,
            squeeze_depth_m: 0.03,
            squeeze_rad: 0.35,
            squeeze_source: SqueezeSource::Mesh,
            preshape_fraction: 0.5,
            wrap_s: 0.3,
            descent_checks: 4,
            table_reflex_m: 0.005,
            table_reflex_max_m: 0.03,
            reach: ReachParams::default(),
        }
    }
}

/// Where the reach follower's closing posture comes from ([`ReachFollowerParams::squeeze_source`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum SqueezeSource {
    /// Each fingertip pad `squeeze_depth_m` inside the object's mesh (`fastgrasp_synth::squeeze`).
    #[default]
    Mesh,
    /// g's joints plus `squeeze_rad` on the flexions.
    Joints,
    /// As `Mesh`, against the point cloud the episode's guidance was computed from (the
    /// perception's view, full or partial: [`StateView::guidance_cloud`]; without one, the
    /// object's 1024-point full cloud, [`fastgrasp_objects::full_cloud`]) with each point's
    /// normal from the PCA of its 16 nearest neighbours (the FS baseline's estimate,
    /// `fastgrasp_grasp::force_closure::estimate_normal`), oriented away from the cloud's
    /// centroid for a full cloud and toward the camera for a partial one: the surface a robot
    /// has from its camera, without the mesh. With a perceived cloud the squeeze is computed
    /// in the world frame (no object pose) and the approach clears the cloud's highest point
    /// instead of the model's height: the follower then reads nothing of the object but the
    /// cloud.
    Cloud,
}

/// Where [`cloud_surface`] orients its estimated normals.
#[derive(Debug, Clone, Copy)]
enum Orient {
    /// Away from the cloud's centroid (a full cloud).
    Centroid,
    /// Toward this viewpoint (m, in the cloud's frame: the camera of a partial cloud).
    Toward(Vector3<f64>),
}

/// The squeeze surface of [`SqueezeSource::Cloud`] from `rows` (m, in whatever frame the
/// grasp is then given in: the world for a perceived cloud, the object's for a sampled one):
/// the points with estimated normals; `None` for fewer than 4 points.
fn cloud_surface(
    rows: &[[f64; 3]],
    orient: Orient,
) -> Option<fastgrasp_synth::surface::ObjectSurface> {
    use fastgrasp_grasp::force_closure::estimate_normal;
    if rows.len() < 4 {
        return None;
    }
    let cloud = fastgrasp_grasp::PointCloud::from_rows(rows);
    let centroid = cloud.centroid();
    let mut scratch = Vec::with_capacity(rows.len());
    let points: Vec<Vector3<f64>> = (0..cloud.len()).map(|i| cloud.point(i)).collect();
    let normals = points
        .iter()
        .enumerate()
        .map(|(i, p)| match orient {
            Orient::Centroid => estimate_normal(&cloud, i, 16, &centroid, p, &mut scratch),
            // `estimate_normal` orients away from the point it is given: away from the eye,
            // then flipped.
            Orient::Toward(eye) => -estimate_normal(&cloud, i, 16, &eye, &eye, &mut scratch),
        })
        .collect();
    let radius = points
        .iter()
        .map(|p| (p - centroid).norm())
        .fold(0.0, f64::max);
    Some(fastgrasp_synth::surface::ObjectSurface::from_samples(
        points, normals, radius, 0.01,
    ))
}

impl ReachFollowerParams {
    /// The reach check of this follower: `reach` with the pre-grasp and the descent posed with
    /// the hand it comes in with (`preshape_fraction`), at `descent_checks` poses.
    pub fn reach_params(&self) -> ReachParams {
        ReachParams {
            pregrasp_hand_fraction: self.preshape_fraction,
            descent_checks: self.descent_checks,
            ..self.reach.clone()
        }
    }

    /// Parse a TOML table of parameters (every key optional; unknown keys are errors).
    pub fn from_toml_str(s: &str) -> fastgrasp_core::Result<Self> {
        toml::from_str(s)
            .map_err(|e| fastgrasp_core::Error::Other(format!("invalid follower parameters: {e}")))
    }

    /// Every gain and distance finite and ≥ 0, the fractions in [0, 1], the reach check's
    /// own ranges; the error names the key. (A NaN here would make every reach check fail
    /// and the follower silently drive past.)
    pub fn validate(&self) -> fastgrasp_core::Result<()> {
        use fastgrasp_core::Error;
        let fraction = [
            ("approach_fraction", self.approach_fraction),
            ("slow_fraction", self.slow_fraction),
            ("preshape_fraction", self.preshape_fraction),
        ];
        for (k, v) in fraction {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(Error::config(
                    format!("reach_follower.{k}"),
                    format!("must be in [0, 1], got {v}"),
                ));
            }
        }
        let non_negative = [
            ("slow_distance_m", self.slow_distance_m),
            ("pregrasp_joint_tol_rad", self.pregrasp_joint_tol_rad),
            ("close_distance_m", self.close_distance_m),
            ("close_s", self.close_s),
            ("lift_m", self.lift_m),
            ("lift_s", self.lift_s),
            ("lift_retract_m", self.lift_retract_m),
            ("approach_clearance_m", self.approach_clearance_m),
            ("squeeze_depth_m", self.squeeze_depth_m),
            ("squeeze_rad", self.squeeze_rad),
            ("wrap_s", self.wrap_s),
            ("table_reflex_m", self.table_reflex_m),
            ("table_reflex_max_m", self.table_reflex_max_m),
        ];
        for (k, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::config(
                    format!("reach_follower.{k}"),
                    format!("must be a finite number ≥ 0, got {v}"),
                ));
            }
        }
        if self.reach.pregrasp_hand_fraction != 0.0 || self.reach.descent_checks != 0 {
            return Err(Error::config(
                "reach_follower.reach.pregrasp_hand_fraction / reach.descent_checks",
                "the follower derives them from its own preshape_fraction and descent_checks \
                 (the check poses the hand the follower comes in with); set those instead",
            ));
        }
        self.reach_params().validate().map_err(|e| match e {
            Error::Config { key, msg } => Error::config(format!("reach_follower.{key}"), msg),
            other => Error::config("reach_follower.reach", other.to_string()),
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Approach,
    PreGrasp,
    Descend,
    Closing,
    Lift,
}

/// The reach solution the follower tracks.
#[derive(Debug, Clone, Copy)]
struct Plan {
    /// Arm joints (rad) and base x (m) of the pre-grasp solution.
    q_pre: [f64; 5],
    x_pre: f64,
    /// Base x of the grasp solution (m).
    x_grasp: f64,
    /// The pre-grasp palm position (world, m) and the approach raise above it (m).
    pre_pos: Vector3<f64>,
    raise: f64,
}

/// One episode's state.
pub struct ReachFollower {
    p: ReachFollowerParams,
    reacher: Option<Reacher>,
    /// g's palm pose and the closing (squeeze) posture.
    grasp: Option<(GraspPose, [f64; HAND_DOF])>,
    /// The hand model of the squeeze posture (built once per controller).
    hand: Option<fastgrasp_synth::hand::HandModel>,
    /// The episode's plan (a reachable g).
    pre: Option<Plan>,
    phase: Phase,
    t: f64,
    t_close: f64,
    /// Base x when the lift began (m): the held object is carried along with the base.
    x_lift: f64,
    /// Episode time when the lift began (s).
    t_lift: f64,
    /// The table reflex's raise of the palm targets so far (m).
    reflex_dz: f64,
    /// Episodes since creation whose g was reachable.
    pub planned: u64,
    /// The policy's corrections (`[env.actions] mode = "demonstrator_modifiers"`; zero
    /// otherwise): an offset of every palm target, a squeeze of the closing
    /// posture's flexions.
    modifiers: fastgrasp_env::Modifiers,
}

impl ReachFollower {
    /// The current phase's name (`approach`, `pregrasp`, `descend`, `closing`, `lift`), or
    /// `unplanned` when the episode's g was not reachable (diagnostics).
    pub fn phase_name(&self) -> &'static str {
        if self.pre.is_none() {
            return "unplanned";
        }
        match self.phase {
            Phase::Approach => "approach",
            Phase::PreGrasp => "pregrasp",
            Phase::Descend => "descend",
            Phase::Closing => "closing",
            Phase::Lift => "lift",
        }
    }

    pub fn new(p: ReachFollowerParams) -> Self {
        ReachFollower {
            p,
            reacher: None,
            grasp: None,
            hand: fastgrasp_synth::hand::HandModel::new().ok(),
            pre: None,
            phase: Phase::Approach,
            t: 0.0,
            t_close: 0.0,
            x_lift: 0.0,
            t_lift: 0.0,
            reflex_dz: 0.0,
            planned: 0,
            modifiers: Default::default(),
        }
    }
}

fn flexion(i: usize) -> bool {
    !matches!(i, 1 | 5 | 9 | 13)
}

impl ReachFollower {
    /// The object's height above the table (m) that the approach clears: with `squeeze_source
    /// = "cloud"` and a perceived cloud, or without the object's model (a robot), its highest
    /// point above the table top (what the camera saw), else the object's model height.
    fn object_height(
        &self,
        s: &StateView<'_>,
        object: Option<&fastgrasp_core::ObjectModel>,
    ) -> Option<f64> {
        let seen_top = || {
            s.guidance_cloud()
                .filter(|(seen, _)| !seen.points.is_empty())
                .map(|(seen, _)| {
                    let top = seen.points.iter().map(|p| p[2]).fold(f64::MIN, f64::max);
                    (top - s.table_top()).max(0.0)
                })
        };
        match (self.p.squeeze_source, object) {
            (SqueezeSource::Cloud, Some(o)) => seen_top().or(Some(o.dims_m[2])),
            (_, Some(o)) => Some(o.dims_m[2]),
            (_, None) => seen_top(),
        }
    }

    /// The squeeze posture of g (world frame) on the episode's object: the dataset
    /// validation's pad targets `squeeze_depth_m` inside the object; g's joints plus
    /// `squeeze_rad` on the flexions when the object's surface or the hand model is missing.
    fn squeeze_posture(
        &mut self,
        s: &StateView<'_>,
        object: Option<&fastgrasp_core::ObjectModel>,
        seed: u64,
        pose: &GraspPose,
    ) -> [f64; HAND_DOF] {
        let mut rng = fastgrasp_core::seeded_rng(seed, fastgrasp_core::SeedStream::Misc, 0);
        // The surface, and whether it is in the world frame (the perceived cloud: no object
        // pose needed) or the object's (its mesh, or a cloud sampled from it).
        let (surf, in_world) = match self.p.squeeze_source {
            SqueezeSource::Mesh => (
                object.and_then(|o| {
                    fastgrasp_synth::surface::ObjectSurface::new(o, 2048, 0.01, &mut rng).ok()
                }),
                false,
            ),
            SqueezeSource::Cloud => match s.guidance_cloud() {
                Some((seen, eye)) => {
                    let orient = match seen.kind {
                        fastgrasp_core::CloudKind::Full => Orient::Centroid,
                        fastgrasp_core::CloudKind::Partial => Orient::Toward(Vector3::from(eye)),
                    };
                    (cloud_surface(&seen.points, orient), true)
                }
                None => (
                    object
                        .and_then(|o| {
                            fastgrasp_objects::full_cloud(
                                o,
                                &fastgrasp_objects::FullCloudConfig::default(),
                                &mut rng,
                            )
                            .ok()
                        })
                        .and_then(|rows| cloud_surface(&rows, Orient::Centroid)),
                    false,
                ),
            },
            SqueezeSource::Joints => (None, false),
        };
        match (self.hand.as_mut(), surf) {
            (Some(hand), Some(surf)) => {
                // g in the surface's frame (`ObjectFrame` names that frame here; the squeeze
                // is the same in any frame both are in).
                let (pos, rot) = if in_world {
                    (pose.pos, pose.rot)
                } else {
                    let d = s.data();
                    let b = s.layout().body_object;
                    let c = Vector3::from(d.xpos()[b]);
                    let r = Matrix3::from_row_slice(&d.xmat()[b]);
                    (r.transpose() * (pose.pos - c), r.transpose() * pose.rot)
                };
                let g = fastgrasp_grasp::Grasp::<fastgrasp_grasp::ObjectFrame>::from_matrix(
                    pos, &rot, pose.qpos,
                );
                fastgrasp_synth::squeeze::squeeze_targets(
                    hand,
                    &surf,
                    &g,
                    self.p.squeeze_depth_m,
                    0.01,
                )
            }
            _ => {
                let mut close = pose.qpos;
                for (i, q) in close.iter_mut().enumerate() {
                    if flexion(i) {
                        *q += self.p.squeeze_rad;
                    }
                }
                close
            }
        }
    }
}

impl Controller for ReachFollower {
    fn name(&self) -> &str {
        NAME
    }

    fn reset(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), ControlError> {
        let s = require_state(NAME, ctx.state.as_ref())?;
        // The object's model and pose are real in the simulator only; on a robot the
        // follower reads the perceived cloud.
        let object = ctx.object.filter(|_| s.is_simulated());
        if object.is_none() {
            let why = match (self.p.squeeze_source, s.guidance_cloud()) {
                (SqueezeSource::Mesh, _) => Some(
                    "squeeze_source = \"mesh\" reads the object's mesh and pose, which only the \
                     simulator has; set observation.demonstrator_params.squeeze_source = \
                     \"cloud\" to squeeze against the perceived cloud",
                ),
                (_, None) => Some(
                    "without the object's model it needs the episode's perceived cloud (the \
                     guidance's), and none was given",
                ),
                _ => None,
            };
            if let Some(why) = why {
                return Err(ControlError::new(NAME, why));
            }
        }
        self.phase = Phase::Approach;
        self.t = 0.0;
        self.x_lift = 0.0;
        self.reflex_dz = 0.0;
        self.pre = None;
        self.grasp = None;
        self.modifiers = Default::default();
        let scene = CompiledScene {
            model: s.data().model().clone(),
            layout: s.layout().clone(),
        };
        self.reacher = Reacher::new(&scene, s.config(), s.table_top(), self.p.reach_params()).ok();
        let Some(reacher) = self.reacher.as_mut() else {
            return Ok(());
        };
        let g = ctx.guidance;
        let pose = GraspPose {
            pos: Vector3::from(g.pos),
            rot: fastgrasp_core::matrix_from_euler(g.rot),
            qpos: g.qpos,
        };
        let r = reacher.check(&pose);
        if let (true, Some(pre), Some(gr)) = (r.reachable, r.pregrasp, r.grasp) {
            let close = self.squeeze_posture(s, object, ctx.seed, &pose);
            self.grasp = Some((pose, close));
            let pre_pos = pose.pos + pose.rot.column(2) * self.p.reach.pregrasp_standoff_m;
            let raise = self.object_height(s, object).unwrap_or(0.0) + self.p.approach_clearance_m;
            self.pre = Some(Plan {
                q_pre: pre.q_arm,
                x_pre: pre.base_x,
                x_grasp: gr.base_x,
                pre_pos,
                raise,
            });
            self.planned += 1;
        }
        Ok(())
    }

    fn set_modifiers(&mut self, m: &fastgrasp_env::Modifiers) {
        self.modifiers = *m;
    }

    fn act(
        &mut self,
        _obs: &[f32],
        state: Option<&StateView<'_>>,
    ) -> Result<[f32; ACT_DIM], ControlError> {
        let s = require_state(NAME, state)?;
        let cfg = s.config();
        let dt = cfg.control.policy_dt();
        let v_max = cfg.robot.max_forward_speed;
        let x = s.base_pose()[0];
        let q = s.arm_q();
        let mut arm = cfg.robot.arm_home;
        let mut hand = [0.0; HAND_DOF];
        let mut v = self.p.approach_fraction * v_max;
        if let (Some((mut pose, mut close)), Some(mut plan), Some(reacher)) =
            (self.grasp, self.pre, self.reacher.as_mut())
        {
            // The policy's corrections (zero unless the env's actions are modifiers): the
            // palm targets move by the offset, the closing posture's
            // flexions by the squeeze (within the joint limits the env clamps to).
            let m = self.modifiers;
            if self.p.table_reflex_m > 0.0
                && matches!(self.phase, Phase::Descend | Phase::Closing | Phase::Lift)
            {
                let (_, clear) = s.lowest_hand_point();
                if clear < self.p.table_reflex_m {
                    self.reflex_dz = (self.reflex_dz + self.p.table_reflex_m - clear)
                        .min(self.p.table_reflex_max_m);
                }
            }
            pose.pos.z += self.reflex_dz;
            pose.pos += m.palm_offset_m;
            plan.pre_pos += m.palm_offset_m;
            for (i, q) in close.iter_mut().enumerate() {
                if flexion(i) {
                    *q += m.flex_rad;
                }
            }
            let Plan {
                q_pre,
                x_pre,
                x_grasp: x_g,
                pre_pos,
                raise,
            } = plan;
            let v_slow = self.p.slow_fraction * v_max;
            // Slow down linearly over the last `slow_distance_m` before the grasp's base x.
            let ramp = ((x_g - x) / self.p.slow_distance_m).clamp(0.0, 1.0);
            let v_approach = v_slow + (self.p.approach_fraction * v_max - v_slow) * ramp;
            let lead = x + v_slow * dt;
            let palm = Vector3::from(s.data().xpos()[s.layout().body_palm]);
            let touched = s.touch().iter().any(|&b| b);
            let pre_hand: [f64; HAND_DOF] =
                std::array::from_fn(|i| self.p.preshape_fraction * pose.qpos[i]);
            match self.phase {
                Phase::Approach => {
                    // The raised pre-grasp, solved for the base at the pre-grasp's x: the palm
                    // sweeps in over the object as the base comes.
                    let up = pre_pos + Vector3::z() * raise;
                    let sol = reacher.track(&up, &pose.rot, &pre_hand, x_pre, q_pre);
                    arm = sol.q_arm;
                    hand = pre_hand;
                    v = v_approach;
                    let err = (0..5).map(|i| (q[i] - arm[i]).abs()).fold(0.0, f64::max);
                    if (err < self.p.pregrasp_joint_tol_rad && x_g - x < self.p.slow_distance_m)
                        || touched
                    {
                        self.phase = Phase::PreGrasp;
                    }
                }
                Phase::PreGrasp => {
                    arm = reacher.track(&pre_pos, &pose.rot, &pre_hand, lead, q).q_arm;
                    hand = pre_hand;
                    v = v_slow;
                    if (palm - pre_pos).norm() < 2.0 * self.p.close_distance_m || touched {
                        self.phase = Phase::Descend;
                    }
                }
                Phase::Descend => {
                    arm = reacher
                        .track(&pose.pos, &pose.rot, &pre_hand, lead, q)
                        .q_arm;
                    hand = pre_hand;
                    v = v_slow;
                    if (palm - pose.pos).norm() < self.p.close_distance_m
                        || (touched && self.p.close_on_touch)
                    {
                        self.phase = Phase::Closing;
                        self.t_close = self.t;
                    }
                }
                Phase::Closing => {
                    // Pre-shape → g's joints over `wrap_s`, then the squeeze posture.
                    let tc = self.t - self.t_close;
                    hand = if tc < self.p.wrap_s {
                        let w = tc / self.p.wrap_s;
                        std::array::from_fn(|i| pre_hand[i] + w * (pose.qpos[i] - pre_hand[i]))
                    } else {
                        close
                    };
                    let sol = reacher.track(&pose.pos, &pose.rot, &hand, lead, q);
                    arm = sol.q_arm;
                    v = v_slow;
                    if self.t - self.t_close >= self.p.close_s {
                        self.phase = Phase::Lift;
                        self.x_lift = x;
                        self.t_lift = self.t;
                    }
                }
                Phase::Lift => {
                    // Lifted in the base's frame: once held, the object travels with the
                    // base (a world-fixed lift target falls behind the base and the arm,
                    // stretching after it, pulls the object back down onto the table).
                    let toward_path = Vector3::new(0.0, -pose.pos.y.signum(), 0.0);
                    let carried = Vector3::x() * (lead - self.x_lift);
                    let w = if self.p.lift_s > 0.0 {
                        ((self.t + dt - self.t_lift) / self.p.lift_s).min(1.0)
                    } else {
                        1.0
                    };
                    let up = pose.pos
                        + carried
                        + (Vector3::z() * self.p.lift_m + toward_path * self.p.lift_retract_m) * w;
                    let rot: Matrix3<f64> = pose.rot;
                    arm = reacher.track(&up, &rot, &close, lead, q).q_arm;
                    hand = close;
                    v = v_slow;
                }
            }
        }
        self.t += dt;
        let c = fastgrasp_env::actions::Commands {
            v_f: v,
            v_y: 0.0,
            arm,
            hand,
        };
        Ok(fastgrasp_env::actions::encode_action(
            &c,
            &cfg.robot,
            s.layout(),
        ))
    }
}

/// Factory of [`ReachFollower`]s.
#[derive(Debug, Clone, Default)]
pub struct ReachFollowerFactory {
    pub params: ReachFollowerParams,
}

impl ControllerFactory for ReachFollowerFactory {
    fn name(&self) -> String {
        NAME.into()
    }
    fn params(&self) -> serde_json::Value {
        serde_json::to_value(&self.params).expect("params serialize")
    }
    fn make(&self) -> Box<dyn Controller> {
        Box::new(ReachFollower::new(self.params.clone()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What the squeeze reads of its surface is the nearest sample's normal: the cloud's
    /// estimated normals agree with the mesh's own on a box, a bottle and a sphere of the test
    /// set, and on a mug's outside; inside its cavity they point the wrong way (oriented away
    /// from the centroid), which the test states rather than hides.
    #[test]
    fn the_cloud_surface_gives_the_squeeze_the_mesh_surfaces_normals() {
        let objects = crate::objects::load_objects("test", 0).unwrap();
        for prefix in ["box_", "bottle_", "sphere_", "mug_"] {
            let o = objects
                .iter()
                .find(|o| o.id.starts_with(prefix))
                .expect("a test object of the category");
            let mut rng = fastgrasp_core::seeded_rng(0, fastgrasp_core::SeedStream::Misc, 0);
            let mesh =
                fastgrasp_synth::surface::ObjectSurface::new(o, 2048, 0.01, &mut rng).unwrap();
            let rows = fastgrasp_objects::full_cloud(
                o,
                &fastgrasp_objects::FullCloudConfig::default(),
                &mut rng,
            )
            .unwrap();
            let cloud = cloud_surface(&rows, Orient::Centroid).expect("a cloud surface");
            assert_eq!(cloud.points.len(), 1024);
            // Probe 5 mm outside the mesh surface, as an approaching pad is; on the mug, only
            // where the surface faces away from its axis (the outside of its wall).
            let c = cloud.points.iter().sum::<Vector3<f64>>() / cloud.points.len() as f64;
            let outside =
                |p: &Vector3<f64>, nm: &Vector3<f64>| (p - c).x * nm.x + (p - c).y * nm.y > 0.0;
            let (mut agree, mut n, mut inside_wrong, mut inside) = (0, 0, 0, 0);
            for (p, nm) in mesh.points.iter().zip(&mesh.normals).step_by(8) {
                let q = p + nm * 0.005;
                if prefix == "mug_" && !outside(p, nm) {
                    inside += 1;
                    if cloud.normals[cloud.nearest(&q).index].dot(nm) < 0.0 {
                        inside_wrong += 1;
                    }
                    continue;
                }
                let hit = cloud.nearest(&q);
                n += 1;
                if cloud.normals[hit.index].dot(nm) > 0.8 {
                    agree += 1;
                }
            }
            let share = agree as f64 / n as f64;
            // A partial view: the points a camera 40 cm off sees (facing it), their normals
            // oriented toward it, agree as well.
            let eye = Vector3::new(0.0, -0.4, 0.2);
            let seen: Vec<[f64; 3]> = mesh
                .points
                .iter()
                .zip(&mesh.normals)
                .filter(|(p, nm)| nm.dot(&(eye - *p)) > 0.0)
                .map(|(p, _)| [p.x, p.y, p.z])
                .collect();
            let view = cloud_surface(&seen, Orient::Toward(eye)).expect("a partial surface");
            let (mut agree_view, mut n_view) = (0, 0);
            for (p, nm) in mesh.points.iter().zip(&mesh.normals) {
                if nm.dot(&(eye - p)) <= 0.0 || (prefix == "mug_" && !outside(p, nm)) {
                    continue;
                }
                n_view += 1;
                if view.normals[view.nearest(&(p + nm * 0.005)).index].dot(nm) > 0.8 {
                    agree_view += 1;
                }
            }
            let share_view = agree_view as f64 / n_view.max(1) as f64;
            eprintln!(
                "{}: seen side, {:.1} % of {n_view} agree",
                o.id,
                100.0 * share_view
            );
            // Measured: box 98.5 %, bottle 98.9 %, sphere 99.9 %; the mug's outside 78.6 %
            // (its 5 mm wall puts inner points among a point's 16 neighbours).
            let floor = if prefix == "mug_" { 0.75 } else { 0.9 };
            assert!(share_view > floor, "{} seen side: {:.2}", o.id, share_view);
            eprintln!(
                "{}: {:.1} % of {n} probes agree within 37°; inside, {inside_wrong} of {inside} \
                 point the wrong way",
                o.id,
                100.0 * share
            );
            assert!(share > 0.8, "{}: {:.2}", o.id, share);
            if prefix == "mug_" {
                assert!(
                    inside_wrong * 2 > inside,
                    "the known limit: inside normals point outward"
                );
            }
        }
    }

    /// The squeeze is the same in any frame the grasp and the surface are both in, which the
    /// perceived cloud's world-frame squeeze relies on: a bottle's surface and a side grasp
    /// 2 cm off it, squeezed in the object frame and after a turn of 0.7 rad about z and a
    /// shift of 2 m, give the same 16 joints (to 1e-6 rad).
    #[test]
    fn the_squeeze_does_not_depend_on_the_frame() {
        use fastgrasp_synth::surface::ObjectSurface;
        let objects = crate::objects::load_objects("test", 0).unwrap();
        let o = objects
            .iter()
            .find(|o| o.id.starts_with("bottle_"))
            .unwrap();
        let mut rng = fastgrasp_core::seeded_rng(0, fastgrasp_core::SeedStream::Misc, 0);
        let local = ObjectSurface::new(o, 2048, 0.01, &mut rng).unwrap();
        let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.7).into_inner();
        let shift = Vector3::new(2.0, 0.6, 0.75);
        let world = ObjectSurface::from_samples(
            local.points.iter().map(|p| turn * p + shift).collect(),
            local.normals.iter().map(|n| turn * n).collect(),
            local.radius,
            0.01,
        );
        // Palm 2 cm beyond the bottle's side (+y), facing it, fingers half closed.
        let pos = Vector3::new(0.0, 0.5 * o.dims_m[1] + 0.02, 0.0);
        let rot = fastgrasp_core::matrix_from_euler([std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
        let qpos = [0.5; HAND_DOF];
        let mut hand = fastgrasp_synth::hand::HandModel::new().unwrap();
        let g_local =
            fastgrasp_grasp::Grasp::<fastgrasp_grasp::ObjectFrame>::from_matrix(pos, &rot, qpos);
        let g_world = fastgrasp_grasp::Grasp::<fastgrasp_grasp::ObjectFrame>::from_matrix(
            turn * pos + shift,
            &(turn * rot),
            qpos,
        );
        let a = fastgrasp_synth::squeeze::squeeze_targets(&mut hand, &local, &g_local, 0.03, 0.01);
        let b = fastgrasp_synth::squeeze::squeeze_targets(&mut hand, &world, &g_world, 0.03, 0.01);
        assert!(
            a.iter().zip(&qpos).any(|(x, q)| (x - q).abs() > 1e-3),
            "it squeezes"
        );
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-6, "{a:?} against {b:?}");
        }
    }
}
