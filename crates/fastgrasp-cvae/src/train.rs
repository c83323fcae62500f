//! Training of the CVAE (§IV-B, eq. 1): split by object, Adam with cosine learning-rate decay,
//! the β schedule, one checkpoint every `save_every` epochs and after the last, `metrics.csv`,
//! `loss_curve.png` and `summary.md` in the output directory, and resume from its latest
//! checkpoint. The autodiff device lives only here.

use crate::batch::{Batch, PreparedObject, make_batch};
use crate::checkpoint::{self, EpochLog, LossLog, STATE_FORMAT, TrainState};
use crate::cloud::CloudScratch;
use crate::config::CvaeConfig;
use crate::dataset::GraspDataset;
use crate::error::{CvaeError, Result};
use crate::grad_clip::clip_grad_norm;
use crate::loss::{LossValues, cvae_loss, rot_std_tensor};
use crate::model::Cvae;
use crate::split::split_by_object;
use crate::stats::GraspStats;
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Int, Tensor, TensorData};
use fastgrasp_core::{SeedStream, seeded_rng};
use rand::seq::SliceRandom;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Per-call options (the config holds the rest).
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// Total epochs the run should have after this call (a resumed run continues up to it).
    pub epochs: usize,
    /// Continue from `out`'s latest checkpoint (its config and split win).
    pub resume: bool,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// The plain (non-autodiff) burn device to train on, chosen by the caller (the binary's
    /// `--device`): `Device::flex()` for the CPU, a CUDA or wgpu device when the crate is
    /// built with the `cuda` / `wgpu` feature. The autodiff device is built on it.
    pub device: Device,
}

/// What a training call reports.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TrainSummary {
    pub epochs: usize,
    pub epochs_this_call: usize,
    pub train_objects: usize,
    pub val_objects: usize,
    pub train_grasps: usize,
    pub val_grasps: usize,
    pub first_train_loss: f64,
    pub final_train: LossLog,
    pub final_val: Option<LossLog>,
    pub elapsed_s: f64,
    pub checkpoint: PathBuf,
    pub resumed_from_epoch: Option<usize>,
}

fn adam() -> ModuleOptimizer {
    AdamConfig::new().init()
}

/// Cosine decay from `lr0` (epoch 0) to `lr1` (last epoch).
pub fn learning_rate(lr0: f64, lr1: f64, epoch: usize, epochs: usize) -> f64 {
    if epochs <= 1 {
        return lr0;
    }
    let t = epoch as f64 / (epochs - 1) as f64;
    lr1 + 0.5 * (lr0 - lr1) * (1.0 + (std::f64::consts::PI * t.min(1.0)).cos())
}

fn batch_tensors(
    b: &Batch,
    n: usize,
    l: usize,
    dev: &Device,
) -> (Tensor<3>, Tensor<1, Int>, Tensor<2>, Tensor<2>) {
    let m = b.len();
    let pts = Tensor::<3>::from_data(
        TensorData::new(b.points.clone(), [b.num_objects, n, 3]),
        dev,
    );
    let obj = Tensor::<1, Int>::from_data(TensorData::new(b.object.clone(), [m]), dev);
    let g = Tensor::<2>::from_data(TensorData::new(b.g.clone(), [m, crate::GRASP_DIM]), dev);
    let eps = Tensor::<2>::from_data(TensorData::new(b.eps.clone(), [m, l]), dev);
    (pts, obj, g, eps)
}

fn write_csv(path: &Path, history: &[EpochLog]) -> Result<()> {
    let mut s = String::from(
        "epoch,beta,learning_rate,train_total,train_pos,train_rot,train_joint,train_kl,val_total,val_pos,val_rot,val_joint,val_kl,elapsed_s\n",
    );
    for h in history {
        let t = h.train;
        let v = h
            .val
            .map(|v| format!("{},{},{},{},{}", v.total, v.pos, v.rot, v.joint, v.kl))
            .unwrap_or_else(|| ",,,,".into());
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{v},{:.3}\n",
            h.epoch, h.beta, h.learning_rate, t.total, t.pos, t.rot, t.joint, t.kl, h.elapsed_s
        ));
    }
    atomic_write(path, s.as_bytes())
}

/// Write `bytes` to `path` atomically (`fastgrasp_core::write_atomic`).
pub fn atomic_write(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(fastgrasp_core::write_atomic(path, bytes)?)
}

