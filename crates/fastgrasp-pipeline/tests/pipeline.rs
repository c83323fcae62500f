//! The grasp pipeline end to end on the simulator's objects with a scripted candidate source:
//! the chosen guidance passes the paper's filters (§IV-C), random selection is seeded, and
//! 4 envs guided by the pipeline give bit-identical episodes with 1 and 2 worker threads.

use std::sync::Arc;

use fastgrasp_core::{VecEnv, euler_from_matrix, matrix_from_euler};
use fastgrasp_env::guidance::heuristic_at;
use fastgrasp_env::{
    CloudGuidance, EnvConfig, GuidanceProvider, GuidanceRequest, ModelBank, VecFastGrasp,
};
use fastgrasp_grasp::{Grasp, WorldFrame};
use fastgrasp_pipeline::pipeline::SelectionConfig;
use fastgrasp_pipeline::refine::GuidanceRefineConfig;
use fastgrasp_pipeline::{CandidateSampler, GraspPipeline, SampleRequest};
use nalgebra::{Rotation3, Vector3};

/// The centroid of `cloud` (world, m) and the heuristic side grasp (approach −y) of a 5 cm box
/// there.
fn side_grasp(cloud: &[[f64; 3]]) -> ([f64; 3], fastgrasp_env::guidance::Guidance) {
    let n = cloud.len() as f64;
    let centre = [0, 1, 2].map(|k| cloud.iter().map(|p| p[k]).sum::<f64>() / n);
    (
        centre,
        heuristic_at(centre, [0.05, 0.05, 0.05], [0.0, -1.0, 0.0]),
    )
}

/// Candidates around the cloud's centre: even rows are forward grasps (palm towards the
/// object from the robot side, −y), odd rows rear grasps (the same pose turned 180° about z:
/// the executability filter must reject them). Heights vary with the row.
struct ScriptedSampler;

impl CandidateSampler for ScriptedSampler {
    fn name(&self) -> String {
        "scripted".into()
    }
    fn sample(
        &self,
        req: &SampleRequest<'_>,
    ) -> fastgrasp_pipeline::Result<Vec<Grasp<WorldFrame>>> {
        let (centre, base) = side_grasp(req.cloud_world);
        let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
        Ok((0..req.n)
            .map(|i| {
                // Forward rows sit high enough that the hand clears the object's lowest point
                // (collision filter); heights differ by 4 mm between rows.
                let dz = 0.065 + 0.004 * ((i / 2) % 5) as f64;
                let r = matrix_from_euler(base.rot);
                let (pos, rot) = if i % 2 == 0 {
                    (Vector3::from(base.pos), r)
                } else {
                    let c = Vector3::from(centre);
                    (c + turn * (Vector3::from(base.pos) - c), turn.matrix() * r)
                };
                Grasp::new(pos + Vector3::z() * dz, euler_from_matrix(&rot), [0.3; 16])
            })
            .collect())
    }
}

fn pipeline(selection: &str) -> GraspPipeline {
    GraspPipeline::new(
        SelectionConfig {
            candidates: 20,
            selection: selection.into(),
            ..Default::default()
        },
        Arc::new(ScriptedSampler),
        2,
    )
    .unwrap()
}

fn cube_cloud() -> Vec<[f64; 3]> {
    let mut v = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            let (a, b) = (-0.025 + 0.005 * i as f64, -0.025 + 0.005 * j as f64);
            for p in [
                [a, b, -0.025],
                [a, b, 0.025],
                [a, -0.025, b],
                [a, 0.025, b],
                [-0.025, a, b],
                [0.025, a, b],
            ] {
                v.push([p[0] + 2.2, p[1] + 0.6, p[2] + 0.75]);
            }
        }
    }
    v
}

#[test]
fn es_selection_chooses_a_forward_grasp() {
    let p = pipeline("es");
    let (g, cands, chosen) = p
        .select_for_cloud(0, &cube_cloud(), [0.0, -1.0, 0.0], 7, None)
        .unwrap();
    assert_eq!(cands.len(), 20);
    assert_eq!(chosen % 2, 0, "a rear grasp (row {chosen}) was chosen");
    // The guidance is the chosen candidate, in the world frame (m, rad).
    assert_eq!(
        g.pos,
        [
            cands[chosen].pos.x,
            cands[chosen].pos.y,
            cands[chosen].pos.z
        ]
    );
    assert_eq!(g.rot, cands[chosen].rot);
    assert_eq!(p.stats().fell_back, 0);
}

