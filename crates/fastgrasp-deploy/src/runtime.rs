//! The 15 Hz deployment loop (paper §III Real-world Setup, §V-D): at episode start capture the
//! wrist cloud and compute the guidance through [`CloudGuidance`]; then every period read the
//! sensors, assemble O_t with the simulator env's own functions
//! (`fastgrasp_env::observation::{observation_parts, assemble_observation}`, no train/deploy
//! skew), run the controller, decode the action as the env does, tighten touching fingers
//! (§V-D iv), and send through the safety stacks. Deadline misses and jitter are counted.

use std::time::Instant;

use fastgrasp_env::actions::Commands;
use fastgrasp_env::actions::decode_action;
use fastgrasp_env::guidance::PerceivedCloud;
use fastgrasp_env::observation::{Measurements, ObsNoise, assemble_observation, observation_parts};
use fastgrasp_env::{CloudGuidance, Guidance, OBS_DIM, RobotState};
use serde::Serialize;

use crate::RobotIo;
use crate::config::DeployConfig;
use crate::controller::{Controller, EpisodeContext};
use crate::error::{DeployError, Result};
use crate::model::RobotModel;
use crate::sensors::Sensors;
use crate::stack::{SafetyStacks, Sent};
use crate::tactile::tighten;
use crate::timing::{LoopTiming, percentile};
use fastgrasp_core::CloudKind;

/// One episode as the loop saw it.
#[derive(Debug, Clone, Serialize)]
pub struct EpisodeResult {
    pub id: u64,
    pub success: bool,
    /// End reason reported by the robot side (`success`, `drop`, ...) or `loop_timeout`.
    pub reason: String,
    /// Control ticks run in the episode.
    pub ticks: u64,
    /// Points of the cloud the guidance was computed from.
    pub cloud_points: usize,
    /// The guidance (world / odometry frame).
    pub guidance: Guidance,
    /// Cloud capture + guidance computation at the episode's start (ms, wall clock).
    pub guidance_ms: f64,
    /// The table-top height the episode's robot state used (m, odometry frame):
    /// `loop.table_top_m`, else the lowest point of the episode's cloud.
    pub table_top_m: f64,
}

/// What a run reports (the `fastgrasp deploy --json` object).
#[derive(Debug, Clone, Serialize)]
pub struct LoopReport {
    pub controller: String,
    pub guidance: String,
    pub rate_hz: f64,
    pub episodes: usize,
    pub successes: usize,
    /// Ticks whose compute took longer than the period or that started over a period late.
    pub deadline_misses: u64,
    /// Transitions of the watchdog into its tripped state.
    pub watchdog_trips: u64,
    /// Non-finite commands replaced by the NaN guards.
    pub nan_rejections: u64,
    /// Fingers tightened by tactile adaptation, summed over ticks.
    pub tactile_tightenings: u64,
    /// Control ticks (with an active episode).
    pub ticks: u64,
    /// Compute time per tick: sensors → observation → policy → filters → publish (ms),
    /// including, on an episode's first tick, the cloud capture and guidance computation.
    pub p50_step_ms: f64,
    pub p99_step_ms: f64,
    pub max_step_ms: f64,
    /// The control tick alone (measurements → observation → policy → filters → clamp →
    /// publish, ms): what the 15 Hz budget is spent on while an episode runs.
    pub p50_control_ms: f64,
    pub p99_control_ms: f64,
    pub max_control_ms: f64,
    /// Cloud capture + guidance computation, once per episode (ms): mean and largest.
    pub guidance_ms: f64,
    pub max_guidance_ms: f64,
    /// Tick start jitter against the schedule (ms, loop clock; 0 on simulated time).
    pub jitter_p50_ms: f64,
    pub jitter_p99_ms: f64,
    pub jitter_max_ms: f64,
    pub results: Vec<EpisodeResult>,
    /// Observations of every control tick (when recording).
    #[serde(skip)]
    pub obs_log: Vec<Vec<f32>>,
    /// (time, commands that reached the robot) of every tick (when recording).
    #[serde(skip)]
    pub sent_log: Vec<(f64, Sent)>,
    /// (tick time, arrival time of the oldest required stream) of every control tick (when
    /// recording; NaN when a stream never arrived).
    #[serde(skip)]
    pub stamp_log: Vec<(f64, f64)>,
}

