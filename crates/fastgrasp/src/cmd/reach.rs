//! `fastgrasp grasp reach`: whole-body reachability of one grasp pose (`--pos --rot --qpos`),
//! or the reach coverage of a synthesized dataset over an object set (`--dataset`): per object
//! and per height bin, how many validated grasps the robot reaches (library:
//! `fastgrasp_env::reach`, `fastgrasp_eval::reach_coverage`; docs/robot.md "reach").

use fastgrasp_core::HAND_DOF;
use std::path::{Path, PathBuf};

use std::sync::Arc;

use anyhow::{Context, bail};
use fastgrasp_env::{EnvConfig, GraspPose, ModelBank, ReachParams, Reacher};
use fastgrasp_eval::reach_coverage::{
    coverage_csv, coverage_markdown, object_coverage, summarize, yaw_grid,
};
use fastgrasp_sim::Joint4Lock;
use nalgebra::Vector3;
use serde_json::json;

use super::Output;

/// `fastgrasp grasp ...`.
#[derive(clap::Args, Debug)]
pub struct GraspArgs {
    #[command(subcommand)]
    pub command: GraspCommand,
}

#[derive(clap::Subcommand, Debug)]
pub enum GraspCommand {
    /// Is a grasp pose reachable by the whole body (base on its straight path, arm inside the
    /// action box, joint 4 locked, no arm/base/palm–table contact at pre-grasp and grasp)?
    Reach(ReachArgs),
}

#[derive(clap::Args, Debug)]
pub struct ReachArgs {
    /// Palm-frame origin of the grasp, world frame (m): x,y,z.
    #[arg(long, allow_hyphen_values = true)]
    pub pos: Option<String>,
    /// Palm orientation, fixed-axis XYZ Euler angles, world frame (rad): r,p,y.
    #[arg(long, allow_hyphen_values = true)]
    pub rot: Option<String>,
    /// 16 hand joints (rad, LEAP order); default the open hand (zeros).
    #[arg(long, allow_hyphen_values = true)]
    pub qpos: Option<String>,
    /// Table-top height (m); default the middle of `scene.table_height`.
    #[arg(long)]
    pub table_top: Option<f64>,
    /// A synthesized dataset folder (`fastgrasp synth --out`): check every validated grasp of
    /// each object of --objects instead of one pose.
    #[arg(long)]
    pub dataset: Option<PathBuf>,
    /// Object set of --dataset: test | train | primitives | a set folder.
    #[arg(long, default_value = "test")]
    pub objects: String,
    /// Object yaws tried per grasp with --dataset (evenly over one turn).
    #[arg(long, default_value_t = 8)]
    pub yaws: usize,
    /// At most this many validated grasps per object with --dataset (in shard order); 0 = all.
    #[arg(long, default_value_t = 0)]
    pub max_grasps: usize,
    /// With --dataset: only this object; with --png, picture its first reachable grasp.
    #[arg(long)]
    pub object: Option<String>,
    /// Object yaw (deg) of the --object picture.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub yaw_deg: f64,
    /// With --dataset --object: render the robot at the first reachable grasp (two views) into
    /// this PNG.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Pixels per view of --png.
    #[arg(long, default_value_t = 480)]
    pub size: u32,
    /// Where --dataset writes reach_coverage.{md,csv,json}.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite an existing --out report.
    #[arg(long)]
    pub force: bool,
    /// Env config TOML (robot limits, joint-4 lock, scene); default the built-in defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Override `robot.joint4_lock`: link4_horizontal | legacy_tilted.
    #[arg(long)]
    pub joint4_lock: Option<String>,
    /// Reachability parameters TOML (`fastgrasp_env::ReachParams`, every key optional).
    #[arg(long)]
    pub reach_config: Option<PathBuf>,
    /// Worker threads with --dataset (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Object library seed.
    #[arg(long, default_value_t = 0)]
    pub library_seed: u64,
    /// Print one JSON object as the last stdout line.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: GraspArgs) -> anyhow::Result<Output> {
    match a.command {
        GraspCommand::Reach(r) => reach(r),
    }
}

fn env_config(a: &ReachArgs) -> anyhow::Result<EnvConfig> {
    let mut cfg = super::sim::load_env_config(&a.config)?;
    if let Some(l) = &a.joint4_lock {
        cfg.robot.joint4_lock = match l.as_str() {
            "link4_horizontal" => Joint4Lock::Link4Horizontal,
            "legacy_tilted" => Joint4Lock::LegacyTilted,
            other => bail!("--joint4-lock `{other}`: use link4_horizontal or legacy_tilted"),
        };
    }
    cfg.validate()?;
    Ok(cfg)
}

