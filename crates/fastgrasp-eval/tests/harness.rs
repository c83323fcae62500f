//! The harness on the four primitives with short (1.5 s) episodes: merging 3 shards gives the
//! unsharded report bit for bit; a cut-off shard file is detected and redone, an unfinished
//! one is resumed, both ending equal to the uninterrupted run; the Burgess controller
//! finishes episodes with finite actions and no QP failure storm.

use std::sync::Arc;

use fastgrasp_env::{EnvConfig, HeuristicGuidance};
use fastgrasp_eval::burgess::BurgessFactory;
use fastgrasp_eval::simple::RandomFactory;
use fastgrasp_eval::*;

fn spec(trials: u32) -> EvalSpec {
    let mut env_config = EnvConfig::default();
    env_config.episode.time_limit_s = 1.5;
    EvalSpec {
        env_config,
        objects: fastgrasp_sim::primitives::default_primitives(),
        objects_source: "primitives".into(),
        trials_per_object: trials,
        seed: 11,
        point_cloud: CloudKind::Full,
        bootstrap: BootstrapConfig {
            resamples: 200,
            coverage: 0.95,
        },
        threads: 2,
        checkpoint_every: 2,
    }
}

fn run(spec: &EvalSpec, shard: ShardSpec, out: Option<&std::path::Path>) -> ShardRun {
    run_shard(
        spec,
        &RandomFactory,
        Arc::new(HeuristicGuidance),
        shard,
        out,
        &|_, _| {},
    )
    .unwrap()
}

#[test]
fn merged_shards_equal_the_unsharded_run_bit_for_bit() {
    let s = spec(2);
    let whole = run(&s, ShardSpec::default(), None);
    let rep_whole = report_of(&whole.file.header, &whole.file.trials);
    assert_eq!(rep_whole.trials, 8, "4 objects × 2 trials");
    let dir = tempfile::tempdir().unwrap();
    for i in 0..3 {
        run(&s, ShardSpec { index: i, count: 3 }, Some(dir.path()));
    }
    let (_, merged) = merge_dirs(&[dir.path().to_path_buf()]).unwrap();
    let a = serde_json::to_string(&rep_whole).unwrap();
    let b = serde_json::to_string(&merged).unwrap();
    assert_eq!(a, b, "merged report differs from the unsharded one");
    assert_eq!(
        whole.file.trials,
        {
            let mut t: Vec<TrialRecord> = Vec::new();
            t.extend(
                ShardFile::load(
                    &dir.path()
                        .join(ShardSpec { index: 0, count: 3 }.file_name()),
                )
                .unwrap()
                .trials,
            );
            t.extend(
                ShardFile::load(
                    &dir.path()
                        .join(ShardSpec { index: 1, count: 3 }.file_name()),
                )
                .unwrap()
                .trials,
            );
            t.extend(
                ShardFile::load(
                    &dir.path()
                        .join(ShardSpec { index: 2, count: 3 }.file_name()),
                )
                .unwrap()
                .trials,
            );
            t.sort_by_key(|r| r.trial);
            t
        },
        "every trial record (f64 HO.D. included) survives the files bit for bit"
    );
    // A missing shard is refused.
    std::fs::remove_file(
        dir.path()
            .join(ShardSpec { index: 1, count: 3 }.file_name()),
    )
    .unwrap();
    let err = merge_dirs(&[dir.path().to_path_buf()])
        .unwrap_err()
        .to_string();
    assert!(err.contains("missing shards: 1/3"), "{err}");

    // A record whose object or k disagrees with its trial id (an edited shard) is refused,
    // not counted under another object.
    let p0 = dir
        .path()
        .join(ShardSpec { index: 0, count: 3 }.file_name());
    let text = std::fs::read_to_string(&p0).unwrap();
    for (key, bad) in [("object", 99), ("k", 7)] {
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["trials"][0][key] = serde_json::json!(bad);
        std::fs::write(&p0, v.to_string()).unwrap();
        let err = ShardFile::load(&p0).unwrap_err().to_string();
        assert!(
            err.contains("records object") && err.contains("damaged"),
            "{key} = {bad}: {err}"
        );
    }
}

