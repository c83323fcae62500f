//! The `fastgrasp-grasps/1` dataset on disk: `DIR/run.json` (the run's config and objects,
//! written first), `DIR/shards/<index:04>_<id>.npz` (one per object, atomic), then
//! `DIR/manifest.json` and `DIR/summary.md` (rebuilt from the shards, atomic). Objects run in
//! parallel (rayon); a killed run resumes: complete shards are kept, missing, truncated or
//! corrupt ones are redone. A folder holding another run's work is refused, never overwritten.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use fastgrasp_core::ObjectModel;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::config::SynthConfig;
use crate::energy::ENERGY_TERMS;
use crate::error::SynthError;
use crate::shard::{ShardData, read_shard, tmp_path, write_shard};
use crate::synth_object::{StageSeconds, synth_object_timed};
use crate::validation::FailReason;

/// Dataset format tag.
pub const FORMAT: &str = "fastgrasp-grasps/1";

/// One object of a run: its index in the source list (stable across `--limit`) and the model.
#[derive(Debug, Clone)]
pub struct RunObject {
    /// Index in the object source (the shard name and RNG streams use it).
    pub index: usize,
    /// The object.
    pub object: ObjectModel,
}

/// Per-object line of the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectEntry {
    pub index: usize,
    pub id: String,
    pub category: String,
    pub difficulty: String,
    pub split: String,
    pub dims_m: [f64; 3],
    pub shard: String,
    pub proposals: usize,
    pub valid: usize,
    pub kept: usize,
}

/// Totals of a run (also the CLI's JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Totals {
    pub objects: usize,
    pub proposals: usize,
    pub valid: usize,
    pub kept: usize,
    /// valid / proposals (0–1).
    pub valid_rate: f64,
    /// Mean initial hand–object penetration over all proposals with a measurement (mm).
    pub mean_penetration_mm: f64,
    /// Mean penetration over the valid proposals (mm).
    pub mean_penetration_valid_mm: f64,
    /// Count per failure reason name.
    pub fail_counts: BTreeMap<String, usize>,
    /// Objects computed in this invocation / taken from existing shards.
    pub objects_computed: usize,
    pub objects_resumed: usize,
    /// CPU seconds of the objects computed in this invocation (thread CPU time).
    pub core_seconds: f64,
    /// Valid grasps of the computed objects per core-second.
    pub valid_grasps_per_core_s: f64,
    /// The same figure under the name the synthesis issue reads (`valid_per_core_s`).
    #[serde(default)]
    pub valid_per_core_s: f64,
    /// Wall seconds per pipeline stage summed over the computed objects (the profile).
    #[serde(default)]
    pub stage_s: StageSeconds,
}

/// Use `n` worker threads for the object loop (0 = rayon's default, all cores); only the
/// first call in a process takes effect.
pub fn set_threads(n: usize) {
    if n > 0 {
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
}

/// Shard file name of an object.
pub fn shard_name(index: usize, id: &str) -> String {
    format!("shards/{index:04}_{id}.npz")
}

/// This thread's CPU time (s) from `/proc/thread-self/stat` (utime + stime at 100 Hz); falls
/// back to `None` where unavailable.
fn thread_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ut: f64 = f.get(11)?.parse().ok()?;
    let st: f64 = f.get(12)?.parse().ok()?;
    Some((ut + st) / 100.0)
}

fn write_atomic(path: &Path, text: &str) -> Result<(), SynthError> {
    fastgrasp_core::write_atomic(path, text.as_bytes())
        .map_err(|e| SynthError::io(path, format!("cannot write: {e}")))
}

fn run_json(cfg: &SynthConfig, objects: &[RunObject]) -> Value {
    json!({
        "format": FORMAT,
        "config": cfg,
        "objects": objects.iter().map(|o| json!({"index": o.index, "id": o.object.id})).collect::<Vec<_>>(),
    })
}

/// Refuse `out` if it holds finished or started work of a different run.
fn check_out_dir(out: &Path, cfg: &SynthConfig, objects: &[RunObject]) -> Result<(), SynthError> {
    let mine = run_json(cfg, objects);
    for name in ["run.json", "manifest.json"] {
        let p = out.join(name);
        if !p.exists() {
            continue;
        }
        let text = std::fs::read_to_string(&p).map_err(|e| SynthError::io(&p, e))?;
        let v: Value = serde_json::from_str(&text).map_err(|e| {
            SynthError::io(
                &p,
                format!("not JSON ({e}); remove it or choose another --out"),
            )
        })?;
        let same = if name == "run.json" {
            v == mine
        } else {
            v.get("config") == mine.get("config")
                && v.get("objects").and_then(|o| o.as_array()).map(|a| {
                    a.iter()
                        .map(|o| (o.get("index").cloned(), o.get("id").cloned()))
                        .collect::<Vec<_>>()
                }) == mine.get("objects").and_then(|o| o.as_array()).map(|a| {
                    a.iter()
                        .map(|o| (o.get("index").cloned(), o.get("id").cloned()))
                        .collect::<Vec<_>>()
                })
        };
        if !same {
            return Err(SynthError::Refused {
                path: out.to_path_buf(),
                msg: format!(
                    "holds a different synthesis run ({name} differs in config or objects); finished work is never overwritten — choose another --out or delete the folder"
                ),
            });
        }
    }
    Ok(())
}

