//! `fastgrasp hand fk`, `fastgrasp quality` and `fastgrasp select`: LEAP keypoints and grasp guidance
//! selection (§IV-C) from the command line (library: `fastgrasp-grasp`; layout: docs/grasp_selection.md).

use std::path::PathBuf;

use anyhow::{Context, bail};
use fastgrasp_grasp::{
    HAND_DOF, HandKinematics, PointCloud, SelectionMode, SelectionParams, Selector, WorldFrame,
    envelopment_from_parts, read_candidates, read_points,
};
use nalgebra::Vector3;
use serde_json::json;

use super::Output;

/// `fastgrasp hand ...`.
#[derive(clap::Args, Debug)]
pub struct HandArgs {
    #[command(subcommand)]
    pub command: HandCommand,
}

/// Hand subcommands.
#[derive(clap::Subcommand, Debug)]
pub enum HandCommand {
    /// Keypoints (fingertips, palm centre, palm normal) in the palm frame for 16 joint angles.
    Fk {
        /// 16 comma-separated joint angles (rad), order if(mcp,rot,pip,dip), mf, rf, th(cmc,axl,mcp,ipl).
        #[arg(long, allow_hyphen_values = true)]
        qpos: String,
        /// Print one JSON object as the last stdout line.
        #[arg(long)]
        json: bool,
    },
}

/// `fastgrasp quality --input q.json`.
#[derive(clap::Args, Debug)]
pub struct QualityArgs {
    /// JSON file: {"points": [[x,y,z],...], "thumb": [..], "fingers": [[..],[..],[..]] (index, middle,
    /// ring), "palm_center": [..], "palm_normal": [..]} (m, one frame).
    #[arg(long)]
    pub input: PathBuf,
    /// Print one JSON object as the last stdout line.
    #[arg(long)]
    pub json: bool,
}

/// `fastgrasp select --points pc.npy --candidates c.npz --mode es`.
#[derive(clap::Args, Debug)]
pub struct SelectArgs {
    /// Object point cloud `.npy`, shape (N, 3), float64/float32, m, same frame as the candidates.
    #[arg(long)]
    pub points: PathBuf,
    /// Candidate `.npz` (pos (K,3), rot (K,3) Euler, qpos (K,16), optional rot6d (K,6)).
    #[arg(long)]
    pub candidates: PathBuf,
    /// es | gdc | gwc | fs | random.
    #[arg(long, default_value = "es")]
    pub mode: String,
    /// Unit normal from the object towards the robot, in the candidates' frame.
    #[arg(long, default_value = "0,-1,0", allow_hyphen_values = true)]
    pub robot_dir: String,
    /// Vertical of the candidates' frame (collision filter).
    #[arg(long, default_value = "0,0,1", allow_hyphen_values = true)]
    pub up: String,
    /// Seed of the random mode.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print one JSON object as the last stdout line.
    #[arg(long)]
    pub json: bool,
}

/// `n` comma-separated finite numbers of the flag `--name` (the error names the flag).
pub(super) fn parse_floats(name: &str, s: &str, n: usize) -> anyhow::Result<Vec<f64>> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--{name} `{s}` is not a comma-separated list of numbers"))?;
    if v.len() != n {
        bail!(
            "--{name} needs exactly {n} comma-separated numbers, got {}",
            v.len()
        );
    }
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        bail!("--{name} entry {i} is {x}; every entry must be finite");
    }
    Ok(v)
}