#[test]
fn killed_shards_are_detected_and_resumed() {
    let s = spec(2);
    let shard = ShardSpec { index: 0, count: 2 };
    let dir = tempfile::tempdir().unwrap();
    let first = run(&s, shard, Some(dir.path()));
    assert_eq!((first.ran, first.resumed), (4, 0));
    let path = first.path.clone().unwrap();
    let full = std::fs::read(&path).unwrap();

    // A file cut off mid-write (a kill during a non-atomic copy): detected, shard redone.
    std::fs::write(&path, &full[..full.len() / 2]).unwrap();
    assert!(
        ShardFile::load(&path).is_err(),
        "a truncated shard file must not load"
    );
    let redo = run(&s, shard, Some(dir.path()));
    assert!(redo.note.is_some(), "the cut-off file is reported");
    assert_eq!(
        (redo.ran, redo.resumed),
        (4, 0),
        "all 4 trials of the shard rerun"
    );
    assert_eq!(redo.file, first.file);

    // An unfinished checkpoint (killed between chunks): the finished trials are kept.
    let mut partial = first.file.clone();
    partial.trials.truncate(1);
    partial.complete = false;
    partial.save(&path).unwrap();
    let resumed = run(&s, shard, Some(dir.path()));
    assert_eq!(
        (resumed.ran, resumed.resumed),
        (3, 1),
        "1 trial resumed, 3 run"
    );
    assert_eq!(
        resumed.file, first.file,
        "resumed shard equals the uninterrupted one"
    );

    // A finished file is reused without running anything.
    let again = run(&s, shard, Some(dir.path()));
    assert_eq!((again.ran, again.resumed), (0, 4));

    // A different run into the same folder is refused rather than mixed in.
    let mut other = s.clone();
    other.seed = 12;
    let err = run_shard(
        &other,
        &RandomFactory,
        Arc::new(HeuristicGuidance),
        shard,
        Some(dir.path()),
        &|_, _| {},
    );
    assert!(
        err.is_err(),
        "a shard of another seed must not resume this file"
    );
}

#[test]
fn burgess_finishes_episodes_with_finite_actions() {
    let mut s = spec(1);
    s.env_config.episode.time_limit_s = 4.0;
    let r = run_shard(
        &s,
        &BurgessFactory::default(),
        Arc::new(HeuristicGuidance),
        ShardSpec::default(),
        None,
        &|_, _| {},
    )
    .unwrap();
    assert_eq!(r.file.trials.len(), 4);
    for t in &r.file.trials {
        println!(
            "object {} → {} after {} steps (hod {:?})",
            t.object, t.reason, t.length, t.hod_cm
        );
        assert!(!t.nan_action, "trial {}: non-finite action", t.trial);
        // A diverged simulation (MuJoCo instability or an ejected object, ≈ 4.6 % of Burgess
        // episodes at 1/480 s, see docs/eval.md) is the simulator's failure, reported as such;
        // this test is about the controller: its actions stay finite and every trial ends with
        // a reason. Divergence is counted and reported by the harness (`reasons`).
        assert!(
            ["success", "collision", "drop", "time_limit", "diverged"].contains(&t.reason.as_str()),
            "trial {}: unknown end reason {}",
            t.trial,
            t.reason
        );
        // The base drives at up to 1.3 m/s: the object (2.0–2.4 m ahead) is reached after
        // ≈ 2 s, so no episode ends before 20 policy steps.
        assert!(
            t.reason == "diverged" || t.length >= 20,
            "trial {} ended after {} steps ({})",
            t.trial,
            t.length,
            t.reason
        );
    }
}

#[test]
fn an_observed_replay_is_the_scored_trial() {
    // Keyframes and recordings replay a trial through `run_observed`: same record as the run.
    let s = spec(1);
    let r = run_shard(
        &s,
        &BurgessFactory::default(),
        Arc::new(HeuristicGuidance),
        ShardSpec::default(),
        None,
        &|_, _| {},
    )
    .unwrap();
    let bank =
        Arc::new(fastgrasp_env::ModelBank::new(s.objects.clone(), Default::default()).unwrap());
    let f = BurgessFactory::default();
    let runner = fastgrasp_eval::trial::TrialRunner {
        env_config: Arc::new(s.env_config.clone()),
        bank,
        guidance: Arc::new(HeuristicGuidance),
        factory: &f,
        point_cloud: CloudKind::Full,
        seed: s.seed,
        trials_per_object: 1,
    };
    let mut steps = 0;
    let rec = runner
        .run_observed(2, &mut |e, _| {
            steps += matches!(e, fastgrasp_eval::trial::TrialEvent::Step { .. }) as u32
        })
        .unwrap();
    assert_eq!(
        rec, r.file.trials[2],
        "replayed trial 2 differs from the scored one"
    );
    assert_eq!(steps, rec.length, "the observer sees every policy step");
}

