//! Reach coverage of an object set: for each object, how many of its synthesized (validated)
//! grasps the whole-body reachability check (`fastgrasp_env::reach`) accepts with the object
//! resting at the centre of the scene's placement ranges, over several object yaws; summed per
//! object-height bin ([`crate::report::HEIGHT_BINS_CM`]). `fastgrasp grasp reach --dataset`.

use fastgrasp_core::HAND_DOF;
use std::collections::BTreeMap;

use fastgrasp_core::{Difficulty, ObjectModel};
use fastgrasp_env::{EnvConfig, GraspPose, ModelBank, ReachParams, Reacher};
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::Serialize;

use crate::report::{height_bin_edges, in_height_bin};

/// One grasp in the object frame: palm origin (m), palm → object rotation, hand joints (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectGrasp {
    pub pos: Vector3<f64>,
    pub rot: Matrix3<f64>,
    pub qpos: [f64; HAND_DOF],
}

/// Coverage of one object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObjectCoverage {
    pub id: String,
    pub difficulty: Difficulty,
    /// Resting height (m).
    pub height_m: f64,
    /// Grasps checked (validated grasps of the dataset).
    pub grasps: usize,
    /// Object yaws tried (rad).
    pub yaws: usize,
    /// Grasps reachable at yaw 0.
    pub reachable_at_yaw0: usize,
    /// (grasp, yaw) pairs reachable.
    pub reachable_pairs: usize,
    /// Yaws at which at least one grasp is reachable.
    pub yaws_covered: usize,
    /// Verdict counts over all (grasp, yaw) pairs.
    pub verdicts: BTreeMap<String, usize>,
    /// Counts of the first unintended contact of the refused pairs (`"finger-table"`,
    /// `"arm-table (link2_col_b, table_top)"` …; depths dropped).
    pub contacts: BTreeMap<String, usize>,
}

impl ObjectCoverage {
    /// At least one grasp reachable at some yaw.
    pub fn covered(&self) -> bool {
        self.yaws_covered > 0
    }
}

/// Coverage summed over the objects of one height bin.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoverageBin {
    pub lo_cm: f64,
    pub hi_cm: Option<f64>,
    pub objects: usize,
    /// Objects with ≥ 1 reachable grasp at some yaw.
    pub covered: usize,
    /// Objects with ≥ 1 reachable grasp at yaw 0.
    pub covered_at_yaw0: usize,
    /// Mean over objects of the fraction of yaws with ≥ 1 reachable grasp.
    pub yaw_coverage: f64,
}

/// The set's coverage.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Coverage {
    pub objects: Vec<ObjectCoverage>,
    pub by_height: Vec<CoverageBin>,
    pub covered: usize,
    pub covered_at_yaw0: usize,
    pub yaw_coverage: f64,
    pub grasps: usize,
    pub reachable_pairs: usize,
    /// Object placement used: x, y (m), table top (m).
    pub placement: [f64; 3],
}

/// Evenly spaced yaws over one turn (rad), starting at 0.
pub fn yaw_grid(n: usize) -> Vec<f64> {
    (0..n.max(1))
        .map(|k| k as f64 * std::f64::consts::TAU / n.max(1) as f64)
        .collect()
}

/// Reach coverage of one object: its grasps placed on the object resting at the centre of the
/// scene ranges (table top at the middle of `scene.table_height`) at each of `yaws`.
pub fn object_coverage(
    bank: &ModelBank,
    index: usize,
    cfg: &EnvConfig,
    grasps: &[ObjectGrasp],
    yaws: &[f64],
    params: &ReachParams,
) -> fastgrasp_core::Result<ObjectCoverage> {
    let object: &ObjectModel = bank.object(index);
    let scene = bank.scene(index)?;
    let [x, y, table_top] = placement(cfg);
    let mut reacher = Reacher::new(&scene, cfg, table_top, params.clone())?;
    let centre = Vector3::new(x, y, table_top + object.rest_z);
    let mut cov = ObjectCoverage {
        id: object.id.clone(),
        difficulty: object.difficulty,
        height_m: object.dims_m[2],
        grasps: grasps.len(),
        yaws: yaws.len(),
        reachable_at_yaw0: 0,
        reachable_pairs: 0,
        yaws_covered: 0,
        verdicts: BTreeMap::new(),
        contacts: BTreeMap::new(),
    };
    for (k, &yaw) in yaws.iter().enumerate() {
        let r_obj = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).into_inner();
        let mut any = false;
        for g in grasps {
            let pose = GraspPose {
                pos: centre + r_obj * g.pos,
                rot: r_obj * g.rot,
                qpos: g.qpos,
            };
            let r = reacher.check(&pose);
            *cov.verdicts.entry(r.verdict.as_str().into()).or_insert(0) += 1;
            if let Some(c) = &r.contact {
                let key = c.split(" mm").next().unwrap_or(c);
                let key =
                    key.trim_end_matches(|ch: char| ch.is_ascii_digit() || ch == '.' || ch == ' ');
                *cov.contacts.entry(key.to_string()).or_insert(0) += 1;
            }
            if r.reachable {
                any = true;
                cov.reachable_pairs += 1;
                if k == 0 {
                    cov.reachable_at_yaw0 += 1;
                }
            }
        }
        if any {
            cov.yaws_covered += 1;
        }
    }
    Ok(cov)
}

