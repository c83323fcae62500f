//! The reach follower run on a robot's measured state (`fastgrasp_env::RobotState`: the
//! kinematic model posed at the measured joints, the perceived cloud, no object model) acts as
//! it does on the simulator's state: two followers in lock step on one episode, one reading
//! the env, one reading only what a robot's sensors give.

use std::path::Path;
use std::sync::Arc;

use fastgrasp_env::observation::measure;
use fastgrasp_env::{
    Controller, EnvConfig, EpisodeContext, FastGraspEnv, GuidanceProvider, ModelBank, OBS_DIM,
    ObjectSchedule, RobotState, StateView,
};
use fastgrasp_eval::CloudKind;
use fastgrasp_eval::reach_follower::{ReachFollower, ReachFollowerParams, SqueezeSource};

fn repo(p: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(p)
}

/// Episode `obj` of the four primitives reset, and the robot state a loop would measure from
/// it: the table top, the joints and base pose, the guidance's perceived (partial) cloud.
fn reset_with_robot_state(
    cfg: &Arc<EnvConfig>,
    guidance: &Arc<dyn GuidanceProvider>,
    obj: usize,
    obs_len: usize,
) -> (FastGraspEnv, Vec<f32>, RobotState) {
    let objects = fastgrasp_sim::primitives::default_primitives();
    let bank = Arc::new(ModelBank::for_robot(objects, Default::default(), &cfg.robot).unwrap());
    let mut env = FastGraspEnv::new(
        cfg.clone(),
        bank,
        guidance.clone(),
        0,
        obj as u64,
        ObjectSchedule::Fixed(obj),
    );
    let mut obs = vec![0f32; obs_len];
    env.reset(&mut obs).unwrap();
    let mut robot = RobotState::new(cfg).unwrap();
    robot.set_table_top(env.table_top());
    let thr = cfg.episode.touch_threshold_n;
    robot.update(&measure(env.data(), env.layout(), thr), env.sent_commands());
    let (seen, eye) = env.guidance_cloud().expect("the pipeline gives its cloud");
    assert_eq!(seen.kind, fastgrasp_core::CloudKind::Partial);
    robot.set_cloud(Some((seen.clone(), eye)));
    (env, obs, robot)
}

#[test]
fn the_follower_acts_the_same_on_the_robots_measured_state() {
    let mut preset =
        fastgrasp_train::TrainPreset::load(&repo("configs/train/ours-follower.toml")).unwrap();
    preset.pipeline.cvae = repo("").join(&preset.pipeline.cvae);
    preset.pipeline.select.cloud = fastgrasp_pipeline::cloud::CloudKind::Partial;
    let cfg = Arc::new(preset.env.clone());
    let (guidance, _) = fastgrasp_train::train::guidance_provider(&preset, 1).unwrap();
    let params = ReachFollowerParams {
        squeeze_source: SqueezeSource::Cloud,
        ..Default::default()
    };
    let thr = cfg.episode.touch_threshold_n;
    let mut compared = 0;
    for obj in 0..4 {
        let (mut env, mut obs, mut robot) = reset_with_robot_state(&cfg, &guidance, obj, OBS_DIM);
        let (mut sim_f, mut robot_f) = (
            ReachFollower::new(params.clone()),
            ReachFollower::new(params.clone()),
        );
        let (bank_ref, _) = env.shared();
        let g = *env.guidance();
        let ctx = |object, state| EpisodeContext {
            trial: 0,
            seed: 7,
            object,
            env_config: &cfg,
            guidance: &g,
            point_cloud: CloudKind::Partial,
            state: Some(state),
        };
        sim_f
            .reset(&ctx(Some(bank_ref.object(obj)), StateView::new(&env)))
            .unwrap();
        robot_f.reset(&ctx(None, robot.view())).unwrap();
        assert_eq!(sim_f.phase_name(), robot_f.phase_name(), "object {obj}");
        for step in 0..120 {
            let a = sim_f.act(&obs, Some(&StateView::new(&env))).unwrap();
            robot.update(&measure(env.data(), env.layout(), thr), env.sent_commands());
            let b = robot_f.act(&obs, Some(&robot.view())).unwrap();
            let d = a
                .iter()
                .zip(&b)
                .map(|(x, y)| (x - y).abs())
                .fold(0f32, f32::max);
            assert!(
                d < 2e-3,
                "object {obj} step {step} ({}): actions differ by {d}\n sim   {a:?}\n robot {b:?}",
                sim_f.phase_name()
            );
            compared += 1;
            if env.step(&a, &mut obs).end.is_some() {
                break;
            }
        }
    }
    assert!(compared > 100, "{compared} steps compared");
}