/// A shard on disk that belongs to object `o` (complete and consistent), if any.
fn existing_shard(path: &Path, o: &RunObject, cfg: &SynthConfig) -> Option<ShardData> {
    let d = read_shard(path).ok()?;
    let ok = !d.is_empty()
        && d.object_index.iter().all(|&i| i == o.index as i64)
        && d.cloud.len() == cfg.dataset.cloud_points;
    ok.then_some(d)
}

/// Run (or resume) synthesis of `objects` into `out`; `on_proposal` ticks per proposal,
/// `on_object` per finished object. Returns the totals (the manifest is written).
pub fn run(
    objects: &[RunObject],
    cfg: &SynthConfig,
    out: &Path,
    on_proposal: &(dyn Fn() + Sync),
    on_object: &(dyn Fn(&str) + Sync),
) -> Result<Totals, SynthError> {
    cfg.validate()?;
    if objects.is_empty() {
        return Err(SynthError::config(
            "objects",
            "no objects to synthesise; check --objects and --limit",
        ));
    }
    let mut seen = std::collections::HashSet::new();
    for o in objects {
        if !seen.insert(o.index) {
            return Err(SynthError::config(
                "objects",
                format!("object index {} appears twice", o.index),
            ));
        }
    }
    std::fs::create_dir_all(out.join("shards"))
        .map_err(|e| SynthError::io(out, format!("cannot create the output folder: {e}")))?;
    check_out_dir(out, cfg, objects)?;
    write_atomic(
        &out.join("run.json"),
        &serde_json::to_string_pretty(&run_json(cfg, objects)).expect("json"),
    )?;
    let timing: Mutex<(usize, usize, f64, usize)> = Mutex::new((0, 0, 0.0, 0));
    let stages: Mutex<StageSeconds> = Mutex::new(StageSeconds::default());
    let results: Vec<Result<(), SynthError>> = objects
        .par_iter()
        .map(|o| {
            let path = out.join(shard_name(o.index, &o.object.id));
            if existing_shard(&path, o, cfg).is_some() {
                timing.lock().expect("lock").1 += 1;
                on_object(&o.object.id);
                return Ok(());
            }
            let _ = std::fs::remove_file(tmp_path(&path));
            let c0 = thread_cpu_s();
            let w0 = std::time::Instant::now();
            let (d, st) = synth_object_timed(&o.object, o.index, cfg, on_proposal)?;
            stages.lock().expect("lock").add(&st);
            let secs = match (c0, thread_cpu_s()) {
                (Some(a), Some(b)) if b > a => b - a,
                _ => w0.elapsed().as_secs_f64(),
            };
            write_shard(&path, &d)?;
            {
                let mut t = timing.lock().expect("lock");
                t.0 += 1;
                t.2 += secs;
                t.3 += d.valid.iter().filter(|&&v| v == 1).count();
            }
            on_object(&o.object.id);
            Ok(())
        })
        .collect();
    for r in results {
        r?;
    }
    let (computed, resumed, secs, valid_computed) = *timing.lock().expect("lock");
    let mut totals = write_manifest(objects, cfg, out)?;
    totals.objects_computed = computed;
    totals.objects_resumed = resumed;
    totals.core_seconds = secs;
    totals.valid_grasps_per_core_s = if secs > 0.0 {
        valid_computed as f64 / secs
    } else {
        0.0
    };
    totals.valid_per_core_s = totals.valid_grasps_per_core_s;
    totals.stage_s = *stages.lock().expect("lock");
    write_manifest_with(objects, cfg, out, &totals)?;
    Ok(totals)
}

/// Rebuild the manifest and summary from the shards of `objects` (every shard must be
/// complete); returns the totals without timing.
pub fn write_manifest(
    objects: &[RunObject],
    cfg: &SynthConfig,
    out: &Path,
) -> Result<Totals, SynthError> {
    write_manifest_with(objects, cfg, out, &Totals::default())
}