fn reach_params(a: &ReachArgs) -> anyhow::Result<ReachParams> {
    let p = match &a.reach_config {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read --reach-config {}", path.display()))?;
            toml::from_str::<ReachParams>(&text).with_context(|| {
                format!(
                    "--reach-config {}: not valid reach parameters",
                    path.display()
                )
            })?
        }
        None => ReachParams::default(),
    };
    p.validate()?;
    Ok(p)
}

fn reach(a: ReachArgs) -> anyhow::Result<Output> {
    let cfg = env_config(&a)?;
    let params = reach_params(&a)?;
    if let Some(dir) = &a.dataset {
        if a.pos.is_some() || a.rot.is_some() {
            bail!("--dataset checks a dataset's grasps: drop --pos/--rot (or drop --dataset)");
        }
        if let Some(id) = &a.object {
            return picture(&a, dir, id, &cfg, &params);
        }
        return coverage(&a, dir, &cfg, &params);
    }
    let (Some(pos), Some(rot)) = (&a.pos, &a.rot) else {
        bail!("give a grasp pose (--pos x,y,z --rot r,p,y [--qpos ...]) or --dataset DIR");
    };
    let p = super::grasp::parse_floats("pos", pos, 3)?;
    let r = super::grasp::parse_floats("rot", rot, 3)?;
    let q = match &a.qpos {
        Some(q) => super::grasp::parse_floats("qpos", q, HAND_DOF)?,
        None => vec![0.0; HAND_DOF],
    };
    let table_top = a
        .table_top
        .unwrap_or(0.5 * (cfg.scene.table_height[0] + cfg.scene.table_height[1]));
    if !table_top.is_finite() {
        bail!("--table-top must be finite");
    }
    let obj = fastgrasp_sim::primitives::probe_object();
    let bank = ModelBank::for_robot(vec![obj], Default::default(), &cfg.robot)?;
    let scene = bank.scene(0)?;
    let mut reacher = Reacher::new(&scene, &cfg, table_top, params)?;
    let pose = GraspPose {
        pos: Vector3::new(p[0], p[1], p[2]),
        rot: fastgrasp_core::matrix_from_euler([r[0], r[1], r[2]]),
        qpos: std::array::from_fn(|i| q[i]),
    };
    let res = reacher.check(&pose);
    let human = format!(
        "{} (joint 4 at {:.4} rad){}",
        res.verdict.as_str(),
        cfg.robot.q4(),
        res.contact
            .as_ref()
            .map(|c| format!(": {c}"))
            .unwrap_or_default()
    );
    let mut v = serde_json::to_value(&res)?;
    v["ok"] = json!(true);
    v["q4_rad"] = json!(cfg.robot.q4());
    v["table_top_m"] = json!(table_top);
    Ok(Output {
        json: a.json,
        human,
        value: v,
    })
}