/// Validation loss: every validation object once (fixed augmentation seed), all its grasps.
fn validate(
    model: &Cvae,
    prepared: &[PreparedObject],
    cfg: &CvaeConfig,
    stats: &GraspStats,
    beta: f64,
    dev: &Device,
) -> Option<LossValues> {
    if prepared.is_empty() {
        return None;
    }
    let mut rng = seeded_rng(cfg.train.seed, SeedStream::Misc, 7_777);
    let mut scratch = CloudScratch::default();
    let rot_std = rot_std_tensor(&stats.std, dev);
    let mut sum = LossValues::default();
    let mut count = 0usize;
    let ids: Vec<usize> = (0..prepared.len()).collect();
    for chunk in ids.chunks(cfg.train.objects_per_batch) {
        let b = make_batch(prepared, chunk, None, cfg, stats, &mut rng, &mut scratch);
        let (pts, obj, g, eps) =
            batch_tensors(&b, cfg.model.pointnet.points, cfg.model.latent_dim, dev);
        let (recon, mu, logvar) = model.forward_train(pts, obj, g.clone(), eps);
        let v = cvae_loss(recon, g, mu, logvar, rot_std.clone(), &cfg.loss, beta).values();
        sum.add_scaled(&v, b.len() as f64);
        count += b.len();
    }
    let mut out = LossValues::default();
    out.add_scaled(&sum, 1.0 / count.max(1) as f64);
    Some(out)
}

