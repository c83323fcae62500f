//! The data a recording is made of, without the `rerun` feature: the replay scores trials
//! exactly like the harness, the gathered episode has the expected shapes and only finite
//! numbers, and the rebuilt candidates contain the guidance a pipeline-guided episode used.

mod common;

use fastgrasp_eval::CloudKind;
use fastgrasp_eval::burgess::{BurgessFactory, BurgessParams};
use fastgrasp_eval::simple::ZeroFactory;
use fastgrasp_record::{BodyGroup, CANDIDATES, TACTILE_NAMES, record_trial};

#[test]
fn replay_scores_like_the_harness() {
    let bank = common::primitives();
    let burgess = BurgessFactory {
        params: BurgessParams::default(),
    };
    let zero = ZeroFactory;
    let factories: [&dyn fastgrasp_eval::ControllerFactory; 2] = [&burgess, &zero];
    for f in factories {
        let r = common::runner(
            common::env_config(Some(2.0)),
            bank.clone(),
            common::heuristic(),
            f,
            CloudKind::Full,
        );
        for trial in 0..bank.len() as u64 {
            let harness = r.run(trial).unwrap();
            let ep = record_trial(&r, trial, None).unwrap();
            assert_eq!(ep.record, harness, "{} trial {trial}", f.name());
            assert_eq!(ep.frames.len() as u32, harness.length + 1);
            assert!(ep.frames.last().unwrap().ended);
            assert!(ep.candidates.is_none() && ep.candidates_error.is_some());
        }
    }
}

#[test]
fn gathered_episode_has_the_expected_shapes() {
    let bank = common::primitives();
    let burgess = BurgessFactory {
        params: BurgessParams::default(),
    };
    let r = common::runner(
        common::env_config(Some(1.0)),
        bank.clone(),
        common::heuristic(),
        &burgess,
        CloudKind::Full,
    );
    let p = common::pipeline(CloudKind::Full);
    let ep = record_trial(&r, 0, Some(&p)).unwrap();
    ep.validate().unwrap();
    assert_eq!(ep.frames.len() as u32, ep.steps() + 1);
    assert!(
        ep.steps() >= 1 && ep.steps() <= 15 + 2,
        "{} steps",
        ep.steps()
    );
    assert_eq!(ep.frames[0].time_s, 0.0);
    assert!((ep.policy_dt - 1.0 / 15.0).abs() < 1e-12);
    // Bodies: base, arm and hand (LEAP alone has 17 bodies), then the table.
    let robot = ep.bodies.robot_count();
    assert!(robot >= 20, "{robot} robot bodies");
    assert_eq!(ep.bodies.bodies.len(), robot + 1);
    assert_eq!(ep.bodies.bodies.last().unwrap().group, BodyGroup::Scene);
    for name in ["base", "cr5_base", "palm"] {
        assert!(
            ep.bodies.bodies.iter().any(|b| b.name == name),
            "body `{name}` is drawn"
        );
    }
    let geoms: usize = ep.bodies.bodies.iter().map(|b| b.geoms.len()).sum();
    assert!(geoms >= robot, "{geoms} drawn geoms");
    // The robot moves: the base's pose changes over the episode.
    let b0 = ep.frames[0].bodies[0].pos;
    let b1 = ep.frames.last().unwrap().bodies[0].pos;
    assert!((b1[0] - b0[0]).abs() > 1e-3, "base moved {b0:?} → {b1:?}");
    // The object and its mesh.
    assert_eq!(ep.object_id, bank.object(0).id);
    assert!(!ep.object_vertices.is_empty() && !ep.object_faces.is_empty());
    let nv = ep.object_vertices.len() as u32;
    assert!(ep.object_faces.iter().flatten().all(|&i| i < nv));
    assert!(ep.frames[0].object.pos[2] > ep.table_top);
    // The pipeline's view: cloud near the object, 150 candidates, a valid choice.
    let c = ep.candidates.as_ref().expect("candidates");
    assert_eq!(c.grasps.len(), CANDIDATES);
    assert!(c.chosen < CANDIDATES);
    assert!(c.cloud.len() >= 256, "{} cloud points", c.cloud.len());
    let o = ep.frames[0].object.pos;
    for p in &c.cloud {
        let d = ((p[0] - o[0]).powi(2) + (p[1] - o[1]).powi(2) + (p[2] - o[2]).powi(2)).sqrt();
        assert!(d < 0.3, "cloud point {p:?} is {d} m from the object");
    }
    for g in &c.grasps {
        let n = g.approach.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((n - 1.0).abs() < 1e-9);
    }
    // Scripted controllers keep the heuristic guidance.
    assert!(!ep.guidance_is_chosen);
    assert_eq!(ep.guidance_source, "heuristic");
    // Tactile bits and reward terms per step.
    assert_eq!(TACTILE_NAMES.len(), ep.frames[0].touch.len());
    assert_eq!(ep.term_names.len(), 10);
    assert!(ep.frames[0].terms.iter().all(|&t| t == 0.0));
    assert!(
        ep.frames[1..]
            .iter()
            .any(|f| f.terms.iter().any(|&t| t != 0.0)),
        "some reward term is non-zero"
    );
    for f in &ep.frames[1..] {
        let sum: f64 = f.terms.iter().sum();
        assert!((sum - f.reward).abs() < 1e-9 * (1.0 + f.reward.abs()));
    }
}