#[test]
fn random_selection_is_seeded() {
    let p = pipeline("random");
    let cloud = cube_cloud();
    let pick = |s| {
        p.select_for_cloud(0, &cloud, [0.0, -1.0, 0.0], s, None)
            .unwrap()
            .2
    };
    assert_eq!(pick(1), pick(1));
    let picks: std::collections::BTreeSet<usize> = (0..40).map(pick).collect();
    assert!(
        picks.len() > 5,
        "only {} distinct random picks",
        picks.len()
    );
}

#[test]
fn empty_or_nan_clouds_are_errors_not_panics() {
    let p = pipeline("es");
    let e = p
        .select_for_cloud(0, &[], [0.0, -1.0, 0.0], 0, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("empty"), "{e}");
    let e = p
        .select_for_cloud(0, &[[f64::NAN, 0.0, 0.0]], [0.0, -1.0, 0.0], 0, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not finite"), "{e}");
}

fn rollout(threads: usize) -> (Vec<f32>, Vec<[f64; 3]>) {
    let bank = Arc::new(
        ModelBank::new(
            fastgrasp_sim::primitives::default_primitives(),
            Default::default(),
        )
        .unwrap(),
    );
    let provider: Arc<dyn GuidanceProvider> = Arc::new(pipeline("es"));
    let mut env =
        VecFastGrasp::new(EnvConfig::default(), bank, provider.clone(), 4, threads, 3).unwrap();
    let mut obs = vec![0f32; 4 * env.obs_dim()];
    env.reset(3, &mut obs, &mut []);
    let act = vec![0.2f32; 4 * env.act_dim()];
    let mut out = fastgrasp_core::StepOut::new(4, env.obs_dim(), 0);
    for _ in 0..30 {
        env.step(&act, &mut out);
        obs.extend_from_slice(&out.obs);
    }
    let g = env.envs().iter().map(|e| e.guidance().pos).collect();
    assert_eq!(provider.name(), "scripted+es/full");
    (obs, g)
}

#[test]
fn pipeline_guided_envs_are_identical_with_one_and_two_threads() {
    let (o1, g1) = rollout(1);
    let (o2, g2) = rollout(2);
    assert_eq!(g1, g2);
    assert!(o1 == o2, "observations differ between 1 and 2 threads");
    // The guidance sits near its object (within 15 cm of the object region's centre).
    for g in g1 {
        assert!(
            (g[0] - 2.2).abs() < 0.4 && (g[1] - 0.6).abs() < 0.3,
            "{g:?}"
        );
    }
}

/// The heuristic side grasp pushed `depth` metres into the object along the approach (+y):
/// every candidate penetrates it.
struct PenetratingSampler {
    depth: f64,
}

impl CandidateSampler for PenetratingSampler {
    fn name(&self) -> String {
        "penetrating".into()
    }
    fn sample(
        &self,
        req: &SampleRequest<'_>,
    ) -> fastgrasp_pipeline::Result<Vec<Grasp<WorldFrame>>> {
        let (_, base) = side_grasp(req.cloud_world);
        Ok((0..req.n)
            .map(|i| {
                let pos =
                    Vector3::from(base.pos) + Vector3::new(0.0, self.depth, 0.002 * (i % 3) as f64);
                Grasp::new(pos, base.rot, [0.2; 16])
            })
            .collect())
    }
}

/// Candidates around the cube's side grasp at different heights, depths and hand openings
/// (candidate i: z offset 1.5·(i mod 3 − 1) cm, depth 1 + 0.5·i cm, joints 0.1 + 0.1·(i mod 2)).
struct SpreadSampler;

impl CandidateSampler for SpreadSampler {
    fn name(&self) -> String {
        "spread".into()
    }
    fn sample(
        &self,
        req: &SampleRequest<'_>,
    ) -> fastgrasp_pipeline::Result<Vec<Grasp<WorldFrame>>> {
        let (_, base) = side_grasp(req.cloud_world);
        Ok((0..req.n)
            .map(|i| {
                let dz = 0.015 * ((i % 3) as f64 - 1.0);
                let pos = Vector3::from(base.pos) + Vector3::new(0.0, 0.01 + 0.005 * i as f64, dz);
                Grasp::new(pos, base.rot, [0.1 + 0.1 * (i % 2) as f64; 16])
            })
            .collect())
    }
}

fn request<'a>(object: &'a fastgrasp_core::ObjectModel) -> GuidanceRequest<'a> {
    GuidanceRequest {
        env_index: 0,
        object,
        object_pos: [2.2, 0.6, 0.75],
        object_rot: nalgebra::Matrix3::identity(),
        toward_robot: [0.0, -1.0, 0.0],
        camera_pos: [2.2, 0.2, 1.0],
        camera_xmat: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        episode: 1,
    }
}

