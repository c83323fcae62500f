//! One FastGrasp environment (paper §III Simulation Setup, §IV-D): reset, step at 15 Hz over
//! 4 physics steps of 60 Hz (each integrated in MuJoCo substeps), observation, the ten reward
//! terms, terminations (unintended collision, drop, divergence), success and HO.D.

use crate::terminations::{
    Phase, TICK_TERMINATIONS, TickState, ejected, held, lifted, success_at_time_limit, time_limit,
};
use fastgrasp_core::HAND_DOF;
use std::sync::Arc;

use fastgrasp_core::{SeedStream, euler_from_matrix, seeded_rng};
use fastgrasp_sim::mujoco_rs::prelude::*;
use fastgrasp_sim::{Part, RobotLayout};
use nalgebra::{Matrix3, Rotation3, Vector3};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::actions::{ACT_DIM, CommandFilter, Commands, decode_action};
use crate::config::{EnvConfig, RobotConfig};
use crate::contacts::{ContactSummary, summarize};
use crate::guidance::{Guidance, GuidanceProvider, GuidanceRequest};
use crate::model_bank::{CompiledScene, ModelBank};
use crate::modifiers::MOD_DIM;
use crate::observation::{
    OBS_DIM, ObsNoise, PLAN_DIM, ReachPlan, assemble_observation, assemble_plan, measure,
    observation_parts,
};
use crate::randomization::{ModelScales, gaussian};
use crate::rewards::{RewardInputs, term_names};

/// Why an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// Held for the hold duration: success (terminated).
    Success,
    /// Unintended collision (terminated).
    Collision,
    /// Object dropped / fell off the table (terminated).
    Drop,
    /// Simulation diverged (NaN / MuJoCo instability warning); counted, terminated.
    Diverged,
    /// Time limit (truncated, not a failure for PPO).
    TimeLimit,
}

impl EndReason {
    pub fn as_str(&self) -> &'static str {
        match self {
            EndReason::Success => "success",
            EndReason::Collision => "collision",
            EndReason::Drop => "drop",
            EndReason::Diverged => "diverged",
            EndReason::TimeLimit => "time_limit",
        }
    }
    /// Terminal for bootstrapping (everything but the time limit).
    pub fn is_terminal(&self) -> bool {
        !matches!(self, EndReason::TimeLimit)
    }
}

/// Result of one environment step.
#[derive(Debug, Clone, Copy, Default)]
pub struct StepResult {
    pub reward: f64,
    /// Weighted reward terms (paper order (i)–(x)).
    pub terms: [f64; 10],
    pub end: Option<EndReason>,
}

/// Summary of a finished episode.
#[derive(Debug, Clone, serde::Serialize)]
pub struct EpisodeSummary {
    pub object: String,
    pub length: u32,
    pub reason: EndReason,
    pub success: bool,
    /// HO.D. (cm): object displacement in the palm frame from first hand contact to the end;
    /// `None` when the hand never touched the object.
    pub hod_cm: Option<f64>,
    pub ret: f64,
    pub term_sums: [f64; 10],
    /// Detail of a collision (`"hand-table (th_tip_col, table_top)"`: the parts, then the geoms).
    pub detail: String,
}

/// How envs pick their object at each reset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObjectSchedule {
    /// env i uses objects i, i+stride, i+2·stride, ... (mod set size): distinct per env.
    Stride { stride: usize },
    /// Always this object.
    Fixed(usize),
}