fn vec3(name: &str, s: &str) -> anyhow::Result<Vector3<f64>> {
    let v = parse_floats(name, s, 3)?;
    let v = Vector3::new(v[0], v[1], v[2]);
    if v.norm() < 1e-12 {
        bail!("--{name} must be a non-zero direction, e.g. 0,-1,0");
    }
    Ok(v)
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Run `fastgrasp hand ...`.
pub fn run_hand(args: HandArgs) -> anyhow::Result<Output> {
    match args.command {
        HandCommand::Fk { qpos, json } => {
            let v = parse_floats("qpos", &qpos, HAND_DOF)?;
            let q: [f64; HAND_DOF] = std::array::from_fn(|i| v[i]);
            let mut kin = HandKinematics::new().context("loading the LEAP hand MJCF")?;
            let kp = kin.palm_keypoints(&q)?;
            let value = json!({
                "ok": true, "frame": "palm",
                "if_tip": arr(&kp.fingers[0]), "mf_tip": arr(&kp.fingers[1]), "rf_tip": arr(&kp.fingers[2]),
                "th_tip": arr(&kp.thumb), "palm_center": arr(&kp.palm_center), "palm_normal": arr(&kp.palm_normal),
            });
            let human = format!(
                "palm frame (m): if {:.4?} mf {:.4?} rf {:.4?} th {:.4?} palm_center {:.4?}",
                arr(&kp.fingers[0]),
                arr(&kp.fingers[1]),
                arr(&kp.fingers[2]),
                arr(&kp.thumb),
                arr(&kp.palm_center)
            );
            Ok(Output {
                json,
                human: if json { String::new() } else { human },
                value,
            })
        }
    }
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct QualityInput {
    points: Vec<[f64; 3]>,
    thumb: [f64; 3],
    fingers: [[f64; 3]; 3],
    palm_center: [f64; 3],
    palm_normal: [f64; 3],
}

/// Run `fastgrasp quality`.
pub fn run_quality(args: QualityArgs) -> anyhow::Result<Output> {
    let path = &args.input;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read --input {}", path.display()))?;
    let q: QualityInput = serde_json::from_str(&text).with_context(|| {
        format!(
            "--input {} is not valid quality JSON: needs points [[x,y,z],...], thumb [x,y,z], fingers [[..],[..],[..]], \
             palm_center [..], palm_normal [..] (finite numbers)",
            path.display()
        )
    })?;
    let cloud = PointCloud::from_rows(&q.points);
    cloud
        .validate()
        .with_context(|| format!("--input {} `points`", path.display()))?;
    let all = q
        .fingers
        .iter()
        .chain([&q.thumb, &q.palm_center, &q.palm_normal]);
    if all.flatten().any(|x| !x.is_finite()) {
        bail!(
            "--input {}: thumb/fingers/palm_center/palm_normal must be finite",
            path.display()
        );
    }
    let normal = Vector3::from(q.palm_normal);
    if normal.norm() < 1e-12 {
        bail!(
            "--input {}: palm_normal must be a non-zero vector (it is normalised)",
            path.display()
        );
    }
    let fingers = q.fingers.map(Vector3::from);
    let s = envelopment_from_parts(
        &cloud,
        &fingers,
        &Vector3::from(q.thumb),
        &Vector3::from(q.palm_center),
        &normal,
    );
    let value = json!({"ok": true, "gwc": s.gwc, "gdc": s.gdc, "gdc_thumb": s.gdc_thumb, "quality": s.quality});
    let human = format!(
        "GWC {:?} GDC {:?} GDC_thumb {} Quality {}",
        s.gwc, s.gdc, s.gdc_thumb, s.quality
    );
    Ok(Output {
        json: args.json,
        human: if args.json { String::new() } else { human },
        value,
    })
}

/// Run `fastgrasp select`.
pub fn run_select(args: SelectArgs) -> anyhow::Result<Output> {
    let mode = SelectionMode::parse(&args.mode).with_context(|| {
        format!(
            "--mode `{}` is unknown; use es, gdc, gwc, fs or random",
            args.mode
        )
    })?;
    let robot_dir = vec3("robot-dir", &args.robot_dir)?;
    let up = vec3("up", &args.up)?;
    let points = read_points(&args.points).context("--points")?;
    let cands = read_candidates::<WorldFrame>(&args.candidates).context("--candidates")?;
    let mut params = SelectionParams {
        score_rejected: true,
        seed: args.seed,
        ..Default::default()
    };
    params.filters.collision.up = up;
    let mut sel = Selector::new(params).context("loading the LEAP hand MJCF")?;
    let s = sel.select(&points, &cands, mode, robot_dir)?;
    let rows: Vec<serde_json::Value> = s
        .candidates
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let e = r.envelopment;
            json!({
                "index": i,
                "passed": r.passed,
                "executable": r.executability.pass,
                "approach_angle_deg": r.executability.approach_angle_rad.to_degrees(),
                "rotation_angle_deg": r.executability.rotation_angle_rad.to_degrees(),
                "collision_free": r.collision.map(|c| c.pass),
                "hand_lowest_m": r.collision.map(|c| c.hand_lowest_m),
                "object_lowest_m": r.collision.map(|c| c.object_lowest_m),
                "gwc": e.map(|e| e.gwc), "gdc": e.map(|e| e.gdc),
                "gdc_thumb": e.map(|e| e.gdc_thumb), "quality": e.map(|e| e.quality),
                "epsilon": r.epsilon,
                "score": r.score,
            })
        })
        .collect();
    let human = format!(
        "{} of {} candidates pass the filters; mode {}; chosen {:?}{}",
        s.n_passed,
        cands.len(),
        mode.name(),
        s.chosen,
        if s.fell_back {
            " (none passed: best of all)"
        } else {
            ""
        }
    );
    let value = json!({
        "ok": true, "mode": mode.name(), "chosen": s.chosen, "fell_back": s.fell_back,
        "n_candidates": cands.len(), "n_passed": s.n_passed, "candidates": rows,
    });
    Ok(Output {
        json: args.json,
        human,
        value,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fastgrasp_grasp::{Grasp, write_candidates, write_points};

    /// The error text of a run that must fail.
    fn err(r: anyhow::Result<Output>) -> String {
        match r {
            Ok(o) => panic!("expected an error, got {}", o.value),
            Err(e) => format!("{e:#}"),
        }
    }

    #[test]
    fn hand_fk_at_q0_matches_facts_fingertips_within_2mm() {
        // FACTS.md §2.5, q = 0, palm frame (m).
        let facts = [
            ("if_tip", [0.1322, 0.0076, -0.0195]),
            ("mf_tip", [0.1321, -0.0378, -0.0195]),
            ("rf_tip", [0.1321, -0.0832, -0.0195]),
            ("th_tip", [-0.0823, 0.1367, -0.0219]),
        ];
        let qpos = vec!["0"; HAND_DOF].join(",");
        let out = run_hand(HandArgs {
            command: HandCommand::Fk { qpos, json: true },
        })
        .unwrap();
        for (name, expect) in facts {
            let got: Vec<f64> = serde_json::from_value(out.value[name].clone()).unwrap();
            let err = (Vector3::from_column_slice(&got) - Vector3::from(expect)).norm();
            assert!(
                err < 2e-3,
                "{name} = {got:?}, FACTS {expect:?}, error {err:.4} m"
            );
        }
        assert_eq!(out.value["palm_normal"], json!([0.0, 0.0, -1.0]));
    }

    #[test]
    fn hand_fk_rejects_wrong_count_and_nan() {
        let bad = |q: &str| {
            err(run_hand(HandArgs {
                command: HandCommand::Fk {
                    qpos: q.into(),
                    json: true,
                },
            }))
        };
        assert!(bad("0,0,0").contains("exactly 16"));
        let nan = [vec!["0"; 15], vec!["NaN"]].concat().join(",");
        assert!(bad(&nan).contains("finite"));
    }

    #[test]
    fn quality_of_a_box_between_thumb_and_index() {
        // Box x∈[0.02,0.06] × z∈[0.01,0.05]; thumb at x = 0.04 → GWC_index = 0.5; depth 0.03 → GDC 0.5.
        let dir = tempfile::tempdir().unwrap();
        let mut pts = Vec::new();
        for x in [0.02, 0.06] {
            for y in [-0.01, 0.01] {
                for z in [0.01, 0.05] {
                    pts.push([x, y, z]);
                }
            }
        }
        let input = json!({"points": pts, "thumb": [0.04, 0.0, 0.03], "fingers": [[0.0, 0.0, 0.03], [0.0, 0.0, 0.03], [0.0, 0.0, 0.03]],
                           "palm_center": [0.0, 0.0, 0.0], "palm_normal": [0.0, 0.0, 1.0]});
        let path = dir.path().join("q.json");
        std::fs::write(&path, input.to_string()).unwrap();
        let out = run_quality(QualityArgs {
            input: path.clone(),
            json: true,
        })
        .unwrap();
        assert!(
            (out.value["gwc"][0].as_f64().unwrap() - 0.5).abs() < 1e-12,
            "{}",
            out.value
        );
        assert!((out.value["gdc_thumb"].as_f64().unwrap() - 0.5).abs() < 1e-12);
        assert!(
            (out.value["quality"].as_f64().unwrap() - 0.375).abs() < 1e-12,
            "3 · 0.5 · 0.5 · 0.5"
        );
        // Empty points and a missing file are errors naming the input.
        std::fs::write(
            &path,
            json!({"points": [], "thumb": [0,0,0], "fingers": [[0,0,0],[0,0,0],[0,0,0]],
                                     "palm_center": [0,0,0], "palm_normal": [0,0,1]})
            .to_string(),
        )
        .unwrap();
        let empty = err(run_quality(QualityArgs {
            input: path,
            json: true,
        }));
        assert!(empty.contains("empty"), "{empty}");
        let missing = err(run_quality(QualityArgs {
            input: dir.path().join("none.json"),
            json: true,
        }));
        assert!(missing.contains("none.json"), "{missing}");
    }

    #[test]
    fn select_reads_npz_and_reports_every_candidate() {
        let dir = tempfile::tempdir().unwrap();
        let pc = dir.path().join("pc.npy");
        let pts: Vec<[f64; 3]> = (0..64)
            .map(|i| {
                [
                    0.01 * (i % 4) as f64,
                    0.5 + 0.01 * (i / 16) as f64,
                    0.75 + 0.01 * ((i / 4) % 4) as f64,
                ]
            })
            .collect();
        write_points(&pc, &pts).unwrap();
        let good = Grasp::<WorldFrame>::new(
            Vector3::new(0.05, 0.45, 0.80),
            [std::f64::consts::FRAC_PI_2, 0.0, 0.0],
            [0.3; HAND_DOF],
        );
        let rear = Grasp::<WorldFrame>::new(
            Vector3::new(0.05, 0.60, 0.80),
            [-std::f64::consts::FRAC_PI_2, 0.0, 0.0],
            [0.3; HAND_DOF],
        );
        let c = dir.path().join("c.npz");
        write_candidates(&c, &[rear, good]).unwrap();
        for mode in ["es", "gdc", "gwc", "fs", "random"] {
            let args = SelectArgs {
                points: pc.clone(),
                candidates: c.clone(),
                mode: mode.into(),
                robot_dir: "0,-1,0".into(),
                up: "0,0,1".into(),
                seed: 0,
                json: true,
            };
            let out = run_select(args).unwrap();
            assert_eq!(
                out.value["candidates"].as_array().unwrap().len(),
                2,
                "mode {mode}"
            );
            assert_eq!(
                out.value["candidates"][0]["executable"],
                json!(false),
                "rear grasp, mode {mode}"
            );
        }
        let bad = SelectArgs {
            points: pc,
            candidates: dir.path().join("x.npz"),
            mode: "es".into(),
            robot_dir: "0,-1,0".into(),
            up: "0,0,1".into(),
            seed: 0,
            json: true,
        };
        let e = err(run_select(bad));
        assert!(e.contains("x.npz"), "{e}");
    }
}
