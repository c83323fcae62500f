//! `fastgrasp demo`: the main job on shipped defaults, in minutes. Generates (or reuses) the
//! default object set, runs evaluation episodes on held-out easy and hard objects at the
//! paper's speed (1.3 m/s, 1.0 rad/s) with the best controller the project ships, and writes a
//! short report: a Table I-shaped Markdown table, per-object CSV, and pictures of the scene and
//! of the hand closed on an object.
//!
//! Controller: no trained whole-body policy or CVAE is shipped yet, so the demo runs the
//! Burgess et al. reactive QP baseline (paper Table I row 1) with the heuristic guidance, and
//! says so in the report.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use fastgrasp_core::{Difficulty, Split};
use fastgrasp_env::{EnvConfig, HeuristicGuidance, ModelBank};
use fastgrasp_eval::burgess::controller::BurgessFactory;
use fastgrasp_eval::{BootstrapConfig, EvalSpec, PointCloudKind, ShardSpec, report_of, run_shard};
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
    /// Skip the pictures (e.g. on a machine without EGL/Mesa).
    #[arg(long)]
    pub no_pictures: bool,
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> anyhow::Result<Output> {
    let t0 = Instant::now();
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
    // 2. Evaluation episodes at the paper's speed.
    let spec = EvalSpec {
        env_config: EnvConfig::default(),
        objects: chosen.clone(),
        objects_source: format!(
            "demo: first {} easy + {} hard test objects of the default set",
            a.easy, a.hard
        ),
        trials_per_object: a.trials_per_object,
        seed: a.seed,
        point_cloud: PointCloudKind::Full,
        bootstrap: BootstrapConfig::default(),
        threads: a.threads,
        checkpoint_every: 8,
    };
    let factory = BurgessFactory::default();
    let total = chosen.len() as u64 * a.trials_per_object as u64;
    eprintln!(
        "[2/4] {} trials: {} objects × {} (Burgess QP baseline, heuristic guidance)",
        total,
        chosen.len(),
        a.trials_per_object
    );
    let pb = super::progress(total, "trials");
    let eval_dir = a.out.join("eval");
    let run = run_shard(
        &spec,
        &factory,
        Arc::new(HeuristicGuidance),
        ShardSpec::default(),
        Some(&eval_dir),
        &|done, _| pb.set_position(done as u64),
    )?;
    pb.finish_and_clear();
    let report = report_of(&run.file.header, &run.file.trials);
    // 3. Report files.
    eprintln!("[3/4] writing the report");
    let table = fastgrasp_eval::tables::table1_markdown(&[&report]);
    let md = format!(
        "# FastGrasp demo\n\nHeld-out objects of the default procedural set, {} trials each, at 1.3 m/s and 1.0 rad/s.\n\
         Controller: **Burgess et al. reactive QP baseline** (no trained whole-body policy or CVAE is shipped yet;\n\
         guidance: the heuristic forward grasp). Our simulator is MuJoCo with our own models, so the paper's\n\
         numbers (Isaac Sim) are a reference, not a comparison of like with like.\n\n{table}\n\n\
         Per-object results: `per_object.csv`. Pictures: `scene.png` (robot, table, object) and\n\
         `scene_grasp.png` (the LEAP hand closed on a 5 cm cube).\n\nWall time: {:.1} s.\n",
        a.trials_per_object,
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
        let bank = Arc::new(ModelBank::new(vec![chosen[0].clone()], Default::default())?);
        match fastgrasp_env::snapshot::scene_and_grasp_pictures(
            EnvConfig::default(),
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
        o.insert("controller".into(), json!("burgess"));
        o.insert("seconds".into(), json!(t0.elapsed().as_secs_f64()));
    }
    let human = format!("{table}\nwrote {}", a.out.join("report.md").display());
    Ok(Output {
        json: a.json,
        human,
        value: v,
    })
}