/// Train (or continue training) on `ds`, writing into `out`. A directory that already holds a
/// run is only continued with `opts.resume`; it is never overwritten.
pub fn train(
    ds: &GraspDataset,
    cfg: &CvaeConfig,
    out: &Path,
    opts: &TrainOptions,
) -> Result<TrainSummary> {
    let has_run = out.join("checkpoints").join("latest").exists();
    if has_run && !opts.resume {
        return Err(CvaeError::input(
            "--out",
            format!(
                "{} already holds a training run; pass --resume to continue it or choose another --out",
                out.display()
            ),
        ));
    }
    if opts.epochs == 0 {
        return Err(CvaeError::input("--epochs", "must be at least 1"));
    }
    std::fs::create_dir_all(out).map_err(|e| CvaeError::io(out, e))?;
    let dev = opts.device.clone();
    let train_dev = dev.clone().autodiff();
    let (cfg, stats, mut state, mut model, mut optim, resumed) = if opts.resume && has_run {
        let dir = checkpoint::resolve(out)?;
        let meta = checkpoint::load_meta(&dir)?;
        let mut model = Cvae::new(
            &meta.config.model,
            &mut seeded_rng(0, SeedStream::Misc, 0),
            &train_dev,
        );
        checkpoint::load_model(&dir, &mut model)?;
        let optim = checkpoint::load_optim(&dir, adam())?;
        let e = meta.state.epoch;
        (meta.config, meta.stats, meta.state, model, optim, Some(e))
    } else {
        cfg.validate()?;
        let split = split_by_object(ds, cfg.train.val_fraction, cfg.train.seed);
        let train_g: Vec<[f64; crate::GRASP_DIM]> = split
            .train
            .iter()
            .flat_map(|id| {
                let o = &ds.objects[ds.position(id).expect("split of ds")];
                let c = crate::cloud::centroid(&o.cloud);
                let cv = nalgebra::Vector3::from(c);
                (0..o.len()).map(move |i| {
                    let mut v = [0.0; crate::GRASP_DIM];
                    v[0..3]
                        .copy_from_slice(&(nalgebra::Vector3::from(o.pos[i]) - cv).as_slice()[..3]);
                    v[3..9].copy_from_slice(&o.rot6d[i]);
                    v[9..].copy_from_slice(&o.qpos[i]);
                    v
                })
            })
            .collect();
        let mut stats = GraspStats::compute(&train_g, cfg.augment.random_yaw);
        if let Some(pc) = crate::standoff::palm_center_in_palm() {
            let r = cfg.sampling.standoff_radius_m;
            let v: Vec<f64> = split
                .train
                .iter()
                .flat_map(|id| {
                    let o = &ds.objects[ds.position(id).expect("split of ds")];
                    (0..o.len()).filter_map(move |i| {
                        let g: fastgrasp_grasp::Grasp<fastgrasp_grasp::ObjectFrame> =
                            fastgrasp_grasp::Grasp::from_rot6d(
                                nalgebra::Vector3::from(o.pos[i]),
                                o.rot6d[i],
                                o.qpos[i],
                            );
                        crate::standoff::standoff(&g, &pc, &o.cloud, r)
                    })
                })
                .collect();
            stats.standoff_m = crate::standoff::median(v);
        }
        let count = |ids: &[String]| -> usize {
            ids.iter()
                .map(|id| ds.objects[ds.position(id).unwrap()].len())
                .sum()
        };
        let state = TrainState {
            format: STATE_FORMAT,
            epoch: 0,
            train_grasps: count(&split.train),
            val_grasps: count(&split.val),
            split,
            dataset: ds.dir.display().to_string(),
            history: Vec::new(),
            elapsed_s: 0.0,
        };
        let model = Cvae::new(
            &cfg.model,
            &mut seeded_rng(cfg.train.seed, SeedStream::Policy, 1),
            &train_dev,
        );
        (cfg.clone(), stats, state, model, adam(), None)
    };
    if state.split.train.is_empty() {
        return Err(CvaeError::input(
            "--dataset",
            "no training objects after the split; the dataset needs at least two objects with kept grasps",
        ));
    }
    let find = |id: &String| -> Result<usize> {
        ds.position(id).ok_or_else(|| {
            CvaeError::input(
                "--dataset",
                format!("object `{id}` of the checkpoint's split is not in this dataset; resume on the dataset it was trained on ({})", state.dataset),
            )
        })
    };
    let mut prep_rng = seeded_rng(cfg.train.seed, SeedStream::Misc, 5_000);
    let n = cfg.model.pointnet.points;
    let prepared_train: Vec<PreparedObject> = state
        .split
        .train
        .iter()
        .map(|id| find(id).map(|i| PreparedObject::new(&ds.objects[i], n, &mut prep_rng)))
        .collect::<Result<_>>()?;
    let prepared_val: Vec<PreparedObject> = state
        .split
        .val
        .iter()
        .map(|id| find(id).map(|i| PreparedObject::new(&ds.objects[i], n, &mut prep_rng)))
        .collect::<Result<_>>()?;

    let t = &cfg.train;
    let per_batch = t.objects_per_batch * t.grasps_per_object;
    let steps = state.train_grasps.div_ceil(per_batch).max(1);
    let start_epoch = state.epoch;
    let todo = opts.epochs.saturating_sub(start_epoch);
    let pb = if opts.progress {
        indicatif::ProgressBar::new((todo * steps) as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} steps {msg} (ETA {eta})",
        )
        .expect("static template")
        .progress_chars("=> "),
    );
    let rot_std = rot_std_tensor(&stats.std, &train_dev);
    let t0 = Instant::now();
    let elapsed0 = state.elapsed_s;
    let mut scratch = CloudScratch::default();
    let mut last_dir = None;
    let first_train_loss = state.history.first().map(|h| h.train.total);
    for epoch in start_epoch..opts.epochs {
        let beta = cfg.loss.beta.beta(epoch);
        let lr = learning_rate(t.learning_rate, t.final_learning_rate, epoch, opts.epochs);
        let mut rng = seeded_rng(t.seed, SeedStream::Misc, 10_000 + epoch as u64);
        let mut order: Vec<usize> = (0..prepared_train.len()).collect();
        order.shuffle(&mut rng);
        let mut cursor = 0;
        let mut sum = LossValues::default();
        let mut count = 0usize;
        for _ in 0..steps {
            let mut objs = Vec::with_capacity(t.objects_per_batch);
            while objs.len() < t.objects_per_batch.min(prepared_train.len()) {
                if cursor == order.len() {
                    order.shuffle(&mut rng);
                    cursor = 0;
                }
                objs.push(order[cursor]);
                cursor += 1;
            }
            let b = make_batch(
                &prepared_train,
                &objs,
                Some(t.grasps_per_object),
                &cfg,
                &stats,
                &mut rng,
                &mut scratch,
            );
            let (pts, obj, g, eps) = batch_tensors(&b, n, cfg.model.latent_dim, &train_dev);
            let (recon, mu, logvar) = model.forward_train(pts, obj, g.clone(), eps);
            let terms = cvae_loss(recon, g, mu, logvar, rot_std.clone(), &cfg.loss, beta);
            let v = terms.values();
            if !v.total.is_finite() {
                return Err(CvaeError::Other(format!(
                    "training diverged at epoch {} (loss {}); lower train.learning_rate",
                    epoch + 1,
                    v.total
                )));
            }
            let mut grads = GradientsParams::from_grads(terms.total.backward(), &model);
            clip_grad_norm(&model, &mut grads, t.max_grad_norm);
            model = optim.step(lr, model, grads);
            sum.add_scaled(&v, b.len() as f64);
            count += b.len();
            pb.inc(1);
            pb.set_message(format!("epoch {} loss {:.4}", epoch + 1, v.total));
        }
        let mut train_v = LossValues::default();
        train_v.add_scaled(&sum, 1.0 / count.max(1) as f64);
        let val_v = validate(&model.valid(), &prepared_val, &cfg, &stats, beta, &dev);
        state.epoch = epoch + 1;
        state.elapsed_s = elapsed0 + t0.elapsed().as_secs_f64();
        state.history.push(EpochLog {
            epoch: epoch + 1,
            beta,
            learning_rate: lr,
            train: train_v.into(),
            val: val_v.map(Into::into),
            elapsed_s: state.elapsed_s,
        });
        write_csv(&out.join("metrics.csv"), &state.history)?;
        if state.epoch % t.save_every == 0 || state.epoch == opts.epochs {
            crate::plot::loss_curve(&out.join("loss_curve.png"), &state.history)?;
            last_dir = Some(checkpoint::save(
                out,
                &cfg,
                &stats,
                &state,
                &model.valid(),
                &optim,
            )?);
        }
    }
    pb.finish_and_clear();
    let checkpoint = match last_dir {
        Some(d) => d,
        None => checkpoint::resolve(out)?,
    };
    let last = state.history.last().ok_or_else(|| {
        CvaeError::input(
            "--epochs",
            format!(
                "the run already has {} epochs; pass a larger --epochs to continue",
                state.epoch
            ),
        )
    })?;
    let summary = TrainSummary {
        epochs: state.epoch,
        epochs_this_call: todo,
        train_objects: state.split.train.len(),
        val_objects: state.split.val.len(),
        train_grasps: state.train_grasps,
        val_grasps: state.val_grasps,
        first_train_loss: first_train_loss.unwrap_or(state.history[0].train.total),
        final_train: last.train,
        final_val: last.val,
        elapsed_s: state.elapsed_s,
        checkpoint,
        resumed_from_epoch: resumed,
    };
    atomic_write(
        &out.join("summary.md"),
        summary_markdown(&summary, &cfg, &state).as_bytes(),
    )?;
    Ok(summary)
}

