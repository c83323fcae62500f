//! `fastgrasp cvae ...`: train the grasp generator (§IV-B, eq. 1) on a synthesized dataset,
//! sample candidates for a point cloud, and evaluate a checkpoint in MuJoCo on held-out objects.
//!
//! - `cvae train --dataset DIR --out CKPT --epochs E --json` → `epochs`, `train_loss`,
//!   `val_loss`, per-term losses, `checkpoint`;
//! - `cvae sample --ckpt CKPT --points pc.npy -n 150 --out cands.npz --json` → the
//!   `fastgrasp select` candidate file (cloud frame, Euler `rot` and `rot6d`);
//! - `cvae eval --ckpt CKPT --json` → `raw_valid_rate`, `top1_valid_rate`,
//!   `mean_penetration_mm`, `diversity`, ... (docs/cvae.md); with `--refine` also
//!   `refined_raw_valid_rate`, `refined_top1_valid_rate`, `refined_choice_top1_valid_rate`,
//!   `refined_mean_penetration_mm`,
//!   `refine_ms_per_grasp`, ... of the samples refined against the object;
//! - `cvae sample --refine --object ID` refines the candidates against a library object whose
//!   frame the cloud is in.

use super::Output;
use anyhow::{Context, bail};
use fastgrasp_cvae::eval::{EvalParams, evaluate};
use fastgrasp_cvae::{
    CloudKind, CvaeConfig, CvaeSampler, GraspDataset, Refiner, TrainOptions, train,
};
use fastgrasp_grasp::{ObjectFrame, read_points, write_candidates};
use fastgrasp_synth::ValidationParams;
use std::path::PathBuf;
use std::time::Instant;

/// The shipped default config (`configs/cvae.toml`).
pub const SHIPPED_CONFIG: &str = include_str!("../../../../configs/cvae.toml");

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub command: CvaeCommand,
}