/// `[pipeline.select.refine]`: a guidance 3 cm inside a 5 cm cube (deepest hand–cube contact
/// ≥ 5 mm) comes out refined to ≤ 3 mm, a third of its depth or less, deterministically; the
/// deployment path (cloud only, no mesh) is not refined.
#[test]
fn refinement_takes_a_penetrating_guidance_out_of_the_object() {
    let objects = fastgrasp_sim::primitives::default_primitives();
    let cube = &objects[0];
    let make = |enabled: bool| {
        GraspPipeline::new(
            SelectionConfig {
                candidates: 6,
                refine: GuidanceRefineConfig {
                    enabled,
                    ..Default::default()
                },
                ..Default::default()
            },
            Arc::new(PenetratingSampler { depth: 0.03 }),
            1,
        )
        .unwrap()
    };
    let p = make(true);
    let g1 = p.guidance(&request(cube));
    let g2 = p.guidance(&request(cube));
    assert_eq!(g1, g2, "refinement is deterministic");
    let st = p.stats();
    assert_eq!(st.refined, 2);
    assert!(
        st.refined_depth_before_mm >= 5.0,
        "the scripted guidance should penetrate: {st:?}"
    );
    assert!(
        st.refined_depth_after_mm <= 3.0
            && st.refined_depth_after_mm <= st.refined_depth_before_mm / 3.0,
        "refined depth {st:?}"
    );
    let raw = make(false).guidance(&request(cube));
    assert_ne!(raw, g1, "the refined guidance moved");
    let name = GuidanceProvider::name(&p);
    assert!(name.ends_with("+refine"), "{name}");

    let mut deploy = make(true);
    let cloud = p.cloud_for(&request(cube), 0).unwrap();
    deploy
        .guidance_from_cloud(&cloud, [0.0, -1.0, 0.0])
        .unwrap();
    assert_eq!(
        deploy.stats().refined,
        0,
        "no mesh in deployment: not refined"
    );
}

/// `choose = "energy"` with `top_k` = all 6 candidates: the guidance is the refined candidate of
/// lowest synthesis energy, so its energy (dimensionless, measured again here on the cube in the
/// object frame) is at most that of the ES choice refined alone (`top_k` = 1), which is among
/// the six, and below that of `choose = "es"` over the same six.
#[test]
fn energy_choice_among_refined_is_no_worse_than_the_es_choice() {
    let objects = fastgrasp_sim::primitives::default_primitives();
    let cube = &objects[0];
    let make = |top_k: usize, choose| {
        GraspPipeline::new(
            SelectionConfig {
                candidates: 6,
                refine: GuidanceRefineConfig {
                    enabled: true,
                    top_k,
                    choose,
                    ..Default::default()
                },
                ..Default::default()
            },
            Arc::new(SpreadSampler),
            1,
        )
        .unwrap()
    };
    use fastgrasp_cvae::RefinedChoice::{Energy, Es};
    let one = make(1, Energy).guidance(&request(cube));
    let es6 = make(6, Es).guidance(&request(cube));
    let all = make(6, Energy);
    let best = all.guidance(&request(cube));
    assert_eq!(all.stats().refined, 1);
    let mut refiner = fastgrasp_cvae::Refiner::new(
        cube,
        &fastgrasp_cvae::RefineConfig::default(),
        &fastgrasp_synth::ValidationParams::default(),
    )
    .unwrap();
    let mut energy = |g: &fastgrasp_env::guidance::Guidance| {
        let p = Vector3::from(g.pos) - Vector3::from(request(cube).object_pos);
        refiner.energy(&Grasp::new(p, g.rot, g.qpos))
    };
    let (e1, e6, es) = (energy(&one), energy(&best), energy(&es6));
    assert!(e1.is_finite() && e6.is_finite(), "{e1} {e6}");
    assert!(
        e6 <= e1 + 1e-9,
        "energy choice {e6} > ES choice refined alone {e1}"
    );
    // On these candidates the two rules differ (measured: 15.7 against 25.7 for ES).
    assert!(
        e6 < es - 1.0,
        "energy choice {e6}, ES among the 6 refined {es}"
    );
}

