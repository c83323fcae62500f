//! `fastgrasp synth`: LEAP-hand grasp synthesis on an object set → the `fastgrasp-grasps/1`
//! dataset (per-object npz shards, manifest, summary; resumable), docs/synth.md.

use std::path::PathBuf;

use anyhow::Context;
use fastgrasp_grasp::{Grasp, ObjectFrame};
use fastgrasp_synth::dataset::{RunObject, run, shard_name};
use fastgrasp_synth::hand::HandModel;
use fastgrasp_synth::render::render_grasp;
use fastgrasp_synth::shard::read_shard;
use fastgrasp_synth::{FailReason, SynthConfig};
use serde_json::json;

use super::Output;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Object source: `train` (training split of the default library), `test`, `primitives` or
    /// a set folder.
    #[arg(long, default_value = "train")]
    pub objects: String,
    /// Use N objects spread evenly over the source list (all when omitted).
    #[arg(long, conflicts_with = "ids")]
    pub limit: Option<usize>,
    /// Only these objects of the source, by id (comma-separated, e.g. `rod_008,small_000`);
    /// their shards keep the names they have in a run over the whole source.
    #[arg(long, value_delimiter = ',')]
    pub ids: Vec<String>,
    /// Kept (valid, diverse) grasps wanted per object; also the proposals per round.
    #[arg(long)]
    pub grasps_per_object: Option<usize>,
    /// Synthesis config (TOML, see configs/synth.toml); defaults when omitted.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Seed override (config `seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Object library seed (the default set uses 0).
    #[arg(long, default_value_t = 0)]
    pub library_seed: u64,
    /// Output folder (resumed when it holds the same run; refused when it holds another).
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Render a few kept grasps (hand keypoints over the object cloud) into OUT/png/.
    #[arg(long)]
    pub png: bool,
    /// Print one JSON object as the last stdout line.
    #[arg(long)]
    pub json: bool,
}

pub fn run_synth(a: Args) -> anyhow::Result<Output> {
    let mut cfg = match &a.config {
        Some(p) => SynthConfig::from_toml_file(p)?,
        None => SynthConfig::default(),
    };
    if let Some(k) = a.grasps_per_object {
        cfg.dataset.grasps_per_object = k;
        cfg.dataset.proposals_per_round = k;
    }
    if let Some(s) = a.seed {
        cfg.seed = s;
    }
    cfg.validate()?;
    let all = fastgrasp_eval::objects::load_objects(&a.objects, a.library_seed)
        .with_context(|| format!("loading objects `{}`", a.objects))?;
    if all.is_empty() {
        anyhow::bail!(
            "--objects `{}` holds no objects; use train, test, primitives or a set folder",
            a.objects
        );
    }
    if a.ids.iter().any(|id| id.trim().is_empty()) {
        anyhow::bail!(
            "--ids holds an empty id (two commas in a row or one at an end): give ids separated by single commas"
        );
    }
    let unknown: Vec<&str> = a
        .ids
        .iter()
        .filter(|id| !all.iter().any(|o| &o.id == *id))
        .map(String::as_str)
        .collect();
    if !unknown.is_empty() {
        let some: Vec<&str> = all.iter().take(6).map(|o| o.id.as_str()).collect();
        let known = if all.len() > some.len() {
            format!("its {} ids are like {}, …", all.len(), some.join(", "))
        } else {
            format!("its ids are {}", some.join(", "))
        };
        anyhow::bail!(
            "--ids names objects that `{}` does not hold: {}; {known}",
            a.objects,
            unknown.join(", ")
        );
    }
    let picks: Vec<usize> = match a.limit {
        _ if !a.ids.is_empty() => (0..all.len())
            .filter(|&i| a.ids.contains(&all[i].id))
            .collect(),
        Some(0) => anyhow::bail!("--limit must be at least 1"),
        Some(n) if n < all.len() => (0..n).map(|i| i * all.len() / n).collect(),
        _ => (0..all.len()).collect(),
    };
    let objects: Vec<RunObject> = picks
        .iter()
        .map(|&i| RunObject {
            index: i,
            object: all[i].clone(),
        })
        .collect();
    fastgrasp_synth::dataset::set_threads(a.threads);
    let max_props = objects.len() * cfg.dataset.proposals_per_round * cfg.dataset.max_rounds;
    let pb = super::progress(max_props as u64, "proposals");
    let w0 = std::time::Instant::now();
    let totals = run(&objects, &cfg, &a.out, &|| pb.inc(1), &|id| {
        pb.set_message(format!("done {id}"))
    })?;
    pb.finish_and_clear();
    let wall = w0.elapsed().as_secs_f64();
    let mut pngs = Vec::new();
    if a.png {
        let dir = a.out.join("png");
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        let mut hand = HandModel::new()?;
        for o in objects.iter().take(6) {
            let d = read_shard(&a.out.join(shard_name(o.index, &o.object.id)))?;
            let rows: Vec<usize> = (0..d.len()).filter(|&i| d.kept[i] == 1).take(2).collect();
            let rows = if rows.is_empty() { vec![0] } else { rows };
            for i in rows {
                let g = Grasp::<ObjectFrame>::new(d.pos[i].into(), d.rot[i], d.qpos[i]);
                let reason = FailReason::from_code(d.fail_reason[i])
                    .map(|r| r.name())
                    .unwrap_or("?");
                let p = dir.join(format!("{:04}_{}_{i:03}.png", o.index, o.object.id));
                render_grasp(
                    &p,
                    &mut hand,
                    &d.cloud,
                    &g,
                    &format!(
                        "{} grasp {i}: {reason}, penetration {:.1} mm, displacement {:.1} mm",
                        o.object.id, d.penetration_mm[i], d.max_displacement_mm[i]
                    ),
                )?;
                pngs.push(p.display().to_string());
            }
        }
    }
    let human = format!(
        "synth: {} objects ({} computed, {} resumed), {} proposals, {} valid ({:.1} %), {} kept, mean penetration {:.2} mm, {:.3} valid grasps per core-second; {} ({:.0} s)",
        totals.objects,
        totals.objects_computed,
        totals.objects_resumed,
        totals.proposals,
        totals.valid,
        100.0 * totals.valid_rate,
        totals.kept,
        totals.mean_penetration_mm,
        totals.valid_grasps_per_core_s,
        a.out.display(),
        wall
    );
    let mut value = serde_json::to_value(&totals)?;
    value["out"] = json!(a.out.display().to_string());
    value["wall_s"] = json!(wall);
    value["png"] = json!(pngs);
    Ok(Output {
        json: a.json,
        human,
        value,
    })
}
