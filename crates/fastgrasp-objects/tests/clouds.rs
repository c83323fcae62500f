//! Full and partial point clouds.
//!
//! Full clouds: 1024 points, each within 1 mm of the object's surface mesh, for one object of
//! every category. Partial clouds from a camera 0.6 m away: noise-free points lie within
//! 1.5 mm of the surface (MuJoCo's primitives and meshes sit where the surface mesh says) and
//! only on faces turned towards the camera; with the D435i noise they stay within 1 cm; an
//! object outside the field of view, or hidden under the table, gives a typed error with a
//! clear message instead of an empty cloud. Region-of-interest casting changes nothing but the
//! ray count, and a hand-written model with the camera's mount body in the way works once that
//! body is excluded.

mod common;

use common::nearest_on_mesh;
use fastgrasp_core::{ObjectModel, SeedStream, seeded_rng};
use fastgrasp_objects::geometry::{dot, sub};
use fastgrasp_objects::library::{LibraryConfig, build, plan};
use fastgrasp_objects::{
    CloudError, DemoView, FullCloudConfig, ObjectError, PartialCloudConfig, capture_demo,
    full_cloud, object_mesh, to_object,
};

/// The first object of each category of the default plan.
fn one_per_category() -> Vec<ObjectModel> {
    let cfg = LibraryConfig::default();
    let mut seen = std::collections::HashSet::new();
    plan(&cfg)
        .unwrap()
        .into_iter()
        .filter(|e| seen.insert(e.category))
        .map(|e| build(&cfg, &e).unwrap())
        .collect()
}

#[test]
fn full_cloud_points_lie_on_the_surface_within_one_millimetre() {
    let mut rng = seeded_rng(0, SeedStream::Misc, 1);
    for o in one_per_category() {
        let pc = full_cloud(&o, &FullCloudConfig::default(), &mut rng).unwrap();
        assert_eq!(pc.len(), 1024, "{}", o.id);
        let mesh = object_mesh(&o);
        let worst = pc
            .iter()
            .map(|p| nearest_on_mesh(&mesh, *p).0)
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-3,
            "{}: farthest point {worst:e} m from the surface",
            o.id
        );
        // Farthest-point sampling spreads the points: they span the object's bounding box.
        for k in 0..3 {
            let lo = pc.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
            let hi = pc.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
            assert!(
                hi - lo > 0.9 * o.dims_m[k],
                "{}: cloud spans {:.4} of {:.4} m on axis {k}",
                o.id,
                hi - lo,
                o.dims_m[k]
            );
        }
    }
}

#[test]
fn partial_cloud_sees_only_the_camera_facing_side() {
    let exact = PartialCloudConfig {
        noise: false,
        ..Default::default()
    };
    let mut rng = seeded_rng(0, SeedStream::Misc, 2);
    for o in one_per_category() {
        // Items under 3 cm get ~10 rays of the default grid at 0.6 m, a 1 cm rod ~30: look
        // at those from 0.3 m.
        let distance_m = if matches!(o.category.as_str(), "small" | "rod") {
            0.3
        } else {
            0.6
        };
        let view = DemoView {
            distance_m,
            ..Default::default()
        };
        let cap =
            capture_demo(&o, &view, &exact, &mut rng).unwrap_or_else(|e| panic!("{}: {e}", o.id));
        assert!(cap.cloud.hits >= 32, "{}: {} hits", o.id, cap.cloud.hits);
        assert_eq!(cap.cloud.points.len(), 1024);
        let mesh = object_mesh(&o);
        let local = to_object(&cap.cloud.points, cap.object_pos, &cap.object_rot);
        let eye = to_object(&[cap.camera.pos], cap.object_pos, &cap.object_rot)[0];
        let mut back = 0;
        for p in &local {
            let (d, n) = nearest_on_mesh(&mesh, *p);
            assert!(d < 1.5e-3, "{}: ray hit {d:e} m off the surface mesh", o.id);
            if dot(n, sub(eye, *p)) < -1e-9 {
                back += 1;
            }
        }
        // Points on an edge can be nearest to the adjoining, turned-away face; none may be
        // on the far side.
        assert!(
            back * 50 <= local.len(),
            "{}: {back} of {} points on faces turned away from the camera",
            o.id,
            local.len()
        );
        let centre_dist = dot(sub(eye, [0.0; 3]), sub(eye, [0.0; 3])).sqrt();
        for p in &local {
            let along = dot(*p, sub(eye, [0.0; 3])) / centre_dist;
            assert!(
                along > -0.5 * o.dims_m.iter().cloned().fold(0.0, f64::max) - 1e-3,
                "{}: point behind the object",
                o.id
            );
        }
    }
}

#[test]
fn region_of_interest_casting_gives_the_full_grid_cloud_with_fewer_rays() {
    for o in one_per_category().iter().step_by(3) {
        let view = DemoView {
            distance_m: 0.5,
            ..Default::default()
        };
        let full_cfg = PartialCloudConfig {
            roi: false,
            width: 424,
            height: 240,
            ..Default::default()
        };
        let roi_cfg = PartialCloudConfig {
            roi: true,
            ..full_cfg
        };
        let full = capture_demo(o, &view, &full_cfg, &mut seeded_rng(5, SeedStream::Misc, 5))
            .unwrap()
            .cloud;
        let roi = capture_demo(o, &view, &roi_cfg, &mut seeded_rng(5, SeedStream::Misc, 5))
            .unwrap()
            .cloud;
        assert_eq!(full.rays, 424 * 240);
        assert!(
            roi.rays * 4 < full.rays,
            "{}: {} of {} rays cast",
            o.id,
            roi.rays,
            full.rays
        );
        assert_eq!(
            (roi.hits, &roi.points),
            (full.hits, &full.points),
            "{}: same object hits and points",
            o.id
        );
    }
}