/// The loop's inputs besides the robot.
pub struct DeployLoop<'a> {
    pub cfg: &'a DeployConfig,
    pub model: &'a RobotModel,
    pub controller: &'a mut dyn Controller,
    pub guidance: &'a mut dyn CloudGuidance,
    /// Keep the per-tick observations and sent commands in the report.
    pub record: bool,
}

struct Active {
    id: u64,
    guidance: Guidance,
    start_t: f64,
    ticks: u64,
    cloud_points: usize,
    guidance_s: f64,
    table_top: f64,
}

/// The commands a [`Sent`] carries, as the env names them (the robot state's `sent`).
fn commands(s: &Sent) -> Commands {
    Commands {
        v_f: s.base[0],
        v_y: s.base[1],
        arm: s.arm,
        hand: s.hand,
    }
}

/// The table top of an episode (m): `configured`, else the lowest point of its cloud (the
/// segmented object rests on the table).
pub fn table_top_of(configured: Option<f64>, cloud: &[[f64; 3]]) -> f64 {
    configured.unwrap_or_else(|| cloud.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min))
}

/// The newest sample of every required stream, and the oldest arrival time among them.
fn read_measurements(s: &mut dyn Sensors) -> Option<(Measurements, f64)> {
    let j = s.joint_positions()?;
    let v = s.base_velocity()?;
    let c = s.tactile()?;
    let o = s.object()?;
    let p = s.base_pose()?;
    let oldest = j.t.min(v.t).min(c.t).min(o.t).min(p.t);
    Some((
        Measurements {
            q_arm: j.value.arm,
            q_hand: j.value.hand,
            v_f: v.value[0],
            v_y: v.value[1],
            obj_cam: o.value.in_camera,
            obj_palm_dist: o.value.palm_distance,
            contacts: c.value,
            base_pose: p.value,
        },
        oldest,
    ))
}

