//! Table runners: the variants of a paper table, each a preset naming a controller (and its
//! settings), run through the harness and rendered beside the paper's figures — labelled as
//! different simulators (paper: Isaac Sim; here: MuJoCo 3.17).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::report::{GroupResult, Report};

/// `configs/tables.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct TablesConfig {
    pub table1: Table1Config,
    pub table2: Table2Config,
    /// The shared training budget of the rows that name a `preset` (`fastgrasp tables train`).
    pub train: TablesTrainConfig,
}

/// `[train]`: every learned row that names a `preset` is trained with the same budget
/// (issue 24 item 4: "each trained with the same recipe and budget") by `fastgrasp tables
/// train`, into `<runs>/<preset stem>`, and its checkpoint at `iterations` is copied to
/// `<shipped>/<preset stem>` (weights and normalisers, no optimiser state), which the table
/// runners read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TablesTrainConfig {
    /// Run folders (resumable; not shipped).
    pub runs: PathBuf,
    /// Shipped folders, one per preset: `checkpoints/iter_<iterations>`, `preset.toml`,
    /// `metrics.csv`, `reward_curve.png`, `summary.json`.
    pub shipped: PathBuf,
    /// PPO iterations of every row (each = the preset's `num_envs` × `num_steps` env steps).
    pub iterations: usize,
    /// Env worker threads of each run (results depend on the seed, not on this).
    pub threads: usize,
}

impl Default for TablesTrainConfig {
    fn default() -> Self {
        TablesTrainConfig {
            runs: "runs/tables".into(),
            shipped: "models/tables".into(),
            iterations: 50,
            threads: 2,
        }
    }
}

impl TablesTrainConfig {
    /// The folder name of a preset: its file stem (`configs/train/wo-gdc.toml` → `wo-gdc`).
    pub fn stem(preset: &Path) -> fastgrasp_core::Result<String> {
        preset
            .file_stem()
            .and_then(|s| s.to_str())
            .filter(|s| !s.is_empty())
            .map(str::to_string)
            .ok_or_else(|| {
                fastgrasp_core::Error::Other(format!(
                    "tables config: preset `{}` has no file name; name a TOML file such as \
                     configs/train/wo-gdc.toml",
                    preset.display()
                ))
            })
    }

    /// The shipped folder a preset's row reads.
    pub fn shipped_dir(&self, preset: &Path) -> fastgrasp_core::Result<PathBuf> {
        Ok(self.shipped.join(Self::stem(preset)?))
    }

    /// The run folder a preset trains in.
    pub fn run_dir(&self, preset: &Path) -> fastgrasp_core::Result<PathBuf> {
        Ok(self.runs.join(Self::stem(preset)?))
    }

    /// The checkpoint folder name at the budget (`iter_000050`).
    pub fn checkpoint_name(&self) -> String {
        format!("iter_{:06}", self.iterations)
    }
}

impl TablesConfig {
    /// Parse TOML (every key optional) and check the rows.
    pub fn from_toml_str(s: &str) -> fastgrasp_core::Result<Self> {
        let c: TablesConfig = toml::from_str(s)
            .map_err(|e| fastgrasp_core::Error::Other(format!("invalid tables config: {e}")))?;
        c.validate()?;
        Ok(c)
    }

    fn validate(&self) -> fastgrasp_core::Result<()> {
        let bad = |m: String| Err(fastgrasp_core::Error::Other(format!("tables config: {m}")));
        if self.train.iterations == 0 {
            return bad(
                "[train] iterations must be ≥ 1 (the shared PPO budget of every row)".into(),
            );
        }
        for r in &self.table1.rows {
            if r.ckpt.is_some() && r.preset.is_some() {
                return bad(format!(
                    "row `{}` names both `ckpt` and `preset`; keep one (`preset` = trained by \
                     `fastgrasp tables train` with the shared budget)",
                    r.method
                ));
            }
        }
        for r in &self.table2.rows {
            match (&r.ckpt, &r.preset) {
                (Some(_), Some(_)) => {
                    return bad(format!(
                        "row `{}` names both `ckpt` and `preset`; keep one",
                        r.label
                    ));
                }
                (None, None) => {
                    return bad(format!(
                        "row `{}` names neither `ckpt` nor `preset`; an ablation is a trained policy",
                        r.label
                    ));
                }
                _ => {}
            }
        }
        // Two presets may not share a folder name.
        let mut seen: std::collections::BTreeMap<String, &Path> = Default::default();
        for p in self.presets() {
            let stem = TablesTrainConfig::stem(p)?;
            if let Some(q) = seen.insert(stem.clone(), p)
                && q != p
            {
                return bad(format!(
                    "presets `{}` and `{}` share the folder name `{stem}`; rename one",
                    q.display(),
                    p.display()
                ));
            }
        }
        Ok(())
    }

