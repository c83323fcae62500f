//! `fastgrasp tables train|table1|table2 --config configs/tables.toml`: train every learned
//! row with the shared budget (`train`, resumable), run every variant of a paper table through
//! the evaluation harness (resumable in `--out`) and render the paper-shaped table with our
//! figures beside the paper's, labelled as different simulators.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use fastgrasp_env::EnvConfig;
use fastgrasp_env::HeuristicGuidance;
use fastgrasp_eval::table_runner::{
    Table1Config, TablesConfig, table1_with_paper, table2_with_paper,
};
use fastgrasp_eval::{BootstrapConfig, CloudKind, EvalSpec, ShardSpec, report_of, run_shard};
use serde_json::json;

use super::Output;

/// The shipped tables config (embedded).
pub const SHIPPED: &str = include_str!("../../../../configs/tables.toml");

#[derive(clap::Args, Debug)]
pub struct Args {
    /// train (every learned row at the shared budget) | table1 (methods × full/partial
    /// cloud) | table2 (ablations).
    pub table: String,
    /// With `train`: only these presets (file stems, comma-separated, e.g. `fastgrasp,wo-gdc`).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Tables TOML (default: built-in = configs/tables.toml).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder: one run folder per variant, table1.md.
    #[arg(long, default_value = "out/tables")]
    pub out: PathBuf,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> anyhow::Result<Output> {
    if !a.only.is_empty() && a.table != "train" {
        anyhow::bail!("--only selects presets to train: use it with `tables train`");
    }
    let cfg: TablesConfig = match &a.config {
        Some(p) => {
            let s = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            TablesConfig::from_toml_str(&s)
                .map_err(|e| anyhow::anyhow!("tables config {}: {e}", p.display()))?
        }
        None => TablesConfig::from_toml_str(SHIPPED)
            .map_err(|e| anyhow::anyhow!("built-in configs/tables.toml: {e}"))?,
    };
    match a.table.as_str() {
        "table1" => table1(&cfg, &a),
        "table2" => table2(&cfg, &a),
        "train" => super::tables_train::run(&cfg, &a),
        other => anyhow::bail!("unknown table `{other}`: use train, table1 or table2"),
    }
}

/// A folder name for a row label (`Ours (TS + ES)` → `ours-ts-es`).
fn slug(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    out.trim_matches('-').to_string()
}

/// The table's env overrides applied to `env`.
fn with_overrides(mut env: EnvConfig, c: &Table1Config) -> EnvConfig {
    if let Some(v) = c.max_forward_speed {
        env.robot.max_forward_speed = v;
    }
    if let Some(v) = c.max_yaw_rate {
        env.robot.max_yaw_rate = v;
    }
    if let Some(v) = c.time_limit_s {
        env.episode.time_limit_s = v;
    }
    env
}

fn table1(cfg: &TablesConfig, a: &Args) -> anyhow::Result<Output> {
    let t0 = Instant::now();
    let c = &cfg.table1;
    let env_config = with_overrides(EnvConfig::default(), c);
    env_config.validate()?;
    let objects = fastgrasp_eval::objects::load_objects(&c.objects, 0)?;
    let mut runs = Vec::new();
    let mut rows_json = Vec::new();
    for row in &c.rows {
        let ckpt = cfg.row_checkpoint(row.ckpt.as_deref(), row.preset.as_deref())?;
        if let Some(ck) = &ckpt
            && !ck.exists()
        {
            eprintln!(
                "{}: {} is not trained yet — row skipped",
                row.method,
                ck.display()
            );
            rows_json.push(json!({"method": row.method, "skipped": "not trained", "ckpt": ck}));
            continue;
        }
        let mut reports = Vec::new();
        for pc in [CloudKind::Full, CloudKind::Partial] {
            let (factory, guidance, trained_env): super::eval::Setup = match &ckpt {
                Some(ck) => super::eval::learned_setup(ck, None, pc, a.threads)?,
                None => (
                    super::eval::factory_by_name(&row.controller, None, None)?,
                    Arc::new(HeuristicGuidance),
                    None,
                ),
            };
            let env_config = with_overrides(trained_env.unwrap_or_else(|| env_config.clone()), c);
            let spec = EvalSpec {
                env_config,
                objects: objects.clone(),
                objects_source: c.objects.clone(),
                trials_per_object: c.trials_per_object,
                seed: c.seed,
                point_cloud: pc,
                bootstrap: BootstrapConfig::default(),
                threads: a.threads,
                checkpoint_every: 32,
            };
            let key = match &ckpt {
                Some(_) => slug(&row.method),
                None => row.controller.clone(),
            };
            let dir = a.out.join(format!("{key}-{}", pc.as_str()));
            let total = objects.len() as u64 * c.trials_per_object as u64;
            let pb = super::progress(total, &format!("{} ({})", row.method, pc.as_str()));
            let res = run_shard(
                &spec,
                factory.as_ref(),
                guidance,
                ShardSpec::default(),
                Some(&dir),
                &|d, _| pb.set_position(d as u64),
            )?;
            pb.finish_and_clear();
            let rep = report_of(&res.file.header, &res.file.trials);
            super::eval::write_tables(&dir, &rep)?;
            reports.push(rep);
        }
        let part = reports.pop().expect("two reports");
        let full = reports.pop().expect("two reports");
        rows_json.push(json!({"method": row.method, "full": full.summary_json(), "partial": part.summary_json()}));
        runs.push((row.clone(), full, part));
    }
    let md = table1_with_paper(&runs);
    let path = a.out.join("table1.md");
    fastgrasp_core::write_atomic(&path, md.as_bytes())?;
    let v = json!({"table": "table1", "rows": rows_json, "markdown": path, "wall_s": t0.elapsed().as_secs_f64()});
    Ok(Output {
        json: a.json,
        human: md,
        value: v,
    })
}

fn table2(cfg: &TablesConfig, a: &Args) -> anyhow::Result<Output> {
    let t0 = Instant::now();
    let c = &cfg.table2;
    if c.rows.is_empty() {
        anyhow::bail!(
            "the tables config has no [[table2.rows]]; see configs/tables.toml for the ablation rows"
        );
    }
    let objects = fastgrasp_eval::objects::load_objects(&c.objects, 0)?;
    let mut runs = Vec::new();
    let mut rows_json = Vec::new();
    for row in &c.rows {
        let ckpt = cfg
            .row_checkpoint(row.ckpt.as_deref(), row.preset.as_deref())?
            .expect("validated: a Table II row names a ckpt or a preset");
        if !ckpt.exists() {
            eprintln!("{}: {} is not trained yet", row.label, ckpt.display());
            rows_json.push(json!({"label": row.label, "skipped": "not trained", "ckpt": ckpt}));
            runs.push((row.clone(), ckpt, None));
            continue;
        }
        let (factory, guidance, trained_env) =
            super::eval::learned_setup(&ckpt, None, CloudKind::Full, a.threads)?;
        let spec = EvalSpec {
            env_config: trained_env.unwrap_or_default(),
            objects: objects.clone(),
            objects_source: c.objects.clone(),
            trials_per_object: c.trials_per_object,
            seed: c.seed,
            point_cloud: CloudKind::Full,
            bootstrap: BootstrapConfig::default(),
            threads: a.threads,
            checkpoint_every: 32,
        };
        let dir = a.out.join(format!("table2-{}", slug(&row.label)));
        let total = objects.len() as u64 * c.trials_per_object as u64;
        let pb = super::progress(total, &row.label);
        let res = run_shard(
            &spec,
            factory.as_ref(),
            guidance,
            ShardSpec::default(),
            Some(&dir),
            &|d, _| pb.set_position(d as u64),
        )?;
        pb.finish_and_clear();
        let rep = report_of(&res.file.header, &res.file.trials);
        super::eval::write_tables(&dir, &rep)?;
        rows_json.push(json!({"label": row.label, "ckpt": ckpt, "report": rep.summary_json()}));
        runs.push((row.clone(), ckpt, Some(rep)));
    }
    let md = table2_with_paper(&runs);
    let path = a.out.join("table2.md");
    std::fs::create_dir_all(&a.out)?;
    fastgrasp_core::write_atomic(&path, md.as_bytes())?;
    let v = json!({"table": "table2", "rows": rows_json, "markdown": path, "wall_s": t0.elapsed().as_secs_f64()});
    Ok(Output {
        json: a.json,
        human: md,
        value: v,
    })
}
