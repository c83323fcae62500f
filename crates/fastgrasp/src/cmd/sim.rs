//! `fastgrasp sim rollout | bench | snapshot | info`: the simulation on its own.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::Context;
use fastgrasp_core::{SeedStream, StepOut, VecEnv, seeded_rng};
use fastgrasp_env::{ACT_DIM, EnvConfig, HeuristicGuidance, ModelBank, OBS_DIM, VecFastGrasp};
use rand::RngExt;
use serde_json::json;

use super::Output;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub command: SimCommand,
}

/// Options shared by the sim commands.
#[derive(clap::Args, Debug, Clone)]
pub struct EnvOpts {
    /// Env config TOML (defaults: configs/env.toml values, built in).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Objects: `primitives` (built-in cube, cylinders, box), `test` (held-out objects of the
    /// default library), or a set folder written by `fastgrasp objects generate|import`.
    #[arg(long, default_value = "primitives")]
    pub objects: String,
    /// Seed (episodes, randomization, random policy).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print one JSON object as the last line.
    #[arg(long)]
    pub json: bool,
}

#[derive(clap::Subcommand, Debug)]
pub enum SimCommand {
    /// Run episodes with a simple policy and report each episode.
    Rollout {
        #[arg(long, default_value_t = 4)]
        envs: usize,
        #[arg(long, default_value_t = 8)]
        episodes: usize,
        /// random | zero | forward (drive at full speed, arm at home, hand open)
        #[arg(long, default_value = "random")]
        policy: String,
        #[arg(long, default_value_t = 0)]
        threads: usize,
        #[command(flatten)]
        opts: EnvOpts,
    },
    /// Env policy steps/s against bare mj_step of the same models (same process).
    Bench {
        #[arg(long, default_value_t = 48)]
        envs: usize,
        #[arg(long, default_value_t = 2)]
        threads: usize,
        #[arg(long, default_value_t = 10.0)]
        seconds: f64,
        #[command(flatten)]
        opts: EnvOpts,
    },
    /// Render the scene (and the hand closed on an object) to PNG.
    Snapshot {
        #[arg(long, default_value = "scene.png")]
        out: PathBuf,
        #[arg(long, default_value_t = 480)]
        size: u32,
        #[command(flatten)]
        opts: EnvOpts,
    },
    /// Model statistics of the whole-body robot scene.
    Info {
        #[command(flatten)]
        opts: EnvOpts,
    },
}

pub fn load_env_config(path: &Option<PathBuf>) -> anyhow::Result<EnvConfig> {
    Ok(match path {
        Some(p) => EnvConfig::from_toml_file(p).context("--config (env config)")?,
        None => EnvConfig::default(),
    })
}

/// The object set named by `--objects` as a model bank.
/// The robot (its joint-4 lock) is the one `--config` describes.
fn object_bank(opts: &EnvOpts) -> anyhow::Result<Arc<ModelBank>> {
    let objects = fastgrasp_eval::objects::load_objects(&opts.objects, 0)?;
    let cfg = load_env_config(&opts.config)?;
    Ok(Arc::new(ModelBank::for_robot(
        objects,
        Default::default(),
        &cfg.robot,
    )?))
}

pub fn run(args: Args) -> anyhow::Result<Output> {
    match args.command {
        SimCommand::Rollout {
            envs,
            episodes,
            policy,
            threads,
            opts,
        } => rollout(envs, episodes, &policy, threads, &opts),
        SimCommand::Bench {
            envs,
            threads,
            seconds,
            opts,
        } => bench(envs, threads, seconds, &opts),
        SimCommand::Snapshot { out, size, opts } => snapshot(&out, size, &opts),
        SimCommand::Info { opts } => {
            let bank = object_bank(&opts)?;
            let scene = bank.scene(0)?;
            let f = scene.model.ffi();
            let cfg = load_env_config(&opts.config)?;
            let v = json!({"nq": f.nq, "nv": f.nv, "nu": f.nu, "ngeom": f.ngeom, "nsensor": f.nsensor,
                "timestep_s": f.opt.timestep, "obs_dim": OBS_DIM, "act_dim": ACT_DIM,
                "policy_hz": 1.0 / cfg.control.policy_dt(), "physics_hz": cfg.control.physics_hz,
                "substeps": cfg.control.substeps});
            Ok(Output {
                json: opts.json,
                human: format!("{v:#}"),
                value: v,
            })
        }
    }
}

/// Largest `--episodes` of `sim rollout`.
pub const MAX_ROLLOUT_EPISODES: usize = 1_000_000;
/// Largest `--threads`.
pub const MAX_THREADS: usize = 1024;
/// Largest `--size` of `sim snapshot` (pixels per side of each view).
pub const MAX_SNAPSHOT_SIZE: u32 = 4096;
/// Largest `--seconds` of `sim bench`.
pub const MAX_BENCH_SECONDS: f64 = 3600.0;

/// `--envs` in [1, fastgrasp_env::MAX_ENVS] and `--threads` in [0, MAX_THREADS] (0: all cores).
fn check_envs(envs: usize, threads: usize) -> anyhow::Result<()> {
    let max = fastgrasp_env::MAX_ENVS;
    if envs == 0 || envs > max {
        anyhow::bail!("--envs {envs}: must be in [1, {max}] (each env holds a MuJoCo scene)");
    }
    if threads > MAX_THREADS {
        anyhow::bail!("--threads {threads}: must be in [0, {MAX_THREADS}] (0: all cores)");
    }
    Ok(())
}