    /// The presets of the learned rows, in order (Table I's rows, then Table II's), each once.
    pub fn presets(&self) -> Vec<&Path> {
        let mut out: Vec<&Path> = Vec::new();
        let all = self
            .table1
            .rows
            .iter()
            .filter_map(|r| r.preset.as_deref())
            .chain(self.table2.rows.iter().filter_map(|r| r.preset.as_deref()));
        for p in all {
            if !out.contains(&p) {
                out.push(p);
            }
        }
        out
    }

    /// The checkpoint folder a row reads: its `ckpt`, or its preset's shipped folder.
    pub fn row_checkpoint(
        &self,
        ckpt: Option<&Path>,
        preset: Option<&Path>,
    ) -> fastgrasp_core::Result<Option<PathBuf>> {
        match (ckpt, preset) {
            (Some(c), _) => Ok(Some(c.to_path_buf())),
            (None, Some(p)) => Ok(Some(
                self.train
                    .shipped_dir(p)?
                    .join("checkpoints")
                    .join(self.train.checkpoint_name()),
            )),
            (None, None) => Ok(None),
        }
    }
}

/// Table I: methods × {full, partial} point cloud × {easy, hard, average}.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Table1Config {
    /// `--objects` of every run.
    pub objects: String,
    pub trials_per_object: u32,
    pub seed: u64,
    /// Overrides of the env config (m/s, rad/s, s); `None` keeps the default.
    pub max_forward_speed: Option<f64>,
    pub max_yaw_rate: Option<f64>,
    pub time_limit_s: Option<f64>,
    /// The rows, in order.
    pub rows: Vec<Table1Row>,
}

impl Default for Table1Config {
    fn default() -> Self {
        Table1Config {
            objects: "test".into(),
            trials_per_object: 5,
            seed: 0,
            max_forward_speed: None,
            max_yaw_rate: None,
            time_limit_s: None,
            rows: vec![Table1Row {
                method: "Burgess et al.".into(),
                controller: "burgess".into(),
                ckpt: None,
                preset: None,
                paper: Some("burgess".into()),
            }],
        }
    }
}

/// One method of Table I.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table1Row {
    /// Row label.
    pub method: String,
    /// `--controller` of the runs (ignored when `ckpt` is given).
    #[serde(default)]
    pub controller: String,
    /// A learned policy's checkpoint or run folder (`fastgrasp train`); its preset gives the
    /// env config and the grasp pipeline. A missing folder skips the row ("not trained").
    #[serde(default)]
    pub ckpt: Option<std::path::PathBuf>,
    /// A training preset instead of `ckpt`: the row reads its checkpoint at the shared budget
    /// (`[train]`), trained by `fastgrasp tables train`.
    #[serde(default)]
    pub preset: Option<std::path::PathBuf>,
    /// Key of the paper's row to print beside it (`burgess`, `os`, `ts_fs`, `ours`).
    pub paper: Option<String>,
}

/// The paper's Table I: (key, label, full [easy, hard, avg] (S.R. %, HO.D. cm), partial [...]);
/// `None` HO.D. is the paper's "-".
pub type PaperCell = (f64, Option<f64>);
pub const PAPER_TABLE1: [(&str, &str, [PaperCell; 3], [PaperCell; 3]); 4] = [
    (
        "burgess",
        "Burgess et al.",
        [(10.11, Some(7.58)), (5.33, Some(8.11)), (8.31, Some(7.78))],
        [(10.11, Some(7.58)), (5.33, Some(8.11)), (8.31, Some(7.78))],
    ),
    (
        "os",
        "One-Stage (OS)",
        [(3.13, Some(7.38)), (2.87, Some(7.72)), (3.03, Some(7.51))],
        [(0.0, None), (0.0, None), (0.0, None)],
    ),
    (
        "ts_fs",
        "TS + FS",
        [
            (52.43, Some(1.95)),
            (24.60, Some(3.11)),
            (41.99, Some(2.39)),
        ],
        [(0.0, None), (0.0, None), (0.0, None)],
    ),
    (
        "ours",
        "Ours (TS + ES)",
        [
            (59.50, Some(1.62)),
            (34.42, Some(1.73)),
            (50.09, Some(1.668)),
        ],
        [
            (47.17, Some(2.67)),
            (24.09, Some(3.97)),
            (38.51, Some(3.21)),
        ],
    ),
];