/// A single FastGrasp environment.
pub struct FastGraspEnv {
    cfg: Arc<EnvConfig>,
    bank: Arc<ModelBank>,
    provider: Arc<dyn GuidanceProvider>,
    index: usize,
    schedule: ObjectSchedule,
    episode: u64,
    obj: usize,
    scene: Option<Arc<CompiledScene>>,
    data: Option<MjData<Box<MjModel>>>,
    rng_reset: ChaCha8Rng,
    rng_noise: ChaCha8Rng,
    /// Arm joint-target noise in radians (`randomization.arm_noise_units = "rad"`): its own
    /// stream, so the other noise draws are those of the normalised rule.
    rng_arm_noise: ChaCha8Rng,
    filter: CommandFilter,
    desired: Commands,
    guidance: Guidance,
    table_top: f64,
    obj_rest_z: f64,
    steps: u32,
    hold_time: f64,
    ever_held: bool,
    contact_palm: Option<Vector3<f64>>,
    /// The cloud g was computed from (world, m) and the wrist camera's position at reset
    /// (world, m), where the guidance provider perceives one.
    guidance_cloud: Option<(crate::guidance::PerceivedCloud, [f64; 3])>,
    last_palm_pos: Vector3<f64>,
    ret: f64,
    term_sums: [f64; 10],
    last_touch: [bool; 9],
    diverged_total: u64,
    contacts_buf: Vec<(usize, usize)>,
    last_detail: String,
    last_summary: Option<EpisodeSummary>,
    /// The reward inputs of the last step (None before the first, or after a diverged one).
    last_inputs: Option<RewardInputs>,
    /// g's reach solution of this episode (`observation.reach_plan`; None when g is not
    /// reachable or the switch is off).
    plan: Option<ReachPlan>,
    /// When set, every `ctrl` vector sent to MuJoCo is appended here (benchmark replay).
    ctrl_record: Option<Vec<f64>>,
    /// Curriculum difficulty of the next episodes (1 = the paper's settings, the default).
    difficulty: f64,
    /// The robot limits of the current episode (`cfg.robot` at difficulty 1).
    robot: RobotConfig,
    /// The scripted demonstrator whose action the observation carries
    /// (`observation.demonstrator`; made at the first reset).
    prior: Option<Box<dyn crate::controller::Controller>>,
    /// The demonstrator's episode counter (its `EpisodeContext::trial`).
    prior_episodes: u64,
    /// An action error of the demonstrator in `step` (its block was zeroed); the next reset
    /// reports it.
    prior_error: Option<crate::controller::ControlError>,
    /// The demonstrator's action executed in the last step under `[env.actions] mode =
    /// "demonstrator_modifiers"` (its observation block; zeros after a reset).
    last_prior_action: [f32; ACT_DIM],
}

fn mat_from_mj(x: &[f64; 9]) -> Matrix3<f64> {
    Matrix3::from_row_slice(x)
}

impl FastGraspEnv {
    /// A new env; call [`FastGraspEnv::reset`] before stepping.
    pub fn new(
        cfg: Arc<EnvConfig>,
        bank: Arc<ModelBank>,
        provider: Arc<dyn GuidanceProvider>,
        index: usize,
        seed: u64,
        schedule: ObjectSchedule,
    ) -> Self {
        FastGraspEnv {
            bank,
            provider,
            index,
            schedule,
            episode: 0,
            obj: usize::MAX,
            scene: None,
            data: None,
            rng_reset: seeded_rng(seed, SeedStream::Reset, index as u64),
            rng_noise: seeded_rng(seed, SeedStream::Noise, index as u64),
            rng_arm_noise: seeded_rng(seed, SeedStream::Noise, (1u64 << 40) | index as u64),
            filter: CommandFilter::default(),
            desired: Commands::default(),
            guidance: Guidance {
                pos: [0.0; 3],
                rot: [0.0; 3],
                qpos: [0.0; HAND_DOF],
            },
            table_top: 0.0,
            obj_rest_z: 0.0,
            steps: 0,
            hold_time: 0.0,
            ever_held: false,
            contact_palm: None,
            guidance_cloud: None,
            last_palm_pos: Vector3::zeros(),
            ret: 0.0,
            term_sums: [0.0; 10],
            last_touch: [false; 9],
            diverged_total: 0,
            contacts_buf: Vec::with_capacity(64),
            last_detail: String::new(),
            last_summary: None,
            last_inputs: None,
            plan: None,
            ctrl_record: None,
            difficulty: 1.0,
            robot: cfg.robot.clone(),
            prior: None,
            prior_episodes: 0,
            prior_error: None,
            last_prior_action: [0.0; ACT_DIM],
            cfg,
        }
    }

    pub fn config(&self) -> &EnvConfig {
        &self.cfg
    }
    pub fn layout(&self) -> &RobotLayout {
        &self.scene.as_ref().expect("reset first").layout
    }
    /// The MuJoCo data (for rendering, rays, tests).
    pub fn data(&self) -> &MjData<Box<MjModel>> {
        self.data.as_ref().expect("reset first")
    }
    pub fn data_mut(&mut self) -> &mut MjData<Box<MjModel>> {
        self.data.as_mut().expect("reset first")
    }
    pub fn guidance(&self) -> &Guidance {
        &self.guidance
    }
    /// The point cloud this episode's g was computed from and the wrist camera position at
    /// reset (world, m); `None` when the guidance provider perceives none.
    pub fn guidance_cloud(&self) -> Option<(&crate::guidance::PerceivedCloud, [f64; 3])> {
        self.guidance_cloud.as_ref().map(|(c, eye)| (c, *eye))
    }
    pub fn object_index(&self) -> usize {
        self.obj
    }
    pub fn table_top(&self) -> f64 {
        self.table_top
    }
    /// Episodes reset because the simulation diverged, since creation.
    pub fn diverged_total(&self) -> u64 {
        self.diverged_total
    }
    /// The summary of the last finished episode.
    pub fn last_summary(&self) -> Option<&EpisodeSummary> {
        self.last_summary.as_ref()
    }
    /// The shared bank and guidance provider (to build sibling envs).
    pub fn shared(&self) -> (Arc<ModelBank>, Arc<dyn GuidanceProvider>) {
        (self.bank.clone(), self.provider.clone())
    }
    /// Start (`Some(buffer)`) or stop (`None`) recording the controls sent to MuJoCo; returns
    /// the previous buffer (one `nu`-vector per MuJoCo step).
    pub fn record_ctrl(&mut self, buf: Option<Vec<f64>>) -> Option<Vec<f64>> {
        std::mem::replace(&mut self.ctrl_record, buf)
    }
    /// Curriculum difficulty d ∈ [0, 1] for the episodes from the next reset on
    /// ([`crate::curriculum`]); 1 (the default) is the paper's setting.
    pub fn set_difficulty(&mut self, d: f64) {
        self.difficulty = d.clamp(0.0, 1.0);
    }
    pub fn difficulty(&self) -> f64 {
        self.difficulty
    }
    /// The robot limits in force this episode (the config's at difficulty 1).
    pub fn robot_limits(&self) -> &RobotConfig {
        &self.robot
    }

