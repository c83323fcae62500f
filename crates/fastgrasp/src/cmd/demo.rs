//! `fastgrasp demo`: the main job on shipped defaults, in minutes. Generates (or reuses) the
//! default object set, runs evaluation episodes on held-out easy and hard objects at the
//! paper's speed (1.3 m/s, 1.0 rad/s) with the best controller the project ships, and writes a
//! short report: a Table I-shaped Markdown table, per-object CSV, and pictures of the scene and
//! of the hand closed on an object.
//!
//! Controller: the best shipped policy (`models/policy-default`, trained with `fastgrasp
//! train`: PPO on four corrections of the in-env reach follower; `fastgrasp deploy` runs the
//! same folder) guided by its preset's CVAE through the grasp pipeline of its training preset;
//! the report adds its reward curve and keyframes of one episode. `--policy
//! models/policy-legacy` runs the earlier paper-recipe policy of the legacy robot instead. Without a shipped policy (or with `--baseline`) the demo runs the Burgess et al.
//! reactive QP baseline (paper Table I row 1) with the heuristic guidance and says so; a
//! `--policy` other than the shipped one that names no folder is an error, not a fallback.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use fastgrasp_core::{Difficulty, Split};
use fastgrasp_env::{EnvConfig, GuidanceProvider, HeuristicGuidance, ModelBank};
use fastgrasp_eval::ControllerFactory;
use fastgrasp_eval::burgess::controller::BurgessFactory;
use fastgrasp_eval::{BootstrapConfig, CloudKind, EvalSpec, ShardSpec, report_of, run_shard};
use fastgrasp_train::PolicyFactory;
use serde_json::json;

use super::Output;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output folder (objects/, eval/, report.md, PNGs).
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Held-out easy objects to evaluate.
    #[arg(long, default_value_t = 6)]
    pub easy: usize,
    /// Held-out hard objects to evaluate.
    #[arg(long, default_value_t = 4)]
    pub hard: usize,
    #[arg(long, default_value_t = 2)]
    pub trials_per_object: u32,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Learned policy (checkpoint or run folder with its preset.toml).
    #[arg(long, default_value = SHIPPED_POLICY)]
    pub policy: PathBuf,
    /// Run the Burgess QP baseline instead of the learned policy.
    #[arg(long)]
    pub baseline: bool,
    /// Skip the pictures (e.g. on a machine without EGL/Mesa).
    #[arg(long)]
    pub no_pictures: bool,
    #[arg(long)]
    pub json: bool,
}

/// The shipped policy `--policy` defaults to; only its absence falls back to the baseline.
const SHIPPED_POLICY: &str = "models/policy-default";

