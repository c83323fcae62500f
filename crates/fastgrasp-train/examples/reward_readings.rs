//! What each reading of the reward table makes best (issue 24 item 1): the reach follower
//! drives `EPISODES` training episodes of a preset (its env, objects and guidance) twice — as
//! it grasps, and as a "hover" variant that stops at g's pre-grasp (0.12 m stand-off, inside
//! the R_hand and R_reach gates, outside R_pre-grasp's) and never closes — and every step's
//! reward inputs are re-scored under each reward reading (the preset's weights). A reading
//! under which hovering out-earns a successful grasp teaches PPO to hover.
//!
//! `cargo run --release -p fastgrasp-train --example reward_readings -- PRESET.toml [EPISODES]`
//!
//! Prints a Markdown table: mean undiscounted return per episode for the grasping follower's
//! successes, its drive-pasts (time limits: mostly no reachable g, arm at home), its
//! collisions, and the hover variant, under each reading.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use fastgrasp_env::rewards::{HeightTarget, RewardConfig, RewardInputs};
use fastgrasp_env::{FastGraspEnv, ModelBank, ObjectSchedule};
use fastgrasp_eval::reach_follower::{ReachFollowerFactory, ReachFollowerParams};
use fastgrasp_eval::{CloudKind, ControllerFactory, EpisodeContext, StateView};
use fastgrasp_train::preset::TrainPreset;
use fastgrasp_train::train::{guidance_provider, training_objects};
use fastgrasp_train::{Result, TrainError};
use rayon::prelude::*;

/// One episode: its end reason and every step's reward inputs.
struct Trace {
    reason: String,
    inputs: Vec<RewardInputs>,
}

fn run(
    preset: &TrainPreset,
    bank: &Arc<ModelBank>,
    provider: &Arc<dyn fastgrasp_env::GuidanceProvider>,
    params: ReachFollowerParams,
    episodes: usize,
) -> Result<Vec<Trace>> {
    let env_cfg = Arc::new(preset.env.clone());
    let factory = ReachFollowerFactory { params };
    (0..episodes)
        .into_par_iter()
        .map(|i| {
            let obj = i % bank.len();
            let mut e = FastGraspEnv::new(
                env_cfg.clone(),
                bank.clone(),
                provider.clone(),
                200_000 + i,
                7,
                ObjectSchedule::Fixed(obj),
            );
            e.set_difficulty(1.0);
            let mut obs = vec![0f32; FastGraspEnv::obs_dim()];
            e.reset(&mut obs).map_err(TrainError::other)?;
            let mut ctl = factory.make();
            let g = *e.guidance();
            ctl.reset(&EpisodeContext {
                trial: i as u64,
                seed: 7 ^ i as u64,
                object: Some(bank.object(obj)),
                env_config: &env_cfg,
                guidance: &g,
                point_cloud: CloudKind::Full,
                state: Some(StateView::new(&e)),
            })
            .unwrap();
            let mut t = Trace {
                reason: String::new(),
                inputs: Vec::new(),
            };
            loop {
                let a = ctl.act(&obs, Some(&StateView::new(&e))).unwrap();
                let r = e.step(&a, &mut obs);
                if let Some(x) = e.last_reward_inputs() {
                    t.inputs.push(*x);
                }
                if r.end.is_some() {
                    t.reason = e.last_summary().expect("summary").reason.as_str().into();
                    return Ok(t);
                }
            }
        })
        .collect()
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .ok_or_else(|| TrainError::other("usage: reward_readings PRESET.toml [EPISODES]"))?;
    let preset = TrainPreset::load(Path::new(path))?;
    let episodes: usize = match args.get(1) {
        Some(n) => n.parse().map_err(|e| TrainError::arg("EPISODES", e))?,
        None => 192,
    };
    let objects = training_objects(&preset.objects)?;
    let bank = Arc::new(
        ModelBank::for_robot(objects, Default::default(), &preset.env.robot)
            .map_err(TrainError::other)?,
    );
    let (provider, _) = guidance_provider(&preset, preset.run.threads)?;
    let grasp = run(
        &preset,
        &bank,
        &provider,
        ReachFollowerParams::default(),
        episodes,
    )?;
    let hover = run(
        &preset,
        &bank,
        &provider,
        ReachFollowerParams {
            close_distance_m: 0.0,
            ..Default::default()
        },
        episodes,
    )?;

    let literal = preset.env.rewards.clone();
    let mut readings: Vec<(&str, RewardConfig)> = vec![("paper literal", literal.clone())];
    let mut h = literal.clone();
    h.params.height_target = HeightTarget::Guidance;
    readings.push(("R_height to g's height", h.clone()));
    let mut s = literal.clone();
    s.params.pregrasp_shift = true;
    readings.push(("R_pre-grasp shifted", s));
    let mut hs = h;
    hs.params.pregrasp_shift = true;
    readings.push(("both", hs));

    let score = |rw: &RewardConfig, t: &Trace, sums: &mut [f64; 10]| -> f64 {
        let mut out = [0.0; 10];
        let mut total = 0.0;
        for x in &t.inputs {
            total += rw.evaluate(x, &mut out);
            for (s, o) in sums.iter_mut().zip(out) {
                *s += o;
            }
        }
        total
    };
    let groups: Vec<(String, Vec<&Trace>)> = {
        let mut by: BTreeMap<String, Vec<&Trace>> = BTreeMap::new();
        for t in &grasp {
            by.entry(format!("follower {}", t.reason))
                .or_default()
                .push(t);
        }
        let mut v: Vec<_> = by.into_iter().collect();
        v.push((
            "hover at the pre-grasp (all)".into(),
            hover.iter().collect(),
        ));
        let mut hv: BTreeMap<String, Vec<&Trace>> = BTreeMap::new();
        for t in &hover {
            hv.entry(format!("hover {}", t.reason)).or_default().push(t);
        }
        v.extend(hv);
        v
    };
    println!(
        "{} episodes per variant, preset `{}`; mean return per episode (undiscounted)\n",
        episodes, preset.name
    );
    print!("| episodes | n | mean steps |");
    for (name, _) in &readings {
        print!(" {name} |");
    }
    println!();
    println!("|---|---|---|{}", "---|".repeat(readings.len()));
    let names = fastgrasp_env::rewards::term_names();
    let mut terms_md = String::new();
    for (g, ts) in &groups {
        let n = ts.len() as f64;
        let steps = ts.iter().map(|t| t.inputs.len()).sum::<usize>() as f64 / n;
        print!("| {g} | {} | {steps:.0} |", ts.len());
        for (ri, (_, rw)) in readings.iter().enumerate() {
            let mut sums = [0.0; 10];
            let m = ts.iter().map(|t| score(rw, t, &mut sums)).sum::<f64>() / n;
            print!(" {m:.1} |");
            if ri == 0 || ri == readings.len() - 1 {
                terms_md += &format!("| {g} | {} |", readings[ri].0);
                for s in sums {
                    terms_md += &format!(" {:.1} |", s / n);
                }
                terms_md += "\n";
            }
        }
        println!();
    }
    println!("\nMean weighted term sums per episode:\n");
    println!("| episodes | reading | {} |", names.join(" | "));
    println!("|---|---|{}", "---|".repeat(names.len()));
    print!("{terms_md}");
    Ok(())
}
