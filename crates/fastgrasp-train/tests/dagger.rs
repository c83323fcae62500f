//! DAgger rounds of the warm start (docs/decisions.md "DAgger warm start"): with β = 1 the
//! demonstrator executes every step and a round reproduces its demonstrations exactly; with
//! β = 0 the cloned policy drives, and the stored targets are still the demonstrator's
//! actions, in the states the policy reached.

use std::sync::Arc;

use fastgrasp_env::ModelBank;
use fastgrasp_rl::Demonstrations;
use fastgrasp_train::TrainPreset;
use fastgrasp_train::train::{guidance_provider, training_objects};
use fastgrasp_train::warm_start::{collect_demonstrations, dagger_round};

/// The CI smoke preset.
fn smoke() -> TrainPreset {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/train/smoke.toml");
    TrainPreset::load(&path).unwrap()
}

/// The preset's training objects (for its robot) and its guidance.
fn bank_and_guidance(
    preset: &TrainPreset,
) -> (Arc<ModelBank>, Arc<dyn fastgrasp_env::GuidanceProvider>) {
    let bank = Arc::new(
        ModelBank::for_robot(
            training_objects(&preset.objects).unwrap(),
            Default::default(),
            &preset.env.robot,
        )
        .unwrap(),
    );
    (bank, guidance_provider(preset, 1).unwrap().0)
}

/// The untrained policy of a fresh run of `preset` (its checkpoint folder lives in `dir`).
fn fresh_policy(
    preset: &TrainPreset,
    bank: &Arc<ModelBank>,
    provider: &Arc<dyn fastgrasp_env::GuidanceProvider>,
    dir: &std::path::Path,
) -> fastgrasp_rl::Policy {
    let env = fastgrasp_env::vec_env::VecFastGrasp::new(
        preset.env.clone(),
        bank.clone(),
        provider.clone(),
        preset.ppo.runner.num_envs,
        1,
        preset.ppo.runner.seed,
    )
    .unwrap();
    fastgrasp_rl::Runner::new(Box::new(env), preset.ppo.clone(), dir)
        .unwrap()
        .policy()
}

#[test]
fn a_round_labels_the_policys_states_with_the_demonstrators_actions() {
    let mut preset = smoke();
    preset.warm_start.episodes = 3;
    preset.warm_start.dagger.episodes = 3;
    let (bank, provider) = bank_and_guidance(&preset);
    let gamma = preset.ppo.algorithm.gamma;
    let ws = &preset.warm_start;
    let (demos, _) = collect_demonstrations(
        &preset.env,
        bank.clone(),
        provider.clone(),
        ws,
        gamma,
        2,
        &|| {},
    )
    .unwrap();

    // The untrained policy of a fresh smoke run drives.
    let dir = tempfile::tempdir().unwrap();
    let policy = fresh_policy(&preset, &bank, &provider, dir.path());

    // β = 1 on round 0's episodes: the demonstrator executes every step → its demonstrations.
    let mut cfg = ws.clone();
    cfg.dagger.beta = 1.0;
    let mut same = Demonstrations::new(demos.obs_dim, demos.act_dim);
    let st = dagger_round(
        &preset.env,
        bank.clone(),
        provider.clone(),
        &cfg,
        &policy,
        0,
        gamma,
        &mut same,
        2,
        &|| {},
    )
    .unwrap();
    assert_eq!(st.episodes, 3);
    assert_eq!(same.obs, demos.obs, "β = 1 replays the demonstrations");
    assert_eq!(same.actions, demos.actions);

    // β = 0: the policy drives. The first state of each episode is the reset state, so the
    // first label equals the demonstration's first action; later states differ.
    cfg.dagger.beta = 0.0;
    let mut driven = Demonstrations::new(demos.obs_dim, demos.act_dim);
    dagger_round(
        &preset.env,
        bank,
        provider,
        &cfg,
        &policy,
        0,
        gamma,
        &mut driven,
        2,
        &|| {},
    )
    .unwrap();
    let a = demos.act_dim;
    assert_eq!(
        driven.actions[..a],
        demos.actions[..a],
        "first label is the demonstrator's"
    );
    assert_ne!(
        driven.obs, demos.obs,
        "the policy, not the demonstrator, drove"
    );
    let first = policy.act(&driven.obs[..demos.obs_dim]).unwrap();
    assert_ne!(
        first.as_slice(),
        &driven.actions[..a],
        "the stored target is not the policy's own action"
    );
    assert!(
        driven
            .actions
            .iter()
            .all(|v| v.is_finite() && v.abs() <= 1.0)
    );
}

