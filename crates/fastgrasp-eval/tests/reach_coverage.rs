//! Reach coverage on the shipped test-object dataset (`data/grasps/test-table`: table-aware,
//! top-down/pitched synthesized grasps): a 4.8 cm T-shape's top-down grasp and a 20 cm
//! bottle's grasps are reachable with joint 4 locked link-4-horizontal and not with the
//! legacy lock; the dataset guidance picks a reachable grasp and counts it.

mod common;

use std::sync::Arc;

use fastgrasp_env::{EnvConfig, GuidanceProvider, GuidanceRequest, ModelBank, ReachParams};
use fastgrasp_eval::dataset_guidance::{ReachableDatasetGuidance, dataset_grasps};
use fastgrasp_eval::reach_coverage::{object_coverage, yaw_grid};
use fastgrasp_sim::Joint4Lock;

use common::{dataset, follower_guidance};

fn legacy() -> EnvConfig {
    let mut cfg = EnvConfig::default();
    cfg.robot.joint4_lock = Joint4Lock::LegacyTilted;
    cfg.robot.arm_home[4] = std::f64::consts::PI;
    cfg.robot.arm_action_half_range = [1.5, 1.2, 1.5, 1.5, 1.5];
    cfg
}

#[test]
fn low_and_tall_objects_are_reached_only_with_link4_horizontal() {
    let all = fastgrasp_eval::objects::load_objects("test", 0).unwrap();
    let objects: Vec<_> = all
        .into_iter()
        .filter(|o| o.id == "t_shape_016" || o.id == "bottle_011")
        .collect();
    assert_eq!(objects.len(), 2);
    for cfg in [EnvConfig::default(), legacy()] {
        let bank = ModelBank::for_robot(objects.clone(), Default::default(), &cfg.robot).unwrap();
        for i in 0..bank.len() {
            let o = bank.object(i);
            let grasps = dataset_grasps(dataset(), &o.id, 0).unwrap().unwrap();
            assert!(!grasps.is_empty(), "{}: no validated grasp shipped", o.id);
            let c = object_coverage(
                &bank,
                i,
                &cfg,
                &grasps,
                &yaw_grid(8),
                &ReachParams::default(),
            )
            .unwrap();
            println!(
                "{:?} {}: {} reachable of {} (grasp, yaw) pairs",
                cfg.robot.joint4_lock,
                o.id,
                c.reachable_pairs,
                c.grasps * c.yaws
            );
            match cfg.robot.joint4_lock {
                Joint4Lock::Link4Horizontal => assert!(c.reachable_pairs >= 4, "{c:?}"),
                Joint4Lock::LegacyTilted => assert_eq!(c.reachable_pairs, 0, "{c:?}"),
            }
        }
    }
}

#[test]
fn dataset_guidance_hands_out_a_reachable_grasp() {
    let objects: Vec<_> = fastgrasp_eval::objects::load_objects("test", 0)
        .unwrap()
        .into_iter()
        .filter(|o| o.id == "bottle_011")
        .collect();
    let cfg = EnvConfig::default();
    let bank =
        Arc::new(ModelBank::for_robot(objects.clone(), Default::default(), &cfg.robot).unwrap());
    let grasps = fastgrasp_eval::dataset_guidance::load_dataset(dataset(), &objects, 0).unwrap();
    let g = ReachableDatasetGuidance::new(bank, grasps, cfg, ReachParams::default()).unwrap();
    let o = &objects[0];
    let req = GuidanceRequest {
        env_index: 0,
        object: o,
        object_pos: [2.2, 0.62, 0.625 + o.rest_z],
        object_rot: nalgebra::Matrix3::identity(),
        toward_robot: [0.0, -1.0, 0.0],
        camera_pos: [2.2, 0.2, 1.0],
        camera_xmat: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        episode: 1,
    };
    let guidance = g.guidance(&req);
    use std::sync::atomic::Ordering::Relaxed;
    assert_eq!(
        (g.reachable.load(Relaxed), g.fallback.load(Relaxed)),
        (1, 0)
    );
    // The guidance is one of the dataset's grasps placed at the object (within its size).
    let d = nalgebra::Vector3::from(guidance.pos) - nalgebra::Vector3::from(req.object_pos);
    assert!(
        d.norm() < 0.25,
        "palm {:.3} m from the bottle's centre",
        d.norm()
    );
}

