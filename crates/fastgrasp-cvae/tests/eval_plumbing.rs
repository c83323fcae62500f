//! The evaluation path end to end on one real library object (box_000 of the default library):
//! an untrained sampler's candidates go through the MuJoCo validator and the ES selection; the
//! report's rates are fractions in [0, 1], penetration is finite, diversity positive, and the
//! dataset's own (fixture) grasps give a coverage of 1 against themselves.

mod common;

use fastgrasp_cvae::dataset::{GraspDataset, ObjectGrasps};
use fastgrasp_cvae::diversity::coverage;
use fastgrasp_cvae::eval::{EvalParams, evaluate};
use fastgrasp_grasp::{Grasp, ObjectFrame};
use nalgebra::Vector3;

#[test]
fn eval_report_on_a_library_object() {
    let (model, cloud) = common::library_object("box_000");
    let grasps: Vec<Grasp<ObjectFrame>> = (0..4)
        .map(|i| {
            Grasp::new(
                Vector3::new(0.1 * (i as f64 - 1.5), -0.1, 0.0),
                [1.57, 0.0, 0.0],
                [0.3; 16],
            )
        })
        .collect();
    let o = ObjectGrasps {
        index: 0,
        id: "box_000".into(),
        difficulty: "easy".into(),
        cloud: cloud.clone(),
        pos: grasps.iter().map(|g| [g.pos.x, g.pos.y, g.pos.z]).collect(),
        rot6d: grasps.iter().map(|g| g.rot6d()).collect(),
        qpos: grasps.iter().map(|g| g.qpos).collect(),
    };
    let ds = GraspDataset {
        dir: "fixture".into(),
        objects: vec![o],
        skipped: vec![],
        without_grasps: vec![],
    };
    assert_eq!(coverage(&grasps, &grasps), 1.0);
    let sampler = common::untrained_sampler();
    let p = EvalParams {
        n: 6,
        trials: 2,
        ..Default::default()
    };
    let mut calls = 0;
    let r = evaluate(
        &sampler,
        &ds,
        &["box_000".to_string()],
        std::slice::from_ref(&model),
        &p,
        |_, _| calls += 1,
    )
    .unwrap();
    assert_eq!(calls, 1);
    assert_eq!(r.raw_grasps, 6);
    for v in [
        r.raw_valid_rate,
        r.top1_valid_rate,
        r.filtered_valid_rate,
        r.coverage,
    ] {
        assert!((0.0..=1.0).contains(&v), "{v}");
    }
    assert!(r.mean_penetration_mm.is_finite() && r.diversity > 0.0);
    assert!(r.markdown("test").contains("box_000"));
    // Refinement limited to the first of 3 trials: the refined top-1 figures count 1 trial,
    // the ES choice refined alone is still measured on all 3 (at most 3 valid).
    let pr = EvalParams {
        n: 4,
        trials: 3,
        refine: Some(fastgrasp_cvae::refine::RefineConfig {
            optimizer_iterations: 0,
            surface_samples: 256,
            ..Default::default()
        }),
        refine_all_trials: 1,
        ..Default::default()
    };
    let on_box = |p: &EvalParams| {
        evaluate(
            &sampler,
            &ds,
            &["box_000".to_string()],
            std::slice::from_ref(&model),
            p,
            |_, _| {},
        )
        .unwrap()
    };
    let rr = on_box(&pr);
    let f = rr.objects[0].refined.as_ref().unwrap();
    assert_eq!(f.top1_trials, 1);
    assert!(f.top1_valid <= 1 && f.choice_refined_valid <= 3);
    assert_eq!(
        f.refined_grasps, 4,
        "only trial 0's 4 samples are refined in full"
    );
    assert!((0.0..=1.0).contains(&rr.refined_top1_valid_rate.unwrap()));
    // The pipeline's choice with top_k = n refines every sample and chooses among them by
    // ES: the same grasp as the refined top-1 when every trial refines all samples.
    let all = EvalParams {
        refine_all_trials: usize::MAX,
        refine_top_k: 4,
        ..pr.clone()
    };
    let ra = on_box(&all);
    let fa = ra.objects[0].refined.as_ref().unwrap();
    assert_eq!(fa.top1_trials, 3);
    assert_eq!(
        fa.choice_refined_valid, fa.top1_valid,
        "top_k = n is the refined top-1"
    );
    assert_eq!(ra.refine_top_k, Some(4));
    // No trial refining every sample: the all-sample figures are absent (not 0 %), the
    // pipeline's choice (top_k = 2) is still measured on every trial.
    let choice_only = EvalParams {
        refine_all_trials: 0,
        refine_top_k: 2,
        ..pr.clone()
    };
    let rc = on_box(&choice_only);
    let fc = rc.objects[0].refined.as_ref().unwrap();
    assert_eq!((fc.top1_trials, fc.refined_grasps), (0, 0));
    assert!(fc.choice_refined_valid <= 3);
    assert!(rc.refined_raw_valid_rate.is_none() && rc.refined_top1_valid_rate.is_none());
    assert!(rc.refined_diversity.is_none() && rc.refined_mean_penetration_mm.is_none());
    assert!((0.0..=1.0).contains(&rc.refined_choice_top1_valid_rate.unwrap()));
    assert!(rc.markdown("test").contains("2 best refined"));
    // An object that is not in the library is a clear error.
    let e = evaluate(&sampler, &ds, &["nope".to_string()], &[], &p, |_, _| {}).unwrap_err();
    assert!(e.to_string().contains("nope"), "{e}");
}