fn rollout(
    envs: usize,
    episodes: usize,
    policy: &str,
    threads: usize,
    opts: &EnvOpts,
) -> anyhow::Result<Output> {
    check_envs(envs, threads)?;
    if episodes == 0 || episodes > MAX_ROLLOUT_EPISODES {
        anyhow::bail!("--episodes {episodes}: must be in [1, {MAX_ROLLOUT_EPISODES}]");
    }
    if !["random", "zero", "forward"].contains(&policy) {
        anyhow::bail!("unknown --policy `{policy}`: use random, zero or forward");
    }
    let cfg = load_env_config(&opts.config)?;
    let guidance = Arc::new(HeuristicGuidance);
    let mut env = VecFastGrasp::new(cfg, object_bank(opts)?, guidance, envs, threads, opts.seed)?;
    let n = env.num_envs();
    let d = env.obs_dim();
    let mut obs = vec![0f32; n * d];
    env.reset(opts.seed, &mut obs, &mut []);
    let mut out = StepOut::new(n, d, 0);
    let mut rng = seeded_rng(opts.seed, SeedStream::Policy, 0);
    let mut actions = vec![0f32; n * ACT_DIM];
    let hand_range = env.envs()[0].layout().hand_range;
    let pb = super::progress(episodes as u64, "episodes");
    let mut records = Vec::new();
    while records.len() < episodes {
        match policy {
            "random" => actions
                .iter_mut()
                .for_each(|a| *a = rng.random_range(-1.0..=1.0)),
            "forward" => {
                actions.iter_mut().for_each(|a| *a = 0.0);
                for i in 0..n {
                    actions[i * ACT_DIM] = 1.0;
                    for (k, r) in hand_range.iter().enumerate() {
                        // hand fully open: the action that maps to q = 0
                        actions[i * ACT_DIM + 7 + k] = (-1.0 - 2.0 * r[0] / (r[1] - r[0])) as f32;
                    }
                }
            }
            _ => actions.iter_mut().for_each(|a| *a = 0.0),
        }
        env.step(&actions, &mut out);
        for e in out.episodes.drain(..) {
            if records.len() < episodes {
                pb.inc(1);
                records.push(e);
            }
        }
    }
    pb.finish_and_clear();
    let names = env.reward_term_names();
    let eps: Vec<serde_json::Value> = records
        .iter()
        .map(|e| {
            let terms: serde_json::Map<String, serde_json::Value> =
                names.iter().zip(&e.term_sums).map(|(k, v)| (k.clone(), json!(v))).collect();
            json!({"env": e.env, "object": e.object, "length": e.length, "reason": e.reason,
                   "success": e.success, "hod_cm": e.hod_cm, "return": e.ret, "reward_terms": terms})
        })
        .collect();
    let successes = records.iter().filter(|e| e.success).count();
    let mut human = format!(
        "{:<4} {:<18} {:>6} {:<11} {:>7} {:>8}\n",
        "env", "object", "steps", "reason", "success", "return"
    );
    for e in &records {
        human += &format!(
            "{:<4} {:<18} {:>6} {:<11} {:>7} {:>8.2}\n",
            e.env, e.object, e.length, e.reason, e.success, e.ret
        );
    }
    let v = json!({"policy": policy, "guidance": "heuristic", "envs": n, "seed": opts.seed,
        "episodes": eps, "successes": successes, "diverged": env.diverged_total()});
    Ok(Output {
        json: opts.json,
        human,
        value: v,
    })
}

fn bench(envs: usize, threads: usize, seconds: f64, opts: &EnvOpts) -> anyhow::Result<Output> {
    check_envs(envs, threads)?;
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= MAX_BENCH_SECONDS) {
        anyhow::bail!("--seconds {seconds}: must be in (0, {MAX_BENCH_SECONDS}] s");
    }
    let cfg = load_env_config(&opts.config)?;
    let mut env = VecFastGrasp::new(
        cfg,
        object_bank(opts)?,
        Arc::new(HeuristicGuidance),
        envs,
        threads,
        opts.seed,
    )?;
    eprintln!("benchmarking {envs} envs on {threads} threads for {seconds} s ...");
    let r = fastgrasp_env::bench::bench(&mut env, threads, seconds, opts.seed);
    let human = format!(
        "env: {:.0} policy steps/s, raw mj_step: {:.0} policy steps/s, ratio {:.3} ({} MuJoCo steps per policy step)",
        r.policy_steps_per_s, r.raw_policy_steps_per_s, r.ratio, r.mj_steps_per_policy_step
    );
    Ok(Output {
        json: opts.json,
        human,
        value: serde_json::to_value(&r)?,
    })
}

fn snapshot(out: &std::path::Path, size: u32, opts: &EnvOpts) -> anyhow::Result<Output> {
    if !(16..=MAX_SNAPSHOT_SIZE).contains(&size) {
        anyhow::bail!("--size {size}: must be in [16, {MAX_SNAPSHOT_SIZE}] pixels (default 480)");
    }
    let cfg = load_env_config(&opts.config)?;
    let paths = fastgrasp_env::snapshot::scene_and_grasp_pictures(
        cfg,
        object_bank(opts)?,
        out,
        size,
        opts.seed,
    )?;
    let v = json!({"scene_png": paths.0, "grasp_png": paths.1});
    Ok(Output {
        json: opts.json,
        human: format!("wrote {} and {}", paths.0.display(), paths.1.display()),
        value: v,
    })
}
