//! Aggregation of trial records (paper §V-A, Table I): per-object S.R. and HO.D., easy / hard
//! / average with 95 % intervals. Averages are object-weighted: every object counts once,
//! whatever its trial count (with equal trials per object this equals pooling the trials).
//!
//! HO.D. is averaged over *successful* trials (the paper reports it beside S.R. and writes
//! "-" where nothing succeeded): per object the mean over its successful trials, then the mean
//! over the objects that have one. `hod_contact_cm` does the same over every trial with hand
//! contact, as a diagnostic for methods that rarely succeed.

use std::collections::BTreeMap;

use fastgrasp_core::Difficulty;

use crate::stats::{BootstrapConfig, Z95, bootstrap_mean, mean, wilson};
use crate::trial::TrialRecord;

/// One evaluated object.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObjectInfo {
    pub id: String,
    pub difficulty: Difficulty,
    /// Resting height (`ObjectModel::dims_m[2]`, m); `None` in shard files written before it
    /// was recorded.
    #[serde(default)]
    pub height_m: Option<f64>,
}

/// Edges of the object-height bins of [`Report::by_height`] (cm): < 6, 6–9, 9–13, ≥ 13.
/// Chosen from the hand's geometry (docs/eval.md "S.R. by object height"): the level palm's
/// lower edge hangs 7.4 cm below its grasp centre, so objects under ≈ 9 cm cannot be
/// enveloped by a level side grasp with the approach axis horizontal.
pub const HEIGHT_BINS_CM: [f64; 3] = [6.0, 9.0, 13.0];

/// Success over the objects of one height bin.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HeightBin {
    /// Lower edge (cm, inclusive).
    pub lo_cm: f64,
    /// Upper edge (cm, exclusive); `None` = no upper edge.
    pub hi_cm: Option<f64>,
    pub objects: usize,
    pub trials: u64,
    pub successes: u64,
    /// Object-weighted success rate (0–1).
    pub sr: f64,
    /// Wilson 95 % interval over the pooled trials.
    pub sr_ci: [f64; 2],
}

/// Per-object result.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObjectResult {
    pub id: String,
    pub difficulty: Difficulty,
    /// Resting height (m), when known.
    #[serde(default)]
    pub height_m: Option<f64>,
    pub trials: u32,
    pub successes: u32,
    /// Success rate (0–1).
    pub sr: f64,
    /// Wilson 95 % interval of `sr`.
    pub sr_ci: [f64; 2],
    /// Mean HO.D. over successful trials (cm).
    pub hod_cm: Option<f64>,
    /// Mean HO.D. over trials with hand contact (cm).
    pub hod_contact_cm: Option<f64>,
    /// Episode end reasons and their counts.
    pub reasons: BTreeMap<String, u32>,
}

/// Aggregate over a group of objects (easy, hard, or all).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GroupResult {
    pub objects: usize,
    pub trials: u64,
    pub successes: u64,
    /// Object-weighted success rate (0–1).
    pub sr: f64,
    /// Wilson 95 % interval over the pooled trials.
    pub sr_ci: [f64; 2],
    /// Percentile-bootstrap 95 % interval over objects (accounts for between-object spread).
    pub sr_ci_boot: Option<[f64; 2]>,
    /// Object-weighted mean HO.D. over successful trials (cm); `None` without a success.
    pub hod_cm: Option<f64>,
    /// Bootstrap-over-objects 95 % interval of `hod_cm`.
    pub hod_ci: Option<[f64; 2]>,
    /// Objects that contribute to `hod_cm` (at least one success).
    pub hod_objects: usize,
    /// Object-weighted mean HO.D. over trials with contact (cm), diagnostic.
    pub hod_contact_cm: Option<f64>,
    /// End reasons over all trials of the group.
    pub reasons: BTreeMap<String, u64>,
}

/// The whole evaluation result.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Report {
    pub controller: String,
    pub point_cloud: String,
    pub objects_source: String,
    pub seed: u64,
    pub trials_per_object: u32,
    pub trials: u64,
    /// Trials whose controller produced a non-finite action.
    pub nan_actions: u64,
    pub easy: GroupResult,
    pub hard: GroupResult,
    pub average: GroupResult,
    /// S.R. per object-height bin ([`HEIGHT_BINS_CM`]); empty when heights are unknown.
    #[serde(default)]
    pub by_height: Vec<HeightBin>,
    pub per_object: Vec<ObjectResult>,
}

