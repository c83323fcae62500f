//! The training pipeline end to end on the CI smoke preset (primitives, heuristic guidance,
//! 4 envs): a fresh run clones the Burgess demonstrations first (warm_start.json, an
//! iteration-0 checkpoint, a falling action MSE), then runs PPO; a second start over the run
//! is refused; `--resume` continues without a new warm start. Every shipped preset in
//! configs/train loads, and each ablation differs from the main preset only where its file says.

use std::path::{Path, PathBuf};

use fastgrasp_train::TrainPreset;
use fastgrasp_train::train::{TrainOptions, train};

fn configs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs")
}

/// With the reach plan observation (`observation.reach_plan`) the whole chain — warm start,
/// DAgger, PPO — runs on 71-entry observations and the checkpoint reads 71.
#[test]
fn smoke_run_with_the_reach_plan_observation_trains_a_71_entry_policy() {
    let mut preset = TrainPreset::load(&configs().join("train/smoke.toml")).unwrap();
    preset.env.observation.reach_plan = true;
    preset.warm_start.controller = "reach-follower".into();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let opts = TrainOptions {
        out: out.clone(),
        iterations: Some(1),
        resume: false,
        progress: false,
    };
    let o = train(&preset, &opts).unwrap();
    assert_eq!(o.summary.iterations, 1);
    assert!(o.warm_start.expect("warm start").demonstrations.transitions > 0);
    let p = fastgrasp_rl::Policy::load(&out).unwrap();
    assert_eq!(
        p.obs_dim(),
        fastgrasp_env::OBS_DIM + fastgrasp_env::observation::PLAN_DIM
    );
    // The eval-side factory accepts it.
    fastgrasp_train::PolicyFactory::load(&out).unwrap();
}

#[test]
fn smoke_run_warm_starts_trains_and_resumes() {
    let mut preset = TrainPreset::load(&configs().join("train/smoke.toml")).unwrap();
    assert!(
        preset.warm_start.enabled,
        "the smoke preset exercises the warm start"
    );
    // PPO regularised toward the warm start's aggregate (ours-dagger-bc's switch).
    preset.ppo.algorithm.bc_coef = 0.5;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let opts = TrainOptions {
        out: out.clone(),
        iterations: None,
        resume: false,
        progress: false,
    };
    let o = train(&preset, &opts).unwrap();
    assert_eq!(o.summary.iterations, 2);
    let ws = o.warm_start.expect("a fresh run warm-starts");
    assert_eq!(ws.demonstrations.episodes, 6);
    assert!(ws.demonstrations.transitions > 0);
    assert!(
        ws.fit.action_mse_last < ws.fit.action_mse_first,
        "action MSE {} → {}",
        ws.fit.action_mse_first,
        ws.fit.action_mse_last
    );
    // The DAgger round: 4 policy-driven episodes, every visited state added to the aggregate.
    assert_eq!(ws.dagger.len(), 1);
    assert_eq!(ws.dagger[0].episodes.episodes, 4);
    assert!(
        ws.dagger[0].episodes.transitions > ws.demonstrations.transitions,
        "aggregate {} after {} demonstrated transitions",
        ws.dagger[0].episodes.transitions,
        ws.demonstrations.transitions
    );
    assert_eq!(
        ws.dagger[0].fit.transitions,
        ws.dagger[0].episodes.transitions
    );
    assert!(out.join("warm_start.json").is_file());
    // The aggregate is kept as the BC anchor, and the PPO log has the regulariser's columns.
    let anchor = fastgrasp_rl::load_anchor(&out.join(fastgrasp_rl::ANCHOR_FILE)).unwrap();
    assert_eq!(anchor.len(), ws.dagger[0].episodes.transitions);
    let header = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert!(header.lines().next().unwrap().contains("losses/bc_loss"));
    for it in ["iter_000000", "iter_000001", "iter_000002"] {
        assert!(out.join("checkpoints").join(it).is_dir(), "{it} missing");
    }
    // The cloned policy (iteration 0) is a loadable policy.
    let p = fastgrasp_rl::Policy::load(&out.join("checkpoints/iter_000000")).unwrap();
    assert_eq!(p.obs_dim(), fastgrasp_env::OBS_DIM);
    // The residual arm heads (smoke: `residual_actions = "arm"`): five pass-throughs from the
    // arm joints (obs 0..5) into the arm actions (2..7), fixed through the demonstrations'
    // normaliser and stored with the checkpoint.
    let st = fastgrasp_rl::checkpoint::load_state(&out.join("checkpoints/iter_000000")).unwrap();
    assert_eq!(st.config.policy.residual.len(), 5);
    let pairs: Vec<(usize, usize)> = st.residual.iter().map(|t| (t.obs, t.action)).collect();
    assert_eq!(pairs, (0..5).map(|i| (i, 2 + i)).collect::<Vec<_>>());
    assert!(st.residual.iter().all(|t| t.w > 0.0 && t.w.is_finite()));

    // Starting again over the run is refused and leaves it as it was.
    let e = train(&preset, &opts).unwrap_err().to_string();
    assert!(e.contains("--resume"), "{e}");
    // Resuming continues from iteration 2, without collecting demonstrations again.
    let r = train(
        &preset,
        &TrainOptions {
            iterations: Some(1),
            resume: true,
            ..opts.clone()
        },
    )
    .unwrap();
    assert!(r.warm_start.is_none());
    assert!(r.resumed_from.is_some());
    // The FastGrasp env saves no episode state: the resume says it is not exact.
    assert!(r.resumed_inexactly);
    assert!(out.join("checkpoints/iter_000003").is_dir());
    // Without its anchor a BC-regularised run cannot resume: the error names the file.
    std::fs::remove_file(out.join(fastgrasp_rl::ANCHOR_FILE)).unwrap();
    let e = train(
        &preset,
        &TrainOptions {
            iterations: Some(1),
            resume: true,
            ..opts.clone()
        },
    )
    .unwrap_err();
    assert!(format!("{e:#}").contains("bc_anchor.bin"), "{e:#}");
    assert!(!out.join("checkpoints/iter_000004").exists());
}