fn coverage(
    a: &ReachArgs,
    dataset: &Path,
    cfg: &EnvConfig,
    params: &ReachParams,
) -> anyhow::Result<Output> {
    if a.yaws == 0 || a.yaws > 360 {
        bail!("--yaws must be in 1..=360, got {}", a.yaws);
    }
    if let Some(out) = &a.out
        && out.join("reach_coverage.json").exists()
        && !a.force
    {
        bail!(
            "--out {} already holds a reach coverage report; choose another folder or pass --force",
            out.display()
        );
    }
    let objects = fastgrasp_eval::objects::load_objects(&a.objects, a.library_seed)?;
    let mut grasps = Vec::with_capacity(objects.len());
    let mut missing = Vec::new();
    for o in &objects {
        match fastgrasp_eval::dataset_guidance::dataset_grasps(dataset, &o.id, a.max_grasps)? {
            Some(g) => grasps.push(g),
            None => {
                missing.push(o.id.clone());
                grasps.push(Vec::new());
            }
        }
    }
    let bank = Arc::new(ModelBank::for_robot(
        objects.clone(),
        Default::default(),
        &cfg.robot,
    )?);
    let yaws = yaw_grid(a.yaws);
    let threads = if a.threads == 0 {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    } else {
        a.threads
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("thread pool")?;
    let pb = super::progress(objects.len() as u64, "objects");
    let t0 = std::time::Instant::now();
    let per: Vec<_> = pool.install(|| {
        use rayon::prelude::*;
        (0..objects.len())
            .into_par_iter()
            .map(|i| {
                let r = object_coverage(&bank, i, cfg, &grasps[i], &yaws, params);
                pb.inc(1);
                r
            })
            .collect::<fastgrasp_core::Result<Vec<_>>>()
    })?;
    pb.finish_and_clear();
    let cov = summarize(per, cfg);
    let title = format!(
        "{} objects of `{}`, dataset {}, joint 4 {:?} (q4 = {:.4} rad)",
        objects.len(),
        a.objects,
        dataset.display(),
        cfg.robot.joint4_lock,
        cfg.robot.q4()
    );
    let md = coverage_markdown(&cov, &title);
    let value = json!({
        "ok": true,
        "objects": objects.len(),
        "covered": cov.covered,
        "covered_at_yaw0": cov.covered_at_yaw0,
        "yaw_coverage": cov.yaw_coverage,
        "grasps": cov.grasps,
        "reachable_pairs": cov.reachable_pairs,
        "by_height": cov.by_height,
        "missing_in_dataset": missing,
        "joint4_lock": cfg.robot.joint4_lock,
        "q4_rad": cfg.robot.q4(),
        "placement": cov.placement,
        "seconds": t0.elapsed().as_secs_f64(),
    });
    if let Some(out) = &a.out {
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        fastgrasp_core::write_atomic(&out.join("reach_coverage.md"), md.as_bytes())?;
        fastgrasp_core::write_atomic(
            &out.join("reach_coverage.csv"),
            coverage_csv(&cov).as_bytes(),
        )?;
        let mut full = value.clone();
        full["per_object"] = serde_json::to_value(&cov.objects)?;
        fastgrasp_core::write_atomic(
            &out.join("reach_coverage.json"),
            serde_json::to_string_pretty(&full)?.as_bytes(),
        )?;
    }
    Ok(Output {
        json: a.json,
        human: md,
        value,
    })
}

/// The first reachable grasp of object `id` of the dataset at the coverage placement and
/// `--yaw-deg`, optionally rendered (`--png`).
fn picture(
    a: &ReachArgs,
    dataset: &Path,
    id: &str,
    cfg: &EnvConfig,
    params: &ReachParams,
) -> anyhow::Result<Output> {
    if !(a.yaw_deg.is_finite() && a.size >= 16 && a.size <= 4096) {
        bail!("--yaw-deg must be finite and --size in 16..=4096");
    }
    let objects = fastgrasp_eval::objects::load_objects(&a.objects, a.library_seed)?;
    let object = objects
        .iter()
        .find(|o| o.id == id)
        .with_context(|| format!("--object {id}: not in --objects {}", a.objects))?
        .clone();
    let grasps = fastgrasp_eval::dataset_guidance::dataset_grasps(dataset, id, a.max_grasps)?
        .with_context(|| format!("--dataset {} holds no shard of {id}", dataset.display()))?;
    let bank = ModelBank::for_robot(vec![object.clone()], Default::default(), &cfg.robot)?;
    let scene = bank.scene(0)?;
    let [x, y, table_top] = fastgrasp_eval::reach_coverage::placement(cfg);
    let mut reacher = Reacher::new(&scene, cfg, table_top, params.clone())?;
    let yaw = a.yaw_deg.to_radians();
    let r_obj = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).into_inner();
    let centre = Vector3::new(x, y, table_top + object.rest_z);
    let mut found = None;
    for (k, g) in grasps.iter().enumerate() {
        let pose = GraspPose {
            pos: centre + r_obj * g.pos,
            rot: r_obj * g.rot,
            qpos: g.qpos,
        };
        let res = reacher.check(&pose);
        if res.reachable {
            found = Some((k, pose, res));
            break;
        }
    }
    let Some((k, pose, res)) = found else {
        bail!(
            "none of the {} validated grasps of {id} is reachable at yaw {} deg",
            grasps.len(),
            a.yaw_deg
        );
    };
    let mut written = None;
    if let Some(png) = &a.png {
        if png.exists() && !a.force {
            bail!(
                "--png {} exists; pass --force to overwrite it",
                png.display()
            );
        }
        let sol = res
            .grasp
            .context("a reachable grasp has a grasp solution")?;
        reacher.picture(&sol, &pose, centre, yaw, a.size, png)?;
        written = Some(png.clone());
    }
    let pitch = (-pose.rot.column(2).z).asin().to_degrees();
    let v = json!({
        "ok": true, "object": id, "grasp_index": k, "palm_normal_pitch_deg": -pitch,
        "result": serde_json::to_value(&res)?, "png": written,
    });
    Ok(Output {
        json: a.json,
        human: format!(
            "{id}: grasp {k} reachable (palm normal {:.0}° below horizontal), base x {:.3} m, arm {:.3?}",
            -pitch,
            res.grasp.map(|g| g.base_x).unwrap_or(f64::NAN),
            res.grasp.map(|g| g.q_arm).unwrap_or_default()
        ),
        value: v,
    })
}