fn object_result(info: &ObjectInfo, trials: &[&TrialRecord]) -> ObjectResult {
    let n = trials.len() as u32;
    let k = trials.iter().filter(|t| t.success).count() as u32;
    let hod_s: Vec<f64> = trials
        .iter()
        .filter(|t| t.success)
        .filter_map(|t| t.hod_cm)
        .collect();
    let hod_c: Vec<f64> = trials.iter().filter_map(|t| t.hod_cm).collect();
    let mut reasons = BTreeMap::new();
    for t in trials {
        *reasons.entry(t.reason.clone()).or_insert(0) += 1;
    }
    ObjectResult {
        id: info.id.clone(),
        difficulty: info.difficulty,
        height_m: info.height_m,
        trials: n,
        successes: k,
        sr: if n > 0 { k as f64 / n as f64 } else { 0.0 },
        sr_ci: wilson(k as u64, n as u64, Z95),
        hod_cm: mean(&hod_s),
        hod_contact_cm: mean(&hod_c),
        reasons,
    }
}

fn group_result(
    objs: &[&ObjectResult],
    boot: &BootstrapConfig,
    seed: u64,
    stream: u64,
) -> GroupResult {
    let trials: u64 = objs.iter().map(|o| o.trials as u64).sum();
    let successes: u64 = objs.iter().map(|o| o.successes as u64).sum();
    let srs: Vec<f64> = objs.iter().map(|o| o.sr).collect();
    let hods: Vec<f64> = objs.iter().filter_map(|o| o.hod_cm).collect();
    let hodc: Vec<f64> = objs.iter().filter_map(|o| o.hod_contact_cm).collect();
    let mut reasons = BTreeMap::new();
    for o in objs {
        for (r, c) in &o.reasons {
            *reasons.entry(r.clone()).or_insert(0) += *c as u64;
        }
    }
    GroupResult {
        objects: objs.len(),
        trials,
        successes,
        sr: mean(&srs).unwrap_or(0.0),
        sr_ci: wilson(successes, trials, Z95),
        sr_ci_boot: bootstrap_mean(&srs, boot, seed, 2 * stream),
        hod_cm: mean(&hods),
        hod_ci: bootstrap_mean(&hods, boot, seed, 2 * stream + 1),
        hod_objects: hods.len(),
        hod_contact_cm: mean(&hodc),
        reasons,
    }
}

/// The bins of [`HEIGHT_BINS_CM`] as (lower cm, upper cm or `None` for the last), from 0.
pub fn height_bin_edges() -> Vec<(f64, Option<f64>)> {
    let mut edges = Vec::new();
    let mut lo = 0.0;
    for &e in &HEIGHT_BINS_CM {
        edges.push((lo, Some(e)));
        lo = e;
    }
    edges.push((lo, None));
    edges
}

/// Is a resting height of `height_m` (m) in the bin lo_cm ≤ h < hi_cm (cm; no upper bound for `None`)?
pub fn in_height_bin(height_m: f64, lo_cm: f64, hi_cm: Option<f64>) -> bool {
    let h = height_m * 100.0;
    h >= lo_cm && hi_cm.is_none_or(|hi| h < hi)
}

/// S.R. per height bin of [`HEIGHT_BINS_CM`] (object-weighted, Wilson over pooled trials);
/// empty if any object's height is unknown. Empty bins are kept (0 objects, S.R. 0).
pub fn height_bins(per_object: &[ObjectResult]) -> Vec<HeightBin> {
    if per_object.iter().any(|o| o.height_m.is_none()) {
        return Vec::new();
    }
    height_bin_edges()
        .into_iter()
        .map(|(lo_cm, hi_cm)| {
            let objs: Vec<&ObjectResult> = per_object
                .iter()
                .filter(|o| in_height_bin(o.height_m.unwrap_or(0.0), lo_cm, hi_cm))
                .collect();
            let trials: u64 = objs.iter().map(|o| o.trials as u64).sum();
            let successes: u64 = objs.iter().map(|o| o.successes as u64).sum();
            let srs: Vec<f64> = objs.iter().map(|o| o.sr).collect();
            HeightBin {
                lo_cm,
                hi_cm,
                objects: objs.len(),
                trials,
                successes,
                sr: mean(&srs).unwrap_or(0.0),
                sr_ci: wilson(successes, trials, Z95),
            }
        })
        .collect()
}