    /// Force the object of the next reset (evaluation harness).
    pub fn set_schedule(&mut self, s: ObjectSchedule) {
        self.schedule = s;
    }

    fn next_object(&self) -> usize {
        let n = self.bank.len();
        match self.schedule {
            ObjectSchedule::Stride { stride } => {
                (self.index + self.episode as usize * stride.max(1)) % n
            }
            ObjectSchedule::Fixed(i) => i % n,
        }
    }

    /// Start a new episode (paper §III: robot at its initial state, object relocated on a table
    /// of random height). Writes the first observation into `obs` (length [`OBS_DIM`]).
    pub fn reset(&mut self, obs: &mut [f32]) -> fastgrasp_core::Result<()> {
        let q4 = self.cfg.robot.q4();
        if (self.bank.q4() - q4).abs() > 1e-9 {
            return Err(fastgrasp_core::Error::config(
                "robot.joint4_lock",
                format!(
                    "the env config locks joint 4 at q4 = {q4:.6} rad but its model bank was \
                     compiled with q4 = {:.6} rad; build the bank with ModelBank::for_robot(.., \
                     &config.robot)",
                    self.bank.q4()
                ),
            ));
        }
        let obj = self.next_object();
        self.episode += 1;
        if obj != self.obj || self.data.is_none() {
            let scene = self.bank.scene(obj)?;
            let model = scene.model.clone();
            self.data = Some(MjData::new(Box::new(model)));
            self.scene = Some(scene);
            self.obj = obj;
        }
        let cfg = self.cfg.clone();
        let scene = self.scene.clone().unwrap();
        let layout = &scene.layout;
        let bank = self.bank.clone();
        let object = bank.object(obj);
        let sc = &cfg.scene;
        let dr = &cfg.randomization;
        let rng = &mut self.rng_reset;
        let uni = |rng: &mut ChaCha8Rng, r: [f64; 2], on: bool| {
            if on && r[1] > r[0] {
                rng.random_range(r[0]..=r[1])
            } else {
                0.5 * (r[0] + r[1])
            }
        };
        let object_x = crate::curriculum::object_x_at(&cfg.curriculum, sc, self.difficulty);
        self.robot = crate::curriculum::robot_at(&cfg.curriculum, &cfg.robot, self.difficulty);
        let table_top = uni(rng, sc.table_height, dr.table_height);
        let ox = uni(rng, object_x, dr.object_pose);
        let oy = uni(rng, sc.object_y, dr.object_pose);
        let yaw = if dr.object_pose {
            rng.random_range(-sc.object_yaw..=sc.object_yaw)
        } else {
            0.0
        };
        let scales = ModelScales::sample(dr, rng);
        self.table_top = table_top;
        self.obj_rest_z = table_top + object.rest_z;

        let data = self.data.as_mut().unwrap();
        data.reset();
        // The MuJoCo timestep follows the control config (physics_hz × substeps).
        data.model_opt_mut().timestep = cfg.control.mj_dt();
        // Noslip passes (the MJCF's own option has none; the synthesis validation keeps that).
        data.model_opt_mut().noslip_iterations = cfg.control.noslip_iterations as i32;
        apply_model_scales(data, &scene, &scales);
        // Table: its top at the body origin (mocap), centred on the object region in x.
        let table = self.bank.table();
        let tx = 0.5 * (object_x[0] + object_x[1]);
        let ty = sc.table_near_edge_y + table.half_y;
        data.mocap_pos_mut()[layout.mocap_table] = [tx, ty, table_top];
        // Robot initial state: base at the origin facing +x, arm at home, hand open.
        {
            let q = data.qpos_mut();
            for i in 0..5 {
                q[layout.arm_qpos[i]] = cfg.robot.arm_home[i];
            }
            let a = layout.object_qpos;
            q[a] = ox;
            q[a + 1] = oy;
            q[a + 2] = self.obj_rest_z + 0.001;
            q[a + 3] = (0.5 * yaw).cos();
            q[a + 4] = 0.0;
            q[a + 5] = 0.0;
            q[a + 6] = (0.5 * yaw).sin();
        }
        let mut sent = Commands {
            arm: cfg.robot.arm_home,
            ..Default::default()
        };
        for i in 0..HAND_DOF {
            sent.hand[i] = 0.0f64.clamp(layout.hand_range[i][0], layout.hand_range[i][1]);
            data.qpos_mut()[layout.hand_qpos[i]] = sent.hand[i];
        }
        self.filter = CommandFilter { sent };
        self.desired = sent;
        self.filter.write_ctrl(data.ctrl_mut(), layout);
        data.forward();

        let object_rot = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).into_inner();
        let req = GuidanceRequest {
            env_index: self.index,
            object,
            object_pos: [ox, oy, self.obj_rest_z],
            object_rot,
            toward_robot: [0.0, -1.0, 0.0],
            camera_pos: data.cam_xpos()[layout.camera_wrist],
            camera_xmat: data.cam_xmat()[layout.camera_wrist],
            episode: self.episode,
        };
        let (g, cloud) = self.provider.guidance_with_cloud(&req);
        self.guidance = g;
        self.guidance_cloud = cloud.map(|c| (c, req.camera_pos));
        self.plan = if cfg.observation.reach_plan {
            Self::reach_plan(&scene, &cfg, table_top, &self.guidance)?
        } else {
            None
        };
        self.steps = 0;
        self.hold_time = 0.0;
        self.ever_held = false;
        self.contact_palm = None;
        self.ret = 0.0;
        self.last_inputs = None;
        self.term_sums = [0.0; 10];
        self.last_touch = [false; 9];
        self.last_detail.clear();
        self.last_palm_pos = Vector3::from(data.xpos()[layout.body_palm]);
        self.last_prior_action = [0.0; ACT_DIM];
        self.observe(obs);
        if let Some(name) = &cfg.observation.demonstrator {
            let mut prior = match self.prior.take() {
                Some(p) => p,
                None => crate::prior::make(name, &cfg.observation.demonstrator_params)?,
            };
            if let Some(e) = self.prior_error.take() {
                return Err(prior_error(name, &e));
            }
            let (bank, _) = self.shared();
            let ctx = crate::controller::EpisodeContext {
                trial: self.prior_episodes,
                seed: self.object_index() as u64,
                object: Some(bank.object(self.object_index())),
                env_config: self.config(),
                guidance: self.guidance(),
                point_cloud: self
                    .guidance_cloud
                    .as_ref()
                    .map_or(fastgrasp_core::CloudKind::Full, |(c, _)| c.kind),
                state: Some(crate::controller::StateView::new(self)),
            };
            let reset = prior.reset(&ctx);
            self.prior_episodes += 1;
            reset.map_err(|e| prior_error(name, &e))?;
            self.prior = Some(prior);
            self.observe_prior(obs);
            if let Some(e) = self.prior_error.take() {
                return Err(prior_error(name, &e));
            }
        }
        Ok(())
    }

    /// Write the demonstrator's action for the current state into its observation block
    /// (`observation.demonstrator`; a no-op without one).
    fn observe_prior(&mut self, obs: &mut [f32]) {
        let off = self.cfg.observation.demonstrator_offset();
        if self.cfg.actions.mode == crate::modifiers::ActionMode::DemonstratorModifiers {
            // The demonstrator acts in `step`, with the policy's modifiers; the block shows
            // what it executed last.
            if self.prior.is_some() {
                obs[off..off + ACT_DIM].copy_from_slice(&self.last_prior_action);
            }
            return;
        }
        let Some(mut prior) = self.prior.take() else {
            return;
        };
        let state = crate::controller::StateView::new(self);
        match prior.act(&obs[..off], Some(&state)) {
            Ok(a) => obs[off..off + ACT_DIM].copy_from_slice(&a),
            Err(e) => {
                obs[off..off + ACT_DIM].fill(0.0);
                self.prior_error = Some(e);
            }
        }
        self.prior = Some(prior);
    }

    /// The demonstrator's action for the current state with the policy's modifiers
    /// (`action[..MOD_DIM]`); zeros (base stops, arm home, hand open) if it fails, which the
    /// next reset reports.
    fn modified_prior_action(&mut self, action: &[f32]) -> [f32; ACT_DIM] {
        let m = self.cfg.actions.modifiers(action);
        let Some(mut prior) = self.prior.take() else {
            return [0.0; ACT_DIM];
        };
        prior.set_modifiers(&m);
        let state = crate::controller::StateView::new(self);
        let a = match prior.act(&[], Some(&state)) {
            Ok(a) => a,
            Err(e) => {
                self.prior_error = Some(e);
                [0.0; ACT_DIM]
            }
        };
        self.prior = Some(prior);
        a
    }

    /// Palm-frame position of the object centre.
    fn object_in_palm(data: &MjData<Box<MjModel>>, layout: &RobotLayout) -> Vector3<f64> {
        let p = Vector3::from(data.xpos()[layout.body_palm]);
        let r = mat_from_mj(&data.xmat()[layout.body_palm]);
        let o = Vector3::from(data.xipos()[layout.body_object]);
        r.transpose() * (o - p)
    }

    /// The geom pairs of `data`'s active (not excluded) contacts, into `buf`.
    pub(crate) fn collect_contacts(data: &MjData<Box<MjModel>>, buf: &mut Vec<(usize, usize)>) {
        buf.clear();
        for c in data.contact() {
            if c.exclude == 0 {
                buf.push((c.geom1 as usize, c.geom2 as usize));
            }
        }
    }

    /// MuJoCo's instability warnings (it resets the data itself on a bad qacc).
    fn warned(data: &MjData<Box<MjModel>>) -> bool {
        let w = data.warning();
        w[MjtWarning::mjWARN_BADQACC as usize].number > 0
            || w[MjtWarning::mjWARN_BADQPOS as usize].number > 0
            || w[MjtWarning::mjWARN_BADQVEL as usize].number > 0
    }

    /// A non-finite state.
    fn non_finite(data: &MjData<Box<MjModel>>) -> bool {
        !(data.qpos().iter().all(|v| v.is_finite()) && data.qvel().iter().all(|v| v.is_finite()))
    }

    /// Apply one policy action (length [`ACT_DIM`], in [-1, 1]; under `[env.actions] mode =
    /// "demonstrator_modifiers"` its first [`MOD_DIM`] entries are the demonstrator's
    /// corrections and the rest is ignored); writes the next observation.
    /// When the episode ends, `obs` holds its last observation and the caller resets.
    pub fn step(&mut self, action: &[f32], obs: &mut [f32]) -> StepResult {
        debug_assert!(action.len() >= self.cfg.actions.act_dim());
        let cfg = self.cfg.clone();
        // Under `[env.actions] mode = "demonstrator_modifiers"` the policy's action corrects
        // the demonstrator, whose action is executed; R_action penalises the corrections.
        let executed;
        let (action, policy_sq): (&[f32], Option<f64>) =
            if cfg.actions.mode == crate::modifiers::ActionMode::DemonstratorModifiers {
                let m = action.get(..MOD_DIM).unwrap_or(action);
                let sq = m
                    .iter()
                    .filter(|v| v.is_finite())
                    .map(|&v| f64::from(v.clamp(-1.0, 1.0)).powi(2))
                    .sum();
                executed = self.modified_prior_action(action);
                self.last_prior_action = executed;
                (&executed[..], Some(sq))
            } else {
                (action, None)
            };
        let scene = self.scene.clone().expect("reset first");
        let layout = &scene.layout;
        // Action noise (domain randomization) and non-finite rejection.
        let arm_rad = cfg.randomization.arm_noise_units == crate::randomization::ArmNoiseUnits::Rad;
        let mut a = [0f32; ACT_DIM];
        let mut action_sq = 0.0;
        for i in 0..ACT_DIM {
            let mut v = if action[i].is_finite() {
                action[i]
            } else {
                0.0
            };
            v = v.clamp(-1.0, 1.0);
            action_sq += (v as f64) * (v as f64);
            if cfg.randomization.action_noise > 0.0 {
                let n = gaussian(&mut self.rng_noise);
                // Arm entries (2..7) take radians after decoding under `arm_noise_units = "rad"`;
                // the draw is made either way so the other entries' noise is unchanged.
                if !(arm_rad && (2..7).contains(&i)) {
                    v += (cfg.randomization.action_noise * n) as f32;
                }
            }
            a[i] = v;
        }
        if let Some(sq) = policy_sq {
            action_sq = sq;
        }
        self.desired = decode_action(&a, &self.robot, layout);
        if arm_rad && cfg.randomization.arm_action_noise_rad > 0.0 {
            for i in 0..5 {
                let r = layout.arm_range[i];
                let n = cfg.randomization.arm_action_noise_rad * gaussian(&mut self.rng_arm_noise);
                self.desired.arm[i] = (self.desired.arm[i] + n).clamp(r[0], r[1]);
            }
        }
        let mj_dt = cfg.control.mj_dt();
        let phys_dt = 1.0 / cfg.control.physics_hz;
        let mut end: Option<EndReason> = None;
        let data = self.data.as_mut().unwrap();
        'outer: for _ in 0..cfg.control.decimation {
            for _ in 0..cfg.control.substeps {
                self.filter.advance(&self.desired, &self.robot, mj_dt);
                self.filter.write_ctrl(data.ctrl_mut(), layout);
                if let Some(rec) = self.ctrl_record.as_mut() {
                    rec.extend_from_slice(data.ctrl());
                }
                data.step();
            }
            if Self::warned(data) || (self.steps == 0 && Self::non_finite(data)) {
                end = Some(EndReason::Diverged);
                self.diverged_total += 1;
                break 'outer;
            }
            Self::collect_contacts(data, &mut self.contacts_buf);
            let cs: ContactSummary = summarize(
                &self.contacts_buf,
                layout,
                crate::contacts::HandTableRule::of(
                    cfg.episode.hand_table_terminates,
                    cfg.episode.finger_table_allowed,
                ),
            );
            let oz = data.xipos()[layout.body_object][2];
            let ep = &cfg.episode;
            let tick = |hold_time, ever_held| TickState {
                contacts: &cs,
                object_z: oz,
                rest_z: self.obj_rest_z,
                table_top: self.table_top,
                hold_time,
                ever_held,
            };
            // The termination table (`terminations.rs`): checks before the hold update …
            let before = tick(self.hold_time, self.ever_held);
            if let Some(t) = TICK_TERMINATIONS
                .iter()
                .find(|t| t.phase == Phase::BeforeHold && (t.check)(&before, ep))
            {
                if let Some((p1, p2)) = cs.unintended {
                    // "hand-table (th_tip_col, table)": the parts, then the geoms that touched.
                    let m = data.model();
                    let name = |g: usize| {
                        m.id_to_name(MjtObjBase::mjOBJ_GEOM, g)
                            .map_or_else(|| format!("geom {g}"), str::to_string)
                    };
                    self.last_detail = match cs.unintended_geoms {
                        Some((g1, g2)) => format!(
                            "{}-{} ({}, {})",
                            part_name(p1),
                            part_name(p2),
                            name(g1),
                            name(g2)
                        ),
                        None => format!("{}-{}", part_name(p1), part_name(p2)),
                    };
                }
                end = Some(t.reason);
                break 'outer;
            }
            if cs.hand_object > 0 && self.contact_palm.is_none() {
                self.contact_palm = Some(Self::object_in_palm(data, layout));
            }
            if held(&cs, lifted(oz, self.obj_rest_z, ep), ep) {
                self.hold_time += phys_dt;
                self.ever_held = true;
            } else {
                self.hold_time = 0.0;
            }
            // … and after it.
            let after = tick(self.hold_time, self.ever_held);
            if let Some(t) = TICK_TERMINATIONS
                .iter()
                .find(|t| t.phase == Phase::AfterHold && (t.check)(&after, ep))
            {
                end = Some(t.reason);
                break 'outer;
            }
        }
        if end.is_none() {
            let v = &data.qvel()[layout.object_qvel..layout.object_qvel + 3];
            if ejected(
                (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
                &cfg.episode,
            ) {
                self.last_detail = "object ejected".into();
                end = Some(EndReason::Diverged);
                self.diverged_total += 1;
            }
        }
        if end.is_none() && Self::non_finite(data) {
            end = Some(EndReason::Diverged);
            self.diverged_total += 1;
        }
        self.steps += 1;
        if end.is_none() && time_limit(self.steps, cfg.control.policy_dt(), &cfg.episode) {
            end = Some(if success_at_time_limit(self.hold_time, &cfg.episode) {
                EndReason::Success
            } else {
                EndReason::TimeLimit
            });
        }
        let diverged = end == Some(EndReason::Diverged);
        let mut res = StepResult {
            end,
            ..Default::default()
        };
        if diverged {
            // State is not trustworthy: no reward, a zero observation, and the caller resets.
            obs.iter_mut().for_each(|o| *o = 0.0);
            self.last_inputs = None;
        } else {
            let x = self.reward_inputs(action_sq);
            res.reward = cfg.rewards.evaluate(&x, &mut res.terms);
            self.last_inputs = Some(x);
            self.observe(obs);
            self.observe_prior(obs);
        }
        self.ret += res.reward;
        for i in 0..10 {
            self.term_sums[i] += res.terms[i];
        }
        if let Some(reason) = end {
            let hod_cm = match (self.contact_palm, diverged) {
                (Some(p0), false) => {
                    let p1 = Self::object_in_palm(self.data.as_ref().unwrap(), layout);
                    Some((p1 - p0).norm() * 100.0)
                }
                _ => None,
            };
            self.last_summary = Some(EpisodeSummary {
                object: self.bank.object(self.obj).id.clone(),
                length: self.steps,
                reason,
                success: reason == EndReason::Success,
                hod_cm,
                ret: self.ret,
                term_sums: self.term_sums,
                detail: self.last_detail.clone(),
            });
        }
        res
    }

    /// g's whole-body reach solution (`fastgrasp_env::reach`, default parameters, as the
    /// pipeline's reach filter and the reach follower solve it); None when not reachable.
    fn reach_plan(
        scene: &crate::model_bank::CompiledScene,
        cfg: &EnvConfig,
        table_top: f64,
        g: &crate::guidance::Guidance,
    ) -> fastgrasp_core::Result<Option<ReachPlan>> {
        let mut r = crate::reach::Reacher::new(scene, cfg, table_top, Default::default())?;
        let res = r.check(&crate::reach::GraspPose {
            pos: Vector3::from(g.pos),
            rot: fastgrasp_core::matrix_from_euler(g.rot),
            qpos: g.qpos,
        });
        Ok(match (res.reachable, res.pregrasp, res.grasp) {
            (true, Some(p), Some(q)) => Some(ReachPlan {
                q_pre: p.q_arm,
                q_grasp: q.q_arm,
                x_pre: p.base_x,
                x_grasp: q.base_x,
            }),
            _ => None,
        })
    }

    fn reward_inputs(&mut self, action_sq: f64) -> RewardInputs {
        let layout = &self.scene.as_ref().unwrap().layout;
        let data = self.data.as_ref().unwrap();
        let cfg = &self.cfg;
        let palm = Vector3::from(data.xpos()[layout.body_palm]);
        let rot_ee = euler_from_matrix(&mat_from_mj(&data.xmat()[layout.body_palm]));
        let v_ee = (palm - self.last_palm_pos).norm() / cfg.control.policy_dt();
        let g = Vector3::from(self.guidance.pos);
        let v_close =
            ((g - self.last_palm_pos).norm() - (g - palm).norm()) / cfg.control.policy_dt();
        self.last_palm_pos = palm;
        let shoulder = Vector3::from(data.xpos()[layout.body_shoulder]);
        let qv = data.qvel();
        let yaw = data.qpos()[layout.base_qpos[2]];
        let (vx, vy) = (qv[layout.base_qvel[0]], qv[layout.base_qvel[1]]);
        let v_f = vx * yaw.cos() + vy * yaw.sin();
        let q = data.qpos();
        let mut q_hand = [0.0; HAND_DOF];
        for i in 0..HAND_DOF {
            q_hand[i] = q[layout.hand_qpos[i]];
        }
        let touch = self.last_touch;
        let mut c_fingers = [false; 8];
        c_fingers.copy_from_slice(&touch[1..9]);
        RewardInputs {
            pos_ee: palm.into(),
            rot_ee,
            v_ee,
            v_close,
            r_arm: (palm - shoulder).norm(),
            v_f,
            v_y: qv[layout.base_qvel[2]],
            base_xy: [q[layout.base_qpos[0]], q[layout.base_qpos[1]]],
            base_vel_xy: [vx, vy],
            base_yaw: yaw,
            heading0: [1.0, 0.0],
            pos_obj: data.xipos()[layout.body_object],
            q_hand,
            pos_g: self.guidance.pos,
            rot_g: self.guidance.rot,
            q_g: self.guidance.qpos,
            c_palm: touch[0],
            c_fingers,
            hold_time: self.hold_time,
            action_sq,
        }
    }

    /// Assemble O_t from the current state (with observation noise), through the functions
    /// the deployment runtime uses (`observation::{measure, observation_parts}`).
    fn observe(&mut self, obs: &mut [f32]) {
        let layout = &self.scene.as_ref().unwrap().layout;
        let data = self.data.as_ref().unwrap();
        let cfg = &self.cfg;
        let dr = &cfg.randomization;
        let rng = &mut self.rng_noise;
        let noise = |s: f64| if s > 0.0 { s * gaussian(rng) } else { 0.0 };
        let m = measure(data, layout, cfg.episode.touch_threshold_n);
        self.last_touch = m.contacts;
        let sigma = ObsNoise {
            joint: dr.obs_noise_joint,
            object: dr.obs_noise_object,
        };
        let p = observation_parts(&m, &self.guidance, sigma, noise);
        assemble_observation(
            &p,
            cfg.observation.tactile,
            cfg.observation.guidance,
            &mut obs[..OBS_DIM],
        );
        if cfg.observation.reach_plan {
            assemble_plan(
                self.plan.as_ref(),
                m.base_pose[0],
                &mut obs[OBS_DIM..OBS_DIM + PLAN_DIM],
            );
        }
    }

    /// What the reward terms read at the last step (world frame; None before the first step
    /// of an episode or after a diverged one): lets a script re-score a trajectory under
    /// another reward reading.
    pub fn last_reward_inputs(&self) -> Option<&RewardInputs> {
        self.last_inputs.as_ref()
    }

    /// Reward term names in table order.
    pub fn reward_term_names() -> Vec<String> {
        term_names()
    }

    /// Current binary touch bits (palm first).
    pub fn touch(&self) -> [bool; 9] {
        self.last_touch
    }

    /// Base forward velocity (m/s) from the state.
    pub fn base_forward_velocity(&self) -> f64 {
        let layout = self.layout();
        let d = self.data();
        let yaw = d.qpos()[layout.base_qpos[2]];
        d.qvel()[layout.base_qvel[0]] * yaw.cos() + d.qvel()[layout.base_qvel[1]] * yaw.sin()
    }

    /// The commands the last action decoded to, action noise included (the rate limiter's
    /// target): arm joint targets in rad, hand joint targets in rad, base speeds in m/s, rad/s.
    pub fn desired_commands(&self) -> &Commands {
        &self.desired
    }

    /// The commands currently sent to the actuators (after rate limiting).
    pub fn sent_commands(&self) -> &Commands {
        &self.filter.sent
    }

    /// Replace the commands currently sent (the rate limiter's state), e.g. after a scripted
    /// [`crate::hand_posture::close_on_object`] so that stepping continues from that posture.
    pub fn set_sent_commands(&mut self, sent: Commands) {
        self.filter.sent = sent;
        self.desired = sent;
    }

    /// Observation dimension of the paper's O_t (the default config's).
    pub const fn obs_dim() -> usize {
        OBS_DIM
    }

    /// Observation dimension of this env's config (longer with `observation.reach_plan`).
    pub fn obs_len(&self) -> usize {
        self.cfg.observation.obs_dim()
    }
}