/// The reach follower plans on reachable guidance: at reset it solves g's reach, and its
/// first action drives the base at full speed with the arm leaving home for the raised
/// pre-grasp; without a reachable g it plans nothing and holds the arm at home.
#[test]
fn reach_follower_plans_on_reachable_guidance() {
    use fastgrasp_eval::CloudKind;
    use fastgrasp_eval::controller::{Controller, EpisodeContext, StateView};
    use fastgrasp_eval::reach_follower::{ReachFollower, ReachFollowerParams};
    let objects: Vec<_> = fastgrasp_eval::objects::load_objects("test", 0)
        .unwrap()
        .into_iter()
        .filter(|o| o.id == "bottle_011")
        .collect();
    let cfg = EnvConfig {
        randomization: fastgrasp_env::randomization::RandomizationConfig::none(),
        ..Default::default()
    };
    // The follower's own check (pre-shaped pre-grasp and descent).
    let (bank, provider) = follower_guidance(&objects, &cfg);
    let mut env = fastgrasp_env::FastGraspEnv::new(
        Arc::new(cfg.clone()),
        bank,
        provider.clone(),
        0,
        0,
        fastgrasp_env::ObjectSchedule::Fixed(0),
    );
    let mut obs = vec![0f32; fastgrasp_env::OBS_DIM];
    env.reset(&mut obs).unwrap();
    let mut c = ReachFollower::new(ReachFollowerParams::default());
    let g = *env.guidance();
    let ctx = EpisodeContext {
        trial: 0,
        seed: 0,
        object: Some(&objects[0]),
        env_config: &cfg,
        guidance: &g,
        point_cloud: CloudKind::Full,
        state: Some(StateView::new(&env)),
    };
    c.reset(&ctx).unwrap();
    use std::sync::atomic::Ordering::Relaxed;
    let reachable = provider.reachable.load(Relaxed) == 1;
    // Seed 0's placement of the bottle has a reachable dataset grasp.
    assert!(reachable, "no reachable guidance at this placement");
    assert_eq!(c.planned, 1);
    let a = c.act(&obs, Some(&StateView::new(&env))).unwrap();
    assert!(a[0] > 0.99, "base command {} of full speed", a[0]);
    let arm_moves = a[2..7].iter().any(|v| v.abs() > 1e-3);
    assert_eq!(arm_moves, reachable, "arm action {:?}", &a[2..7]);
}

/// The reach follower grasps and holds (2 s, the evaluation's success criterion) at the
/// paper's setting (1.3 m/s) from reachable dataset guidance, fingertips allowed on the table,
/// with its base at 3 % of the speed limit while the hand closes (the default); at 10 % the
/// arm, holding the palm on g against the moving base, sweeps into the table while closing.
/// Six trials (of the 96 test objects × 5, seed 0, `follower_ends` example) that ended
/// arm–table while closing at 10 % and are held at 3 % (docs/decisions.md "follower grasp
/// speed"): a regression test of that measured effect, both ways.
#[test]
fn reach_follower_holds_where_a_faster_base_put_the_arm_on_the_table() {
    use fastgrasp_eval::CloudKind;
    use fastgrasp_eval::controller::ControllerFactory;
    use fastgrasp_eval::reach_follower::{ReachFollowerFactory, ReachFollowerParams};
    use fastgrasp_eval::trial::TrialRunner;
    let objects = fastgrasp_eval::objects::load_objects("test", 0).unwrap();
    let mut cfg = EnvConfig::default();
    cfg.episode.finger_table_allowed = true;
    assert_eq!(
        cfg.robot.max_forward_speed, 1.3,
        "the paper's speed limit (m/s)"
    );
    let (bank, guidance) = follower_guidance(&objects, &cfg);
    // box_026, cylinder_032, sphere_012, sphere_023, can_018, l_shape_013 (3.2 cm).
    let trials = [18u64, 86, 115, 126, 246, 407];
    let run = |slow_fraction: f64| {
        let factory = ReachFollowerFactory {
            params: ReachFollowerParams {
                slow_fraction,
                ..Default::default()
            },
        };
        let runner = TrialRunner {
            env_config: Arc::new(cfg.clone()),
            bank: bank.clone(),
            guidance: guidance.clone(),
            factory: &factory as &dyn ControllerFactory,
            point_cloud: CloudKind::Full,
            seed: 0,
            trials_per_object: 5,
        };
        let recs = runner
            .run_listed(&trials, &format!("slow {slow_fraction}"))
            .unwrap();
        let held = recs.iter().filter(|r| r.success).count();
        let arm_table = recs
            .iter()
            .filter(|r| r.detail.contains("arm-table"))
            .count();
        (held, arm_table)
    };
    assert_eq!(ReachFollowerParams::default().slow_fraction, 0.03);
    let (held, arm_table) = run(0.03);
    assert!(held >= 5, "3 %: {held} of 6 trials held the object 2 s");
    assert_eq!(arm_table, 0, "3 %: arm–table ends");
    let (held_fast, arm_table_fast) = run(0.1);
    assert!(
        arm_table_fast >= 4 && held_fast <= 1,
        "10 %: {arm_table_fast} of 6 arm–table ends, {held_fast} held"
    );
}
