//! Whether the episode's guidance is a grasp that holds: for training episodes of a preset
//! (its pipeline, objects and env), the chosen guidance g is taken into the object's frame and
//! run through the synthesis crate's six-direction MuJoCo validation (2 mm penetration, 2 cm
//! displacement) — the test every dataset grasp passed. Compare a preset with
//! `[pipeline.select.refine] enabled = true` against one without.
//!
//! `cargo run --release -p fastgrasp-train --example guidance_validity -- PRESET.toml [EPISODES]`

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use fastgrasp_env::{FastGraspEnv, ModelBank, ObjectSchedule};
use fastgrasp_grasp::{FrameTransform, Grasp, ObjectFrame, WorldFrame};
use fastgrasp_synth::{ValidationParams, Validator};
use fastgrasp_train::preset::TrainPreset;
use fastgrasp_train::train::{guidance_provider, training_objects};
use fastgrasp_train::{Result, TrainError};
use nalgebra::{Matrix3, Vector3};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .ok_or_else(|| TrainError::other("usage: guidance_validity PRESET.toml [EPISODES]"))?;
    let episodes: usize = args
        .get(1)
        .map_or(Ok(60), |s| s.parse())
        .map_err(|e| TrainError::arg("EPISODES", e))?;
    let preset = TrainPreset::load(Path::new(path))?;
    let objects = training_objects(&preset.objects)?;
    let n_obj = objects.len();
    let bank =
        Arc::new(ModelBank::new(objects.clone(), Default::default()).map_err(TrainError::other)?);
    let (provider, pipeline) = guidance_provider(&preset, 1)?;
    let mut validators: BTreeMap<String, Validator> = BTreeMap::new();
    let (mut valid, mut pen_sum) = (0usize, 0.0);
    let mut reasons: BTreeMap<String, usize> = BTreeMap::new();
    let t0 = std::time::Instant::now();
    for ep in 0..episodes {
        let k = (ep * 7) % n_obj;
        let mut env = FastGraspEnv::new(
            Arc::new(preset.env.clone()),
            bank.clone(),
            provider.clone(),
            0,
            ep as u64,
            ObjectSchedule::Fixed(k),
        );
        let mut obs = vec![0f32; FastGraspEnv::obs_dim()];
        env.reset(&mut obs).map_err(TrainError::other)?;
        let g = *env.guidance();
        let d = env.data();
        let b = env.layout().body_object;
        let to_world: FrameTransform<ObjectFrame, WorldFrame> = FrameTransform::new(
            Matrix3::from_row_slice(&d.xmat()[b]),
            Vector3::from(d.xpos()[b]),
        );
        let grasp = Grasp::<WorldFrame>::new(Vector3::from(g.pos), g.rot, g.qpos)
            .to_frame(&to_world.inverse());
        let obj = &objects[k];
        if !validators.contains_key(&obj.id) {
            let v = Validator::new(obj, &ValidationParams::default()).map_err(TrainError::other)?;
            validators.insert(obj.id.clone(), v);
        }
        let r = validators
            .get_mut(&obj.id)
            .ok_or_else(|| TrainError::other("validator cache"))?
            .validate(&grasp);
        valid += r.valid as usize;
        if r.penetration_mm.is_finite() {
            pen_sum += r.penetration_mm;
        }
        *reasons.entry(r.fail_reason.name().to_string()).or_default() += 1;
    }
    println!("preset {path}, {episodes} training episodes");
    println!(
        "guidance valid (six-direction MuJoCo validation): {valid} of {episodes} = {:.1} %; mean initial penetration {:.2} mm",
        100.0 * valid as f64 / episodes as f64,
        pen_sum / episodes as f64
    );
    println!("outcomes: {reasons:?}");
    if let Some(p) = pipeline {
        println!("pipeline: {:?}", p.stats());
    }
    println!("wall {:.1} s", t0.elapsed().as_secs_f64());
    Ok(())
}