#[derive(clap::Subcommand, Debug)]
pub enum CvaeCommand {
    /// Train the CVAE on a `fastgrasp synth` dataset (split by object; resumable).
    Train {
        /// Dataset directory (manifest.json + shards/).
        #[arg(long, default_value = "data/grasps/default")]
        dataset: PathBuf,
        /// Output directory (checkpoints/, metrics.csv, loss_curve.png, summary.md).
        #[arg(long)]
        out: PathBuf,
        /// Total epochs (default: the config's `train.epochs`).
        #[arg(long)]
        epochs: Option<usize>,
        /// TOML config (default: configs/cvae.toml, embedded).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Seed (overrides `train.seed`).
        #[arg(long)]
        seed: Option<u64>,
        /// Train on single-view partial clouds instead of full ones (`augment.cloud`).
        #[arg(long)]
        partial: bool,
        /// Continue the run in --out from its latest checkpoint.
        #[arg(long)]
        resume: bool,
        /// Replace what --out holds (its checkpoints, metrics and summary) with a new run.
        #[arg(long)]
        force: bool,
        /// Hide the progress bar.
        #[arg(long)]
        no_progress: bool,
        /// burn device for the network: `cpu` (flex, always built), `cuda[:N]` (build with
        /// `--features cuda`), `wgpu` (build with `--features wgpu`).
        #[arg(long, default_value = "cpu")]
        device: String,
        #[arg(long)]
        json: bool,
    },
    /// Sample grasp candidates for a point cloud (.npy, N×3, z up) into a candidate .npz.
    Sample {
        /// Checkpoint directory or training run directory.
        #[arg(long, default_value = "models/cvae-default")]
        ckpt: PathBuf,
        /// Point cloud .npy (N, 3) float64/float32, m.
        #[arg(long)]
        points: PathBuf,
        /// Number of candidates.
        #[arg(short = 'n', long = "num", default_value_t = 150)]
        n: usize,
        /// Output .npz (pos, rot, qpos, rot6d), in the cloud's frame.
        #[arg(long)]
        out: PathBuf,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Raw decoder output: skip the standoff correction (`sampling.standoff_correction`).
        #[arg(long)]
        no_standoff_correction: bool,
        /// Refine the candidates against the object (`[refine]`, docs/cvae.md); needs --object.
        #[arg(long)]
        refine: bool,
        /// Library object id whose frame the cloud is in (the refinement's geometry).
        #[arg(long)]
        object: Option<String>,
        /// Seed of the object library --object comes from.
        #[arg(long, default_value_t = 0)]
        library_seed: u64,
        /// Override `refine.optimizer_iterations`.
        #[arg(long)]
        refine_iterations: Option<usize>,
        /// Replace an existing --out file.
        #[arg(long)]
        force: bool,
        /// burn device for the network: `cpu` (flex, always built), `cuda[:N]` (build with
        /// `--features cuda`), `wgpu` (build with `--features wgpu`).
        #[arg(long, default_value = "cpu")]
        device: String,
        #[arg(long)]
        json: bool,
    },
    /// Evaluate a checkpoint: MuJoCo validity of raw samples and of the ES top-1 on held-out objects.
    Eval {
        #[arg(long, default_value = "models/cvae-default")]
        ckpt: PathBuf,
        /// Dataset directory (default: the one the checkpoint was trained on).
        #[arg(long)]
        dataset: Option<PathBuf>,
        /// `val` (the checkpoint's held-out objects), `all` (every object of --dataset with a
        /// shard, those without grasps included) or comma-separated object ids.
        #[arg(long, default_value = "val")]
        objects: String,
        /// Training preset whose `[pipeline.select]` (filters, forward cone, reach filter)
        /// and `[env]` (robot, joint-4 lock, scene) the evaluation uses (default: the paper's
        /// recipe, configs/train/paper-recipe.toml, with the plain reach check every `cvae
        /// eval` figure used; `--preset configs/fastgrasp.toml` checks reach as the main
        /// preset's follower executes it).
        #[arg(long)]
        preset: Option<PathBuf>,
        /// Skip the whole-body reach check of the choices (the `*reachable*` figures are then
        /// null and the pipeline's choice is the ES top-1).
        #[arg(long)]
        no_reach: bool,
        /// Candidates per cloud.
        #[arg(short = 'n', long = "num", default_value_t = 150)]
        n: usize,
        /// ES selections per object (robot directions around it).
        #[arg(long, default_value_t = 4)]
        trials: usize,
        /// Evaluate at most this many objects (0: all).
        #[arg(long, default_value_t = 0)]
        limit: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// full | partial (the single-view approximation).
        #[arg(long, default_value = "full")]
        cloud: String,
        /// Seed of the object library the dataset was made from.
        #[arg(long, default_value_t = 0)]
        library_seed: u64,
        /// Raw decoder output: skip the standoff correction (`sampling.standoff_correction`).
        #[arg(long)]
        no_standoff_correction: bool,
        /// Override `sampling.standoff_offset_m` (m).
        #[arg(long)]
        standoff_offset_m: Option<f64>,
        /// Also refine the samples against the object and report both figures (`[refine]`).
        #[arg(long)]
        refine: bool,
        /// Override `refine.optimizer_iterations`.
        #[arg(long)]
        refine_iterations: Option<usize>,
        /// With --refine: refine all n samples in the first K trials only (default every
        /// trial; 0 = none, the refined raw figures are then null). The pipeline's refined
        /// choice (`refined_choice_top1_valid_rate`) is still measured on every trial.
        #[arg(long)]
        refine_all_trials: Option<usize>,
        /// With --refine: the pipeline's `[pipeline.select.refine] top_k` for the refined
        /// choice — refine the ES ranking's K best, then choose among them (≥ 1; default 1).
        #[arg(long)]
        refine_top_k: Option<usize>,
        /// With --refine-top-k > 1: choose among the refined by `es` (the selection again,
        /// default) or `energy` (lowest synthesis energy).
        #[arg(long)]
        refine_choose: Option<String>,
        /// With --refine and the reach check: `true` refines the ES ranking's first
        /// --refine-top-k reachable candidates and chooses among the refined that stay
        /// reachable, `false` refines the reach filter's pick and the next best (default: the
        /// preset's `[pipeline.select.refine] reach_aware`).
        #[arg(long)]
        refine_reach_aware: Option<bool>,
        /// Write the Markdown report here (refuses to replace a file without --force).
        #[arg(long)]
        report: Option<PathBuf>,
        /// Render trial 0's guidance (the pipeline's choice, refined with --refine) of every
        /// object whose choice is reachable: the robot reaching it, `DIR/<object>.png`, and
        /// `DIR/pictures.md` listing every object's outcome.
        #[arg(long)]
        pictures: Option<PathBuf>,
        /// Pixels per view of --pictures.
        #[arg(long, default_value_t = 360)]
        picture_size: u32,
        #[arg(long)]
        force: bool,
        /// burn device for the network: `cpu` (flex, always built), `cuda[:N]` (build with
        /// `--features cuda`), `wgpu` (build with `--features wgpu`).
        #[arg(long, default_value = "cpu")]
        device: String,
        #[arg(long)]
        json: bool,
    },
}

