//! `fastgrasp eval record`: replay one trial of an evaluation run (the run's flags, its trial
//! id) and write a rerun `.rrd` recording of it (crate `fastgrasp-record`, cargo feature
//! `rerun`; without it the command exits with the rebuild instruction).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use fastgrasp_eval::CloudKind;
use fastgrasp_pipeline::GraspPipeline;
use fastgrasp_pipeline::pipeline::SelectionConfig;
use serde_json::json;

use super::Output;
use super::eval::{RunArgs, Setup};

/// The message of a build without the `rerun` feature.
pub const NO_RERUN: &str = "`fastgrasp eval record` writes rerun .rrd files, but this binary was built without the `rerun` feature; rebuild with `cargo build --release -p fastgrasp --features rerun`";

/// The shipped-CVAE pipeline that proposes candidates for episodes whose guidance does not
/// come from a pipeline (scripted controllers, heuristic presets).
fn display_pipeline(cvae: &Path, point_cloud: CloudKind) -> anyhow::Result<GraspPipeline> {
    let sampler = fastgrasp_pipeline::cvae_sampler::load(cvae)
        .map_err(|e| anyhow::anyhow!("--cvae {}: {e}", cvae.display()))?;
    let cfg = SelectionConfig {
        cloud: point_cloud,
        ..Default::default()
    };
    GraspPipeline::new(cfg, sampler, 1).map_err(anyhow::Error::msg)
}

#[cfg(feature = "rerun")]
fn write(
    ep: &fastgrasp_record::Episode,
    out: &Path,
    force: bool,
) -> anyhow::Result<serde_json::Value> {
    let info = fastgrasp_record::write_rrd(ep, out, force)?;
    let s = fastgrasp_record::inspect_rrd(out)?;
    Ok(json!({
        "bytes": info.bytes,
        "frames": info.frames,
        "entities": s.entities.len(),
        "chunks": s.chunks,
        "rows": s.rows,
        "sim_time_s": s.max_time_s,
    }))
}

#[cfg(not(feature = "rerun"))]
fn write(
    _ep: &fastgrasp_record::Episode,
    _out: &Path,
    _force: bool,
) -> anyhow::Result<serde_json::Value> {
    anyhow::bail!(NO_RERUN)
}

/// Run `fastgrasp eval record`.
pub fn record(trial: u64, cvae: &Path, force: bool, a: RunArgs) -> anyhow::Result<Output> {
    if !cfg!(feature = "rerun") {
        anyhow::bail!(NO_RERUN);
    }
    let point_cloud = CloudKind::parse(&a.pc)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("out/record/trial{trial}.rrd")));
    fastgrasp_record::check_out(&out, force)?;
    let ((factory, guidance, trained_env), pipeline): (Setup, Option<Arc<GraspPipeline>>) =
        match &a.ckpt {
            Some(c) => super::eval::learned_setup_with_pipeline(
                c,
                a.preset.as_deref(),
                point_cloud,
                a.threads,
            )?,
            None => (super::eval::factory(&a, point_cloud)?, None),
        };
    let pipeline = match pipeline {
        Some(p) => p,
        None => Arc::new(display_pipeline(cvae, point_cloud)?),
    };
    let env_config = super::eval::env_config_of(&a, trained_env)?;
    eprintln!("loading objects `{}` ...", a.objects);
    let objects = fastgrasp_eval::objects::load_objects(&a.objects, a.library_seed)?;
    let total = objects.len() as u64 * a.trials_per_object.max(1) as u64;
    if trial >= total {
        anyhow::bail!(
            "--trial {trial}: the run has {total} trials (0..{total}: {} objects × --trials-per-object {})",
            objects.len(),
            a.trials_per_object.max(1)
        );
    }
    let bank = Arc::new(fastgrasp_env::ModelBank::for_robot(
        objects,
        Default::default(),
        &env_config.robot,
    )?);
    let runner = fastgrasp_eval::trial::TrialRunner {
        env_config: Arc::new(env_config),
        bank,
        guidance,
        factory: factory.as_ref(),
        point_cloud,
        seed: a.seed,
        trials_per_object: a.trials_per_object,
    };
    let ep = fastgrasp_record::record_trial(&runner, trial, Some(&pipeline))?;
    if let Some(e) = &ep.candidates_error {
        eprintln!("warning: no candidates in the recording: {e}");
    }
    let file = write(&ep, &out, force)?;
    let r = &ep.record;
    let c = ep.candidates.as_ref();
    let mut v = json!({
        "out": out,
        "trial": trial,
        "object": ep.object_id,
        "k": r.k,
        "controller": ep.controller,
        "guidance": ep.guidance_source,
        "pc": ep.point_cloud,
        "steps": r.length,
        "success": r.success,
        "reason": r.reason,
        "detail": r.detail,
        "hod_cm": r.hod_cm,
        "candidates": c.map_or(0, |c| c.grasps.len()),
        "chosen": c.map(|c| c.chosen),
        "candidates_source": c.map(|c| c.source.clone()),
        "candidates_error": ep.candidates_error,
        "guidance_is_chosen": ep.guidance_is_chosen,
        "cloud_points": c.map_or(0, |c| c.cloud.len()),
        "robot_bodies": ep.bodies.robot_count(),
        "rerun_version": fastgrasp_record::RERUN_VERSION,
        "record": r,
    });
    if let (Some(o), serde_json::Value::Object(f)) = (v.as_object_mut(), file) {
        o.extend(f);
    }
    let human = format!(
        "trial {trial} ({}, k = {}): {} after {} steps, HO.D. {:?} cm; {} candidates; recording {} ({} bytes) — open it with `rerun {}` (pip install rerun-sdk=={})",
        ep.object_id,
        r.k,
        r.reason,
        r.length,
        r.hod_cm,
        c.map_or(0, |c| c.grasps.len()),
        out.display(),
        v["bytes"],
        out.display(),
        fastgrasp_record::RERUN_VERSION,
    );
    Ok(Output {
        json: a.json,
        human,
        value: v,
    })
}
