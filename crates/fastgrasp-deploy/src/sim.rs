//! The simulator as one more robot (ARCHITECTURE.md: "the sim is one more implementation of the
//! traits"): a [`FastGraspEnv`] stepped in lock step with the loop's clock. Sensors come from
//! MuJoCo through `fastgrasp_env::observation::measure` (the env's own code), the wrist cloud
//! from the depth-camera ray model of `fastgrasp_objects::partial_cloud`, commands go back into
//! the env through the inverse of its action mapping (the env then applies its own rate limits).

use fastgrasp_core::HAND_DOF;
use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;

use fastgrasp_env::observation::{Measurements, measure};
use fastgrasp_env::{ACT_DIM, EnvConfig, FastGraspEnv, HeuristicGuidance, ModelBank, OBS_DIM};
use fastgrasp_env::{Guidance, ObjectSchedule};
use fastgrasp_objects::partial_cloud::{CameraPose, DepthCamera, PartialCloudConfig};
use fastgrasp_sim::RobotLayout;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::clock::Clock;
use crate::command::CommandSink;
use crate::config::{CloudView, DeployConfig};
use crate::error::{DeployError, Result};
use crate::sensors::*;
use crate::stack::RobotSinks;

/// Map commands (v_f m/s, v_y rad/s, arm and hand joint targets rad) to the env's action in
/// [−1, 1]²³: the inverse of `fastgrasp_env::actions::decode_action`.
pub fn encode_commands(
    base: [f64; 2],
    arm: [f64; 5],
    hand: [f64; HAND_DOF],
    cfg: &fastgrasp_env::config::RobotConfig,
    layout: &RobotLayout,
    action: &mut [f32; ACT_DIM],
) {
    let c = |x: f64| x.clamp(-1.0, 1.0) as f32;
    action[0] = c(base[0] / cfg.max_forward_speed);
    action[1] = c(base[1] / cfg.max_yaw_rate);
    for i in 0..5 {
        action[2 + i] = c((arm[i] - cfg.arm_home[i]) / cfg.arm_action_half_range[i]);
    }
    for i in 0..HAND_DOF {
        let [lo, hi] = layout.hand_range[i];
        action[7 + i] = c(2.0 * (hand[i] - lo) / (hi - lo) - 1.0);
    }
}

fn reset_err(source: fastgrasp_core::Error) -> DeployError {
    DeployError::Sim {
        what: "simulator reset",
        source,
    }
}

/// The simulated robot's state, shared by its sensor and command handles.
pub struct SimCore {
    env: FastGraspEnv,
    cfg: Arc<EnvConfig>,
    layout: RobotLayout,
    obs: Vec<f32>,
    /// When set, the env's own observation after every reset and step is appended (the
    /// observation-equality test compares the loop's against these).
    pub env_obs_log: Option<Vec<Vec<f32>>>,
    base: [f64; 2],
    arm: [f64; 5],
    hand: [f64; HAND_DOF],
    meas: Measurements,
    t: f64,
    status: EpisodeStatus,
    done_at: f64,
    end_pause_s: f64,
    camera: DepthCamera,
    view: CloudView,
    view_distance_m: f64,
    view_elevation_deg: f64,
    cloud_rng: ChaCha8Rng,
    /// Policy steps simulated.
    pub steps: u64,
}

impl SimCore {
    fn refresh(&mut self) {
        self.meas = measure(
            self.env.data(),
            &self.layout,
            self.cfg.episode.touch_threshold_n,
        );
    }

    fn start_episode(&mut self) -> Result<()> {
        self.env.reset(&mut self.obs).map_err(reset_err)?;
        self.after_reset();
        Ok(())
    }

    /// Take over the env's initial commands, open a new episode id, read the sensors.
    fn after_reset(&mut self) {
        let s = self.env.sent_commands();
        self.base = [s.v_f, s.v_y];
        self.arm = s.arm;
        self.hand = s.hand;
        if let Some(log) = self.env_obs_log.as_mut() {
            log.push(self.obs.clone());
        }
        self.status = EpisodeStatus {
            id: self.status.id + 1,
            ..Default::default()
        };
        self.refresh();
    }

    /// Advance one policy period: step the env with the latest commands, or, after an episode
    /// ended, wait `end_pause_s` and start the next one.
    pub fn advance(&mut self) -> Result<()> {
        let dt = self.cfg.control.policy_dt();
        if self.status.done {
            if self.t - self.done_at >= self.end_pause_s - 1e-9 {
                self.start_episode()?;
            }
            self.t += dt;
            return Ok(());
        }
        let mut a = [0f32; ACT_DIM];
        encode_commands(
            self.base,
            self.arm,
            self.hand,
            &self.cfg.robot,
            &self.layout,
            &mut a,
        );
        let r = self.env.step(&a, &mut self.obs);
        self.steps += 1;
        self.t += dt;
        if let Some(log) = self.env_obs_log.as_mut() {
            log.push(self.obs.clone());
        }
        self.refresh();
        if let Some(end) = r.end {
            self.status.done = true;
            self.status.success = end == fastgrasp_env::EndReason::Success;
            self.status.reason = end.as_str().to_string();
            self.done_at = self.t;
        }
        Ok(())
    }