impl DeployLoop<'_> {
    /// Run `cfg.loop.episodes` episodes on `io`. Errors (no episode starting, a guidance or
    /// controller failure) stop the robot first and name the cause.
    pub fn run(&mut self, io: RobotIo) -> Result<LoopReport> {
        let cfg = self.cfg;
        let model = self.model;
        let RobotIo { sinks, mut sensors } = io;
        let mut stacks = SafetyStacks::new(cfg, model, sinks);
        let period = cfg.control.period();
        let (arm0, hand0) = model.initial_targets();
        let n = cfg.control.toward_robot;
        let nn = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let toward = [n[0] / nn, n[1] / nn, n[2] / nn];
        let mut report = LoopReport {
            controller: self.controller.name().to_string(),
            guidance: self.guidance.name().to_string(),
            rate_hz: cfg.control.rate_hz,
            episodes: 0,
            successes: 0,
            deadline_misses: 0,
            watchdog_trips: 0,
            nan_rejections: 0,
            tactile_tightenings: 0,
            ticks: 0,
            p50_step_ms: 0.0,
            p99_step_ms: 0.0,
            max_step_ms: 0.0,
            p50_control_ms: 0.0,
            p99_control_ms: 0.0,
            max_control_ms: 0.0,
            guidance_ms: 0.0,
            max_guidance_ms: 0.0,
            jitter_p50_ms: 0.0,
            jitter_p99_ms: 0.0,
            jitter_max_ms: 0.0,
            results: Vec::new(),
            obs_log: Vec::new(),
            sent_log: Vec::new(),
            stamp_log: Vec::new(),
        };
        // What the controller is told at each episode start: the trained robot's action
        // mapping and observation switches, the loop's g, no object model and no simulator.
        let mut env_cfg = cfg.env_config()?;
        env_cfg.robot = model.robot.clone();
        env_cfg.observation = model.observation.clone();
        // The robot's state from its sensors, for controllers that read one (the reach
        // follower under a modifiers policy): the kinematic model at the measured joints.
        let mut robot = RobotState::new(&env_cfg).map_err(|source| DeployError::Model {
            what: "robot model",
            source,
        })?;
        let mut timing = LoopTiming::default();
        let mut obs = [0f32; OBS_DIM];
        let mut last = ([0.0; 2], arm0, hand0);
        let initial = Sent {
            base: [0.0; 2],
            arm: arm0,
            hand: hand0,
        };
        // What reached the robot last (after the safety stacks).
        let mut last_sent = initial;
        let mut active: Option<Active> = None;
        let mut last_finished: Option<u64> = None;
        let mut idle_since = sensors.now();
        let mut next = sensors.now();
        let mut cloud_error: Option<DeployError> = None;
        let result: Result<()> = loop {
            sensors.wait_until(next);
            let t = sensors.now();
            let late = t - next;
            let w0 = Instant::now();
            stacks.set_estop(sensors.estop());
            let status = sensors.episode();
            // Episode bookkeeping: an end, or a new episode to start.
            if let (Some(a), Some(s)) = (active.as_ref(), status.as_ref()) {
                let timed_out = t - a.start_t > cfg.control.episode_timeout_s;
                if s.id != a.id || s.done || timed_out {
                    let (success, reason) = if s.id == a.id && s.done {
                        (s.success, s.reason.clone())
                    } else if timed_out {
                        (false, "loop_timeout".to_string())
                    } else {
                        (false, "ended_unseen".to_string())
                    };
                    report.successes += success as usize;
                    report.results.push(EpisodeResult {
                        id: a.id,
                        success,
                        reason,
                        ticks: a.ticks,
                        cloud_points: a.cloud_points,
                        guidance: a.guidance,
                        guidance_ms: a.guidance_s * 1e3,
                        table_top_m: a.table_top,
                    });
                    last_finished = Some(a.id);
                    active = None;
                    idle_since = t;
                    if report.results.len() >= cfg.control.episodes as usize {
                        break Ok(());
                    }
                }
            }
            if active.is_none() {
                // Start only once every required stream has arrived (else the watchdog would
                // trip on streams that were never there).
                let ready = status
                    .as_ref()
                    .filter(|s| !s.done && Some(s.id) != last_finished);
                let measured = read_measurements(sensors.as_mut());
                if let (Some(s), Some((m0, _))) = (ready, measured) {
                    let g0 = Instant::now();
                    match sensors.capture_cloud() {
                        Ok(cloud) => {
                            let table_top = table_top_of(cfg.control.table_top_m, &cloud);
                            let g = match self.guidance.guidance_on_table(&cloud, toward, table_top)
                            {
                                Ok(g) => g,
                                Err(e) => {
                                    break Err(DeployError::Guidance {
                                        name: report.guidance.clone(),
                                        msg: e.to_string(),
                                    });
                                }
                            };
                            let guidance_s = g0.elapsed().as_secs_f64();
                            timing.guidance_s.push(guidance_s);
                            robot.set_table_top(table_top);
                            last_sent = initial;
                            robot.update(&m0, &commands(&last_sent));
                            let eye = robot.camera_pos();
                            robot.set_cloud(Some((
                                PerceivedCloud {
                                    points: cloud.clone(),
                                    kind: CloudKind::Partial,
                                },
                                eye,
                            )));
                            let ctx = EpisodeContext {
                                trial: s.id,
                                seed: s.id,
                                object: None,
                                env_config: &env_cfg,
                                guidance: &g,
                                point_cloud: CloudKind::Partial,
                                state: Some(robot.view()),
                            };
                            if let Err(e) = self.controller.reset(&ctx) {
                                break Err(DeployError::Controller(e));
                            }
                            // From where the robot is, one period ago (the first
                            // command may move one period's worth).
                            stacks.reset(model, t - period, m0.q_arm, m0.q_hand);
                            last = ([0.0; 2], arm0, hand0);
                            active = Some(Active {
                                id: s.id,
                                guidance: g,
                                start_t: t,
                                ticks: 0,
                                cloud_points: cloud.len(),
                                guidance_s,
                                table_top,
                            });
                        }
                        Err(e) => cloud_error = Some(e),
                    }
                }
                if active.is_none() && t - idle_since > cfg.control.start_timeout_s {
                    let why = match &cloud_error {
                        None => {
                            "no episode signal; is the robot/bridge running and publishing?".into()
                        }
                        Some(e) => format!("the last cloud capture failed: {e}"),
                    };
                    break Err(DeployError::NoEpisode {
                        timeout_s: cfg.control.start_timeout_s,
                        why,
                    });
                }
            }
            // Control.
            let c0 = Instant::now();
            let sent = match active.as_mut() {
                Some(a) => {
                    let cmd = match read_measurements(sensors.as_mut()) {
                        Some((m, oldest)) => {
                            stacks.feed(oldest);
                            if self.record {
                                report.stamp_log.push((t, oldest));
                            }
                            let p =
                                observation_parts(&m, &a.guidance, ObsNoise::default(), |_| 0.0);
                            assemble_observation(
                                &p,
                                model.observation.tactile,
                                model.observation.guidance,
                                &mut obs,
                            );
                            robot.update(&m, &commands(&last_sent));
                            let action = match self.controller.act(&obs, Some(&robot.view())) {
                                Ok(a) => a,
                                Err(e) => break Err(DeployError::Controller(e)),
                            };
                            let c = decode_action(&action, &model.robot, &model.layout);
                            let mut hand = c.hand;
                            report.tactile_tightenings +=
                                tighten(&cfg.tactile, &mut hand, &m.contacts, &model.hand_range())
                                    as u64;
                            if self.record {
                                report.obs_log.push(obs.to_vec());
                            }
                            ([c.v_f, c.v_y], c.arm, hand)
                        }
                        // A stream never arrived: nothing fed, so the watchdog holds/stops.
                        None => {
                            if self.record {
                                report.stamp_log.push((t, f64::NAN));
                            }
                            last
                        }
                    };
                    a.ticks += 1;
                    report.ticks += 1;
                    let sent = stacks.send(t, cmd.0, cmd.1, cmd.2);
                    last = cmd;
                    last_sent = sent;
                    timing.control_s.push(c0.elapsed().as_secs_f64());
                    timing.record(w0.elapsed().as_secs_f64(), late, period);
                    sent
                }
                None => {
                    // Between episodes: base still, arm and hand hold, once the sensors are
                    // there (before that nothing is sent: the robot has no command yet).
                    match read_measurements(sensors.as_mut()) {
                        Some((_, oldest)) => {
                            stacks.feed(oldest);
                            stacks.send(t, [0.0; 2], last.1, last.2)
                        }
                        None => Sent {
                            base: [0.0; 2],
                            arm: last.1,
                            hand: last.2,
                        },
                    }
                }
            };
            if self.record {
                report.sent_log.push((t, sent));
            }
            next += period;
            if sensors.now() > next + period {
                // Fell more than a period behind: skip the missed ticks.
                next = sensors.now();
            }
        };
        // Leave the robot still: zero base, hold arm and hand.
        let t = sensors.now();
        stacks.set_estop(true);
        stacks.send(t, [0.0; 2], last.1, last.2);
        result?;
        report.episodes = report.results.len();
        report.deadline_misses = timing.deadline_misses;
        report.watchdog_trips = stacks.base_watchdog_trips();
        report.nan_rejections = stacks.nan_rejections();
        let ms = |v: f64| v * 1e3;
        report.p50_step_ms = ms(percentile(&timing.step_s, 0.5));
        report.p99_step_ms = ms(percentile(&timing.step_s, 0.99));
        report.max_step_ms = ms(percentile(&timing.step_s, 1.0));
        report.p50_control_ms = ms(percentile(&timing.control_s, 0.5));
        report.p99_control_ms = ms(percentile(&timing.control_s, 0.99));
        report.max_control_ms = ms(percentile(&timing.control_s, 1.0));
        let n_g = timing.guidance_s.len().max(1) as f64;
        report.guidance_ms = ms(timing.guidance_s.iter().sum::<f64>() / n_g);
        report.max_guidance_ms = ms(percentile(&timing.guidance_s, 1.0));
        report.jitter_p50_ms = ms(percentile(&timing.jitter_s, 0.5));
        report.jitter_p99_ms = ms(percentile(&timing.jitter_s, 0.99));
        report.jitter_max_ms = ms(percentile(&timing.jitter_s, 1.0));
        Ok(report)
    }
}
