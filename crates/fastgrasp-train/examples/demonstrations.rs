//! How often the warm start's demonstrating controller (Burgess et al.) succeeds on the
//! training objects at each curriculum difficulty of a preset's `[warm_start]`, and how many
//! transitions it would give the behaviour-cloning fit.
//!
//! `cargo run --release -p fastgrasp-train --example demonstrations -- PRESET.toml [EPISODES]`

use std::path::Path;
use std::sync::Arc;

use fastgrasp_env::ModelBank;
use fastgrasp_train::preset::TrainPreset;
use fastgrasp_train::train::{guidance_provider, training_objects};
use fastgrasp_train::warm_start::collect_demonstrations;
use fastgrasp_train::{Result, TrainError};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .ok_or_else(|| TrainError::other("usage: demonstrations PRESET.toml [EPISODES]"))?;
    let mut preset = TrainPreset::load(Path::new(path))?;
    if let Some(n) = args.get(1) {
        preset.warm_start.episodes = n.parse().map_err(|e| TrainError::arg("EPISODES", e))?;
    }
    let objects = training_objects(&preset.objects)?;
    let bank = Arc::new(ModelBank::new(objects, Default::default()).map_err(TrainError::other)?);
    let (provider, _) = guidance_provider(&preset, preset.run.threads)?;
    let (demos, stats) = collect_demonstrations(
        &preset.env,
        bank,
        provider,
        &preset.warm_start,
        preset.ppo.algorithm.gamma,
        preset.run.threads,
        &|| {},
    )?;
    println!(
        "{}",
        serde_json::to_string_pretty(&stats).map_err(TrainError::other)?
    );
    println!("{} transitions kept", demos.len());
    Ok(())
}
