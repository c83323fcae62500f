//! The evaluation harness: N trials per held-out object, one shard at a time, in parallel
//! (rayon), checkpointed after every chunk of trials, resumable, and aggregated into a
//! [`Report`]. Merging the files of all shards gives the unsharded report bit for bit.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use fastgrasp_core::{Error, ObjectModel};
use fastgrasp_env::{EnvConfig, GuidanceProvider, ModelBank};
use rayon::prelude::*;

use crate::controller::ControllerFactory;
use crate::report::{ObjectInfo, Report, aggregate};
use crate::shard::ShardSpec;
use crate::shard_file::{FORMAT, RunHeader, ShardFile, shard_files, union_of_shards};
use crate::stats::BootstrapConfig;
use crate::trial::{TrialRecord, TrialRunner};
use fastgrasp_core::CloudKind;

/// What to evaluate (everything but the controller).
#[derive(Clone)]
pub struct EvalSpec {
    pub env_config: EnvConfig,
    pub objects: Vec<ObjectModel>,
    /// The `--objects` argument, recorded in reports.
    pub objects_source: String,
    pub trials_per_object: u32,
    pub seed: u64,
    pub point_cloud: CloudKind,
    pub bootstrap: BootstrapConfig,
    /// Worker threads (0 = rayon's default).
    pub threads: usize,
    /// Trials between two checkpoints of the shard file.
    pub checkpoint_every: usize,
}

/// What a shard run did.
pub struct ShardRun {
    pub file: ShardFile,
    /// Where it was saved (when an output folder was given).
    pub path: Option<PathBuf>,
    /// Trials taken from an earlier, interrupted run of the same shard.
    pub resumed: usize,
    /// Trials run now.
    pub ran: usize,
    /// A note on a file that could not be resumed (cut off) and was redone.
    pub note: Option<String>,
}

/// The header of a run of `factory` on `spec`.
pub fn run_header(
    spec: &EvalSpec,
    factory: &dyn ControllerFactory,
    guidance: &dyn GuidanceProvider,
) -> RunHeader {
    RunHeader {
        format: FORMAT,
        controller: factory.name(),
        controller_params: factory.params(),
        guidance: guidance.name().to_string(),
        point_cloud: spec.point_cloud,
        objects_source: spec.objects_source.clone(),
        objects: spec
            .objects
            .iter()
            .map(|o| ObjectInfo {
                id: o.id.clone(),
                difficulty: o.difficulty,
                height_m: Some(o.dims_m[2]),
            })
            .collect(),
        trials_per_object: spec.trials_per_object,
        seed: spec.seed,
        env_config: serde_json::to_value(&spec.env_config).expect("EnvConfig serializes"),
        bootstrap: spec.bootstrap,
    }
}

/// Run (or resume) `shard` of the evaluation. With `out`, the shard file
/// `out/shard-iiii-of-NNNN.json` is written after every `checkpoint_every` trials and at the
/// end; a finished file for the same header is returned without running anything.
/// `progress(done, total)` is called after each trial.
pub fn run_shard(
    spec: &EvalSpec,
    factory: &dyn ControllerFactory,
    guidance: Arc<dyn GuidanceProvider>,
    shard: ShardSpec,
    out: Option<&Path>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> fastgrasp_core::Result<ShardRun> {
    spec.env_config.validate()?;
    if spec.trials_per_object == 0 {
        return Err(Error::config("trials_per_object", "must be >= 1"));
    }
    let header = run_header(spec, factory, guidance.as_ref());
    let ids = shard.trials(header.total_trials());
    let path = out.map(|d| d.join(shard.file_name()));
    let mut done: Vec<TrialRecord> = Vec::new();
    let mut note = None;
    if let Some(p) = path.as_ref().filter(|p| p.exists()) {
        match ShardFile::load(p) {
            Ok(f) if f.header == header && f.shard == shard => done = f.trials,
            Ok(_) => {
                return Err(Error::Input {
                    path: p.clone(),
                    msg: "holds a shard of a different run (controller, objects, seed, trials or env config differ): choose another --out".into(),
                });
            }
            Err(e) => note = Some(format!("redoing shard {shard}: {e}")),
        }
    }
    let resumed = done.len();
    let todo: Vec<u64> = {
        let have: std::collections::HashSet<u64> = done.iter().map(|t| t.trial).collect();
        ids.iter().copied().filter(|t| !have.contains(t)).collect()
    };
    let bank = Arc::new(ModelBank::for_robot(
        spec.objects.clone(),
        Default::default(),
        &spec.env_config.robot,
    )?);
    let runner = TrialRunner {
        env_config: Arc::new(spec.env_config.clone()),
        bank,
        guidance,
        factory,
        point_cloud: spec.point_cloud,
        seed: spec.seed,
        trials_per_object: spec.trials_per_object,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(spec.threads)
        .build()
        .map_err(|e| Error::Other(format!("thread pool: {e}")))?;
    let total = ids.len();
    let counter = std::sync::atomic::AtomicUsize::new(resumed);
    progress(resumed, total);
    let save = |trials: &[TrialRecord], complete: bool| -> fastgrasp_core::Result<()> {
        if let Some(p) = &path {
            let f = ShardFile {
                header: header.clone(),
                shard,
                trials: trials.to_vec(),
                complete,
            };
            f.save(p)?;
        }
        Ok(())
    };
    let chunk = spec.checkpoint_every.max(1);
    for part in todo.chunks(chunk) {
        let recs: Vec<fastgrasp_core::Result<TrialRecord>> = pool.install(|| {
            part.par_iter()
                .map(|&t| {
                    let r = runner.run(t);
                    let d = counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    progress(d, total);
                    r
                })
                .collect()
        });
        for r in recs {
            done.push(r?);
        }
        done.sort_by_key(|t| t.trial);
        let complete = done.len() == total;
        save(&done, complete)?;
    }
    if todo.is_empty() {
        save(&done, true)?;
    }
    let file = ShardFile {
        header,
        shard,
        trials: done,
        complete: true,
    };
    Ok(ShardRun {
        file,
        path,
        resumed,
        ran: todo.len(),
        note,
    })
}

/// Aggregate the trials of one run (a whole run, a shard, or a merged union).
pub fn report_of(header: &RunHeader, trials: &[TrialRecord]) -> Report {
    aggregate(
        &header.controller,
        header.point_cloud.as_str(),
        &header.objects_source,
        &header.objects,
        header.seed,
        header.trials_per_object,
        trials,
        &header.bootstrap,
    )
}

/// Merge every `shard-*.json` in `dirs` into the report of the whole run; errors on missing,
/// unfinished, duplicated or foreign shards.
pub fn merge_dirs(dirs: &[PathBuf]) -> fastgrasp_core::Result<(RunHeader, Report)> {
    let (header, trials) = load_run(dirs)?;
    let report = report_of(&header, &trials);
    Ok((header, report))
}

/// The header and every trial record (ascending by id) of the complete run whose shard files
/// are in `dirs` (folders or files); errors name a missing, unfinished or foreign shard.
pub fn load_run(dirs: &[PathBuf]) -> fastgrasp_core::Result<(RunHeader, Vec<TrialRecord>)> {
    let names = shard_files(dirs)?;
    let files: Vec<ShardFile> = names
        .iter()
        .map(|p| ShardFile::load(p))
        .collect::<fastgrasp_core::Result<_>>()?;
    union_of_shards(&files, &names)
}
