//! How far above the table top the hand would be at the episode's guidance pose: for training
//! episodes of a preset (its pipeline and objects, difficulty 1), the lowest of the hand's
//! keypoints (4 fingertip sites, palm centre, 8 palm-box corners) at the guidance g, relative to
//! the table top, and the object centre's height. Keypoints below the top mean the guidance
//! cannot be reached without the hand–table contact that ends an episode (`collision`).
//!
//! `cargo run --release -p fastgrasp-train --example guidance_clearance -- PRESET.toml [EPISODES]`

use std::path::Path;
use std::sync::Arc;

use fastgrasp_env::{FastGraspEnv, ModelBank, ObjectSchedule};
use fastgrasp_grasp::grasp::{Grasp, WorldFrame};
use fastgrasp_grasp::hand_kinematics::HandKinematics;
use fastgrasp_train::preset::TrainPreset;
use fastgrasp_train::train::{guidance_provider, training_objects};
use fastgrasp_train::{Result, TrainError};
use nalgebra::Vector3;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .ok_or_else(|| TrainError::other("usage: guidance_clearance PRESET.toml [EPISODES]"))?;
    let episodes: usize = args
        .get(1)
        .map_or(Ok(60), |s| s.parse())
        .map_err(|e| TrainError::arg("EPISODES", e))?;
    let preset = TrainPreset::load(Path::new(path))?;
    let objects = training_objects(&preset.objects)?;
    let n_obj = objects.len();
    let bank = Arc::new(ModelBank::new(objects, Default::default()).map_err(TrainError::other)?);
    let (provider, pipeline) = guidance_provider(&preset, 1)?;
    let mut kin = HandKinematics::new().map_err(TrainError::other)?;
    let (mut below, mut below_2cm, mut tips_below) = (0, 0, 0);
    let mut clear = Vec::new();
    let mut obj_h = Vec::new();
    for ep in 0..episodes {
        let mut env = FastGraspEnv::new(
            Arc::new(preset.env.clone()),
            bank.clone(),
            provider.clone(),
            0,
            ep as u64,
            ObjectSchedule::Fixed((ep * 7) % n_obj),
        );
        let mut obs = vec![0f32; FastGraspEnv::obs_dim()];
        env.reset(&mut obs).map_err(TrainError::other)?;
        let g = *env.guidance();
        let top = env.table_top();
        let grasp = Grasp::<WorldFrame>::new(Vector3::from(g.pos), g.rot, g.qpos);
        let k = kin.keypoints(&grasp).map_err(TrainError::other)?;
        let lowest = k
            .tips()
            .iter()
            .chain(std::iter::once(&k.palm_center))
            .chain(k.palm_corners.iter())
            .map(|p| p.z)
            .fold(f64::INFINITY, f64::min);
        let tips_low = k
            .tips()
            .iter()
            .chain(std::iter::once(&k.palm_center))
            .map(|p| p.z)
            .fold(f64::INFINITY, f64::min);
        if tips_low < top {
            tips_below += 1;
        }
        let c = lowest - top;
        clear.push(c);
        obj_h.push(env.data().xipos()[env.layout().body_object][2] - top);
        if c < 0.0 {
            below += 1;
        }
        if c < 0.02 {
            below_2cm += 1;
        }
    }
    clear.sort_by(f64::total_cmp);
    let q = |f: f64| clear[((clear.len() - 1) as f64 * f) as usize];
    println!("preset {path}, {episodes} episodes (difficulty 1)");
    println!(
        "lowest hand keypoint above the table top at the guidance: min {:.3} m, 25 % {:.3}, median {:.3}, 75 % {:.3}, max {:.3}",
        q(0.0),
        q(0.25),
        q(0.5),
        q(0.75),
        q(1.0)
    );
    println!("below the table top: {below} of {episodes}; within 2 cm of it or below: {below_2cm}");
    println!(
        "tips or palm centre below the table top (what the selection's collision filter tests): {tips_below} of {episodes}"
    );
    println!(
        "object centre above the table top: mean {:.3} m",
        obj_h.iter().sum::<f64>() / obj_h.len() as f64
    );
    if let Some(p) = pipeline {
        let st = p.stats();
        println!(
            "pipeline: {} episodes, {} fell back (no candidate passed both filters), mean {:.1} candidates passed",
            st.episodes, st.fell_back, st.mean_passed
        );
    }
    Ok(())
}
