//! Why a training run's episodes end: runs a checkpoint's policy (Gaussian mean) on the
//! training objects at a chosen curriculum difficulty and counts end reasons and collision
//! details, with the closest palm–guidance approach. A diagnostic for training runs.
//!
//! `cargo run --release -p fastgrasp-train --example episode_ends -- RUN_DIR [DIFFICULTY] [EPISODES]`

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use fastgrasp_env::{FastGraspEnv, ModelBank, ObjectSchedule};
use fastgrasp_rl::Policy;
use fastgrasp_train::preset::TrainPreset;
use fastgrasp_train::train::{guidance_provider, training_objects};
use fastgrasp_train::{Result, TrainError};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let run = args
        .first()
        .ok_or_else(|| TrainError::other("usage: episode_ends RUN_DIR [DIFFICULTY] [EPISODES]"))?;
    let difficulty: f64 = args
        .get(1)
        .map_or(Ok(1.0), |s| s.parse())
        .map_err(|e| TrainError::arg("DIFFICULTY", e))?;
    let episodes: usize = args
        .get(2)
        .map_or(Ok(40), |s| s.parse())
        .map_err(|e| TrainError::arg("EPISODES", e))?;
    let preset = TrainPreset::load(&Path::new(run).join("preset.toml"))?;
    let policy =
        Policy::load(Path::new(run)).map_err(|e| TrainError::other(format!("{run}: {e}")))?;
    let objects = training_objects(&preset.objects)?;
    let n_obj = objects.len();
    let bank = Arc::new(ModelBank::new(objects, Default::default()).map_err(TrainError::other)?);
    let (provider, _) = guidance_provider(&preset, 1)?;
    let mut reasons: BTreeMap<String, usize> = BTreeMap::new();
    let (mut closest_sum, mut len_sum) = (0.0, 0u64);
    for ep in 0..episodes {
        let mut env = FastGraspEnv::new(
            Arc::new(preset.env.clone()),
            bank.clone(),
            provider.clone(),
            0,
            ep as u64,
            ObjectSchedule::Fixed(ep % n_obj),
        );
        env.set_difficulty(difficulty);
        let mut obs = vec![0f32; FastGraspEnv::obs_dim()];
        env.reset(&mut obs).map_err(TrainError::other)?;
        let g = env.guidance().pos;
        let palm = env.layout().body_palm;
        let mut closest = f64::INFINITY;
        loop {
            let a = policy.act(&obs).map_err(TrainError::other)?;
            let r = env.step(&a, &mut obs);
            let p = env.data().xpos()[palm];
            let d = ((p[0] - g[0]).powi(2) + (p[1] - g[1]).powi(2) + (p[2] - g[2]).powi(2)).sqrt();
            closest = closest.min(d);
            if r.end.is_some() {
                break;
            }
        }
        let s = env.last_summary().expect("episode ended");
        let key = if s.detail.is_empty() {
            s.reason.as_str().to_string()
        } else {
            format!("{} ({})", s.reason.as_str(), s.detail)
        };
        *reasons.entry(key).or_default() += 1;
        closest_sum += closest;
        len_sum += s.length as u64;
    }
    println!("run {run}, difficulty {difficulty}, {episodes} episodes");
    println!(
        "mean length {:.1} steps, mean closest palm–guidance {:.3} m",
        len_sum as f64 / episodes as f64,
        closest_sum / episodes as f64
    );
    for (k, v) in reasons {
        println!("{v:4}  {k}");
    }
    Ok(())
}
