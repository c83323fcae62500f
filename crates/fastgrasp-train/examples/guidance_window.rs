//! How long the palm stays within the reward gates of the guidance when the base simply
//! drives past the object with the arm at home (the evidence for the training curriculum,
//! docs/decisions.md "curriculum"): for each speed scale, the closest approach (m) and the
//! policy steps within R_reach's 0.25 m gate, over the first training objects.
//!
//! `cargo run --release -p fastgrasp-train --example guidance_window [-- PRESET.toml]`

use std::sync::Arc;

use fastgrasp_env::{ACT_DIM, FastGraspEnv, ModelBank, ObjectSchedule};
use fastgrasp_train::preset::TrainPreset;
use fastgrasp_train::train::{guidance_provider, training_objects};
use fastgrasp_train::{Result, TrainError};

fn main() -> Result<()> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "configs/fastgrasp.toml".into());
    let preset = TrainPreset::load(std::path::Path::new(&path))?;
    let objects = training_objects(&preset.objects)?;
    let n = objects.len().min(6);
    let bank = Arc::new(ModelBank::new(objects, Default::default()).map_err(TrainError::other)?);
    let (provider, _) = guidance_provider(&preset, 1)?;
    let gate = preset.env.rewards.params.reach_gate;
    println!("speed scale | object | closest approach (m) | steps within {gate} m");
    for difficulty in [1.0, 0.0] {
        for obj in 0..n {
            let mut env = FastGraspEnv::new(
                Arc::new(preset.env.clone()),
                bank.clone(),
                provider.clone(),
                0,
                0,
                ObjectSchedule::Fixed(obj),
            );
            env.set_difficulty(difficulty);
            let mut obs = vec![0f32; FastGraspEnv::obs_dim()];
            env.reset(&mut obs).map_err(TrainError::other)?;
            let g = env.guidance().pos;
            let palm = env.layout().body_palm;
            // Full forward speed, no turn, arm at home (a = 0), hand at its lower limits.
            let mut a = [0f32; ACT_DIM];
            a[0] = 1.0;
            a[7..].iter_mut().for_each(|x| *x = -1.0);
            let (mut closest, mut inside) = (f64::INFINITY, 0);
            loop {
                let r = env.step(&a, &mut obs);
                let p = env.data().xpos()[palm];
                let d =
                    ((p[0] - g[0]).powi(2) + (p[1] - g[1]).powi(2) + (p[2] - g[2]).powi(2)).sqrt();
                closest = closest.min(d);
                inside += (d <= gate) as u32;
                if r.end.is_some() {
                    break;
                }
            }
            let speed = env.robot_limits().max_forward_speed;
            println!(
                "{speed:.2} m/s | {} | {closest:.3} | {inside}",
                bank.object(obj).id
            );
        }
    }
    Ok(())
}