#[test]
fn every_shipped_preset_loads_and_ablations_change_only_what_they_say() {
    let main = TrainPreset::load(&configs().join("fastgrasp.toml")).unwrap();
    let mut n = 0;
    for e in std::fs::read_dir(configs().join("train")).unwrap() {
        let path = e.unwrap().path();
        let p = TrainPreset::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        n += 1;
        let stem = path.file_stem().unwrap().to_str().unwrap().to_string();
        // Reward ablations zero exactly their own term.
        if let Some(term) = stem.strip_prefix("wo-r-") {
            let names = fastgrasp_env::FastGraspEnv::reward_term_names();
            let w = p.env.rewards.weights.as_array();
            let w0 = main.env.rewards.weights.as_array();
            for (i, name) in names.iter().enumerate() {
                if name == term {
                    assert_eq!(w[i], 0.0, "{stem}: {name}");
                } else {
                    assert_eq!(w[i], w0[i], "{stem} changes {name}");
                }
            }
            assert_eq!(p.ppo, main.ppo, "{stem} changes PPO");
            assert_eq!(p.pipeline, main.pipeline, "{stem} changes the pipeline");
        }
    }
    assert!(n >= 18, "only {n} presets in configs/train");
    let wo_obs = TrainPreset::load(&configs().join("train/wo-tactile-obs.toml")).unwrap();
    assert!(!wo_obs.env.observation.tactile && main.env.observation.tactile);
    let partial = TrainPreset::load(&configs().join("train/ours-partial.toml")).unwrap();
    assert_ne!(partial.pipeline.select.cloud, main.pipeline.select.cloud);
    // Every Table I/II variant is one key away from the main preset (One-Stage: two, the
    // guidance gone from the pipeline and from the observation).
    let one_key = |file: &str, undo: &dyn Fn(&mut TrainPreset)| {
        let mut p = TrainPreset::load(&configs().join("train").join(file)).unwrap();
        undo(&mut p);
        (p.name, p.description) = (main.name.clone(), main.description.clone());
        assert_eq!(p, main, "{file} changes more than its key");
    };
    for term in fastgrasp_env::FastGraspEnv::reward_term_names() {
        let i = fastgrasp_env::FastGraspEnv::reward_term_names()
            .iter()
            .position(|n| n == &term)
            .unwrap();
        // (The other weights are the main preset's: checked above.)
        one_key(&format!("wo-r-{term}.toml"), &|p| {
            assert_eq!(p.env.rewards.weights.as_array()[i], 0.0);
            p.env.rewards.weights = main.env.rewards.weights.clone();
        });
    }
    one_key("wo-tactile-obs.toml", &|p| p.env.observation.tactile = true);
    one_key("ours-partial.toml", &|p| {
        p.pipeline.select.cloud = main.pipeline.select.cloud
    });
    for (file, mode) in [
        ("ts-fs.toml", "fs"),
        ("wo-gdc-gwc.toml", "random"),
        ("wo-gdc.toml", "gwc"),
        ("wo-gwc.toml", "gdc"),
    ] {
        one_key(file, &|p| {
            assert_eq!(p.pipeline.select.selection, mode);
            p.pipeline.select.selection = main.pipeline.select.selection.clone();
        });
    }
    one_key("one-stage.toml", &|p| {
        assert!(!p.env.observation.guidance);
        p.env.observation.guidance = true;
        p.pipeline.guidance = main.pipeline.guidance;
    });
    // ours-refine differs from the paper's recipe only by the guidance refinement.
    let paper = TrainPreset::load(&configs().join("train/paper-recipe.toml")).unwrap();
    assert_eq!(paper, TrainPreset::paper_recipe());
    let refine = TrainPreset::load(&configs().join("train/ours-refine.toml")).unwrap();
    assert!(refine.pipeline.select.refine.enabled && !paper.pipeline.select.refine.enabled);
    let mut back = refine.clone();
    back.pipeline.select.refine.enabled = false;
    (back.name, back.description) = (paper.name.clone(), paper.description.clone());
    assert_eq!(back, paper, "ours-refine changes more than the refinement");
    // ours-follower-residual differs from ours-follower only by the demonstrator's
    // pass-through (its block in the observation, every action entry a residual on it), no
    // warm start, a narrower start σ and no BC anchor.
    let dagger = TrainPreset::load(&configs().join("train/ours-dagger.toml")).unwrap();
    let follower = TrainPreset::load(&configs().join("train/ours-follower.toml")).unwrap();
    let mut res = TrainPreset::load(&configs().join("train/ours-follower-residual.toml")).unwrap();
    assert_eq!(
        res.pipeline.residual_actions,
        fastgrasp_env::ResidualActions::Demonstrator
    );
    assert_eq!(
        res.env.observation.demonstrator.as_deref(),
        Some("reach-follower")
    );
    assert!(!res.warm_start.enabled && follower.warm_start.enabled);
    res.pipeline.residual_actions = follower.pipeline.residual_actions;
    res.env.observation.demonstrator = None;
    res.warm_start.enabled = true;
    res.ppo.policy.init_noise_std = follower.ppo.policy.init_noise_std;
    res.ppo.algorithm.bc_coef = follower.ppo.algorithm.bc_coef;
    (res.name, res.description) = (follower.name.clone(), follower.description.clone());
    assert_eq!(
        res, follower,
        "ours-follower-residual changes more than the residual on the demonstrator"
    );
    // ours-follower-plan-residual differs from ours-follower-plan only by the arm heads'
    // pass-through of the reach plan; without the plan in the observation it is refused.
    let plan = TrainPreset::load(&configs().join("train/ours-follower-plan.toml")).unwrap();
    let mut pres =
        TrainPreset::load(&configs().join("train/ours-follower-plan-residual.toml")).unwrap();
    assert_eq!(
        pres.pipeline.residual_actions,
        fastgrasp_env::ResidualActions::ArmPlan
    );
    let mut no_plan = pres.clone();
    no_plan.env.observation.reach_plan = false;
    let e = no_plan.validate().unwrap_err().to_string();
    assert!(e.contains("arm_plan") && e.contains("reach_plan"), "{e}");
    pres.pipeline.residual_actions = plan.pipeline.residual_actions;
    (pres.name, pres.description) = (plan.name.clone(), plan.description.clone());
    assert_eq!(
        pres, plan,
        "ours-follower-plan-residual changes more than the heads"
    );
    // The shipped recipe's ablations change only what their names say.
    let same_but = |file: &str, undo: &dyn Fn(&mut TrainPreset)| {
        let mut p = TrainPreset::load(&configs().join("train").join(file)).unwrap();
        undo(&mut p);
        (p.name, p.description) = (dagger.name.clone(), dagger.description.clone());
        assert_eq!(p, dagger, "{file} changes more than its ablation");
    };
    same_but("ours-dagger-bc.toml", &|p| {
        assert!(p.ppo.algorithm.bc_coef > 0.0 && dagger.ppo.algorithm.bc_coef == 0.0);
        p.ppo.algorithm.bc_coef = dagger.ppo.algorithm.bc_coef;
        p.ppo.algorithm.bc_coef_decay = dagger.ppo.algorithm.bc_coef_decay;
    });
    // Its w/o R_tactile ablation: ours-dagger-bc with the tactile weight 0.
    same_but("ours-dagger-bc-wo-r-tactile.toml", &|p| {
        assert_eq!(p.env.rewards.weights.tactile, 0.0);
        assert!(p.ppo.algorithm.bc_coef > 0.0);
        p.env.rewards.weights.tactile = dagger.env.rewards.weights.tactile;
        p.ppo.algorithm.bc_coef = dagger.ppo.algorithm.bc_coef;
        p.ppo.algorithm.bc_coef_decay = dagger.ppo.algorithm.bc_coef_decay;
    });
    // Its partial-cloud variant and w/o Tactile_obs ablation: ours-dagger-bc with that switch.
    same_but("ours-dagger-bc-partial.toml", &|p| {
        assert_eq!(
            p.pipeline.select.cloud,
            fastgrasp_pipeline::CloudKind::Partial
        );
        assert!(p.ppo.algorithm.bc_coef > 0.0);
        p.pipeline.select.cloud = dagger.pipeline.select.cloud;
        p.ppo.algorithm.bc_coef = dagger.ppo.algorithm.bc_coef;
        p.ppo.algorithm.bc_coef_decay = dagger.ppo.algorithm.bc_coef_decay;
    });
    same_but("ours-dagger-bc-wo-tactile-obs.toml", &|p| {
        assert!(!p.env.observation.tactile);
        assert!(p.ppo.algorithm.bc_coef > 0.0);
        p.env.observation.tactile = true;
        p.ppo.algorithm.bc_coef = dagger.ppo.algorithm.bc_coef;
        p.ppo.algorithm.bc_coef_decay = dagger.ppo.algorithm.bc_coef_decay;
    });
    // The demonstrator's thumb is pre-shaped (th_cmc 1.6 rad); the Table I baseline's is flat.
    assert_eq!(dagger.warm_start.burgess.preshape[12], 1.6);
    assert_eq!(
        fastgrasp_eval::burgess::BurgessParams::default().preshape,
        [0.0; 16]
    );
    // The shipped policy's preset is ours-dagger-bc resolved (up to the progress-bar switch).
    let bc = TrainPreset::load(&configs().join("train/ours-dagger-bc.toml")).unwrap();
    let mut shipped = TrainPreset::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../models/policy-legacy/preset.toml"),
    )
    .unwrap();
    shipped.ppo.runner.progress = bc.ppo.runner.progress;
    // It was trained on the robot before the reach fix and pins it: joint 4 at −π/2 with the
    // old home and action box, the 60° forward cone, no reach filter (docs/robot.md "joint 4").
    let r = &shipped.env.robot;
    assert_eq!(r.joint4_lock, fastgrasp_sim::Joint4Lock::LegacyTilted);
    assert_eq!(r.arm_home[4], std::f64::consts::PI);
    assert_eq!(r.arm_action_half_range, [1.5, 1.2, 1.5, 1.5, 1.5]);
    assert_eq!(shipped.pipeline.select.forward_cone_deg, 60.0);
    assert!(!shipped.pipeline.select.reach.enabled);
    assert_eq!(
        shipped.env.randomization.arm_noise_units,
        fastgrasp_env::randomization::ArmNoiseUnits::Normalized
    );
    shipped.env.robot = bc.env.robot.clone();
    shipped.env.randomization.arm_noise_units = bc.env.randomization.arm_noise_units;
    shipped.pipeline.select.forward_cone_deg = bc.pipeline.select.forward_cone_deg;
    shipped.pipeline.select.reach = bc.pipeline.select.reach.clone();
    assert_eq!(
        shipped, bc,
        "models/policy-legacy is not configs/train/ours-dagger-bc.toml (up to its robot pins)"
    );
}

