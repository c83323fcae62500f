//! Whole-body reachability (`fastgrasp_env::reach`): with joint 4 locked link-4-horizontal a
//! top-down grasp over a low object is reachable and the legacy lock cannot reach it; grasps
//! under the table top or far beyond the arm are refused; the answer is deterministic; the
//! pre-shaped descent check refuses what only an open hand clears.

use std::sync::Arc;

use fastgrasp_env::hand_posture::GRASP_CENTER_IN_PALM;
use fastgrasp_env::{EnvConfig, GraspPose, ModelBank, ReachParams, ReachVerdict, Reacher};
use fastgrasp_sim::Joint4Lock;
use nalgebra::{Matrix3, Vector3};

const TABLE_TOP: f64 = 0.625;

fn reacher(lock: Joint4Lock) -> Reacher {
    let mut cfg = EnvConfig::default();
    cfg.robot.joint4_lock = lock;
    let obj = fastgrasp_sim::primitives::box_object("reach_cube", [0.05; 3], 0.1);
    let bank = Arc::new(ModelBank::for_robot(vec![obj], Default::default(), &cfg.robot).unwrap());
    let scene = bank.scene(0).unwrap();
    Reacher::new(&scene, &cfg, TABLE_TOP, ReachParams::default()).unwrap()
}

/// A grasp whose grasp centre sits `h` m above the table at the scene's centre (x 2.2, y 0.62),
/// palm normal pitched `pitch_deg` from horizontal (+y, toward the table) down toward −z,
/// fingers along the driving direction.
fn pose(pitch_deg: f64, h: f64) -> GraspPose {
    let t = pitch_deg.to_radians();
    let n = Vector3::new(0.0, t.cos(), -t.sin());
    let x = Vector3::x();
    let z = -n;
    let rot = Matrix3::from_columns(&[x, z.cross(&x), z]);
    let target = Vector3::new(2.2, 0.62, TABLE_TOP + h);
    GraspPose {
        pos: target - rot * Vector3::from(GRASP_CENTER_IN_PALM),
        rot,
        qpos: [0.0; 16],
    }
}

#[test]
fn top_down_grasp_4_cm_above_the_table_is_reachable_only_with_link4_horizontal() {
    let g = pose(90.0, 0.04);
    let r = reacher(Joint4Lock::Link4Horizontal).check(&g);
    assert!(r.reachable, "{r:?}");
    let s = r.grasp.unwrap();
    assert!(s.pos_err_m < 0.005 && s.rot_err_rad < 0.05, "{s:?}");
    // The base is on its path ahead of the start, the arm inside the action box.
    assert!(s.base_x > 1.0 && s.base_x < 3.5, "base x {} m", s.base_x);
    let legacy = reacher(Joint4Lock::LegacyTilted).check(&g);
    assert!(!legacy.reachable, "legacy lock: {legacy:?}");
}

#[test]
fn grasps_under_the_table_top_or_beyond_the_arm_are_refused() {
    let mut r = reacher(Joint4Lock::Link4Horizontal);
    // Palm 5 cm inside the table, facing up.
    let mut under = pose(90.0, -0.05);
    under.rot = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)) * under.rot;
    let res = r.check(&under);
    assert!(!res.reachable, "{res:?}");
    // 2 m to the robot's left: no arm configuration gets there.
    let mut far = pose(90.0, 0.04);
    far.pos.y += 1.4;
    let res = r.check(&far);
    assert!(
        matches!(
            res.verdict,
            ReachVerdict::PregraspOutOfReach | ReachVerdict::GraspOutOfReach
        ),
        "{res:?}"
    );
    assert!(res.pregrasp.is_none_or(|s| s.pos_err_m > 0.5), "{res:?}");
}

#[test]
fn reach_is_deterministic() {
    let g = pose(75.0, 0.12);
    let a = reacher(Joint4Lock::Link4Horizontal).check(&g);
    let b = reacher(Joint4Lock::Link4Horizontal).check(&g);
    assert_eq!(a, b);
}

/// A top-down grasp whose grasp centre sits 1.5 cm above the object's centre (4 cm above the
/// table for the 5 cm cube), fingers along the driving direction.
struct TopDown;

impl fastgrasp_env::GuidanceProvider for TopDown {
    fn name(&self) -> &str {
        "top-down"
    }
    fn guidance(&self, req: &fastgrasp_env::GuidanceRequest<'_>) -> fastgrasp_env::Guidance {
        let p = pose(90.0, 0.0);
        let c = Vector3::from(req.object_pos) + Vector3::new(0.0, 0.0, 0.015);
        fastgrasp_env::Guidance {
            pos: (c - p.rot * Vector3::from(GRASP_CENTER_IN_PALM)).into(),
            rot: fastgrasp_core::euler_from_matrix(&p.rot),
            qpos: [0.0; 16],
        }
    }
}

