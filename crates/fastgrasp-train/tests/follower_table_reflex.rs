//! The reach follower's table reflex (`ReachFollowerParams::table_reflex_m`, docs/decisions.md
//! "follower table reflex") on the pipeline guidance of `configs/train/ours-follower.toml`,
//! default env (any hand–table contact ends the episode): five trials of the 96 test objects
//! × 5 (seed 0) whose closing ended hand–table without the reflex and that hold the object
//! 2 s with it (`follower_pipeline_ends` example), and the hand's lowest colliding point that
//! the reflex reads.

use std::path::Path;
use std::sync::Arc;

use fastgrasp_env::{EnvConfig, ModelBank};
use fastgrasp_eval::CloudKind;
use fastgrasp_eval::controller::StateView;
use fastgrasp_eval::reach_follower::{ReachFollowerFactory, ReachFollowerParams};
use fastgrasp_eval::trial::TrialRunner;

fn repo(p: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(p)
}

#[test]
fn the_table_reflex_turns_closing_collisions_into_holds() {
    let mut preset =
        fastgrasp_train::TrainPreset::load(&repo("configs/train/ours-follower.toml")).unwrap();
    // The preset names its generator relative to the repository root.
    preset.pipeline.cvae = repo("").join(&preset.pipeline.cvae);
    let cfg = EnvConfig::from_toml_file(&repo("configs/env.toml")).unwrap();
    assert!(
        cfg.episode.hand_table_terminates && !cfg.episode.finger_table_allowed,
        "the default rule: any hand–table contact ends the episode"
    );
    let objects = fastgrasp_eval::objects::load_objects("test", 0).unwrap();
    let bank =
        Arc::new(ModelBank::for_robot(objects.clone(), Default::default(), &cfg.robot).unwrap());
    let (guidance, _) = fastgrasp_train::train::guidance_provider(&preset, 1).unwrap();
    // sphere_000 (6.2 cm), sphere_010, capsule_016 (5.0 cm), ellipsoid_017, ellipsoid_024.
    let trials = [91u64, 111, 148, 198, 210];
    let run = |table_reflex_m: f64| {
        let factory = ReachFollowerFactory {
            params: ReachFollowerParams {
                table_reflex_m,
                ..Default::default()
            },
        };
        let runner = TrialRunner {
            env_config: Arc::new(cfg.clone()),
            bank: bank.clone(),
            guidance: guidance.clone(),
            factory: &factory,
            point_cloud: CloudKind::Full,
            seed: 0,
            trials_per_object: 5,
        };
        let label = format!("reflex {:.0} mm", 1000.0 * table_reflex_m);
        let recs = runner.run_listed(&trials, &label).unwrap();
        let held = recs.iter().filter(|r| r.success).count();
        let hand_table = recs
            .iter()
            .filter(|r| r.detail.contains("hand-table"))
            .count();
        (held, hand_table)
    };
    assert_eq!(ReachFollowerParams::default().table_reflex_m, 0.005);
    let (held_off, hand_table_off) = run(0.0);
    assert!(
        hand_table_off >= 4 && held_off <= 1,
        "off: {hand_table_off} of 5 hand–table ends, {held_off} held"
    );
    let (held, hand_table) = run(0.005);
    assert!(
        held >= 4 && hand_table <= 1,
        "5 mm: {held} of 5 held 2 s, {hand_table} hand–table ends"
    );
}

/// At reset the hand is at the arm's home, well above the table (≥ 5 cm), and the lowest
/// point the reflex reads belongs to a colliding geom (the wrist camera's visual box, which
/// collides with nothing, is skipped).
#[test]
fn the_lowest_hand_point_is_a_colliding_geom_above_the_table_at_home() {
    let cfg = EnvConfig::default();
    let objects: Vec<_> = fastgrasp_eval::objects::load_objects("test", 0)
        .unwrap()
        .into_iter()
        .take(1)
        .collect();
    let bank = Arc::new(ModelBank::for_robot(objects, Default::default(), &cfg.robot).unwrap());
    let mut env = fastgrasp_env::FastGraspEnv::new(
        Arc::new(cfg),
        bank,
        Arc::new(fastgrasp_env::guidance::HeuristicGuidance),
        0,
        0,
        fastgrasp_env::ObjectSchedule::Fixed(0),
    );
    let mut obs = vec![0f32; fastgrasp_env::OBS_DIM];
    env.reset(&mut obs).unwrap();
    let s = StateView::new(&env);
    let (g, clear) = s.lowest_hand_point();
    let m = s.data().model();
    assert!(
        (m.geom_contype()[g] | m.geom_conaffinity()[g]) != 0,
        "geom {g} collides with nothing"
    );
    assert_eq!(s.layout().geom_part[g], fastgrasp_sim::Part::Hand);
    assert!(
        clear > 0.05,
        "lowest hand point {:.1} mm over the table at home",
        1000.0 * clear
    );
}