/// `models/policy-default` is the main preset `configs/fastgrasp.toml` (up to its name, its
/// description and the progress-bar switch: it was trained as `ours-follower-modifiers`,
/// which became the main preset) and its policy outputs the follower's 4 corrections from the
/// observation with the demonstrator's block (58 + 23 entries).
#[test]
fn the_shipped_modifiers_policy_is_its_preset_and_outputs_four_corrections() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let preset = TrainPreset::load(&configs().join("fastgrasp.toml")).unwrap();
    let mut shipped = TrainPreset::load(&root.join("models/policy-default/preset.toml")).unwrap();
    assert_eq!(shipped.name, "ours-follower-modifiers");
    shipped.ppo.runner.progress = preset.ppo.runner.progress;
    (shipped.name, shipped.description) = (preset.name.clone(), preset.description.clone());
    assert_eq!(
        shipped, preset,
        "models/policy-default is not the main preset configs/fastgrasp.toml"
    );
    let f = fastgrasp_train::PolicyFactory::load(&root.join("models/policy-default")).unwrap();
    assert_eq!(f.policy().act_dim(), fastgrasp_env::MOD_DIM);
    assert_eq!(
        f.policy().obs_dim(),
        fastgrasp_env::OBS_DIM + fastgrasp_env::ACT_DIM
    );
    // Trained: the corrections are no longer the untrained policy's zeros.
    let a = f.policy().act(&vec![0.1f32; f.policy().obs_dim()]).unwrap();
    assert!(a.iter().any(|&v| v != 0.0), "{a:?}");
}