    /// Start logging the env's observations (with the current one first).
    pub fn start_obs_log(&mut self) {
        self.env_obs_log = Some(vec![self.obs.clone()]);
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.t
    }
    /// The env's guidance of the current episode (world frame).
    pub fn env_guidance(&self) -> Guidance {
        *self.env.guidance()
    }
    /// The current measurements (what every sensor stream reports).
    pub fn measurements(&self) -> &Measurements {
        &self.meas
    }
    /// The current episode status.
    pub fn status(&self) -> &EpisodeStatus {
        &self.status
    }
    /// The last commands received (base, arm, hand).
    pub fn commands(&self) -> ([f64; 2], [f64; 5], [f64; HAND_DOF]) {
        (self.base, self.arm, self.hand)
    }
    /// Receive commands (the bridge's subscribers, the in-process sinks).
    pub fn set_base(&mut self, v: [f64; 2]) {
        self.base = v;
    }
    pub fn set_arm(&mut self, v: [f64; 5]) {
        self.arm = v;
    }
    pub fn set_hand(&mut self, v: [f64; HAND_DOF]) {
        self.hand = v;
    }
    /// The env (tests, rendering).
    pub fn env(&self) -> &FastGraspEnv {
        &self.env
    }

    /// Capture the wrist camera's object cloud (world frame, m) in the current state. At the
    /// home posture the wrist camera does not see an object 2 m ahead (and re-aiming it from
    /// the wrist looks through the hand), so when the object is outside its field of view the
    /// cloud is taken by the same depth-camera model placed `view_distance_m` from the object,
    /// looking at it from where `sim.cloud_view` says (by default on the line to the wrist
    /// camera: the side the env's perception sees): the stand-in for pointing the camera at
    /// the table before the run (docs/deploy.md).
    pub fn capture_cloud(&mut self) -> Result<Vec<[f64; 3]>> {
        let cam = self.layout.camera_wrist;
        let objects = self.layout.object_geoms.clone();
        let body_object = self.layout.body_object;
        let (dist, elev) = (self.view_distance_m, self.view_elevation_deg.to_radians());
        let data = self.env.data_mut();
        let mut pose = CameraPose::from_xmat(data.cam_xpos()[cam], &data.cam_xmat()[cam]);
        pose.mount_body = Some(data.model().cam_bodyid()[cam] as usize);
        let target = data.xipos()[body_object];
        if !self.camera.in_fov(&pose, target) {
            let eye = match self.view {
                CloudView::WristLine => {
                    let w = data.cam_xpos()[cam];
                    let d = [w[0] - target[0], w[1] - target[1], w[2] - target[2]];
                    let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-9);
                    std::array::from_fn(|k| target[k] + dist * d[k] / n)
                }
                // The robot side of the object: −y (the table is on the robot's left).
                CloudView::RobotSide => [
                    target[0],
                    target[1] - dist * elev.cos(),
                    target[2] + dist * elev.sin(),
                ],
            };
            if let Some(p) = CameraPose::look_at(eye, target, [0.0, 0.0, 1.0]) {
                pose = p;
            }
        }
        self.camera
            .capture(data, &pose, &objects, &mut self.cloud_rng)
            .map(|c| c.points)
            .map_err(DeployError::Camera)
    }
}

/// A handle on the simulated robot (cheap to clone; single-threaded).
#[derive(Clone)]
pub struct SimRobot {
    core: Rc<RefCell<SimCore>>,
}

impl SimRobot {
    /// The simulator with the env config of `cfg.sim` (object `cfg.sim.object` of the default
    /// primitives, seed `cfg.sim.seed`), reset to its first episode.
    pub fn new(cfg: &DeployConfig) -> Result<Self> {
        Self::with_env_config(cfg, cfg.env_config()?)
    }