/// The object placement of the coverage check: x, y at the centre of the scene ranges, the table
/// top at the middle of its range (m).
pub fn placement(cfg: &EnvConfig) -> [f64; 3] {
    let s = &cfg.scene;
    [
        0.5 * (s.object_x[0] + s.object_x[1]),
        0.5 * (s.object_y[0] + s.object_y[1]),
        0.5 * (s.table_height[0] + s.table_height[1]),
    ]
}

/// Sum per-object coverage into the set's figures and height bins.
pub fn summarize(objects: Vec<ObjectCoverage>, cfg: &EnvConfig) -> Coverage {
    let frac = |o: &ObjectCoverage| o.yaws_covered as f64 / o.yaws.max(1) as f64;
    let mean = |v: &[f64]| {
        if v.is_empty() {
            0.0
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let mut by_height = Vec::new();
    for (lo_cm, hi_cm) in height_bin_edges() {
        let inb: Vec<&ObjectCoverage> = objects
            .iter()
            .filter(|o| in_height_bin(o.height_m, lo_cm, hi_cm))
            .collect();
        by_height.push(CoverageBin {
            lo_cm,
            hi_cm,
            objects: inb.len(),
            covered: inb.iter().filter(|o| o.covered()).count(),
            covered_at_yaw0: inb.iter().filter(|o| o.reachable_at_yaw0 > 0).count(),
            yaw_coverage: mean(&inb.iter().map(|o| frac(o)).collect::<Vec<_>>()),
        });
    }
    Coverage {
        covered: objects.iter().filter(|o| o.covered()).count(),
        covered_at_yaw0: objects.iter().filter(|o| o.reachable_at_yaw0 > 0).count(),
        yaw_coverage: mean(&objects.iter().map(frac).collect::<Vec<_>>()),
        grasps: objects.iter().map(|o| o.grasps).sum(),
        reachable_pairs: objects.iter().map(|o| o.reachable_pairs).sum(),
        placement: placement(cfg),
        by_height,
        objects,
    }
}

/// The coverage as a Markdown table (per height bin, then the total).
pub fn coverage_markdown(c: &Coverage, title: &str) -> String {
    let mut s = format!(
        "# Reach coverage: {title}\n\nObject at x = {:.2} m, y = {:.2} m, table top {:.3} m; \
         a grasp counts when `fastgrasp_env::reach` accepts it (pre-grasp and grasp, no \
         unintended contact).\n\n| height | objects | covered (any yaw) | covered at yaw 0 | yaw coverage |\n|---|---|---|---|---|\n",
        c.placement[0], c.placement[1], c.placement[2]
    );
    for b in &c.by_height {
        let h = match b.hi_cm {
            Some(hi) => format!("{:.0}–{:.0} cm", b.lo_cm, hi),
            None => format!("≥ {:.0} cm", b.lo_cm),
        };
        s += &format!(
            "| {h} | {} | {} | {} | {:.1} % |\n",
            b.objects,
            b.covered,
            b.covered_at_yaw0,
            100.0 * b.yaw_coverage
        );
    }
    s += &format!(
        "| **all** | {} | **{}** | {} | {:.1} % |\n\nGrasps checked: {}; reachable (grasp, yaw) pairs: {}.\n",
        c.objects.len(),
        c.covered,
        c.covered_at_yaw0,
        100.0 * c.yaw_coverage,
        c.grasps,
        c.reachable_pairs
    );
    s += &uncovered_markdown(c);
    s
}

/// The objects with no grasp reachable at any yaw, and why: no validated grasp in the dataset,
/// or the refusal verdicts over their (grasp, yaw) pairs and the first unintended contacts.
fn uncovered_markdown(c: &Coverage) -> String {
    let missed: Vec<&ObjectCoverage> = c.objects.iter().filter(|o| !o.covered()).collect();
    if missed.is_empty() {
        return String::new();
    }
    let counts = |m: &BTreeMap<String, usize>| {
        let mut v: Vec<(&String, &usize)> = m.iter().filter(|(k, _)| *k != "reachable").collect();
        v.sort_by(|a, b| b.1.cmp(a.1).then(a.0.cmp(b.0)));
        if v.is_empty() {
            "–".to_string()
        } else {
            v.iter()
                .map(|(k, n)| format!("{k} {n}"))
                .collect::<Vec<_>>()
                .join(", ")
        }
    };
    let mut s = format!(
        "\n## Not covered ({} objects)\n\n| object | height | grasps | refusals over (grasp, yaw) pairs | first unintended contacts |\n|---|---|---|---|---|\n",
        missed.len()
    );
    for o in missed {
        let (why, contacts) = if o.grasps == 0 {
            (
                "no validated grasp in the dataset".to_string(),
                "–".to_string(),
            )
        } else {
            (counts(&o.verdicts), counts(&o.contacts))
        };
        s += &format!(
            "| {} | {:.1} cm | {} | {why} | {contacts} |\n",
            o.id,
            100.0 * o.height_m,
            o.grasps
        );
    }
    s
}

/// Per-object CSV: id, difficulty, height_cm, grasps, yaws, reachable_at_yaw0, reachable_pairs,
/// yaws_covered.
pub fn coverage_csv(c: &Coverage) -> String {
    let mut s = String::from(
        "id,difficulty,height_cm,grasps,yaws,reachable_at_yaw0,reachable_pairs,yaws_covered\n",
    );
    for o in &c.objects {
        s += &format!(
            "{},{:?},{:.2},{},{},{},{},{}\n",
            o.id,
            o.difficulty,
            o.height_m * 100.0,
            o.grasps,
            o.yaws,
            o.reachable_at_yaw0,
            o.reachable_pairs,
            o.yaws_covered
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn object(
        id: &str,
        grasps: usize,
        yaws_covered: usize,
        verdicts: &[(&str, usize)],
    ) -> ObjectCoverage {
        ObjectCoverage {
            id: id.into(),
            difficulty: Difficulty::Hard,
            height_m: 0.016,
            grasps,
            yaws: 8,
            reachable_at_yaw0: 0,
            reachable_pairs: yaws_covered,
            yaws_covered,
            verdicts: verdicts.iter().map(|(k, n)| (k.to_string(), *n)).collect(),
            contacts: [("finger-table".to_string(), 3)].into_iter().collect(),
        }
    }

    /// The report names each uncovered object with what refused it (most frequent first) and
    /// lists no covered object there.
    #[test]
    fn the_report_says_why_each_uncovered_object_is_not_covered() {
        let objects = vec![
            object(
                "rod_008",
                6,
                0,
                &[
                    ("pregrasp_collision", 8),
                    ("pregrasp_out_of_reach", 37),
                    ("grasp_collision", 3),
                ],
            ),
            object(
                "box_033",
                9,
                5,
                &[("reachable", 5), ("pregrasp_out_of_reach", 66)],
            ),
            object("plate_002", 0, 0, &[]),
        ];
        let md = coverage_markdown(&summarize(objects, &EnvConfig::default()), "t");
        let section = md
            .split("## Not covered (2 objects)")
            .nth(1)
            .expect("section");
        assert!(
            section.contains("| rod_008 | 1.6 cm | 6 | pregrasp_out_of_reach 37, pregrasp_collision 8, grasp_collision 3 | finger-table 3 |"),
            "{section}"
        );
        assert!(
            section.contains("| plate_002 | 1.6 cm | 0 | no validated grasp in the dataset | – |"),
            "{section}"
        );
        assert!(!section.contains("box_033"), "{section}");
        let all_covered = coverage_markdown(
            &summarize(
                vec![object("box_033", 9, 5, &[("reachable", 5)])],
                &EnvConfig::default(),
            ),
            "t",
        );
        assert!(!all_covered.contains("Not covered"), "{all_covered}");
    }
}
