//! Under- or over-fitting? Refits a fresh policy of a preset on a warm start's aggregate
//! (`bc_anchor.bin` of a run) with every fifth block of 2 000 transitions (≈ 20 episodes)
//! held out, and prints the actor's MSE per action block (base, arm, hand; action units²) on
//! the fitted and the held-out transitions. A held-out error far above the fitted one says the
//! demonstrator's labels do not generalise from these observations (more data or a label the
//! observation determines is the lever); two equal, high errors say the fit is too weak.
//!
//! `cargo run --release -p fastgrasp-train --example clone_fit -- PRESET.toml ANCHOR.bin [EPOCHS] [THIN]`
//!
//! `THIN` = k fits every k-th of the non-held-out blocks (1: all): the held-out error against
//! the amount of data.

use std::path::Path;
use std::sync::Arc;

use fastgrasp_env::ModelBank;
use fastgrasp_rl::Demonstrations;
use fastgrasp_train::preset::TrainPreset;
use fastgrasp_train::train::{guidance_provider, training_objects};
use fastgrasp_train::warm_start::imitation_block_mse;
use fastgrasp_train::{Result, TrainError};

const BLOCK: usize = 2_000;

/// Blocks 4, 9, 14, … are held out; of the others every `thin`-th is fitted.
fn split(d: &Demonstrations, thin: usize) -> (Demonstrations, Demonstrations) {
    let (mut fit, mut held) = (
        Demonstrations::new(d.obs_dim, d.act_dim),
        Demonstrations::new(d.obs_dim, d.act_dim),
    );
    for (b, start) in (0..d.len()).step_by(BLOCK).enumerate() {
        let end = (start + BLOCK).min(d.len());
        let to = if b % 5 == 4 {
            &mut held
        } else if (b - b / 5) % thin == 0 {
            &mut fit
        } else {
            continue;
        };
        to.obs
            .extend_from_slice(&d.obs[start * d.obs_dim..end * d.obs_dim]);
        to.actions
            .extend_from_slice(&d.actions[start * d.act_dim..end * d.act_dim]);
        to.returns.extend_from_slice(&d.returns[start..end]);
    }
    (fit, held)
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: clone_fit PRESET.toml ANCHOR.bin [EPOCHS] [THIN]";
    let preset = TrainPreset::load(Path::new(
        args.first().ok_or_else(|| TrainError::other(usage))?,
    ))?;
    let anchor = fastgrasp_rl::load_anchor(Path::new(
        args.get(1).ok_or_else(|| TrainError::other(usage))?,
    ))
    .map_err(TrainError::other)?;
    let mut bc = preset.warm_start.bc.clone();
    if let Some(e) = args.get(2) {
        bc.epochs = e.parse().map_err(|e| TrainError::arg("EPOCHS", e))?;
    }
    let thin: usize = match args.get(3) {
        Some(k) => k.parse().map_err(|e| TrainError::arg("THIN", e))?,
        None => 1,
    };
    if thin == 0 {
        return Err(TrainError::arg("THIN", "must be ≥ 1"));
    }
    let (fit, held) = split(&anchor, thin);
    let bank = Arc::new(
        ModelBank::for_robot(
            training_objects(&preset.objects)?,
            Default::default(),
            &preset.env.robot,
        )
        .map_err(TrainError::other)?,
    );
    let (provider, _) = guidance_provider(&preset, 1)?;
    let env = fastgrasp_env::vec_env::VecFastGrasp::new(
        preset.env.clone(),
        bank,
        provider,
        preset.ppo.runner.num_envs,
        1,
        preset.ppo.runner.seed,
    )
    .map_err(TrainError::other)?;
    let dir = tempfile::tempdir().map_err(TrainError::other)?;
    let mut runner = fastgrasp_rl::Runner::new(Box::new(env), preset.ppo.clone(), dir.path())
        .map_err(TrainError::other)?;
    let t0 = std::time::Instant::now();
    let stats = runner
        .behaviour_clone(&fit, &bc)
        .map_err(TrainError::other)?;
    let policy = runner.policy();
    let f = imitation_block_mse(&policy, &fit, 20_000)?;
    let h = imitation_block_mse(&policy, &held, 20_000)?;
    println!(
        "{} fitted / {} held-out transitions, {} epochs, {:.0} s; fit's last-epoch MSE {:.5}",
        fit.len(),
        held.len(),
        bc.epochs,
        t0.elapsed().as_secs_f64(),
        stats.action_mse_last
    );
    println!("| transitions | base | arm | hand |\n|---|---|---|---|");
    println!("| fitted | {:.5} | {:.5} | {:.5} |", f[0], f[1], f[2]);
    println!("| held out | {:.5} | {:.5} | {:.5} |", h[0], h[1], h[2]);
    Ok(())
}