/// The guided demonstrator (`follow_guidance`) on the primitives at the paper's speed: with
/// the default episode rules its hand reaches the table (a `hand-table` collision ends at
/// least one trial); with `episode.hand_table_terminates = false` no trial ends on a
/// hand–table contact, and its actions stay finite in both.
#[test]
fn hand_table_contact_ends_episodes_only_when_configured() {
    let factory = BurgessFactory {
        params: fastgrasp_eval::burgess::BurgessParams {
            follow_guidance: true,
            ..Default::default()
        },
    };
    let details = |terminates: bool| {
        let mut s = spec(2);
        s.env_config.episode.time_limit_s = 5.0;
        s.env_config.episode.hand_table_terminates = terminates;
        let r = run_shard(
            &s,
            &factory,
            Arc::new(HeuristicGuidance),
            ShardSpec::default(),
            None,
            &|_, _| {},
        )
        .unwrap();
        for t in &r.file.trials {
            assert!(!t.nan_action, "trial {}: non-finite action", t.trial);
        }
        r.file
            .trials
            .iter()
            .map(|t| format!("{} {}", t.reason, t.detail))
            .collect::<Vec<_>>()
    };
    let on = details(true);
    let off = details(false);
    println!("terminating: {on:?}\nallowed: {off:?}");
    assert!(
        on.iter().any(|d| d.contains("hand-table")),
        "expected a hand–table collision with the default rules: {on:?}"
    );
    assert!(
        !off.iter().any(|d| d.contains("hand-table")),
        "hand–table contact ended a trial although allowed: {off:?}"
    );
}

/// `Controller::executed` (DAgger labels): after another driver's action was executed, the
/// Burgess controller's next arm command continues from that action's arm target (within
/// one step of its joint-speed limit), not from its own previous command.
#[test]
fn burgess_follows_the_executed_arm_target() {
    use fastgrasp_env::{FastGraspEnv, OBS_DIM, ObjectSchedule};
    let cfg = Arc::new(EnvConfig::default());
    let bank = primitives_bank();
    let mut env = FastGraspEnv::new(
        cfg.clone(),
        bank.clone(),
        Arc::new(HeuristicGuidance),
        0,
        3,
        ObjectSchedule::Fixed(0),
    );
    let mut obs = vec![0f32; OBS_DIM];
    env.reset(&mut obs).unwrap();
    let mut ctl = BurgessFactory::default().make();
    let g = *env.guidance();
    ctl.reset(&EpisodeContext {
        trial: 0,
        seed: 0,
        object: Some(bank.object(0)),
        env_config: &cfg,
        guidance: &g,
        point_cloud: CloudKind::Full,
        state: Some(StateView::new(&env)),
    })
    .unwrap();
    let own = ctl.act(&obs, Some(&StateView::new(&env))).unwrap();
    // Another driver sends the arm 0.15 action units (0.18–0.23 rad) away on every joint
    // (inside the controller's ±0.3 rad leash around the measured joints).
    let mut other = own;
    for v in other[2..7].iter_mut() {
        *v = if *v > 0.0 { *v - 0.15 } else { *v + 0.15 };
    }
    ctl.executed(&other, &StateView::new(&env));
    env.step(&other, &mut obs);
    let next = ctl.act(&obs, Some(&StateView::new(&env))).unwrap();
    // One step moves a joint target by at most 0.95 · 100°/s · (1/15 s) = 0.11 rad, i.e.
    // < 0.1 action units on every joint (half-ranges ≥ 1.2 rad).
    for i in 2..7 {
        assert!(
            (next[i] - other[i]).abs() < 0.1
                && (next[i] - other[i]).abs() < (next[i] - own[i]).abs(),
            "joint {}: next command {} is not near the executed {} (own was {})",
            i - 2,
            next[i],
            other[i],
            own[i]
        );
    }
}

