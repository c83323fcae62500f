//! Shard result files: the run header (everything that determines the trials' outcomes), the
//! shard spec and its trial records. Written atomically (temporary file + rename) after every
//! chunk of trials, so an interrupted run resumes from what it finished; a truncated or
//! foreign file is detected on load.

use std::path::{Path, PathBuf};

use fastgrasp_core::Error;

use crate::report::ObjectInfo;
use crate::shard::ShardSpec;
use crate::stats::BootstrapConfig;
use crate::trial::TrialRecord;
use fastgrasp_core::CloudKind;

/// File format version.
pub const FORMAT: u32 = 1;

/// Everything that determines a run's trial outcomes and aggregation; shards merge only when
/// their headers are equal.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunHeader {
    pub format: u32,
    pub controller: String,
    pub controller_params: serde_json::Value,
    /// Name of the guidance provider (`"heuristic"`, ...).
    pub guidance: String,
    pub point_cloud: CloudKind,
    /// The `--objects` argument.
    pub objects_source: String,
    pub objects: Vec<ObjectInfo>,
    pub trials_per_object: u32,
    pub seed: u64,
    /// The full env configuration (limits, detectors, randomization), as JSON.
    pub env_config: serde_json::Value,
    pub bootstrap: BootstrapConfig,
}

impl RunHeader {
    /// Total number of trials of the run.
    pub fn total_trials(&self) -> u64 {
        self.objects.len() as u64 * self.trials_per_object as u64
    }
}

/// One shard's results (complete or in progress).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShardFile {
    pub header: RunHeader,
    pub shard: ShardSpec,
    /// Finished trials, ascending by id.
    pub trials: Vec<TrialRecord>,
    /// Every trial of the shard is in `trials`.
    pub complete: bool,
}

impl ShardFile {
    /// Save atomically.
    pub fn save(&self, path: &Path) -> fastgrasp_core::Result<()> {
        let bytes =
            serde_json::to_vec(self).map_err(|e| Error::Other(format!("serialize shard: {e}")))?;
        fastgrasp_core::write_atomic(path, &bytes)
    }

    /// Load a shard file; errors name the file and what is wrong with it.
    pub fn load(path: &Path) -> fastgrasp_core::Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        let f: ShardFile = serde_json::from_slice(&bytes).map_err(|e| Error::Input {
            path: path.into(),
            msg: format!("not a complete shard file ({e}); it was probably cut off: delete it to redo the shard"),
        })?;
        if f.header.format != FORMAT {
            return Err(Error::Input {
                path: path.into(),
                msg: format!("format {} (this build reads {FORMAT})", f.header.format),
            });
        }
        f.check(path)?;
        Ok(f)
    }

    /// Internal consistency: the trials belong to the shard, ascending, no duplicates, and
    /// `complete` means all of them.
    fn check(&self, path: &Path) -> fastgrasp_core::Result<()> {
        let expected = self.shard.trials(self.header.total_trials());
        let bad = |msg: String| {
            Err(Error::Input {
                path: path.into(),
                msg,
            })
        };
        if self.shard.count == 0 || self.shard.index >= self.shard.count {
            return bad(format!("invalid shard {}", self.shard));
        }
        let mut prev: Option<u64> = None;
        for t in &self.trials {
            if t.trial % self.shard.count as u64 != self.shard.index as u64
                || t.trial >= self.header.total_trials()
            {
                return bad(format!(
                    "trial {} does not belong to shard {}",
                    t.trial, self.shard
                ));
            }
            // The record's object and trial number are functions of its trial id (trial =
            // object × trials_per_object + k); a record that disagrees would be counted
            // under another object (or none) by the report.
            let per = self.header.trials_per_object.max(1) as u64;
            if t.object as u64 != t.trial / per || t.k as u64 != t.trial % per {
                return bad(format!(
                    "trial {} records object {} and k {}, but with {} trials per object it is \
                     object {} (of {}), k {}; the shard was edited or damaged: rerun `fastgrasp \
                     eval` for this shard",
                    t.trial,
                    t.object,
                    t.k,
                    per,
                    t.trial / per,
                    self.header.objects.len(),
                    t.trial % per
                ));
            }
            if prev.is_some_and(|p| p >= t.trial) {
                return bad("trials are not strictly ascending".into());
            }
            prev = Some(t.trial);
        }
        if self.complete && self.trials.len() != expected.len() {
            return bad(format!(
                "marked complete with {} of {} trials",
                self.trials.len(),
                expected.len()
            ));
        }
        Ok(())
    }
}

/// Every `shard-*.json` file in `dirs` (a path that is a file is taken as is), sorted.
pub fn shard_files(dirs: &[PathBuf]) -> fastgrasp_core::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for d in dirs {
        if d.is_file() {
            out.push(d.clone());
            continue;
        }
        let rd = std::fs::read_dir(d).map_err(|e| Error::io(d, e))?;
        for e in rd {
            let p = e.map_err(|e| Error::io(d, e))?.path();
            let n = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            if n.starts_with("shard-") && n.ends_with(".json") {
                out.push(p);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Check that `files` are all `N` complete shards of one run and return their union of trial
/// records (ascending by id) with the shared header.
pub fn union_of_shards(
    files: &[ShardFile],
    names: &[PathBuf],
) -> fastgrasp_core::Result<(RunHeader, Vec<TrialRecord>)> {
    let first = files.first().ok_or_else(|| {
        Error::config("merge", "no shard-*.json files found in the given folders")
    })?;
    let n = first.shard.count;
    let mut seen = vec![false; n as usize];
    for (f, p) in files.iter().zip(names) {
        if f.header != first.header {
            return Err(Error::Input {
                path: p.clone(),
                msg: format!(
                    "belongs to a different run than {} (controller, objects, seed, trials or env config differ)",
                    names[0].display()
                ),
            });
        }
        if f.shard.count != n {
            return Err(Error::Input {
                path: p.clone(),
                msg: format!(
                    "shard {} of a {}-way split, others are {n}-way",
                    f.shard, f.shard.count
                ),
            });
        }
        if !f.complete {
            return Err(Error::Input {
                path: p.clone(),
                msg: format!(
                    "shard {} is unfinished ({} trials): rerun it with the same command to resume",
                    f.shard,
                    f.trials.len()
                ),
            });
        }
        if std::mem::replace(&mut seen[f.shard.index as usize], true) {
            return Err(Error::Input {
                path: p.clone(),
                msg: format!("shard {} given twice", f.shard),
            });
        }
    }
    let missing: Vec<String> = seen
        .iter()
        .enumerate()
        .filter(|(_, s)| !**s)
        .map(|(i, _)| format!("{i}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(Error::config(
            "merge",
            format!("missing shards: {}", missing.join(", ")),
        ));
    }
    let mut all: Vec<TrialRecord> = files
        .iter()
        .flat_map(|f| f.trials.iter().cloned())
        .collect();
    all.sort_by_key(|t| t.trial);
    Ok((first.header.clone(), all))
}