/// The shipped modifiers policy deployed (`fastgrasp_train::deployed_controller`: the policy
/// correcting a reach follower that reads a `RobotState`, the observation assembled from
/// measurements as the deployed loop does) executes the env's own actions on the same
/// episode, step for step (observation and action noise off: training-time randomization).
#[test]
fn the_deployed_modifiers_policy_executes_what_the_env_executes() {
    use fastgrasp_env::observation::{ObsNoise, assemble_observation, observation_parts};
    let ckpt = repo("models/policy-default");
    let mut preset = fastgrasp_train::TrainPreset::load(&ckpt.join("preset.toml")).unwrap();
    preset.pipeline.cvae = repo("").join(&preset.pipeline.cvae);
    preset.pipeline.select.cloud = fastgrasp_pipeline::cloud::CloudKind::Partial;
    // The robot has no mesh: both followers squeeze against the perceived cloud.
    preset
        .env
        .observation
        .demonstrator_params
        .insert("squeeze_source".into(), toml::Value::String("cloud".into()));
    preset.env.randomization.obs_noise_joint = 0.0;
    preset.env.randomization.obs_noise_object = 0.0;
    preset.env.randomization.action_noise = 0.0;
    preset.env.randomization.arm_action_noise_rad = 0.0;
    let cfg = Arc::new(preset.env.clone());
    fastgrasp_eval::priors::register();
    let (guidance, _) = fastgrasp_train::train::guidance_provider(&preset, 1).unwrap();
    let env_policy = fastgrasp_train::PolicyFactory::load(&ckpt).unwrap();
    let thr = cfg.episode.touch_threshold_n;
    let off = cfg.observation.demonstrator_offset();
    let mut steps = 0;
    for obj in 0..4 {
        let (mut env, mut obs, mut robot) =
            reset_with_robot_state(&cfg, &guidance, obj, off + fastgrasp_env::ACT_DIM);
        let deployed = fastgrasp_train::deployed_controller(&ckpt, Some(&cfg), false).unwrap();
        assert!(deployed.notes.is_empty(), "{:?}", deployed.notes);
        let mut deployed = deployed.controller;
        let g = *env.guidance();
        // The env's follower is seeded with the object's index (`fastgrasp_env::prior`).
        deployed
            .reset(&EpisodeContext {
                trial: 0,
                seed: obj as u64,
                object: None,
                env_config: &cfg,
                guidance: &g,
                point_cloud: CloudKind::Partial,
                state: Some(robot.view()),
            })
            .unwrap();
        let mut policy = fastgrasp_eval::ControllerFactory::make(&env_policy);
        for step in 0..120 {
            robot.update(&measure(env.data(), env.layout(), thr), env.sent_commands());
            let m = measure(env.data(), env.layout(), thr);
            let mut o = [0f32; OBS_DIM];
            assemble_observation(
                &observation_parts(&m, &g, ObsNoise::default(), |_| 0.0),
                cfg.observation.tactile,
                cfg.observation.guidance,
                &mut o,
            );
            let od = o
                .iter()
                .zip(&obs[..OBS_DIM])
                .map(|(a, b)| (a - b).abs())
                .fold(0f32, f32::max);
            assert!(
                od < 1e-5,
                "object {obj} step {step}: observations differ by {od}"
            );
            let executed = deployed.act(&o, Some(&robot.view())).unwrap();
            let a = policy.act(&obs, Some(&StateView::new(&env))).unwrap();
            let end = env.step(&a, &mut obs).end;
            let d = executed
                .iter()
                .zip(&obs[off..])
                .map(|(x, y)| (x - y).abs())
                .fold(0f32, f32::max);
            assert!(
                d < 2e-3,
                "object {obj} step {step}: executed actions differ by {d}\n env      {:?}\n deployed {executed:?}",
                &obs[off..]
            );
            steps += 1;
            if end.is_some() {
                break;
            }
        }
    }
    assert!(steps > 100, "{steps} steps compared");
}
