//! Would the reach follower clone if the policy saw g's reach solution? Runs `EPISODES`
//! follower episodes of a preset (the demonstrator drives; β = 1), records each step's policy
//! observation, the follower's action, and g's whole-body reach solution as the follower
//! computes it at reset (pre-grasp and grasp arm joints, and the base's distance to the
//! pre-grasp and grasp base x along its path; zeros and a 0 flag when g is not reachable),
//! then fits the same actor twice — on the observation alone and on the observation plus the
//! solution — with every fifth episode held out, and prints the held-out MSE per block.
//!
//! `cargo run --release -p fastgrasp-train --example plan_observation -- PRESET.toml [EPISODES] [EPOCHS]`

use std::path::Path;
use std::sync::Arc;

use fastgrasp_core::vec_env::{StepOut, VecEnv};
use fastgrasp_env::model_bank::CompiledScene;
use fastgrasp_env::{ACT_DIM, FastGraspEnv, GraspPose, ModelBank, ObjectSchedule, Reacher};
use fastgrasp_eval::reach_follower::{ReachFollowerFactory, ReachFollowerParams};
use fastgrasp_eval::{CloudKind, ControllerFactory, EpisodeContext, StateView};
use fastgrasp_rl::Demonstrations;
use fastgrasp_train::preset::TrainPreset;
use fastgrasp_train::train::{guidance_provider, training_objects};
use fastgrasp_train::warm_start::imitation_block_mse;
use fastgrasp_train::{Result, TrainError};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Extra observation entries: q_pre (5), q_grasp (5), x_pre − x, x_grasp − x, reachable flag.
const PLAN_DIM: usize = 13;

/// An env that only carries dimensions (the fit never steps it).
struct Dims(usize);

impl VecEnv for Dims {
    fn num_envs(&self) -> usize {
        1
    }
    fn obs_dim(&self) -> usize {
        self.0
    }
    fn act_dim(&self) -> usize {
        ACT_DIM
    }
    fn dt(&self) -> f64 {
        1.0
    }
    fn reset(&mut self, _seed: u64, obs: &mut [f32], _critic: &mut [f32]) {
        obs.iter_mut().for_each(|o| *o = 0.0);
    }
    fn step(&mut self, _actions: &[f32], out: &mut StepOut) {
        out.obs.iter_mut().for_each(|o| *o = 0.0);
    }
}