/// Aggregate `records` (any order; one per trial) over `objects`.
pub fn aggregate(
    controller: &str,
    point_cloud: &str,
    objects_source: &str,
    objects: &[ObjectInfo],
    seed: u64,
    trials_per_object: u32,
    records: &[TrialRecord],
    boot: &BootstrapConfig,
) -> Report {
    let mut by_obj: Vec<Vec<&TrialRecord>> = vec![Vec::new(); objects.len()];
    let mut sorted: Vec<&TrialRecord> = records.iter().collect();
    sorted.sort_by_key(|r| r.trial);
    for r in sorted {
        if r.object < objects.len() {
            by_obj[r.object].push(r);
        }
    }
    let per_object: Vec<ObjectResult> = objects
        .iter()
        .zip(&by_obj)
        .map(|(o, t)| object_result(o, t))
        .collect();
    let easy: Vec<&ObjectResult> = per_object
        .iter()
        .filter(|o| o.difficulty == Difficulty::Easy)
        .collect();
    let hard: Vec<&ObjectResult> = per_object
        .iter()
        .filter(|o| o.difficulty == Difficulty::Hard)
        .collect();
    let all: Vec<&ObjectResult> = per_object.iter().collect();
    Report {
        controller: controller.into(),
        point_cloud: point_cloud.into(),
        objects_source: objects_source.into(),
        seed,
        trials_per_object,
        trials: records.len() as u64,
        nan_actions: records.iter().filter(|r| r.nan_action).count() as u64,
        easy: group_result(&easy, boot, seed, 0),
        hard: group_result(&hard, boot, seed, 1),
        average: group_result(&all, boot, seed, 2),
        by_height: height_bins(&per_object),
        per_object,
    }
}