/// `observation.reach_plan` appends g's reach solution: 13 entries after the paper's 58, the
/// flag 1 for a reachable g, the arm joints those `Reacher::check` gives, and the base's
/// distance to the solutions' base x (m, ≈ 2 m at the start: the object is 2.0–2.4 m ahead).
#[test]
fn the_reach_plan_observation_carries_gs_reach_solution() {
    let mut cfg = EnvConfig::default();
    assert_eq!(
        cfg.observation.obs_dim(),
        fastgrasp_env::OBS_DIM,
        "off by default"
    );
    cfg.observation.reach_plan = true;
    cfg.randomization.obs_noise_joint = 0.0;
    // The scene of the top-down test above: table top 0.625 m, object at (2.2, 0.62).
    cfg.scene.table_height = [TABLE_TOP, TABLE_TOP];
    cfg.scene.object_x = [2.2, 2.2];
    cfg.scene.object_y = [0.62, 0.62];
    cfg.curriculum.enabled = false;
    let n = fastgrasp_env::OBS_DIM + fastgrasp_env::observation::PLAN_DIM;
    assert_eq!(cfg.observation.obs_dim(), n);
    let obj = fastgrasp_sim::primitives::box_object("reach_cube", [0.05; 3], 0.1);
    let bank = Arc::new(ModelBank::for_robot(vec![obj], Default::default(), &cfg.robot).unwrap());
    let mut env = fastgrasp_env::FastGraspEnv::new(
        Arc::new(cfg.clone()),
        bank.clone(),
        Arc::new(TopDown),
        0,
        3,
        fastgrasp_env::ObjectSchedule::Fixed(0),
    );
    assert_eq!(env.obs_len(), n);
    let mut obs = vec![0f32; n];
    env.reset(&mut obs).unwrap();
    let plan = &obs[fastgrasp_env::OBS_DIM..];
    // The same solution, solved directly.
    let g = *env.guidance();
    let scene = bank.scene(0).unwrap();
    let mut r = Reacher::new(&scene, &cfg, env.table_top(), ReachParams::default()).unwrap();
    let res = r.check(&GraspPose {
        pos: Vector3::from(g.pos),
        rot: fastgrasp_core::matrix_from_euler(g.rot),
        qpos: g.qpos,
    });
    assert_eq!(
        plan[12], 1.0,
        "the top-down grasp is reachable: {plan:?} {res:?}"
    );
    let (pre, gr) = (res.pregrasp.unwrap(), res.grasp.unwrap());
    for i in 0..5 {
        assert!((plan[i] as f64 - pre.q_arm[i]).abs() < 1e-5, "q_pre[{i}]");
        assert!(
            (plan[5 + i] as f64 - gr.q_arm[i]).abs() < 1e-5,
            "q_grasp[{i}]"
        );
    }
    assert!(
        (1.0..3.5).contains(&plan[10]) && (1.0..3.5).contains(&plan[11]),
        "base x to go {} / {} m",
        plan[10],
        plan[11]
    );
    // A step later the base has moved: the distances shrink by what it drove.
    let x0 = plan[10];
    let mut a = [0f32; fastgrasp_env::ACT_DIM];
    a[0] = 1.0;
    for _ in 0..5 {
        env.step(&a, &mut obs);
    }
    assert!(
        obs[fastgrasp_env::OBS_DIM + 10] < x0,
        "the pre-grasp comes closer"
    );
    assert_eq!(obs[fastgrasp_env::OBS_DIM + 12], 1.0);
}

/// A top-down power grasp 8 cm above the table: the curled fingers clear the table at the
/// grasp, so the open-hand check accepts it, but the hand the reach follower comes in with
/// (half of g's joints) points its fingertips down, 13 mm into the table at the grasp pose.
/// The check with that pre-shape and the descent poses refuses it, naming the descent.
#[test]
fn the_pre_shaped_descent_of_a_top_down_power_grasp_touches_the_table() {
    let mut cfg = EnvConfig::default();
    cfg.robot.joint4_lock = Joint4Lock::Link4Horizontal;
    let obj = fastgrasp_sim::primitives::box_object("reach_cube", [0.05; 3], 0.1);
    let bank = Arc::new(ModelBank::for_robot(vec![obj], Default::default(), &cfg.robot).unwrap());
    let scene = bank.scene(0).unwrap();
    let mut g = pose(90.0, 0.08);
    g.qpos = fastgrasp_env::hand_posture::POWER_GRASP;
    let open = Reacher::new(&scene, &cfg, TABLE_TOP, ReachParams::default())
        .unwrap()
        .check(&g);
    assert!(open.reachable, "{open:?}");
    let pre_shaped = ReachParams {
        pregrasp_hand_fraction: 0.5,
        descent_checks: 4,
        ..Default::default()
    };
    let r = Reacher::new(&scene, &cfg, TABLE_TOP, pre_shaped)
        .unwrap()
        .check(&g);
    assert!(!r.reachable, "{r:?}");
    let c = r.contact.unwrap_or_default();
    assert!(c.starts_with("descent 4/4: finger-table"), "{c}");
    let depth_mm: f64 = c
        .trim_start_matches("descent 4/4: finger-table ")
        .trim_end_matches(" mm")
        .parse()
        .unwrap();
    assert!(
        (5.0..25.0).contains(&depth_mm),
        "{depth_mm} mm into the table"
    );
}