    /// The simulator with an explicit env config (tests: e.g. observation noise off).
    pub fn with_env_config(cfg: &DeployConfig, env_cfg: EnvConfig) -> Result<Self> {
        let env_cfg = Arc::new(env_cfg);
        let prims = fastgrasp_sim::primitives::default_primitives();
        let obj = prims.get(cfg.sim.object).cloned().ok_or_else(|| {
            DeployError::config(
                "sim.object",
                cfg.sim.object,
                format!(
                    "there are {} default primitives (0..{})",
                    prims.len(),
                    prims.len() - 1
                ),
            )
        })?;
        let bank = Arc::new(
            ModelBank::for_robot(vec![obj], Default::default(), &env_cfg.robot).map_err(
                |source| DeployError::Model {
                    what: "simulator model",
                    source,
                },
            )?,
        );
        let mut env = FastGraspEnv::new(
            env_cfg.clone(),
            bank,
            Arc::new(HeuristicGuidance),
            0,
            cfg.sim.seed,
            ObjectSchedule::Fixed(0),
        );
        let mut obs = vec![0f32; OBS_DIM];
        env.reset(&mut obs).map_err(reset_err)?;
        let layout = env.layout().clone();
        let camera =
            DepthCamera::new(PartialCloudConfig::default()).map_err(DeployError::CameraConfig)?;
        let mut core = SimCore {
            env,
            cfg: env_cfg,
            layout,
            obs,
            env_obs_log: None,
            base: [0.0; 2],
            arm: [0.0; 5],
            hand: [0.0; HAND_DOF],
            meas: Measurements::default(),
            t: 0.0,
            status: EpisodeStatus::default(),
            done_at: 0.0,
            end_pause_s: cfg.sim.end_pause_s,
            camera,
            view: cfg.sim.cloud_view,
            view_distance_m: cfg.sim.cloud_view_distance_m,
            view_elevation_deg: cfg.sim.cloud_view_elevation_deg,
            cloud_rng: ChaCha8Rng::seed_from_u64(cfg.sim.seed ^ 0xC10D),
            steps: 0,
        };
        core.after_reset();
        Ok(SimRobot {
            core: Rc::new(RefCell::new(core)),
        })
    }

    /// Borrow the simulator state.
    pub fn core(&self) -> std::cell::RefMut<'_, SimCore> {
        self.core.borrow_mut()
    }

    /// Command sinks and sensors for the loop.
    pub fn io(&self) -> crate::RobotIo {
        crate::RobotIo {
            sinks: RobotSinks {
                base: Box::new(SimBase(self.clone())),
                arm: Box::new(SimArm(self.clone())),
                hand: Box::new(SimHand(self.clone())),
            },
            sensors: Box::new(self.clone()),
        }
    }

    fn stamp<T>(&self, value: T) -> Option<Stamped<T>> {
        Some(Stamped {
            t: self.core.borrow().t,
            value,
        })
    }
}

struct SimBase(SimRobot);
struct SimArm(SimRobot);
struct SimHand(SimRobot);

impl CommandSink<2> for SimBase {
    fn send(&mut self, _t: f64, cmd: [f64; 2]) -> [f64; 2] {
        self.0.core().set_base(cmd);
        cmd
    }
}
impl CommandSink<5> for SimArm {
    fn send(&mut self, _t: f64, cmd: [f64; 5]) -> [f64; 5] {
        self.0.core().set_arm(cmd);
        cmd
    }
}
impl CommandSink<HAND_DOF> for SimHand {
    fn send(&mut self, _t: f64, cmd: [f64; HAND_DOF]) -> [f64; HAND_DOF] {
        self.0.core().set_hand(cmd);
        cmd
    }
}

impl JointStateSource for SimRobot {
    fn joint_positions(&mut self) -> Option<Stamped<JointPositions>> {
        let m = *self.core.borrow().measurements();
        self.stamp(JointPositions {
            arm: m.q_arm,
            hand: m.q_hand,
        })
    }
}
impl BaseVelocitySource for SimRobot {
    fn base_velocity(&mut self) -> Option<Stamped<[f64; 2]>> {
        let m = *self.core.borrow().measurements();
        self.stamp([m.v_f, m.v_y])
    }
}
impl TactileSource for SimRobot {
    fn tactile(&mut self) -> Option<Stamped<[bool; 9]>> {
        let m = *self.core.borrow().measurements();
        self.stamp(m.contacts)
    }
}
impl ObjectSource for SimRobot {
    fn object(&mut self) -> Option<Stamped<ObjectEstimate>> {
        let m = *self.core.borrow().measurements();
        self.stamp(ObjectEstimate {
            in_camera: m.obj_cam,
            palm_distance: m.obj_palm_dist,
        })
    }
}
impl OdometrySource for SimRobot {
    fn base_pose(&mut self) -> Option<Stamped<[f64; 3]>> {
        let m = *self.core.borrow().measurements();
        self.stamp(m.base_pose)
    }
}
impl DepthCloudSource for SimRobot {
    fn capture_cloud(&mut self) -> Result<Vec<[f64; 3]>> {
        self.core().capture_cloud()
    }
}
impl EpisodeSource for SimRobot {
    fn episode(&mut self) -> Option<EpisodeStatus> {
        Some(self.core.borrow().status().clone())
    }
}
impl EStopSource for SimRobot {
    fn estop(&mut self) -> bool {
        false
    }
}
impl Clock for SimRobot {
    fn now(&self) -> f64 {
        self.core.borrow().t
    }
    /// Simulated time: step the physics one policy period at a time until `t`.
    fn wait_until(&mut self, t: f64) {
        loop {
            let mut c = self.core();
            if c.t >= t - 1e-9 {
                return;
            }
            if let Err(e) = c.advance() {
                // A reset failure cannot be returned through the clock: end the episode as
                // diverged so the loop reports it and stops.
                c.status.done = true;
                c.status.reason = format!("diverged: {e}");
                c.t = t;
                return;
            }
        }
    }
}