pub fn run(a: Args) -> anyhow::Result<Output> {
    let t0 = Instant::now();
    // Flags first: nothing is generated or written for a demo that cannot run.
    if a.trials_per_object == 0 {
        anyhow::bail!("--trials-per-object 0: run at least 1 trial per object (default 2)");
    }
    if a.easy + a.hard == 0 {
        anyhow::bail!("--easy 0 --hard 0: evaluate at least one held-out object (default 6 + 4)");
    }
    if !a.baseline && !a.policy.exists() && a.policy != std::path::Path::new(SHIPPED_POLICY) {
        anyhow::bail!(
            "--policy {}: no checkpoint or run folder there; pass one written by `fastgrasp train`, \
             or --baseline for the Burgess QP baseline",
            a.policy.display()
        );
    }
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    // 1. Objects: reuse out/demo/objects when it holds a set, else generate the default set.
    let obj_dir = a.out.join("objects");
    let objects = if obj_dir.join("manifest.json").is_file() {
        eprintln!("[1/4] reusing the object set in {}", obj_dir.display());
        fastgrasp_objects::load_set(&obj_dir)
            .map_err(|e| anyhow::anyhow!("{}: {e}", obj_dir.display()))?
    } else {
        eprintln!(
            "[1/4] generating the default object set (418 objects) into {}",
            obj_dir.display()
        );
        let objs = fastgrasp_objects::default_set(0)
            .map_err(|e| anyhow::anyhow!("object library: {e}"))?;
        fastgrasp_objects::write_set(&obj_dir, &objs, json!({"library": "default", "seed": 0}))
            .map_err(|e| anyhow::anyhow!("{}: {e}", obj_dir.display()))?;
        objs
    };
    let pick = |d: Difficulty, n: usize| {
        objects
            .iter()
            .filter(|o| o.split == Split::Test && o.difficulty == d)
            .take(n)
            .cloned()
            .collect::<Vec<_>>()
    };
    let mut chosen = pick(Difficulty::Easy, a.easy);
    chosen.extend(pick(Difficulty::Hard, a.hard));
    if chosen.is_empty() {
        anyhow::bail!(
            "no held-out objects in {}: delete the folder to regenerate the default set",
            obj_dir.display()
        );
    }
    // 2. The controller: the shipped policy with its pipeline, or the baseline.
    let learned = !a.baseline && a.policy.exists();
    let (factory, guidance, env_config, what): (
        Box<dyn ControllerFactory>,
        Arc<dyn GuidanceProvider>,
        EnvConfig,
        String,
    ) = if learned {
        let mut preset = fastgrasp_train::preset_of(&a.policy, None).map_err(anyhow::Error::msg)?;
        // The paper's evaluation speed, whatever a curriculum trained at.
        preset.env.robot = preset.env.robot.clone().at_paper_speed();
        let f = PolicyFactory::load(&a.policy).map_err(anyhow::Error::msg)?;
        let (g, _) =
            fastgrasp_train::train::guidance_provider(&preset, 2).map_err(anyhow::Error::msg)?;
        let what = format!(
            "the shipped whole-body policy `{}` (preset `{}`), guidance {}",
            a.policy.display(),
            preset.name,
            g.name()
        );
        (
            Box::new(f),
            g,
            fastgrasp_train::preset::evaluation_env(preset.env),
            what,
        )
    } else {
        if !a.baseline {
            eprintln!(
                "note: no shipped policy at {} — running the Burgess QP baseline",
                a.policy.display()
            );
        }
        (
            Box::new(BurgessFactory::default()),
            Arc::new(HeuristicGuidance),
            EnvConfig::default(),
            "the Burgess et al. reactive QP baseline with the heuristic forward-grasp guidance (no learned policy used)".to_string(),
        )
    };
    // 3. Evaluation episodes at the paper's speed.
    let spec = EvalSpec {
        env_config: env_config.clone(),
        objects: chosen.clone(),
        objects_source: format!(
            "demo: first {} easy + {} hard test objects of the default set",
            a.easy, a.hard
        ),
        trials_per_object: a.trials_per_object,
        seed: a.seed,
        point_cloud: CloudKind::Full,
        bootstrap: BootstrapConfig::default(),
        threads: a.threads,
        checkpoint_every: 8,
    };
    let total = chosen.len() as u64 * a.trials_per_object as u64;
    eprintln!(
        "[2/4] {} trials: {} objects × {} ({what})",
        total,
        chosen.len(),
        a.trials_per_object
    );
    let pb = super::progress(total, "trials");
    let eval_dir = a.out.join("eval");
    let run = run_shard(
        &spec,
        factory.as_ref(),
        guidance.clone(),
        ShardSpec::default(),
        Some(&eval_dir),
        &|done, _| pb.set_position(done as u64),
    )?;
    pb.finish_and_clear();
    let report = report_of(&run.file.header, &run.file.trials);
    // 3. Report files.
    eprintln!("[3/4] writing the report");
    let table = fastgrasp_eval::tables::table1_markdown(&[&report]);
    // The learned policy's reward curve and keyframes of its first successful trial.
    let mut extras = String::new();
    if learned {
        let curve = a
            .policy
            .ancestors()
            .take(3)
            .map(|d| d.join("reward_curve.png"))
            .find(|p| p.is_file());
        let summary = a
            .policy
            .ancestors()
            .take(3)
            .map(|d| d.join("summary.md"))
            .find(|p| p.is_file());
        if let Some(sm) = summary {
            std::fs::copy(&sm, a.out.join("policy_summary.md")).context("policy_summary.md")?;
            extras += "The shipped policy's training status, steps and full evaluation: `policy_summary.md`.\n";
        }
        if let Some(c) = curve {
            std::fs::copy(&c, a.out.join("reward_curve.png")).context("reward_curve.png")?;
            extras += "Training reward curve (total and each term, like the paper's Fig. 3): `reward_curve.png`.\n";
        }
        if !a.no_pictures {
            let trial = run
                .file
                .trials
                .iter()
                .find(|t| t.success)
                .or(run.file.trials.first())
                .map(|t| t.trial)
                .unwrap_or(0);
            let runner = fastgrasp_eval::trial::TrialRunner {
                env_config: Arc::new(env_config.clone()),
                bank: Arc::new(ModelBank::for_robot(
                    chosen.clone(),
                    Default::default(),
                    &env_config.robot,
                )?),
                guidance: guidance.clone(),
                factory: factory.as_ref(),
                point_cloud: CloudKind::Full,
                seed: a.seed,
                trials_per_object: a.trials_per_object,
            };
            match fastgrasp_eval::keyframes::trial_keyframes(
                &runner,
                trial,
                &a.out.join("keyframes"),
                360,
            ) {
                Ok((rec, frames)) => {
                    extras += &format!(
                        "Keyframes of trial {trial} ({}, {}): {}.\n",
                        chosen[rec.object].id,
                        rec.reason,
                        frames
                            .iter()
                            .map(|f| format!(
                                "`keyframes/{}` ({}, step {})",
                                f.png.file_name().unwrap_or_default().to_string_lossy(),
                                f.name,
                                f.step
                            ))
                            .collect::<Vec<_>>()
                            .join(", ")
                    );
                }
                Err(e) => eprintln!("warning: keyframes skipped: {e}"),
            }
        }
    }
    let md = format!(
        "# FastGrasp demo\n\nHeld-out objects of the default procedural set, {} trials each, at {} m/s and {} rad/s.\n\
         Controller: {what}. Our simulator is MuJoCo with our own models, so the paper's\n\
         numbers (Isaac Sim) are a reference, not a comparison of like with like.\n\n{table}\n\n\
         Per-object results: `per_object.csv`. Pictures: `scene.png` (robot, table, object) and\n\
         `scene_grasp.png` (the LEAP hand closed on a 5 cm cube).\n{extras}\nWall time: {:.1} s.\n",
        a.trials_per_object,
        fastgrasp_env::config::PAPER_MAX_FORWARD_SPEED,
        fastgrasp_env::config::PAPER_MAX_YAW_RATE,
        t0.elapsed().as_secs_f64()
    );
    std::fs::write(a.out.join("report.md"), md).context("report.md")?;
    std::fs::write(
        a.out.join("per_object.csv"),
        fastgrasp_eval::tables::per_object_csv(&report),
    )
    .context("per_object.csv")?;
    // 4. Pictures.
    let mut pictures = Vec::new();
    if !a.no_pictures {
        eprintln!("[4/4] rendering pictures");
        // The robot of the run (a shipped policy pins the arm it was trained on).
        let bank = Arc::new(ModelBank::for_robot(
            vec![chosen[0].clone()],
            Default::default(),
            &env_config.robot,
        )?);
        match fastgrasp_env::snapshot::scene_and_grasp_pictures(
            env_config.clone(),
            bank,
            &a.out.join("scene.png"),
            480,
            a.seed,
        ) {
            Ok((p1, p2)) => pictures.extend([p1, p2]),
            Err(e) => eprintln!("warning: pictures skipped: {e}"),
        }
    }
    let mut v = report.summary_json();
    if let Some(o) = v.as_object_mut() {
        o.insert("out".into(), json!(a.out));
        o.insert("report_md".into(), json!(a.out.join("report.md")));
        o.insert("pictures".into(), json!(pictures));
        o.insert(
            "controller".into(),
            json!(if learned {
                factory.name()
            } else {
                "burgess".into()
            }),
        );
        o.insert("learned_policy".into(), json!(learned));
        o.insert("seconds".into(), json!(t0.elapsed().as_secs_f64()));
    }
    let human = format!("{table}\nwrote {}", a.out.join("report.md").display());
    Ok(Output {
        json: a.json,
        human,
        value: v,
    })
}