fn write_manifest_with(
    objects: &[RunObject],
    cfg: &SynthConfig,
    out: &Path,
    timing: &Totals,
) -> Result<Totals, SynthError> {
    let mut entries = Vec::new();
    let mut t = Totals {
        objects_computed: timing.objects_computed,
        objects_resumed: timing.objects_resumed,
        core_seconds: timing.core_seconds,
        valid_grasps_per_core_s: timing.valid_grasps_per_core_s,
        valid_per_core_s: timing.valid_per_core_s,
        stage_s: timing.stage_s,
        ..Default::default()
    };
    let (mut pen_sum, mut pen_n, mut pen_v_sum) = (0.0, 0usize, 0.0);
    for r in FailReason::all() {
        t.fail_counts.insert(r.name().to_string(), 0);
    }
    for o in objects {
        let rel = shard_name(o.index, &o.object.id);
        let path: PathBuf = out.join(&rel);
        let d = read_shard(&path)?;
        let valid = d.valid.iter().filter(|&&v| v == 1).count();
        let kept = d.kept.iter().filter(|&&v| v == 1).count();
        for i in 0..d.len() {
            let name = FailReason::from_code(d.fail_reason[i])
                .map(|r| r.name())
                .unwrap_or("unknown");
            *t.fail_counts.entry(name.to_string()).or_default() += 1;
            if d.penetration_mm[i].is_finite() {
                pen_sum += d.penetration_mm[i];
                pen_n += 1;
            }
            if d.valid[i] == 1 {
                pen_v_sum += d.penetration_mm[i];
            }
        }
        t.proposals += d.len();
        t.valid += valid;
        t.kept += kept;
        entries.push(ObjectEntry {
            index: o.index,
            id: o.object.id.clone(),
            category: o.object.category.clone(),
            difficulty: serde_json::to_value(o.object.difficulty)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
            split: serde_json::to_value(o.object.split)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
            dims_m: o.object.dims_m,
            shard: rel,
            proposals: d.len(),
            valid,
            kept,
        });
    }
    t.objects = entries.len();
    t.valid_rate = if t.proposals > 0 {
        t.valid as f64 / t.proposals as f64
    } else {
        0.0
    };
    t.mean_penetration_mm = if pen_n > 0 {
        pen_sum / pen_n as f64
    } else {
        0.0
    };
    t.mean_penetration_valid_mm = if t.valid > 0 {
        pen_v_sum / t.valid as f64
    } else {
        0.0
    };
    let fail_reasons: BTreeMap<String, String> = FailReason::all()
        .iter()
        .map(|r| (r.code().to_string(), r.name().to_string()))
        .collect();
    let manifest = json!({
        "format": FORMAT,
        "config": cfg,
        "energy_terms": ENERGY_TERMS,
        "energy_units": {"dist": "m", "fc": "1", "pen": "m (box samples) + m·cm² (surface samples)", "spen": "m", "joints": "rad"},
        "fail_reasons": fail_reasons,
        "frames": "object frame = ObjectModel frame; pos = palm body origin; rot = fixed-axis XYZ Euler (R = Rz·Ry·Rx); rot6d = first two columns of R",
        "objects": entries,
        "totals": t,
        "proposals": t.proposals,
        "valid": t.valid,
        "kept": t.kept,
        "valid_rate": t.valid_rate,
        "mean_penetration_mm": t.mean_penetration_mm,
    });
    write_atomic(
        &out.join("manifest.json"),
        &serde_json::to_string_pretty(&manifest).expect("json"),
    )?;
    write_atomic(&out.join("summary.md"), &summary_md(&entries, &t))?;
    Ok(t)
}

fn summary_md(entries: &[ObjectEntry], t: &Totals) -> String {
    let mut s = String::new();
    s.push_str("# Grasp synthesis summary (fastgrasp-grasps/1)\n\n");
    s.push_str(&format!(
        "- objects: {}\n- proposals: {}\n- valid: {} ({:.1} %)\n- kept (valid and diverse): {}\n- mean initial penetration: {:.2} mm (all proposals), {:.2} mm (valid)\n",
        t.objects,
        t.proposals,
        t.valid,
        100.0 * t.valid_rate,
        t.kept,
        t.mean_penetration_mm,
        t.mean_penetration_valid_mm
    ));
    if t.core_seconds > 0.0 {
        s.push_str(&format!(
            "- valid grasps per core-second: {:.3} ({} objects computed in {:.1} core-s, {} taken from existing shards)\n",
            t.valid_grasps_per_core_s, t.objects_computed, t.core_seconds, t.objects_resumed
        ));
        let total = t.stage_s.total();
        if total > 0.0 {
            let parts: Vec<String> = t
                .stage_s
                .named()
                .iter()
                .map(|(n, v)| format!("{n} {v:.1} s ({:.0} %)", 100.0 * v / total))
                .collect();
            s.push_str(&format!(
                "- profile (wall s per stage): {}\n",
                parts.join(", ")
            ));
        }
    }
    s.push_str("\n## Failure reasons\n\n| reason | proposals | share |\n|---|---|---|\n");
    for (k, v) in &t.fail_counts {
        s.push_str(&format!(
            "| {k} | {v} | {:.1} % |\n",
            100.0 * *v as f64 / t.proposals.max(1) as f64
        ));
    }
    s.push_str("\n## Objects\n\n| index | id | difficulty | dims (cm) | proposals | valid | kept |\n|---|---|---|---|---|---|---|\n");
    for e in entries {
        s.push_str(&format!(
            "| {} | {} | {} | {:.1} × {:.1} × {:.1} | {} | {} | {} |\n",
            e.index,
            e.id,
            e.difficulty,
            e.dims_m[0] * 100.0,
            e.dims_m[1] * 100.0,
            e.dims_m[2] * 100.0,
            e.proposals,
            e.valid,
            e.kept
        ));
    }
    s
}