fn ours(g: &GroupResult) -> String {
    let hod = g
        .hod_cm
        .map(|h| format!("{h:.2}"))
        .unwrap_or_else(|| "-".into());
    format!("{:.2} ({hod})", 100.0 * g.sr)
}

fn paper(c: &PaperCell) -> String {
    let hod = c.1.map(|h| format!("{h}")).unwrap_or_else(|| "-".into());
    format!("{} ({hod})", c.0)
}

/// Render Table I: for each row, our figures (full, partial) and, under them, the paper's.
/// `runs[i] = (row, full-cloud report, partial-cloud report)`.
pub fn table1_with_paper(runs: &[(Table1Row, Report, Report)]) -> String {
    let mut s = String::from(
        "S.R. (%) and, in parentheses, HO.D. (cm) of held-out objects. **ours** = this project (MuJoCo 3.17, \
         procedural objects); **paper** = FastGrasp Table I (Isaac Sim, 10 × 500 trials per object). \
         Different simulators and object sets: compare trends, not digits.\n\n",
    );
    s += "| Method | source | Full: Easy | Full: Hard | Full: Average | Partial: Easy | Partial: Hard | Partial: Average | trials/object |\n";
    s += "|---|---|---|---|---|---|---|---|---|\n";
    for (row, full, part) in runs {
        s += &format!(
            "| {} | ours | {} | {} | {} | {} | {} | {} | {} |\n",
            row.method,
            ours(&full.easy),
            ours(&full.hard),
            ours(&full.average),
            ours(&part.easy),
            ours(&part.hard),
            ours(&part.average),
            full.trials_per_object
        );
        s += &format!(
            "| | 95 % S.R. | [{:.2}, {:.2}] | [{:.2}, {:.2}] | [{:.2}, {:.2}] | [{:.2}, {:.2}] | [{:.2}, {:.2}] | [{:.2}, {:.2}] | |\n",
            100.0 * full.easy.sr_ci[0],
            100.0 * full.easy.sr_ci[1],
            100.0 * full.hard.sr_ci[0],
            100.0 * full.hard.sr_ci[1],
            100.0 * full.average.sr_ci[0],
            100.0 * full.average.sr_ci[1],
            100.0 * part.easy.sr_ci[0],
            100.0 * part.easy.sr_ci[1],
            100.0 * part.hard.sr_ci[0],
            100.0 * part.hard.sr_ci[1],
            100.0 * part.average.sr_ci[0],
            100.0 * part.average.sr_ci[1],
        );
        if let Some(p) = row
            .paper
            .as_deref()
            .and_then(|k| PAPER_TABLE1.iter().find(|r| r.0 == k))
        {
            s += &format!(
                "| | paper | {} | {} | {} | {} | {} | {} | 5000 |\n",
                paper(&p.2[0]),
                paper(&p.2[1]),
                paper(&p.2[2]),
                paper(&p.3[0]),
                paper(&p.3[1]),
                paper(&p.3[2])
            );
        }
    }
    s
}

/// Table II: ablations of the learned policy (full cloud), easy / hard / average.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Table2Config {
    /// `--objects` of every run.
    pub objects: String,
    pub trials_per_object: u32,
    pub seed: u64,
    /// The rows, in order (paper order: nine reward terms, R_tactile, Tactile_obs, GDC+GWC,
    /// GDC, GWC, Ours).
    pub rows: Vec<Table2Row>,
}

impl Default for Table2Config {
    fn default() -> Self {
        Table2Config {
            objects: "test".into(),
            trials_per_object: 5,
            seed: 0,
            rows: Vec::new(),
        }
    }
}

/// One ablation of Table II.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table2Row {
    /// Row label (`w/o R_radius`, ...).
    pub label: String,
    /// The ablation's checkpoint or run folder; a missing folder is reported as not trained.
    #[serde(default)]
    pub ckpt: Option<std::path::PathBuf>,
    /// A training preset instead of `ckpt` (as in Table I).
    #[serde(default)]
    pub preset: Option<std::path::PathBuf>,
    /// Key of the paper's column ([`PAPER_TABLE2`]).
    pub paper: Option<String>,
}