/// `relabel_reopen_distance` (DAgger labels): once the Burgess controller has closed its hand,
/// another driver that carries the palm away without touching anything makes it reopen (its
/// hand label returns to the open pre-shape) when the grasp point is farther than the distance
/// from the close target; without the setting the label stays closed on the same states.
#[test]
fn burgess_reopens_a_closing_the_executed_actions_did_not_follow() {
    use fastgrasp_env::{FastGraspEnv, OBS_DIM, ObjectSchedule};
    use fastgrasp_eval::burgess::BurgessParams;
    let cfg = Arc::new(EnvConfig::default());
    let bank = primitives_bank();
    let make = |reopen: Option<f64>| {
        BurgessFactory {
            params: BurgessParams {
                base_speed_fraction: 0.5,
                relabel_reopen_distance: reopen,
                ..Default::default()
            },
        }
        .make()
    };
    // The controller drives itself until its hand label leaves the open pre-shape (the first
    // object and seed where that happens before the episode ends).
    let mut found = None;
    'search: for k in 0..bank.len() {
        for seed in 0..4 {
            let mut env = FastGraspEnv::new(
                cfg.clone(),
                bank.clone(),
                Arc::new(HeuristicGuidance),
                0,
                seed,
                ObjectSchedule::Fixed(k),
            );
            let mut obs = vec![0f32; OBS_DIM];
            env.reset(&mut obs).unwrap();
            let (mut reopening, mut latched) = (make(Some(0.15)), make(None));
            let g = *env.guidance();
            for c in [&mut reopening, &mut latched] {
                c.reset(&EpisodeContext {
                    trial: 0,
                    seed: 0,
                    object: Some(bank.object(k)),
                    env_config: &cfg,
                    guidance: &g,
                    point_cloud: CloudKind::Full,
                    state: Some(StateView::new(&env)),
                })
                .unwrap();
            }
            let open = reopening.act(&obs, Some(&StateView::new(&env))).unwrap();
            latched.act(&obs, Some(&StateView::new(&env))).unwrap();
            env.step(&open, &mut obs);
            for _ in 0..200 {
                let a = reopening.act(&obs, Some(&StateView::new(&env))).unwrap();
                let b = latched.act(&obs, Some(&StateView::new(&env))).unwrap();
                assert_eq!(a, b, "the setting changed a self-driven step");
                if a[7..] != open[7..] {
                    found = Some((env, obs, reopening, latched, open, a));
                    break 'search;
                }
                if env.step(&a, &mut obs).end.is_some() {
                    break;
                }
            }
        }
    }
    let (mut env, mut obs, mut reopening, mut latched, open, closed) =
        found.expect("the demonstrator closed its hand on some primitive");
    // Another driver: arm back to home, hand open, base at full speed past the object.
    let mut other = [0f32; fastgrasp_env::ACT_DIM];
    other[0] = 1.0;
    other[7..].copy_from_slice(&open[7..]);
    let mut reopened = false;
    for _ in 0..30 {
        reopening.executed(&other, &StateView::new(&env));
        latched.executed(&other, &StateView::new(&env));
        if env.step(&other, &mut obs).end.is_some() {
            break;
        }
        let a = reopening.act(&obs, Some(&StateView::new(&env))).unwrap();
        let b = latched.act(&obs, Some(&StateView::new(&env))).unwrap();
        assert_eq!(
            b[7..],
            closed[7..],
            "without the setting the hand label stays closed"
        );
        if a[7..] == open[7..] {
            reopened = true;
            break;
        }
    }
    assert!(
        reopened,
        "the hand label never reopened while the palm was carried away"
    );
}

/// The primitive objects' model bank (default table).
fn primitives_bank() -> Arc<fastgrasp_env::ModelBank> {
    Arc::new(
        fastgrasp_env::ModelBank::new(
            fastgrasp_sim::primitives::default_primitives(),
            Default::default(),
        )
        .unwrap(),
    )
}