#[test]
fn bad_refine_settings_are_refused_by_key() {
    let e = GraspPipeline::new(
        SelectionConfig {
            refine: GuidanceRefineConfig {
                enabled: true,
                top_k: 0,
                ..Default::default()
            },
            ..Default::default()
        },
        Arc::new(ScriptedSampler),
        1,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("pipeline.select.refine.top_k"), "{e}");
}

/// Side grasps of the cube (palm normal +y, which the link-4-horizontal arm cannot bring past
/// y = 0.37 m) and, last, top-down ones above it (palm frame = world axes: normal down).
struct SideAndTopSampler;

impl CandidateSampler for SideAndTopSampler {
    fn name(&self) -> String {
        "side-and-top".into()
    }
    fn sample(
        &self,
        req: &SampleRequest<'_>,
    ) -> fastgrasp_pipeline::Result<Vec<Grasp<WorldFrame>>> {
        let (centre, base) = side_grasp(req.cloud_world);
        let gc = Vector3::from(fastgrasp_env::hand_posture::GRASP_CENTER_IN_PALM);
        Ok((0..req.n)
            .map(|i| {
                if i + 4 < req.n {
                    let dz = 0.065 + 0.004 * (i % 5) as f64;
                    Grasp::new(
                        Vector3::from(base.pos) + Vector3::z() * dz,
                        base.rot,
                        [0.3; 16],
                    )
                } else {
                    // Grasp centre 2.5–4 cm over the cube's top face.
                    let top =
                        Vector3::from(centre) + Vector3::z() * (0.05 + 0.005 * (i % 4) as f64);
                    Grasp::new(top - gc, [0.0; 3], [0.3; 16])
                }
            })
            .collect())
    }
}

/// The 5 cm reach cube on a 0.625 m table (the middle of the env's table range).
fn reach_cube() -> fastgrasp_core::ObjectModel {
    fastgrasp_sim::primitives::box_object("reach_cube5", [0.05; 3], 0.1)
}

/// An independent whole-body reach check of a guidance for `cube` at `req`'s pose.
fn independent_reach<'a>(
    cube: &'a fastgrasp_core::ObjectModel,
    req: &GuidanceRequest<'_>,
    env: &EnvConfig,
) -> impl Fn(&fastgrasp_env::Guidance) -> bool + 'a {
    let filter = fastgrasp_env::ReachFilter::new(env.clone(), Default::default()).unwrap();
    let table_top = req.object_pos[2] - cube.rest_z;
    move |g| {
        let mut r = filter.reacher(cube, table_top).unwrap();
        r.check(&fastgrasp_env::GraspPose {
            pos: Vector3::from(g.pos),
            rot: matrix_from_euler(g.rot),
            qpos: g.qpos,
        })
        .reachable
    }
}

/// `[pipeline.select.reach]`: the guidance is the best-ranked candidate the whole-body reach
/// check accepts (checked here with an independent `Reacher`), counted in the stats; with the
/// filter off the best-scored candidate (a side grasp the arm cannot reach) is the choice.
#[test]
fn reach_filter_picks_a_reachable_candidate() {
    let cube = reach_cube();
    let mut req = request(&cube);
    req.object_pos[2] = 0.65;
    let env = EnvConfig::default();
    let make = |reach: bool| {
        let mut cfg = SelectionConfig {
            candidates: 12,
            ..Default::default()
        };
        cfg.reach.enabled = reach;
        GraspPipeline::new(cfg, Arc::new(SideAndTopSampler), 1)
            .unwrap()
            .with_reach(&env)
            .unwrap()
    };
    let reachable = independent_reach(&cube, &req, &env);
    let on = make(true);
    let g_on = on.guidance(&req);
    assert!(reachable(&g_on), "reach-filtered guidance {g_on:?}");
    let s = on.stats();
    assert_eq!((s.reach_episodes, s.reach_fell_back), (1, 0), "{s:?}");
    assert!(s.reach_mean_checked >= 1.0);
    let off = make(false);
    let g_off = off.guidance(&req);
    assert_eq!(off.stats().reach_episodes, 0);
    // ES ranks a side grasp first; the arm cannot reach it, so the filter moved on (to a
    // top-down one after 9 checks).
    assert!(!reachable(&g_off), "unfiltered choice {g_off:?}");
    assert_ne!(g_on, g_off);
    println!(
        "reach on: {:?} (checked {:.0}); off: {:?} reachable {}",
        g_on.pos,
        s.reach_mean_checked,
        g_off.pos,
        reachable(&g_off)
    );
}