struct Episode {
    obs: Vec<f32>,
    plan: Vec<f32>,
    labels: Vec<f32>,
    rewards: Vec<f32>,
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: plan_observation PRESET.toml [EPISODES] [EPOCHS]";
    let preset = TrainPreset::load(Path::new(
        args.first().ok_or_else(|| TrainError::other(usage))?,
    ))?;
    let episodes: usize = match args.get(1) {
        Some(n) => n.parse().map_err(|e| TrainError::arg("EPISODES", e))?,
        None => 400,
    };
    let mut bc = preset.warm_start.bc.clone();
    if let Some(e) = args.get(2) {
        bc.epochs = e.parse().map_err(|e| TrainError::arg("EPOCHS", e))?;
    }
    let bank = Arc::new(
        ModelBank::for_robot(
            training_objects(&preset.objects)?,
            Default::default(),
            &preset.env.robot,
        )
        .map_err(TrainError::other)?,
    );
    let (provider, _) = guidance_provider(&preset, preset.run.threads)?;
    let env_cfg = Arc::new(preset.env.clone());
    let params = ReachFollowerParams::default();
    let factory = ReachFollowerFactory {
        params: params.clone(),
    };
    let t0 = std::time::Instant::now();
    let eps: Vec<Episode> = (0..episodes)
        .into_par_iter()
        .map(|i| -> Result<Episode> {
            let obj = i % bank.len();
            let mut e = FastGraspEnv::new(
                env_cfg.clone(),
                bank.clone(),
                provider.clone(),
                300_000 + i,
                11,
                ObjectSchedule::Fixed(obj),
            );
            e.set_difficulty(1.0);
            let mut obs = vec![0f32; FastGraspEnv::obs_dim()];
            e.reset(&mut obs).map_err(TrainError::other)?;
            let g = *e.guidance();
            // g's reach solution, as the follower computes it at reset.
            let (q_pre, q_gr, x_pre, x_gr, ok) = {
                let s = StateView::new(&e);
                let scene = CompiledScene {
                    model: s.data().model().clone(),
                    layout: s.layout().clone(),
                };
                let mut r = Reacher::new(&scene, s.config(), s.table_top(), params.reach.clone())
                    .map_err(TrainError::other)?;
                let res = r.check(&GraspPose {
                    pos: Vector3::from(g.pos),
                    rot: fastgrasp_core::matrix_from_euler(g.rot),
                    qpos: g.qpos,
                });
                match (res.reachable, res.pregrasp, res.grasp) {
                    (true, Some(p), Some(q)) => (p.q_arm, q.q_arm, p.base_x, q.base_x, 1.0),
                    _ => ([0.0; 5], [0.0; 5], 0.0, 0.0, 0.0),
                }
            };
            let mut ctl = factory.make();
            ctl.reset(&EpisodeContext {
                trial: i as u64,
                seed: 11 ^ i as u64,
                object: Some(bank.object(obj)),
                env_config: &env_cfg,
                guidance: &g,
                point_cloud: CloudKind::Full,
                state: Some(StateView::new(&e)),
            })
            .unwrap();
            let mut ep = Episode {
                obs: Vec::new(),
                plan: Vec::new(),
                labels: Vec::new(),
                rewards: Vec::new(),
            };
            loop {
                let x = StateView::new(&e).base_pose()[0];
                let a = ctl.act(&obs, Some(&StateView::new(&e))).unwrap();
                ep.obs.extend_from_slice(&obs);
                ep.plan.extend(q_pre.iter().chain(&q_gr).map(|&v| v as f32));
                ep.plan.extend([
                    (ok * (x_pre - x)) as f32,
                    (ok * (x_gr - x)) as f32,
                    ok as f32,
                ]);
                ep.labels.extend_from_slice(&a);
                let r = e.step(&a, &mut obs);
                ep.rewards.push(r.reward as f32);
                if r.end.is_some() {
                    return Ok(ep);
                }
            }
        })
        .collect::<Result<_>>()?;
    let od = FastGraspEnv::obs_dim();
    let (mut fit, mut held) = (
        [
            Demonstrations::new(od, ACT_DIM),
            Demonstrations::new(od + PLAN_DIM, ACT_DIM),
        ],
        [
            Demonstrations::new(od, ACT_DIM),
            Demonstrations::new(od + PLAN_DIM, ACT_DIM),
        ],
    );
    let gamma = preset.ppo.algorithm.gamma;
    for (i, ep) in eps.iter().enumerate() {
        let t = ep.rewards.len();
        let aug: Vec<f32> = (0..t)
            .flat_map(|k| {
                ep.obs[k * od..(k + 1) * od]
                    .iter()
                    .chain(&ep.plan[k * PLAN_DIM..(k + 1) * PLAN_DIM])
                    .copied()
                    .collect::<Vec<_>>()
            })
            .collect();
        let to = if i % 5 == 4 { &mut held } else { &mut fit };
        to[0].push_episode(&ep.obs, &ep.labels, &ep.rewards, gamma);
        to[1].push_episode(&aug, &ep.labels, &ep.rewards, gamma);
    }
    println!(
        "{} episodes ({} reachable g) in {:.0} s; {} fitted / {} held-out transitions; {} epochs\n",
        eps.len(),
        eps.iter()
            .filter(|e| e.plan.get(PLAN_DIM - 1) == Some(&1.0))
            .count(),
        t0.elapsed().as_secs_f64(),
        fit[0].len(),
        held[0].len(),
        bc.epochs
    );
    println!("| observation | fitted base / arm / hand | held-out base / arm / hand |");
    println!("|---|---|---|");
    for (k, name) in ["the policy's (58)", "+ g's reach solution (71)"]
        .iter()
        .enumerate()
    {
        let dir = tempfile::tempdir().map_err(TrainError::other)?;
        let mut ppo = preset.ppo.clone();
        ppo.runner.num_envs = 1;
        let mut runner = fastgrasp_rl::Runner::new(Box::new(Dims(fit[k].obs_dim)), ppo, dir.path())
            .map_err(TrainError::other)?;
        runner
            .behaviour_clone(&fit[k], &bc)
            .map_err(TrainError::other)?;
        let p = runner.policy();
        let f = imitation_block_mse(&p, &fit[k], 0)?;
        let h = imitation_block_mse(&p, &held[k], 0)?;
        println!(
            "| {name} | {:.5} / {:.5} / {:.5} | {:.5} / {:.5} / {:.5} |",
            f[0], f[1], f[2], h[0], h[1], h[2]
        );
    }
    Ok(())
}