impl Report {
    /// The flat JSON summary of the CLI (fractions 0–1, cm).
    pub fn summary_json(&self) -> serde_json::Value {
        let g = |x: &GroupResult| (x.sr, x.sr_ci, x.sr_ci_boot, x.hod_cm, x.hod_ci);
        let (es, esc, esb, eh, ehc) = g(&self.easy);
        let (hs, hsc, hsb, hh, hhc) = g(&self.hard);
        let (as_, asc, asb, ah, ahc) = g(&self.average);
        serde_json::json!({
            "controller": self.controller, "pc": self.point_cloud, "objects": self.objects_source,
            "seed": self.seed, "trials_per_object": self.trials_per_object, "trials": self.trials,
            "easy_objects": self.easy.objects, "hard_objects": self.hard.objects,
            "easy_sr": es, "hard_sr": hs, "avg_sr": as_,
            "easy_sr_ci": esc, "hard_sr_ci": hsc, "avg_sr_ci": asc,
            "easy_sr_ci_boot": esb, "hard_sr_ci_boot": hsb, "avg_sr_ci_boot": asb,
            "easy_hod_cm": eh, "hard_hod_cm": hh, "avg_hod_cm": ah,
            "easy_hod_ci": ehc, "hard_hod_ci": hhc, "avg_hod_ci": ahc,
            "avg_hod_contact_cm": self.average.hod_contact_cm,
            "reasons": self.average.reasons, "nan_actions": self.nan_actions,
            "sr_by_height": self.by_height,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(trial: u64, object: usize, success: bool, hod: Option<f64>) -> TrialRecord {
        TrialRecord {
            trial,
            object,
            k: 0,
            success,
            reason: if success { "success" } else { "drop" }.into(),
            detail: String::new(),
            length: 10,
            hod_cm: hod,
            nan_action: false,
        }
    }

    /// Aggregate 2 trials per object, seed 0, default bootstrap.
    fn agg(objects: &[ObjectInfo], r: &[TrialRecord]) -> Report {
        aggregate(
            "t",
            "full",
            "x",
            objects,
            0,
            2,
            r,
            &BootstrapConfig::default(),
        )
    }

    #[test]
    fn averages_are_object_weighted_and_hod_uses_successes_only() {
        let objects = vec![
            ObjectInfo {
                id: "e0".into(),
                difficulty: Difficulty::Easy,
                height_m: None,
            },
            ObjectInfo {
                id: "e1".into(),
                difficulty: Difficulty::Easy,
                height_m: None,
            },
            ObjectInfo {
                id: "h0".into(),
                difficulty: Difficulty::Hard,
                height_m: None,
            },
        ];
        // e0: 2/2 (HO.D. 1, 3), e1: 1/2 (success 2, failure with contact 10), h0: 0/2.
        let r = vec![
            rec(0, 0, true, Some(1.0)),
            rec(1, 0, true, Some(3.0)),
            rec(2, 1, true, Some(2.0)),
            rec(3, 1, false, Some(10.0)),
            rec(4, 2, false, None),
            rec(5, 2, false, Some(4.0)),
        ];
        let rep = agg(&objects, &r);
        assert_eq!(rep.easy.sr, 0.75, "easy S.R. = mean(1.0, 0.5)");
        assert_eq!(rep.hard.sr, 0.0);
        assert!(
            (rep.average.sr - 0.5).abs() < 1e-15,
            "average S.R. = mean over 3 objects (1, 0.5, 0)"
        );
        assert_eq!(
            rep.easy.hod_cm,
            Some(2.0),
            "easy HO.D. = mean(mean(1,3), 2) over successes"
        );
        assert_eq!(
            rep.hard.hod_cm, None,
            "no success on hard: HO.D. undefined ('-')"
        );
        assert_eq!(rep.average.hod_cm, Some(2.0));
        assert_eq!(
            rep.per_object[1].hod_contact_cm,
            Some(6.0),
            "contact HO.D. of e1 = mean(2, 10)"
        );
        assert_eq!(rep.average.successes, 3);
        assert_eq!(rep.average.sr_ci, wilson(3, 6, Z95));
        assert!(rep.by_height.is_empty(), "no heights known: no height bins");
    }

    #[test]
    fn height_bins_split_objects_at_6_9_13_cm() {
        let obj = |id: &str, h: f64| ObjectInfo {
            id: id.into(),
            difficulty: Difficulty::Easy,
            height_m: Some(h),
        };
        // 3 cm (0/2), 5.99 cm (2/2), 9 cm (1/2: the 9 cm edge belongs to 9–13), 20 cm (2/2).
        let objects = vec![
            obj("a", 0.03),
            obj("b", 0.0599),
            obj("c", 0.09),
            obj("d", 0.20),
        ];
        let r = vec![
            rec(0, 0, false, None),
            rec(1, 0, false, None),
            rec(2, 1, true, Some(1.0)),
            rec(3, 1, true, Some(1.0)),
            rec(4, 2, true, Some(1.0)),
            rec(5, 2, false, None),
            rec(6, 3, true, Some(1.0)),
            rec(7, 3, true, Some(1.0)),
        ];
        let rep = agg(&objects, &r);
        let b = &rep.by_height;
        assert_eq!(b.len(), 4, "bins < 6, 6–9, 9–13, ≥ 13 cm");
        assert_eq!(
            (b[0].objects, b[0].successes, b[0].sr),
            (2, 2, 0.5),
            "< 6 cm: a and b"
        );
        assert_eq!(
            (b[1].objects, b[1].trials, b[1].sr),
            (0, 0, 0.0),
            "6–9 cm: empty"
        );
        assert_eq!((b[2].objects, b[2].sr), (1, 0.5), "9–13 cm: c");
        assert_eq!(
            (b[3].hi_cm, b[3].sr),
            (None, 1.0),
            "≥ 13 cm: d, no upper edge"
        );
        assert_eq!(b[0].sr_ci, wilson(2, 4, Z95));
        assert_eq!(rep.per_object[3].height_m, Some(0.20));
    }
}
