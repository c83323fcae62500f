//! The loop's safety on dummy robot pieces (no simulator): a controller emitting NaN never
//! reaches the robot (the NaN guard holds the last good command, counted), the loop ends an
//! episode the robot never closes at `loop.episode_timeout_s`, and every base command respects
//! the 1.3 m/s / 1.0 rad/s clamp; the control tick's time is reported apart from the
//! once-per-episode guidance time; controllers read the robot's measured state (its joints,
//! the episode's cloud, the table top under it), and one that needs what only the simulator
//! has (the object's pose) stops the loop with an error naming it.

use fastgrasp_deploy::dummy::DummySensors;
use fastgrasp_deploy::sensors::EpisodeStatus;
use fastgrasp_deploy::*;
use fastgrasp_env::EpisodeContext;
use fastgrasp_env::{EnvConfig, HeuristicGuidance};

/// Dummy sinks and sensors with a two-point object cloud and episode 1 running.
fn dummy_robot() -> RobotIo {
    let sensors = DummySensors {
        cloud: vec![[2.2, 0.6, 0.7], [2.25, 0.62, 0.75]],
        episode: EpisodeStatus {
            id: 1,
            ..Default::default()
        },
        ..Default::default()
    };
    RobotIo {
        sinks: RobotSinks {
            base: Box::new(DummySink::<2>::default()),
            arm: Box::new(DummySink::<5>::default()),
            hand: Box::new(DummySink::<16>::default()),
        },
        sensors: Box::new(sensors),
    }
}

#[test]
fn nan_actions_are_rejected_and_commands_stay_in_limits() {
    let mut cfg = DeployConfig::default();
    cfg.control.episode_timeout_s = 2.0;
    let model = RobotModel::from_env_config(&EnvConfig::default()).unwrap();
    let mut k = 0u32;
    let mut ctl = FnController::new("nan-every-3rd", move |_: &[f32], a: &mut [f32]| {
        k += 1;
        a.fill(if k.is_multiple_of(3) { f32::NAN } else { 1.0 });
        Ok(())
    });
    let io = dummy_robot();
    let r = DeployLoop {
        cfg: &cfg,
        model: &model,
        controller: &mut ctl,
        guidance: &mut HeuristicGuidance,
        record: true,
    }
    .run(io)
    .unwrap();
    assert_eq!(r.results[0].reason, "loop_timeout");
    assert!(r.nan_rejections > 0);
    for (_, s) in &r.sent_log {
        assert!(
            s.base
                .iter()
                .chain(&s.arm)
                .chain(&s.hand)
                .all(|v| v.is_finite())
        );
        assert!(
            (0.0..=1.3).contains(&s.base[0]) && s.base[1].abs() <= 1.0,
            "{:?}",
            s.base
        );
    }
    assert_eq!(r.watchdog_trips, 0);
}

/// A guidance that takes 40 ms (a CVAE + selection stand-in) around the heuristic one.
struct SlowGuidance;
impl fastgrasp_env::CloudGuidance for SlowGuidance {
    fn name(&self) -> &str {
        "slow"
    }
    fn guidance_from_cloud(
        &mut self,
        cloud: &[[f64; 3]],
        toward: [f64; 3],
    ) -> fastgrasp_core::Result<fastgrasp_env::Guidance> {
        std::thread::sleep(std::time::Duration::from_millis(40));
        HeuristicGuidance.guidance_from_cloud(cloud, toward)
    }
}

#[test]
fn control_tick_time_is_reported_apart_from_the_guidance_time() {
    let mut cfg = DeployConfig::default();
    cfg.control.episode_timeout_s = 1.0;
    let model = RobotModel::from_env_config(&EnvConfig::default()).unwrap();
    let mut ctl = FnController::new("hold", |_: &[f32], a: &mut [f32]| {
        a.fill(0.0);
        Ok(())
    });
    let io = dummy_robot();
    let r = DeployLoop {
        cfg: &cfg,
        model: &model,
        controller: &mut ctl,
        guidance: &mut SlowGuidance,
        record: false,
    }
    .run(io)
    .unwrap();
    assert_eq!(r.episodes, 1);
    // The 40 ms guidance is counted once per episode, in the episode's result too.
    assert!(r.guidance_ms >= 40.0, "guidance {} ms", r.guidance_ms);
    assert!(r.max_guidance_ms >= 40.0);
    assert!(r.results[0].guidance_ms >= 40.0);
    // The whole-tick maximum holds it (the start tick), the control tick never does.
    assert!(r.max_step_ms >= 40.0, "max step {} ms", r.max_step_ms);
    assert!(
        r.max_control_ms < 40.0,
        "control tick max {} ms includes the guidance",
        r.max_control_ms
    );
    assert!(r.p50_control_ms > 0.0 && r.p50_control_ms <= r.p99_control_ms);
}

/// A scripted controller that reads the simulator's own state (the object's pose), as the
/// reach follower does with `squeeze_source = "mesh"` (the one `Controller` trait of the
/// project).
struct NeedsSim;

impl Controller for NeedsSim {
    fn name(&self) -> &str {
        "sim-only"
    }
    fn reset(&mut self, ctx: &EpisodeContext<'_>) -> std::result::Result<(), ControlError> {
        assert!(ctx.object.is_none(), "a real robot has no object model");
        Ok(())
    }
    fn act(
        &mut self,
        _obs: &[f32],
        state: Option<&fastgrasp_env::StateView<'_>>,
    ) -> std::result::Result<[f32; fastgrasp_env::ACT_DIM], ControlError> {
        let s = fastgrasp_env::require_state("sim-only", state)?;
        if !s.is_simulated() {
            return Err(ControlError::new(
                "sim-only",
                "reads the simulator state (the object's pose)",
            ));
        }
        Ok(std::array::from_fn(|i| {
            s.arm_q().get(i).copied().unwrap_or(0.0) as f32
        }))
    }
}

