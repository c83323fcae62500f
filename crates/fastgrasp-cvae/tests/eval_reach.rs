//! The reach check of `cvae eval` (`eval_reach.rs`): an object-frame grasp placed on the
//! object at the coverage placement (x 2.2 m, y 0.62 m, table top 0.625 m) is the world pose
//! the env's own reach test checks — a top-down grasp 4 cm above the table is reachable, the
//! same hand 5 cm inside the table facing up is not; with the reach check on, the evaluation's
//! counts nest as sets do (valid and reachable ≤ each of them, the reach filter's choice
//! reaches at least as often as the ES top-1).

use std::sync::Arc;

mod common;

use fastgrasp_cvae::dataset::{GraspDataset, ObjectGrasps};
use fastgrasp_cvae::eval::{EvalParams, evaluate};
use fastgrasp_cvae::eval_reach::ReachEval;
use fastgrasp_env::hand_posture::GRASP_CENTER_IN_PALM;
use fastgrasp_env::{EnvConfig, ReachParams};
use fastgrasp_grasp::{Grasp, ObjectFrame};
use nalgebra::{Matrix3, Vector3};

const TABLE_TOP: f64 = 0.625;

fn reach_eval() -> ReachEval {
    ReachEval::new(EnvConfig::default(), ReachParams::default(), 4).unwrap()
}

/// Top-down palm (palm normal −z, i.e. the palm frame's −z axis; fingers along +x), grasp
/// centre `h` m above the table, in the frame of an object whose origin is `rest_z` above the
/// table (the env's reach test's `pose(90°, h)`).
fn top_down(h: f64, rest_z: f64) -> Grasp<ObjectFrame> {
    let rot = Matrix3::identity();
    let centre = Vector3::new(0.0, 0.0, h - rest_z);
    Grasp::from_matrix(
        centre - rot * Vector3::from(GRASP_CENTER_IN_PALM),
        &rot,
        [0.0; 16],
    )
}

#[test]
fn a_top_down_grasp_over_the_table_is_reachable_and_one_inside_it_is_not() {
    let cube = fastgrasp_sim::primitives::box_object("reach_cube", [0.05; 3], 0.1);
    let placement = fastgrasp_eval::reach_coverage::placement(&EnvConfig::default());
    let centre = [2.2, 0.62, TABLE_TOP];
    for k in 0..3 {
        assert!(
            (placement[k] - centre[k]).abs() < 1e-12,
            "the env reach test's scene centre"
        );
    }
    let re = reach_eval();
    let mut r = re.object(&cube).unwrap();
    let toward_robot = Vector3::new(0.0, -1.0, 0.0);
    assert!(
        r.reachable(&top_down(0.04, cube.rest_z), &toward_robot),
        "top-down, grasp centre 4 cm above the table"
    );
    // Palm 5 cm inside the table, facing up.
    let up = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
    let inside = Grasp::<ObjectFrame>::from_matrix(
        Vector3::new(0.0, 0.0, -cube.rest_z - 0.05),
        &up,
        [0.0; 16],
    );
    assert!(!r.reachable(&inside, &toward_robot));
    assert!(ReachEval::new(EnvConfig::default(), ReachParams::default(), 0).is_err());
}

#[test]
fn eval_reach_counts_nest() {
    let (model, cloud) = common::library_object("box_000");
    // An object with a cloud and no dataset grasp is evaluated too.
    let ds = GraspDataset {
        dir: "fixture".into(),
        objects: vec![],
        skipped: vec!["box_000".into()],
        without_grasps: vec![ObjectGrasps {
            index: 0,
            id: "box_000".into(),
            difficulty: "easy".into(),
            cloud,
            pos: vec![],
            rot6d: vec![],
            qpos: vec![],
        }],
    };
    assert_eq!(ds.all_ids(), vec!["box_000".to_string()]);
    let sampler = common::untrained_sampler();
    let p = EvalParams {
        n: 8,
        trials: 4,
        reach: Some(Arc::new(reach_eval())),
        ..Default::default()
    };
    let r = evaluate(
        &sampler,
        &ds,
        &ds.all_ids(),
        std::slice::from_ref(&model),
        &p,
        |_, _| {},
    )
    .unwrap();
    let o = &r.objects[0];
    let (t1r, t1vr) = (o.top1_reachable.unwrap(), o.top1_valid_reachable.unwrap());
    let (cr, cv, cvr) = (
        o.choice_reachable.unwrap(),
        o.choice_valid.unwrap(),
        o.choice_valid_reachable.unwrap(),
    );
    assert!(t1vr <= t1r.min(o.top1_valid), "{o:?}");
    assert!(cr >= t1r && cr <= 4, "{o:?}");
    assert!(cvr <= cr.min(cv) && cvr >= t1vr, "{o:?}");
    assert_eq!(o.dataset_grasps, 0);
    assert!((o.height_m - model.dims_m[2]).abs() < 1e-12);
    for v in [
        r.top1_reachable_rate,
        r.top1_valid_reachable_rate,
        r.choice_valid_reachable_rate,
    ] {
        assert!(v.is_some_and(|v| (0.0..=1.0).contains(&v)), "{v:?}");
    }
    // One object: four height bins, one holding it; its interval is not a point (Wilson).
    assert_eq!(r.by_height.len(), 4);
    assert_eq!(r.by_height.iter().map(|b| b.objects).sum::<usize>(), 1);
    let t = r.all.top1_reachable.unwrap();
    assert!(t.ci95[0] <= t.rate && t.rate <= t.ci95[1] && t.ci95[1] - t.ci95[0] > 0.1);
    assert!(r.markdown("t").contains("resting height"));
    // Reach-aware refinement of the 2 first reachable: its valid-and-reachable count is at
    // most its valid count and at most the trials.
    let ra = evaluate(
        &sampler,
        &ds,
        &ds.all_ids(),
        std::slice::from_ref(&model),
        &EvalParams {
            refine: Some(fastgrasp_cvae::refine::RefineConfig {
                optimizer_iterations: 0,
                surface_samples: 256,
                ..Default::default()
            }),
            refine_all_trials: 0,
            refine_top_k: 2,
            refine_reach_aware: true,
            ..p.clone()
        },
        |_, _| {},
    )
    .unwrap();
    let f = ra.objects[0].refined.as_ref().unwrap();
    let vr = f.choice_refined_valid_reachable.unwrap();
    assert!(
        vr <= f.choice_refined_valid && f.choice_refined_valid <= 4,
        "{f:?}"
    );
    assert!(ra.all.refined_choice_valid_reachable.is_some());
    // Without the reach check those figures are absent, not zero.
    let no = evaluate(
        &sampler,
        &ds,
        &ds.all_ids(),
        std::slice::from_ref(&model),
        &EvalParams {
            reach: None,
            ..p.clone()
        },
        |_, _| {},
    )
    .unwrap();
    assert!(no.top1_reachable_rate.is_none() && no.objects[0].choice_valid.is_none());
    assert!(no.all.top1_valid_reachable.is_none());
}