fn summary_markdown(s: &TrainSummary, cfg: &CvaeConfig, st: &TrainState) -> String {
    let f = |l: &LossLog| {
        format!(
            "{:.4} (position {:.4}, rotation {:.4}, joints {:.4}, KL {:.3})",
            l.total, l.pos, l.rot, l.joint, l.kl
        )
    };
    let mut md = format!(
        "# CVAE training summary\n\n\
         - dataset: `{}`\n- objects: {} train / {} validation (split by object, seed {})\n\
         - grasps: {} train / {} validation\n- epochs: {} ({:.1} s of training)\n\
         - cloud: {:?}, N = {}, yaw augmentation {}, jitter {} m\n\
         - latent {}, feature {}, β max {} (warm-up {} epochs)\n\n\
         | | loss |\n|---|---|\n| first train epoch | {:.4} |\n| final train | {} |\n",
        st.dataset,
        s.train_objects,
        s.val_objects,
        cfg.train.seed,
        s.train_grasps,
        s.val_grasps,
        s.epochs,
        s.elapsed_s,
        cfg.augment.cloud,
        cfg.model.pointnet.points,
        cfg.augment.random_yaw,
        cfg.augment.jitter_std_m,
        cfg.model.latent_dim,
        cfg.model.pointnet.feature_dim,
        cfg.loss.beta.beta_max,
        cfg.loss.beta.warmup_epochs,
        s.first_train_loss,
        f(&s.final_train),
    );
    if let Some(v) = &s.final_val {
        md.push_str(&format!("| final validation | {} |\n", f(v)));
    }
    md.push_str(&format!(
        "\nValidation objects: {}\n\nFiles: `metrics.csv` (per epoch), `loss_curve.png`, `checkpoints/latest`.\n",
        st.split.val.join(", ")
    ));
    md
}