#[test]
fn chosen_candidate_is_the_pipeline_guidance() {
    let bank = common::primitives();
    let zero = ZeroFactory;
    for pc in [CloudKind::Full, CloudKind::Partial] {
        let p = common::pipeline(pc);
        let r = common::runner(
            common::env_config(Some(0.2)),
            bank.clone(),
            p.clone(),
            &zero,
            pc,
        );
        let ep = record_trial(&r, 1, Some(&p)).unwrap();
        ep.validate().unwrap();
        let c = ep.candidates.as_ref().expect("candidates");
        assert_eq!(c.grasps.len(), CANDIDATES);
        assert!(
            ep.guidance_is_chosen,
            "{pc:?}: the rebuilt choice {:?} is the env's guidance {:?}",
            c.chosen_guidance, ep.guidance_raw
        );
        assert_eq!(p.stats().errors, 0, "{:?}", p.last_error());
    }
}

#[test]
fn out_of_range_trial_names_the_trial_count() {
    let bank = common::primitives();
    let zero = ZeroFactory;
    let r = common::runner(
        common::env_config(Some(0.2)),
        bank.clone(),
        common::heuristic(),
        &zero,
        CloudKind::Full,
    );
    let n = bank.len();
    let e = record_trial(&r, n as u64, None).unwrap_err().to_string();
    assert!(e.contains(&format!("{n} trials")), "{e}");
}

#[test]
fn body_poses_and_geoms_compose_to_mujoco_geom_poses() {
    use fastgrasp_env::{FastGraspEnv, OBS_DIM, ObjectSchedule};
    use fastgrasp_record::SceneBodies;
    use nalgebra::{Matrix3, Quaternion, UnitQuaternion};

    let bank = common::primitives();
    let mut env = FastGraspEnv::new(
        common::env_config(None),
        bank,
        common::heuristic(),
        0,
        0,
        ObjectSchedule::Fixed(0),
    );
    let mut obs = vec![0f32; OBS_DIM];
    env.reset(&mut obs).unwrap();
    // Move every joint a little so that no rotation is the identity.
    let a = [0.3f32; fastgrasp_env::ACT_DIM];
    for _ in 0..3 {
        env.step(&a, &mut obs);
    }
    let bodies = SceneBodies::new(env.data().model(), env.layout());
    let poses = bodies.poses(env.data());
    let gx = env.data().geom_xpos();
    let gm = env.data().geom_xmat();
    let uq = |q: [f64; 4]| UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
    let mut checked = 0;
    for (b, p) in bodies.bodies.iter().zip(&poses) {
        for g in &b.geoms {
            let r = p.rotate(g.local.pos);
            let w = [p.pos[0] + r[0], p.pos[1] + r[1], p.pos[2] + r[2]];
            let m = gx[g.id];
            let d = ((w[0] - m[0]).powi(2) + (w[1] - m[1]).powi(2) + (w[2] - m[2]).powi(2)).sqrt();
            assert!(
                d < 1e-9,
                "geom {} of `{}`: {w:?} vs MuJoCo {m:?}",
                g.id,
                b.name
            );
            let r = (uq(p.quat) * uq(g.local.quat)).to_rotation_matrix();
            let mj = Matrix3::from_row_slice(&gm[g.id]);
            assert!(
                (r.matrix() - mj).norm() < 1e-9,
                "geom {} of `{}`: orientation",
                g.id,
                b.name
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked} geoms checked");
}

#[test]
fn cloud_lies_on_the_object_mesh_at_reset() {
    let bank = common::primitives();
    let zero = ZeroFactory;
    for trial in 0..bank.len() as u64 {
        let r = common::runner(
            common::env_config(Some(0.2)),
            bank.clone(),
            common::heuristic(),
            &zero,
            CloudKind::Full,
        );
        let p = common::pipeline(CloudKind::Full);
        let ep = record_trial(&r, trial, Some(&p)).unwrap();
        let (lo, hi) = ep.object_vertices.iter().fold(
            ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
            |(mut lo, mut hi), v| {
                for k in 0..3 {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
                (lo, hi)
            },
        );
        // Cloud points in the object frame of the first frame (inverse of the body pose).
        let o = ep.frames[0].object;
        let [w, x, y, z] = o.quat;
        let inv = fastgrasp_record::Pose {
            pos: [0.0; 3],
            quat: [w, -x, -y, -z],
        };
        let c = ep.candidates.as_ref().unwrap();
        for q in &c.cloud {
            let l = inv.rotate([q[0] - o.pos[0], q[1] - o.pos[1], q[2] - o.pos[2]]);
            for k in 0..3 {
                assert!(
                    l[k] > lo[k] - 0.005 && l[k] < hi[k] + 0.005,
                    "{}: cloud point {l:?} outside the mesh bounds {lo:?}..{hi:?}",
                    ep.object_id
                );
            }
        }
    }
}
