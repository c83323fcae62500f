//! How far a cloned policy's actions are from its demonstrator's labels in the states the
//! policy itself visits (the DAgger round's view, β = 0): the mean squared error per action
//! dimension (action units²), grouped as base (v_f, v_y), arm (5 joints) and hand (16), on the
//! preset's training objects. Where the student loses to its teacher, this names the block.
//!
//! `cargo run --release -p fastgrasp-train --example imitation_error -- PRESET.toml CKPT [EPISODES]`

use std::path::Path;
use std::sync::Arc;

use fastgrasp_env::ModelBank;
use fastgrasp_rl::{Demonstrations, Policy};
use fastgrasp_train::preset::TrainPreset;
use fastgrasp_train::train::{guidance_provider, training_objects};
use fastgrasp_train::warm_start::dagger_round;
use fastgrasp_train::{Result, TrainError};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: imitation_error PRESET.toml CKPT [EPISODES]";
    let preset_path = args.first().ok_or_else(|| TrainError::other(usage))?;
    let ckpt = args.get(1).ok_or_else(|| TrainError::other(usage))?;
    let mut preset = TrainPreset::load(Path::new(preset_path))?;
    preset.warm_start.dagger.episodes = match args.get(2) {
        Some(n) => n.parse().map_err(|e| TrainError::arg("EPISODES", e))?,
        None => 100,
    };
    // β = 0 in "round 1": the policy drives every step.
    preset.warm_start.dagger.beta = 0.0;
    let policy = Policy::load(Path::new(ckpt)).map_err(TrainError::other)?;
    let objects = training_objects(&preset.objects)?;
    let bank = Arc::new(ModelBank::new(objects, Default::default()).map_err(TrainError::other)?);
    let (provider, _) = guidance_provider(&preset, preset.run.threads)?;
    let (d, a) = (policy.obs_dim(), policy.act_dim());
    let mut demos = Demonstrations::new(d, a);
    let stats = dagger_round(
        &preset.env,
        bank,
        provider,
        &preset.warm_start,
        &policy,
        1,
        preset.ppo.algorithm.gamma,
        &mut demos,
        preset.run.threads,
        &|| {},
    )?;
    let acts = policy.act(&demos.obs).map_err(TrainError::other)?;
    let mut se = vec![0.0f64; a];
    for (p, l) in acts.chunks(a).zip(demos.actions.chunks(a)) {
        for j in 0..a {
            se[j] += ((p[j] - l[j].clamp(-1.0, 1.0)) as f64).powi(2);
        }
    }
    let n = demos.len().max(1) as f64;
    let mse: Vec<f64> = se.iter().map(|s| s / n).collect();
    let block = |r: std::ops::Range<usize>| mse[r.clone()].iter().sum::<f64>() / r.len() as f64;
    println!(
        "{} episodes ({} successes), {} states; MSE per dim (action units²): base {:.5}, arm {:.5}, hand {:.5}",
        stats.episodes,
        stats.successes,
        demos.len(),
        block(0..2),
        block(2..7),
        block(7..a)
    );
    println!(
        "per dim: {}",
        mse.iter()
            .map(|v| format!("{v:.5}"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    Ok(())
}