/// The paper's Table II: (key, label, [easy, hard, average] (S.R. %, HO.D. cm)).
pub const PAPER_TABLE2: [(&str, &str, [PaperCell; 3]); 15] = [
    (
        "radius",
        "w/o R_radius",
        [(0.0, None), (0.0, None), (0.0, None)],
    ),
    (
        "move",
        "w/o R_move",
        [(0.0, None), (0.0, None), (0.0, None)],
    ),
    ("ori", "w/o R_ori", [(0.0, None), (0.0, None), (0.0, None)]),
    (
        "height",
        "w/o R_height",
        [
            (32.11, Some(2.86)),
            (22.67, Some(2.49)),
            (28.57, Some(2.72)),
        ],
    ),
    (
        "pregrasp",
        "w/o R_pre-grasp",
        [(0.0, None), (0.0, None), (0.0, None)],
    ),
    (
        "hand",
        "w/o R_hand",
        [(0.0, None), (0.0, None), (0.0, None)],
    ),
    (
        "reach",
        "w/o R_reach",
        [(0.0, None), (0.0, None), (0.0, None)],
    ),
    (
        "stable",
        "w/o R_stable",
        [
            (43.51, Some(2.57)),
            (18.51, Some(2.35)),
            (34.13, Some(2.49)),
        ],
    ),
    (
        "action",
        "w/o R_action",
        [
            (60.83, Some(1.72)),
            (28.81, Some(1.28)),
            (48.82, Some(1.56)),
        ],
    ),
    (
        "tactile",
        "w/o R_tactile",
        [
            (47.80, Some(1.64)),
            (23.08, Some(1.76)),
            (38.53, Some(1.69)),
        ],
    ),
    (
        "tactile_obs",
        "w/o Tactile_obs",
        [
            (43.33, Some(2.62)),
            (19.64, Some(2.61)),
            (34.44, Some(2.62)),
        ],
    ),
    (
        "gdc_gwc",
        "w/o GDC+GWC",
        [(0.0, None), (0.0, None), (0.0, None)],
    ),
    (
        "gdc",
        "w/o GDC",
        [
            (43.52, Some(1.67)),
            (19.64, Some(2.61)),
            (34.57, Some(2.02)),
        ],
    ),
    (
        "gwc",
        "w/o GWC",
        [(18.90, Some(4.99)), (7.04, Some(3.76)), (14.45, Some(4.53))],
    ),
    (
        "ours",
        "Ours",
        [
            (59.50, Some(1.62)),
            (34.42, Some(1.73)),
            (50.09, Some(1.668)),
        ],
    ),
];