/// The reach follower demonstrates too (`warm_start.controller = "reach-follower"`): every
/// episode is counted once by end reason, with its return, and its labels are valid actions.
#[test]
fn the_reach_follower_demonstrates_and_returns_are_counted_per_reason() {
    let mut preset = smoke();
    preset.warm_start.episodes = 3;
    preset.warm_start.keep = fastgrasp_train::warm_start::DemoFilter::All;
    preset.warm_start.controller = "reach-follower".into();
    let (bank, provider) = bank_and_guidance(&preset);
    let (demos, stats) = collect_demonstrations(
        &preset.env,
        bank,
        provider,
        &preset.warm_start,
        preset.ppo.algorithm.gamma,
        2,
        &|| {},
    )
    .unwrap();
    assert_eq!(stats.episodes, 3);
    let counted: usize = stats.returns_by_reason.values().map(|r| r.episodes).sum();
    assert_eq!(counted, 3, "{:?}", stats.returns_by_reason);
    for (reason, r) in &stats.returns_by_reason {
        assert_eq!(r.episodes, stats.end_reasons[reason]);
        let terms: f64 = r.mean_terms.values().sum();
        assert!(
            (terms - r.mean_return).abs() < 1e-3 * (1.0 + r.mean_return.abs()),
            "{reason}: the terms add up to the return ({terms} vs {})",
            r.mean_return
        );
        assert!(r.mean_steps >= 1.0);
    }
    assert!(!demos.is_empty());
    assert!(
        demos
            .actions
            .iter()
            .all(|v| v.is_finite() && v.abs() <= 1.0)
    );
}

/// `imitation_block_mse` measures a clone against labels per block: 0 on the policy's own
/// actions; labels 0.1 action units off on the arm only give arm 0.01, base and hand 0.
#[test]
fn imitation_error_is_measured_per_action_block() {
    let preset = smoke();
    let (bank, provider) = bank_and_guidance(&preset);
    let dir = tempfile::tempdir().unwrap();
    let policy = fresh_policy(&preset, &bank, &provider, dir.path());
    let d = fastgrasp_env::OBS_DIM;
    let a = fastgrasp_env::ACT_DIM;
    let obs: Vec<f32> = (0..4 * d).map(|i| ((i % 7) as f32 - 3.0) * 0.1).collect();
    let mut own = Demonstrations::new(d, a);
    for k in 0..4 {
        let act = policy.act(&obs[k * d..(k + 1) * d]).unwrap();
        own.push_episode(&obs[k * d..(k + 1) * d], &act, &[0.0], 0.99);
    }
    let m = fastgrasp_train::warm_start::imitation_block_mse(&policy, &own, 0).unwrap();
    assert!(m.iter().all(|v| *v < 1e-12), "{m:?}");
    let mut off = own.clone();
    for k in 0..4 {
        for j in 2..7 {
            off.actions[k * a + j] += 0.1;
        }
    }
    let m = fastgrasp_train::warm_start::imitation_block_mse(&policy, &off, 0).unwrap();
    assert!(m[0] < 1e-12 && m[2] < 1e-12, "{m:?}");
    assert!((m[1] - 0.01).abs() < 1e-6, "arm 0.1² = 0.01: {m:?}");
    assert!(
        fastgrasp_train::warm_start::imitation_block_mse(&policy, &Demonstrations::new(d, a), 0)
            .is_err()
    );
}