/// The library object `id` (default library of `seed`).
fn library_object(id: &str, seed: u64) -> anyhow::Result<fastgrasp_core::ObjectModel> {
    let models =
        fastgrasp_objects::default_set(seed).map_err(|e| anyhow::anyhow!("object library: {e}"))?;
    models.into_iter().find(|m| m.id == id).with_context(|| {
        format!("--object {id}: not in the object library of --library-seed {seed}")
    })
}

use super::refuse_existing;

/// Largest `-n` of `cvae sample` / `cvae eval` (candidates per cloud; the pipeline uses 150).
pub const MAX_SAMPLES: usize = 100_000;

/// Files `cvae train` writes into `--out` (a run folder or a shipped model folder).
const CVAE_OUT_FILES: &[&str] = &[
    "checkpoints",
    "state.json",
    "model.bpk",
    "metrics.csv",
    "summary.md",
    "loss_curve.png",
];

/// Run `fastgrasp cvae ...`.
pub fn run(args: Args) -> anyhow::Result<Output> {
    match args.command {
        CvaeCommand::Train {
            dataset,
            out,
            epochs,
            config,
            seed,
            partial,
            resume,
            force,
            no_progress,
            device,
            json,
        } => {
            let dev = super::device::burn_device(&device)?;
            if resume {
                if force {
                    bail!(
                        "--resume with --force: --resume continues the run in --out, --force replaces it; pass one"
                    );
                }
                if !out.join("checkpoints").join("latest").exists() {
                    bail!(
                        "--resume: --out {} holds no training checkpoints (checkpoints/latest) to continue; drop --resume to start a run",
                        out.display()
                    );
                }
            } else {
                super::refuse_existing_dir(
                    &out,
                    CVAE_OUT_FILES,
                    force,
                    "--out",
                    "a CVAE model or run",
                )
                .map_err(|e| {
                    if out.join("checkpoints").join("latest").exists() {
                        e.context("it holds a training run: pass --resume to continue it")
                    } else {
                        e
                    }
                })?;
            }
            let mut cfg = match &config {
                Some(p) => CvaeConfig::load(p)?,
                None => CvaeConfig::from_toml_str(SHIPPED_CONFIG, "configs/cvae.toml")?,
            };
            if let Some(s) = seed {
                cfg.train.seed = s;
            }
            if partial {
                cfg.augment.cloud = CloudKind::Partial;
            }
            let epochs = epochs.unwrap_or(cfg.train.epochs);
            let ds = GraspDataset::load(&dataset).with_context(|| "--dataset".to_string())?;
            eprintln!(
                "dataset {}: {} objects, {} kept grasps ({} skipped without grasps)",
                dataset.display(),
                ds.objects.len(),
                ds.num_grasps(),
                ds.skipped.len()
            );
            if force && !resume {
                super::remove_outputs(&out, CVAE_OUT_FILES)?;
            }
            let s = train(
                &ds,
                &cfg,
                &out,
                &TrainOptions {
                    epochs,
                    resume,
                    progress: !no_progress,
                    device: dev,
                },
            )?;
            let v = |l: &fastgrasp_cvae::checkpoint::LossLog| serde_json::json!({"total": l.total, "pos": l.pos, "rot": l.rot, "joint": l.joint, "kl": l.kl});
            let value = serde_json::json!({
                "ok": true, "epochs": s.epochs, "epochs_this_call": s.epochs_this_call,
                "resumed_from_epoch": s.resumed_from_epoch,
                "train_objects": s.train_objects, "val_objects": s.val_objects,
                "train_grasps": s.train_grasps, "val_grasps": s.val_grasps,
                "first_train_loss": s.first_train_loss,
                "train_loss": s.final_train.total, "val_loss": s.final_val.map(|l| l.total),
                "train": v(&s.final_train), "val": s.final_val.as_ref().map(v),
                "elapsed_s": s.elapsed_s, "checkpoint": s.checkpoint.display().to_string(),
                "out": out.display().to_string(),
            });
            let human = format!(
                "trained {} epochs ({:.1} s): train loss {:.4} -> {:.4}, val {}; checkpoint {}",
                s.epochs,
                s.elapsed_s,
                s.first_train_loss,
                s.final_train.total,
                s.final_val
                    .map(|l| format!("{:.4}", l.total))
                    .unwrap_or_else(|| "-".into()),
                s.checkpoint.display()
            );
            Ok(Output { json, human, value })
        }
        CvaeCommand::Sample {
            ckpt,
            points,
            n,
            out,
            seed,
            no_standoff_correction,
            refine,
            object,
            library_seed,
            refine_iterations,
            force,
            device,
            json,
        } => {
            let dev = super::device::burn_device(&device)?;
            if n == 0 || n > MAX_SAMPLES {
                bail!(
                    "-n {n}: the number of candidates must be in [1, {MAX_SAMPLES}] (default 150)"
                );
            }
            refuse_existing(&out, force, "--out")?;
            let mut sampler = CvaeSampler::load_on(&ckpt, dev)?;
            if no_standoff_correction {
                sampler.set_standoff_correction(false);
            }
            let mut rcfg = sampler.config().refine.clone();
            rcfg.enabled |= refine;
            if let Some(k) = refine_iterations {
                rcfg.optimizer_iterations = k;
            }
            let model = match (&object, rcfg.enabled) {
                (Some(id), true) => Some(library_object(id, library_seed)?),
                (None, true) => bail!(
                    "--refine needs the object the cloud shows: --object ID (a library id, cloud in its frame)"
                ),
                (Some(_), false) => bail!("--object is only used with --refine"),
                (None, false) => None,
            };
            let cloud = read_points(&points).with_context(|| "--points".to_string())?;
            let t = Instant::now();
            let mut grasps = sampler
                .sample::<ObjectFrame>(&cloud, n, seed)
                .map_err(|e| {
                    anyhow::anyhow!("{e}").context(format!("--points {}, -n {n}", points.display()))
                })?;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let mut refine_ms = None;
            if let Some(model) = &model {
                let t = Instant::now();
                let mut r = Refiner::new(model, &rcfg, &ValidationParams::default())?;
                grasps = r.refine_all(&grasps).into_iter().map(|r| r.grasp).collect();
                refine_ms = Some(t.elapsed().as_secs_f64() * 1e3);
            }
            let non_finite = grasps
                .iter()
                .filter(|g| {
                    !(g.pos.iter().all(|x| x.is_finite())
                        && g.rot.iter().all(|x| x.is_finite())
                        && g.qpos.iter().all(|x| x.is_finite()))
                })
                .count();
            if non_finite > 0 {
                bail!(
                    "--ckpt {}: {non_finite} of {} sampled grasps are NaN or infinite (damaged weights or statistics); nothing was written to --out. Retrain or use another checkpoint",
                    ckpt.display(),
                    grasps.len()
                );
            }
            let tmp = out.with_extension("tmp.npz");
            write_candidates(&tmp, &grasps).with_context(|| "--out".to_string())?;
            std::fs::rename(&tmp, &out).with_context(|| format!("--out {}", out.display()))?;
            let first: Vec<serde_json::Value> = grasps
                .iter()
                .take(3)
                .map(|g| serde_json::json!({"pos": g.pos.as_slice(), "rot": g.rot, "qpos": g.qpos}))
                .collect();
            let value = serde_json::json!({
                "ok": true, "n": grasps.len(), "out": out.display().to_string(),
                "frame": "the cloud's", "rotation": "rot = fixed-axis XYZ Euler (roll, pitch, yaw), rad; rot6d",
                "points_in": cloud.len(), "points_used": sampler.points_per_cloud(),
                "seed": seed, "sample_ms": ms, "first": first,
                "standoff_correction": sampler.standoff_correction(),
                "refined": model.is_some(), "refine_ms": refine_ms,
                "object": object,
            });
            let human = format!(
                "{} candidates in {:.2} ms{} -> {} (fastgrasp select --points {} --candidates {})",
                grasps.len(),
                ms,
                refine_ms
                    .map(|r| format!(", refined in {r:.0} ms"))
                    .unwrap_or_default(),
                out.display(),
                points.display(),
                out.display()
            );
            Ok(Output { json, human, value })
        }
        CvaeCommand::Eval {
            ckpt,
            dataset,
            objects,
            preset,
            no_reach,
            n,
            trials,
            limit,
            seed,
            cloud,
            library_seed,
            no_standoff_correction,
            standoff_offset_m,
            refine,
            refine_iterations,
            refine_all_trials,
            refine_top_k,
            refine_choose,
            refine_reach_aware,
            report,
            pictures,
            picture_size,
            force,
            device,
            json,
        } => {
            let dev = super::device::burn_device(&device)?;
            if refine_top_k == Some(0) {
                bail!("--refine-top-k must be at least 1 (1 = refine the ES choice alone)");
            }
            if (refine_all_trials.is_some()
                || refine_top_k.is_some()
                || refine_choose.is_some()
                || refine_reach_aware.is_some())
                && !refine
            {
                bail!(
                    "--refine-all-trials, --refine-top-k, --refine-choose and --refine-reach-aware are only used with --refine"
                );
            }
            if refine_reach_aware == Some(true) && no_reach {
                bail!("--refine-reach-aware needs the reach check; drop --no-reach");
            }
            let refine_choose = match refine_choose.as_deref() {
                None => fastgrasp_cvae::RefinedChoice::Es,
                Some(c) => fastgrasp_cvae::RefinedChoice::parse(c)
                    .with_context(|| format!("--refine-choose {c}: expected es or energy"))?,
            };
            if let Some(r) = &report {
                refuse_existing(r, force, "--report")?;
            }
            if let Some(d) = &pictures {
                refuse_existing(&d.join("pictures.md"), force, "--pictures")?;
                if no_reach {
                    bail!("--pictures shows the robot reaching the guidance; drop --no-reach");
                }
                if !(16..=4096).contains(&picture_size) {
                    bail!("--picture-size {picture_size}: must be in 16..=4096 pixels");
                }
            }
            let cloud = CloudKind::parse(&cloud).map_err(|e| anyhow::anyhow!("--cloud: {e}"))?;
            if n == 0 || trials == 0 {
                bail!("-n and --trials must be at least 1");
            }
            if n > MAX_SAMPLES {
                bail!(
                    "-n {n}: the number of candidates must be in [1, {MAX_SAMPLES}] (default 150)"
                );
            }
            if let Some(o) = standoff_offset_m
                && !o.is_finite()
            {
                bail!("--standoff-offset-m {o}: must be a finite distance (m)");
            }
            let preset = match &preset {
                Some(path) => fastgrasp_train::TrainPreset::load(path)
                    .map_err(anyhow::Error::msg)
                    .with_context(|| format!("--preset {}", path.display()))?,
                None => fastgrasp_train::TrainPreset::paper_recipe(),
            };
            let mut sampler = CvaeSampler::load_on(&ckpt, dev)?;
            if no_standoff_correction {
                sampler.set_standoff_correction(false);
            }
            if let Some(o) = standoff_offset_m {
                sampler.set_standoff_offset(o);
            }
            let st = sampler
                .train_state()
                .context("checkpoint has no training state")?;
            let dataset = dataset.unwrap_or_else(|| PathBuf::from(&st.dataset));
            let ds = GraspDataset::load(&dataset)
                .with_context(|| format!("--dataset (default: the checkpoint's {})", st.dataset))?;
            let mut ids: Vec<String> = if objects == "val" {
                st.split.val.clone()
            } else if objects == "all" {
                ds.all_ids()
            } else {
                objects.split(',').map(|s| s.trim().to_string()).collect()
            };
            if limit > 0 {
                ids.truncate(limit);
            }
            if ids.is_empty() {
                bail!("--objects: the checkpoint has no validation objects; name object ids");
            }
            eprintln!("loading the object library (seed {library_seed}) ...");
            let models = fastgrasp_objects::default_set(library_seed)
                .map_err(|e| anyhow::anyhow!("object library: {e}"))?;
            let pb = super::progress(ids.len() as u64, "objects");
            let mut rcfg = sampler.config().refine.clone();
            rcfg.enabled |= refine;
            if let Some(k) = refine_iterations {
                rcfg.optimizer_iterations = k;
            }
            let select = &preset.pipeline.select;
            let reach = if no_reach || !select.reach.enabled {
                None
            } else {
                Some(std::sync::Arc::new(
                    fastgrasp_cvae::eval_reach::ReachEval::new(
                        preset.env.clone(),
                        select.reach.params.clone(),
                        select.reach.max_checks,
                    )?,
                ))
            };
            let p = EvalParams {
                n,
                trials,
                seed,
                cloud,
                selection: select.selection_params(),
                reach,
                refine: rcfg.enabled.then_some(rcfg),
                refine_all_trials: refine_all_trials.unwrap_or(usize::MAX),
                refine_top_k: refine_top_k.unwrap_or(1),
                refine_choose,
                refine_reach_aware: refine_reach_aware.unwrap_or(select.refine.reach_aware),
                ..Default::default()
            };
            let r = evaluate(&sampler, &ds, &ids, &models, &p, |k, _| {
                pb.set_position(k as u64)
            })?;
            pb.finish_and_clear();
            let mut pictures_written = Vec::new();
            if let (Some(dir), Some(re)) = (&pictures, p.reach.as_ref()) {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("--pictures {}", dir.display()))?;
                let mut md = String::from(
                    "# Chosen guidance (trial 0, the pipeline's choice)\n\n\
                     | object | height cm | refined | valid | reachable | picture |\n|---|---|---|---|---|---|\n",
                );
                for o in &r.objects {
                    let Some(c) = &o.choice else { continue };
                    let model = models
                        .iter()
                        .find(|m| m.id == o.id)
                        .context("evaluated object not in the library")?;
                    let png = dir.join(format!("{}.png", o.id));
                    let dir_v = nalgebra::Vector3::from(c.robot_dir);
                    let drawn = c.reachable == Some(true)
                        && re
                            .object(model)?
                            .picture(&c.grasp(), &dir_v, picture_size, &png)?;
                    if drawn {
                        pictures_written.push(png.display().to_string());
                    }
                    md.push_str(&format!(
                        "| {} | {:.1} | {} | {} | {} | {} |\n",
                        o.id,
                        100.0 * o.height_m,
                        if c.refined { "yes" } else { "no" },
                        if c.valid { "yes" } else { "no" },
                        if c.reachable == Some(true) {
                            "yes"
                        } else {
                            "no"
                        },
                        if drawn {
                            format!("![{}]({}.png)", o.id, o.id)
                        } else {
                            "–".into()
                        }
                    ));
                }
                std::fs::write(dir.join("pictures.md"), md)
                    .with_context(|| format!("--pictures {}", dir.display()))?;
            }
            let md = r.markdown(&ckpt.display().to_string());
            if let Some(path) = &report {
                std::fs::write(path, &md)
                    .with_context(|| format!("--report {}", path.display()))?;
            }
            let mut value = serde_json::to_value(&r)?;
            value["ok"] = serde_json::json!(true);
            value["checkpoint"] = serde_json::json!(ckpt.display().to_string());
            value["dataset"] = serde_json::json!(dataset.display().to_string());
            value["cloud"] = serde_json::json!(format!("{cloud:?}").to_lowercase());
            value["standoff_correction"] = serde_json::json!(sampler.standoff_correction());
            value["pictures"] = serde_json::json!(pictures_written);
            Ok(Output {
                json,
                human: md,
                value,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_args(
        ckpt: &std::path::Path,
        points: &std::path::Path,
        out: &std::path::Path,
    ) -> Args {
        Args {
            command: CvaeCommand::Sample {
                ckpt: ckpt.into(),
                points: points.into(),
                n: 150,
                out: out.into(),
                seed: 0,
                no_standoff_correction: false,
                refine: false,
                object: None,
                library_seed: 0,
                refine_iterations: None,
                force: false,
                device: "cpu".into(),
                json: true,
            },
        }
    }

    #[test]
    fn cvae_train_then_sample_and_bad_inputs_are_errors() {
        let tmp = tempfile::tempdir().unwrap();
        let data = tmp.path().join("data");
        let objs = fastgrasp_cvae::fixture::box_objects(5, 16, 1024, 2);
        fastgrasp_cvae::dataset::write_dataset(&data, &objs).unwrap();
        let run_dir = tmp.path().join("run");
        let train_args = |resume| Args {
            command: CvaeCommand::Train {
                dataset: data.clone(),
                out: run_dir.clone(),
                epochs: Some(2),
                config: None,
                seed: None,
                partial: false,
                resume,
                force: false,
                no_progress: true,
                device: "cpu".into(),
                json: true,
            },
        };
        let out = run(train_args(false)).unwrap();
        assert_eq!(out.value["epochs"], 2);
        assert!(out.value["train_loss"].as_f64().unwrap().is_finite());
        // An existing run is not overwritten.
        let e = run(train_args(false)).err().unwrap();
        let e = format!("{e:#}");
        assert!(e.contains("--resume") && e.contains("--force"), "{e}");

        let pc = tmp.path().join("pc.npy");
        fastgrasp_grasp::write_points(&pc, &objs[0].cloud).unwrap();
        let cands = tmp.path().join("c.npz");
        let out = run(sample_args(&run_dir, &pc, &cands)).unwrap();
        assert_eq!(out.value["n"], 150);
        let back = fastgrasp_grasp::read_candidates::<ObjectFrame>(&cands).unwrap();
        assert_eq!(back.len(), 150);
        // The finished candidate file is not replaced without --force.
        let e = run(sample_args(&run_dir, &pc, &cands)).err().unwrap();
        assert!(format!("{e:#}").contains("--force"), "{e:#}");
        // A missing checkpoint and a missing cloud name the input.
        let e = run(sample_args(
            &tmp.path().join("nope"),
            &pc,
            &tmp.path().join("d.npz"),
        ))
        .err()
        .unwrap();
        assert!(format!("{e:#}").contains("fastgrasp cvae train"), "{e:#}");
        let e = run(sample_args(
            &run_dir,
            &tmp.path().join("no.npy"),
            &tmp.path().join("d.npz"),
        ))
        .err()
        .unwrap();
        assert!(format!("{e:#}").contains("--points"), "{e:#}");
        // Refinement needs the object the cloud shows.
        let mut a = sample_args(&run_dir, &pc, &tmp.path().join("r.npz"));
        let CvaeCommand::Sample { refine, .. } = &mut a.command else {
            unreachable!()
        };
        *refine = true;
        let e = run(a).err().unwrap();
        assert!(format!("{e:#}").contains("--object"), "{e:#}");
    }
}