/// Render Table II: per row our figures with Wilson intervals (or "not trained") and, under
/// them, the paper's. `runs[i] = (row, report if the ablation's checkpoint exists)`.
pub fn table2_with_paper(runs: &[(Table2Row, PathBuf, Option<Report>)]) -> String {
    let mut s = String::from(
        "Ablations: S.R. (%) and, in parentheses, HO.D. (cm) on held-out objects, full cloud. \
         **ours** = this project (MuJoCo 3.17, procedural objects); **paper** = FastGrasp Table II \
         (Isaac Sim, 10 × 500 trials per object). Different simulators: compare trends, not digits.\n\n",
    );
    s += "| w/o | source | Easy | Hard | Average | 95 % S.R. (average) | trials/object |\n";
    s += "|---|---|---|---|---|---|---|\n";
    for (row, ckpt, rep) in runs {
        match rep {
            Some(r) => {
                s += &format!(
                    "| {} | ours | {} | {} | {} | [{:.2}, {:.2}] | {} |\n",
                    row.label,
                    ours(&r.easy),
                    ours(&r.hard),
                    ours(&r.average),
                    100.0 * r.average.sr_ci[0],
                    100.0 * r.average.sr_ci[1],
                    r.trials_per_object
                );
            }
            None => {
                s += &format!(
                    "| {} | ours | not trained (`{}` missing) | | | | |\n",
                    row.label,
                    ckpt.display()
                );
            }
        }
        if let Some(p) = row
            .paper
            .as_deref()
            .and_then(|k| PAPER_TABLE2.iter().find(|r| r.0 == k))
        {
            s += &format!(
                "| | paper | {} | {} | {} | | 5000 |\n",
                paper(&p.2[0]),
                paper(&p.2[1]),
                paper(&p.2[2])
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_config_round_trips_through_toml_and_paper_rows_are_complete() {
        let c = TablesConfig::default();
        let t = toml::to_string(&c).unwrap();
        let back: TablesConfig = toml::from_str(&t).unwrap();
        assert_eq!(c, back);
        // The paper's averages are the object-weighted (60/36) means of easy and hard S.R.
        for (k, _, full, _) in PAPER_TABLE1 {
            let avg = (60.0 * full[0].0 + 36.0 * full[1].0) / 96.0;
            assert!(
                (avg - full[2].0).abs() < 0.8,
                "{k}: (60·easy + 36·hard)/96 = {avg:.2}, paper {}",
                full[2].0
            );
        }
    }

    #[test]
    fn the_shipped_tables_config_parses_and_names_every_paper_column() {
        let text = include_str!("../../../configs/tables.toml");
        let c = TablesConfig::from_toml_str(text).unwrap();
        // The paper's four methods, ours trained on partial clouds, and the shipped policy.
        assert_eq!(c.table1.rows.len(), 6);
        // Every learned row of the paper's tables is trained with the shared budget: a preset
        // that exists, never a hand-picked checkpoint (the shipped policy's row is extra).
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        for r in &c.table1.rows {
            match (&r.preset, &r.ckpt) {
                (Some(p), None) => assert!(root.join(p).is_file(), "{}", p.display()),
                (None, Some(ck)) => assert!(
                    r.paper.is_none() && root.join(ck).is_dir(),
                    "`{}`: a checkpoint row is beside the paper's rows, not one of them",
                    r.method
                ),
                (None, None) => assert!(!r.controller.is_empty(), "{}", r.method),
                _ => unreachable!("validated"),
            }
        }
        for r in &c.table2.rows {
            let p = r
                .preset
                .as_ref()
                .unwrap_or_else(|| panic!("`{}` has no preset", r.label));
            assert!(root.join(p).is_file(), "{}", p.display());
        }
        // Ours is one run shared by both tables.
        let ours1 = c
            .table1
            .rows
            .iter()
            .find(|r| r.paper.as_deref() == Some("ours"))
            .unwrap();
        let ours2 = c
            .table2
            .rows
            .iter()
            .find(|r| r.paper.as_deref() == Some("ours"))
            .unwrap();
        assert_eq!(ours1.preset, ours2.preset);
        assert_eq!(
            c.presets().len(),
            3 + 15,
            "OS, TS+FS, ours-partial and Table II's 15"
        );
        let keys: Vec<&str> = c
            .table2
            .rows
            .iter()
            .filter_map(|r| r.paper.as_deref())
            .collect();
        for (k, _, _) in PAPER_TABLE2 {
            assert!(keys.contains(&k), "table2 has no row for the paper's `{k}`");
        }
    }

    #[test]
    fn table2_paper_columns_are_complete_and_missing_runs_say_so() {
        assert_eq!(PAPER_TABLE2.len(), 15);
        let keys: std::collections::BTreeSet<&str> = PAPER_TABLE2.iter().map(|r| r.0).collect();
        assert_eq!(keys.len(), 15, "duplicate keys");
        // The paper's average of the w/o R_tactile column: (60·47.80 + 36·23.08)/96 = 38.53.
        let t = PAPER_TABLE2.iter().find(|r| r.0 == "tactile").unwrap();
        let avg = (60.0 * t.2[0].0 + 36.0 * t.2[1].0) / 96.0;
        assert!((avg - t.2[2].0).abs() < 0.01, "{avg}");
        let row = Table2Row {
            label: "w/o Tactile_obs".into(),
            ckpt: Some("runs/none".into()),
            preset: None,
            paper: Some("tactile_obs".into()),
        };
        let md = table2_with_paper(&[(row, "runs/none".into(), None)]);
        assert!(md.contains("not trained (`runs/none` missing)"), "{md}");
        assert!(md.contains("43.33 (2.62)"), "{md}");
    }

    #[test]
    fn rows_resolve_to_the_budget_checkpoint_and_bad_rows_are_refused() {
        let c = TablesConfig::from_toml_str(
            "[train]\niterations = 40\nshipped = \"m/t\"\n[[table2.rows]]\nlabel = \"w/o GDC\"\n\
             preset = \"configs/train/wo-gdc.toml\"\n",
        )
        .unwrap();
        let r = &c.table2.rows[0];
        assert_eq!(
            c.row_checkpoint(r.ckpt.as_deref(), r.preset.as_deref())
                .unwrap(),
            Some(PathBuf::from("m/t/wo-gdc/checkpoints/iter_000040"))
        );
        assert_eq!(c.presets(), vec![Path::new("configs/train/wo-gdc.toml")]);
        for (toml, needle) in [
            ("[[table2.rows]]\nlabel = \"x\"\n", "neither"),
            (
                "[[table2.rows]]\nlabel = \"x\"\nckpt = \"a\"\npreset = \"b.toml\"\n",
                "both",
            ),
            ("[train]\niterations = 0\n", "iterations"),
            (
                "[[table2.rows]]\nlabel = \"x\"\npreset = \"a/p.toml\"\n\
                 [[table2.rows]]\nlabel = \"y\"\npreset = \"b/p.toml\"\n",
                "share the folder name `p`",
            ),
        ] {
            let e = TablesConfig::from_toml_str(toml).unwrap_err().to_string();
            assert!(e.contains(needle), "{toml}: {e}");
        }
    }
}