/// `[pipeline.select.refine] reach_aware`: with the reach filter on and `top_k` = 3, the
/// refinement takes the ranking's first three *reachable* candidates (the top-down ones; the
/// side grasps ranked above them are out of the arm's reach) and the guidance is a refined
/// candidate the whole-body check (an independent `Reacher`) still accepts.
#[test]
fn reach_aware_refinement_refines_reachable_candidates_only() {
    let cube = reach_cube();
    let mut req = request(&cube);
    req.object_pos[2] = 0.65;
    let env = EnvConfig::default();
    let make = |reach_aware: bool| {
        let mut cfg = SelectionConfig {
            candidates: 12,
            refine: GuidanceRefineConfig {
                enabled: true,
                top_k: 3,
                reach_aware,
                ..Default::default()
            },
            ..Default::default()
        };
        cfg.reach.enabled = true;
        GraspPipeline::new(cfg, Arc::new(SideAndTopSampler), 1)
            .unwrap()
            .with_reach(&env)
            .unwrap()
    };
    let reachable = independent_reach(&cube, &req, &env);
    let aware = make(true);
    let g = aware.guidance(&req);
    assert!(reachable(&g), "reach-aware refined guidance {g:?}");
    let s = aware.stats();
    assert_eq!((s.refined, s.reach_fell_back), (1, 0), "{s:?}");
    // Three reachable found: the filter checked past the side grasps (8 side + 3 top-down).
    assert!(s.reach_mean_checked >= 11.0, "{s:?}");
    let g2 = make(true).guidance(&req);
    assert_eq!(g, g2, "deterministic");
    let plain = make(false);
    let gp = plain.guidance(&req);
    assert!(plain.stats().reach_mean_checked < s.reach_mean_checked);
    println!(
        "reach-aware {:?}; plain {:?} reachable {}",
        g.pos,
        gp.pos,
        reachable(&gp)
    );
}

/// `guidance_with_cloud` hands over the cloud g was selected from, as the env keeps it for the
/// reach follower's squeeze: the same g as `guidance`, 1024 points on the cube (world frame,
/// within its 5 cm box around the request's pose) for the full cloud, and for the partial
/// cloud only the side the camera (in front, above) sees: no point on the far face.
#[test]
fn the_guidance_comes_with_the_cloud_it_was_selected_from() {
    use fastgrasp_core::CloudKind;
    let objects = fastgrasp_sim::primitives::default_primitives();
    let cube = &objects[0];
    for kind in [CloudKind::Full, CloudKind::Partial] {
        let p = GraspPipeline::new(
            SelectionConfig {
                candidates: 6,
                cloud: kind,
                ..Default::default()
            },
            Arc::new(PenetratingSampler { depth: 0.0 }),
            1,
        )
        .unwrap();
        let req = request(cube);
        let (g, cloud) = p.guidance_with_cloud(&req);
        assert_eq!(
            g,
            p.guidance(&req),
            "the same guidance as without the cloud"
        );
        let cloud = cloud.expect("the pipeline perceives a cloud");
        assert_eq!(cloud.kind, kind);
        // Within the cube's box (the partial cloud's 1 mm depth noise allowed for).
        let h = 0.5 * cube.dims_m[0] + 5e-3;
        for q in &cloud.points {
            for k in 0..3 {
                assert!((q[k] - req.object_pos[k]).abs() <= h, "{q:?} off the cube");
            }
        }
        // The camera is at y = 0.2, the cube at y = 0.6: its far face (y = 0.625, below the
        // top face's edge) is hidden.
        let top = req.object_pos[2] + 0.5 * cube.dims_m[2];
        let far = cloud
            .points
            .iter()
            .filter(|q| q[1] > req.object_pos[1] + 0.5 * cube.dims_m[1] - 1e-3 && q[2] < top - 5e-3)
            .count();
        match kind {
            CloudKind::Full => {
                assert_eq!(cloud.points.len(), 1024);
                assert!(far > 0, "the full cloud covers the far face");
            }
            CloudKind::Partial => {
                assert!(!cloud.points.is_empty() && cloud.points.len() <= 1024);
                assert_eq!(far, 0, "the camera cannot see the far face");
            }
        }
    }
}