#[test]
fn a_controller_that_needs_the_simulator_stops_the_loop_with_its_name() {
    let mut cfg = DeployConfig::default();
    cfg.control.episode_timeout_s = 1.0;
    let model = RobotModel::from_env_config(&EnvConfig::default()).unwrap();
    let mut ctl = NeedsSim;
    let err = DeployLoop {
        cfg: &cfg,
        model: &model,
        controller: &mut ctl,
        guidance: &mut HeuristicGuidance,
        record: false,
    }
    .run(dummy_robot())
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("sim-only") && err.contains("simulator state"),
        "{err}"
    );
}

/// Records what the loop's robot state says at every tick.
#[derive(Default)]
struct StateProbe {
    ticks: usize,
    /// Largest |arm joint in the state − arm joint in O_t| (rad).
    arm_err: f64,
    table_top: f64,
    cloud: Option<(usize, fastgrasp_core::CloudKind)>,
}

impl Controller for StateProbe {
    fn name(&self) -> &str {
        "state-probe"
    }
    fn reset(&mut self, ctx: &EpisodeContext<'_>) -> std::result::Result<(), ControlError> {
        let s = ctx
            .state
            .as_ref()
            .expect("the loop passes the robot's state");
        assert!(!s.is_simulated() && ctx.object.is_none());
        self.table_top = s.table_top();
        self.cloud = s.guidance_cloud().map(|(c, _)| (c.points.len(), c.kind));
        Ok(())
    }
    fn act(
        &mut self,
        obs: &[f32],
        state: Option<&fastgrasp_env::StateView<'_>>,
    ) -> std::result::Result<[f32; fastgrasp_env::ACT_DIM], ControlError> {
        let s = fastgrasp_env::require_state("state-probe", state)?;
        for (q, o) in s.arm_q().iter().zip(&obs[..5]) {
            self.arm_err = self.arm_err.max((q - f64::from(*o)).abs());
        }
        self.ticks += 1;
        Ok([0.0; fastgrasp_env::ACT_DIM])
    }
}

/// One episode of the dummy robot under `cfg`, probed.
fn probed(cfg: &DeployConfig, model: &RobotModel) -> StateProbe {
    let mut probe = StateProbe::default();
    DeployLoop {
        cfg,
        model,
        controller: &mut probe,
        guidance: &mut HeuristicGuidance,
        record: false,
    }
    .run(dummy_robot())
    .unwrap();
    probe
}

#[test]
fn the_loop_gives_controllers_the_robots_measured_state() {
    let mut cfg = DeployConfig::default();
    cfg.control.episode_timeout_s = 0.5;
    let model = RobotModel::from_env_config(&EnvConfig::default()).unwrap();
    let probe = probed(&cfg, &model);
    assert!(probe.ticks >= 5, "{} ticks", probe.ticks);
    // O_t's arm joints are the measured ones (f32): the state's agree to f32 rounding.
    assert!(
        probe.arm_err < 1e-6,
        "arm joints differ by {} rad",
        probe.arm_err
    );
    // No `loop.table_top_m`: the table top is the cloud's lowest point (0.70 m).
    assert!(
        (probe.table_top - 0.70).abs() < 1e-12,
        "{}",
        probe.table_top
    );
    assert_eq!(probe.cloud, Some((2, fastgrasp_core::CloudKind::Partial)));
    // A configured table top wins.
    cfg.control.table_top_m = Some(0.65);
    assert_eq!(probed(&cfg, &model).table_top, 0.65);
}

/// The robot's arm is measured at 0 rad while the controller asks for the arm's home (up to
/// π away): the episode's first command moves from the measured joints by at most one
/// period of the 100°/s limit, and the base from rest by one period of its acceleration
/// limit (before, the first command of an episode passed unlimited).
#[test]
fn an_episode_starts_from_where_the_robot_is() {
    let mut cfg = DeployConfig::default();
    cfg.control.episode_timeout_s = 1.0;
    cfg.low_pass.enabled = false;
    let model = RobotModel::from_env_config(&EnvConfig::default()).unwrap();
    let (home, _) = model.initial_targets();
    let mut ctl = ScriptedBaseline::new(&model, Default::default());
    let r = DeployLoop {
        cfg: &cfg,
        model: &model,
        controller: &mut ctl,
        guidance: &mut HeuristicGuidance,
        record: true,
    }
    .run(dummy_robot())
    .unwrap();
    let (_, first) = r.sent_log[0];
    let step = cfg.limits.arm_max_deg_s.to_radians() * cfg.control.period();
    assert!(
        home.iter().any(|h| h.abs() > 1.0),
        "home {home:?} is far from 0"
    );
    for (i, a) in first.arm.iter().enumerate() {
        assert!(
            a.abs() <= step + 1e-9,
            "joint {i}: {a} rad in the first tick (≤ {step})"
        );
    }
    let dv = cfg.limits.v_f[1] / cfg.limits.time_to_max_speed_s * cfg.control.period();
    assert!(
        first.base[0].abs() <= dv + 1e-9,
        "base {} m/s",
        first.base[0]
    );
    // And it gets there at the limit's pace: after 10 ticks, 10 steps closer.
    let (_, tenth) = r.sent_log[9];
    let moved = (tenth.arm[0] - first.arm[0]).abs();
    assert!(moved > 8.0 * step, "j1 moved {moved} rad in 9 ticks");
}