#[test]
fn depth_noise_stays_within_a_centimetre_at_sixty_centimetres() {
    let o = one_per_category().remove(0);
    let mut rng = seeded_rng(0, SeedStream::Misc, 3);
    let cap = capture_demo(
        &o,
        &DemoView::default(),
        &PartialCloudConfig::default(),
        &mut rng,
    )
    .unwrap();
    let mesh = object_mesh(&o);
    let local = to_object(&cap.cloud.points, cap.object_pos, &cap.object_rot);
    let d: Vec<f64> = local.iter().map(|p| nearest_on_mesh(&mesh, *p).0).collect();
    let worst = d.iter().cloned().fold(0.0, f64::max);
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
    // sigma_z(0.6 m) = 0.36 * 0.08 / (447 * 0.05) = 1.3 mm along the ray.
    assert!(worst < 0.01, "worst {worst:e} m");
    assert!(
        rms > 2e-4 && rms < 3e-3,
        "noise is on and millimetre-sized: rms {rms:e} m"
    );
}

#[test]
fn object_outside_the_field_of_view_gives_a_clear_empty_cloud_error() {
    let o = one_per_category().remove(0);
    let mut rng = seeded_rng(0, SeedStream::Misc, 4);
    let away = DemoView {
        target_offset_m: [0.0, 0.0, 3.0],
        ..Default::default()
    };
    let err = capture_demo(&o, &away, &PartialCloudConfig::default(), &mut rng).unwrap_err();
    assert!(
        matches!(err, ObjectError::Cloud(CloudError::OutsideFov { .. })),
        "{err}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains("empty partial cloud") && msg.contains("outside the camera"),
        "{msg}"
    );

    // Seen from below the table top the object is in view but hidden.
    let below = DemoView {
        elevation_deg: -30.0,
        ..Default::default()
    };
    let err = capture_demo(&o, &below, &PartialCloudConfig::default(), &mut rng).unwrap_err();
    assert!(
        matches!(err, ObjectError::Cloud(CloudError::NotVisible { .. })),
        "{err}"
    );
    assert!(err.to_string().contains("occluded"), "{err}");

    // Too far for the grid: a handful of hits is reported, not padded silently.
    let far = DemoView {
        distance_m: 1.5,
        ..Default::default()
    };
    let small = PartialCloudConfig {
        width: 40,
        height: 24,
        ..Default::default()
    };
    let err = capture_demo(&o, &far, &small, &mut rng).unwrap_err();
    assert!(
        matches!(err, ObjectError::Cloud(CloudError::TooFew { .. })),
        "{err}"
    );
}

/// Any model works: a hand-written scene with a 4 cm sphere 0.5 m in front of a camera whose
/// mount body carries a plate 0.2 m ahead of the lens. The plate hides the sphere unless the
/// mount body is excluded from the rays.
#[test]
fn capture_works_on_any_model_and_excludes_the_mount_body() {
    use fastgrasp_objects::CameraPose;
    use fastgrasp_objects::scene::body_geoms;
    use mujoco_rs::prelude::*;
    let xml = r#"<mujoco><worldbody>
      <body name="wrist" pos="0 0 1"><geom name="plate" type="box" size="0.1 0.1 0.005" pos="0.2 0 0"/></body>
      <body name="ball" pos="0.5 0 1"><freejoint/><geom name="obj_ball" type="sphere" size="0.02"/></body>
    </worldbody></mujoco>"#;
    let m = MjModel::from_xml_string(xml).unwrap();
    let mut d = MjData::new(&m);
    d.forward();
    let geoms = body_geoms(&m, "ball").unwrap();
    let wrist = m
        .name_to_id(
            mujoco_rs::wrappers::mj_model::MjtObjBase::mjOBJ_BODY,
            "wrist",
        )
        .unwrap();
    let mut pose = CameraPose::look_at([0.0, 0.0, 1.0], [0.5, 0.0, 1.0], [0.0, 0.0, 1.0]).unwrap();
    let cfg = PartialCloudConfig {
        width: 424,
        height: 240,
        noise: false,
        ..Default::default()
    };
    let mut rng = seeded_rng(0, SeedStream::Misc, 6);
    let err = fastgrasp_objects::capture_partial_cloud(&mut d, &pose, &geoms, &cfg, &mut rng)
        .unwrap_err();
    assert!(
        matches!(err, ObjectError::Cloud(CloudError::NotVisible { .. })),
        "plate hides the ball: {err}"
    );
    pose.mount_body = Some(wrist);
    let pc =
        fastgrasp_objects::capture_partial_cloud(&mut d, &pose, &geoms, &cfg, &mut rng).unwrap();
    for p in &pc.points {
        let r = ((p[0] - 0.5).powi(2) + p[1].powi(2) + (p[2] - 1.0).powi(2)).sqrt();
        assert!((r - 0.02).abs() < 1e-6, "on the 2 cm sphere: {r}");
        assert!(p[0] < 0.5, "on the camera's side of the ball");
    }
}