fn part_name(p: Part) -> &'static str {
    match p {
        Part::Floor => "floor",
        Part::Table => "table",
        Part::Object => "object",
        Part::Base => "base",
        Part::Arm => "arm",
        Part::Hand => "hand",
    }
}

/// Write `nominal × scale` into the env's model copy for every randomized parameter.
fn apply_model_scales(data: &mut MjData<Box<MjModel>>, scene: &CompiledScene, s: &ModelScales) {
    let nominal = &scene.model;
    let layout = &scene.layout;
    // SAFETY: only parameter values are written (no sizes or addresses), into arrays whose
    // lengths equal the nominal model's (the copy was cloned from it).
    let m = unsafe { data.model_mut() };
    let nb = nominal.body_mass();
    let mb = m.body_mass_mut();
    mb[layout.body_object] = nb[layout.body_object] * s.object_mass;
    let nf = nominal.geom_friction();
    let mf = m.geom_friction_mut();
    for g in 0..nf.len() {
        let p = layout.geom_part[g];
        if matches!(p, Part::Object | Part::Hand) {
            mf[g][0] = nf[g][0] * s.friction;
        }
    }
    let nd = nominal.dof_damping();
    let nfl = nominal.dof_frictionloss();
    let md = m.dof_damping_mut();
    for &v in layout.arm_qvel.iter().chain(layout.hand_qvel.iter()) {
        md[v] = nd[v] * s.joint_damping;
    }
    let mfl = m.dof_frictionloss_mut();
    for &v in layout.arm_qvel.iter().chain(layout.hand_qvel.iter()) {
        mfl[v] = nfl[v] * s.joint_friction;
    }
    let ng = nominal.actuator_gainprm();
    let nbias = nominal.actuator_biasprm();
    for &a in layout.act_hand.iter() {
        let kp = ng[a][0] * s.hand_kp;
        // SAFETY: gain/bias parameters are plain values MuJoCo reads each step; no sizes change.
        unsafe {
            m.actuator_gainprm_mut()[a][0] = kp;
            m.actuator_biasprm_mut()[a][1] = nbias[a][1] * s.hand_kp;
        }
    }
}

/// The env error for a demonstrator (`observation.demonstrator = name`) that failed.
fn prior_error(name: &str, e: &crate::controller::ControlError) -> fastgrasp_core::Error {
    fastgrasp_core::Error::config(
        "observation.demonstrator",
        format!("the demonstrator `{name}` failed: {e}"),
    )
}
