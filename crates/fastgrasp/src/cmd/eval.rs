//! `fastgrasp eval`: N trials per held-out object with one controller → per-object and
//! easy / hard / average S.R. and HO.D. with 95 % intervals (paper §V-A, Table I), as JSON,
//! Markdown and CSV. `--shard i/N` runs a deterministic slice (resumable from its file in
//! `--out`); `fastgrasp eval merge DIR...` combines the shards bit-identically to an
//! unsharded run; `eval compare A B` pairs two runs of the same trials (discordant trials,
//! McNemar's exact test); `eval keyframes` and `eval record` replay one trial as pictures or as
//! a rerun recording (docs/eval.md).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use fastgrasp_env::{GuidanceProvider, HeuristicGuidance};
use fastgrasp_eval::tables::{per_object_csv, table1_csv, table1_markdown};
use fastgrasp_eval::{
    BootstrapConfig, CloudKind, ControllerFactory, EvalSpec, Report, ShardSpec, merge_dirs,
    report_of, run_shard,
};
use fastgrasp_pipeline::GraspPipeline;
use fastgrasp_train::TrainPreset;
use serde_json::json;

use super::Output;

#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    pub command: Option<EvalCommand>,
    #[command(flatten)]
    pub run: RunArgs,
}

#[allow(clippy::large_enum_variant)]
#[derive(clap::Subcommand, Debug)]
pub enum EvalCommand {
    /// Replay one trial of a run (same flags as the run) and render keyframe PNGs (approach,
    /// first contact, lift or end) into --out (default out/keyframes).
    Keyframes {
        /// Global trial id (object index × trials per object + k), as in the shard files.
        #[arg(long)]
        trial: u64,
        /// Pixels per view (two views per picture).
        #[arg(long, default_value_t = 480)]
        size: u32,
        #[command(flatten)]
        run: RunArgs,
    },
    /// Replay one trial of a run (same flags as the run) and write a rerun `.rrd` recording
    /// of it: robot bodies, object, point cloud, the CVAE's candidates and the chosen guidance,
    /// tactile bits and reward terms over sim time. Needs the `rerun` cargo feature.
    Record {
        /// Global trial id (object index × trials per object + k), as in the shard files.
        #[arg(long)]
        trial: u64,
        /// CVAE checkpoint proposing the candidates shown when the run's guidance is not the
        /// grasp pipeline (scripted controllers); a learned policy's run uses its own.
        #[arg(long, default_value = "models/cvae-default")]
        cvae: PathBuf,
        /// Overwrite an existing --out file.
        #[arg(long)]
        force: bool,
        #[command(flatten)]
        run: RunArgs,
    },
    /// Pair two runs of the same objects, trials and seed: trials only one succeeds on and
    /// McNemar's exact test, overall and per difficulty.
    Compare {
        /// Run A: its --out folder (or shard files).
        a: PathBuf,
        /// Run B, compared against A.
        b: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Merge the shard files of one run (every shard-*.json in the folders) into its report.
    Merge {
        /// Folders (or files) holding shard-*.json.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where to write report.json, table1.md, table1.csv, per_object.csv (default: the first folder).
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
}

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// burgess (the reactive QP baseline) | reach-follower (follows g's reach solution) | zero | random.
    #[arg(long, default_value = "burgess")]
    pub controller: String,
    /// Checkpoint (or run) folder of a learned policy (`fastgrasp train`); replaces
    /// --controller. Its run's `preset.toml` gives the env config and the grasp pipeline.
    #[arg(long)]
    pub ckpt: Option<PathBuf>,
    /// Training preset of --ckpt (default: the `preset.toml` of its run folder).
    #[arg(long)]
    pub preset: Option<PathBuf>,
    /// test (60 easy + 36 hard held-out objects of the default library) | primitives | a set folder.
    #[arg(long, default_value = "test")]
    pub objects: String,
    #[arg(long, default_value_t = 5)]
    pub trials_per_object: u32,
    /// Point cloud given to the method's perception: full | partial.
    #[arg(long, default_value = "full")]
    pub pc: String,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Run shard i of N (0-based), e.g. 3/10.
    #[arg(long)]
    pub shard: Option<String>,
    /// Output folder: the shard file (resumed if present) and, for a whole run, the tables
    /// (`eval keyframes`: the pictures' folder; `eval record`: the `.rrd` file).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Env config TOML (default: built-in defaults = configs/env.toml).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Burgess parameters TOML (every key optional; default: BurgessParams::default()).
    #[arg(long)]
    pub burgess_config: Option<PathBuf>,
    /// Reach-follower parameters TOML (every key optional; default:
    /// ReachFollowerParams::default(); `--controller reach-follower` only).
    #[arg(long)]
    pub follower_config: Option<PathBuf>,
    /// Guidance of a scripted controller: `heuristic` (palm beside the object centre) or
    /// `dataset:DIR` (the first validated grasp of a `fastgrasp synth` dataset that the
    /// whole-body reach check accepts at the episode's object pose; an oracle that measures the
    /// robot and the guided demonstrator apart from the grasp generator), or
    /// `pipeline:PRESET.toml` (the grasp pipeline of a training preset: its CVAE, selection,
    /// reach filter and refinement, exactly as a policy trained with it sees; the preset's
    /// robot must be the run's).
    #[arg(long, default_value = "heuristic")]
    pub guidance: String,
    /// Override robot.max_forward_speed (m/s), e.g. 0.65 for the paper's reduced speed.
    #[arg(long)]
    pub max_forward_speed: Option<f64>,
    /// Override robot.max_yaw_rate (rad/s).
    #[arg(long)]
    pub max_yaw_rate: Option<f64>,
    /// Override episode.time_limit_s (s); at 0.65 m/s the 6 s default leaves < 2 s to hold.
    #[arg(long)]
    pub time_limit_s: Option<f64>,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Object library seed for `--objects test`.
    #[arg(long, default_value_t = 0)]
    pub library_seed: u64,
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> anyhow::Result<Output> {
    match a.command {
        Some(EvalCommand::Merge { dirs, out, json }) => merge(&dirs, out, json),
        Some(EvalCommand::Compare { a, b, json }) => compare(&a, &b, json),
        Some(EvalCommand::Keyframes { trial, size, run }) => keyframes(trial, size, run),
        Some(EvalCommand::Record {
            trial,
            cvae,
            force,
            run,
        }) => super::record::record(trial, &cvae, force, run),
        None => run_eval(a.run),
    }
}

/// Controller, guidance provider and (for learned policies) the training env config.
pub type Setup = (
    Box<dyn ControllerFactory>,
    Arc<dyn GuidanceProvider>,
    Option<fastgrasp_env::EnvConfig>,
);

/// The learned policy at `ckpt` (`fastgrasp_train::learned_setup`) with the preset's cloud
/// replaced by `point_cloud` and `threads` selectors (0 = rayon's default pool), as a
/// [`Setup`], with the run's grasp pipeline when its guidance comes from one.
pub fn learned_setup_with_pipeline(
    ckpt: &Path,
    preset: Option<&Path>,
    point_cloud: CloudKind,
    threads: usize,
) -> anyhow::Result<(Setup, Option<Arc<GraspPipeline>>)> {
    let cloud = point_cloud;
    let threads = if threads == 0 {
        rayon_threads()
    } else {
        threads
    };
    let s = fastgrasp_train::learned_setup(ckpt, preset, cloud, threads)
        .map_err(|e| anyhow::anyhow!("--ckpt {e}"))?;
    Ok(((Box::new(s.factory), s.guidance, Some(s.env)), s.pipeline))
}

/// [`learned_setup_with_pipeline`] without the pipeline.
pub fn learned_setup(
    ckpt: &Path,
    preset: Option<&Path>,
    point_cloud: CloudKind,
    threads: usize,
) -> anyhow::Result<Setup> {
    learned_setup_with_pipeline(ckpt, preset, point_cloud, threads).map(|(s, _)| s)
}

pub(super) fn factory(a: &RunArgs, point_cloud: CloudKind) -> anyhow::Result<Setup> {
    if let Some(c) = &a.ckpt {
        return learned_setup(c, a.preset.as_deref(), point_cloud, a.threads);
    }
    Ok((
        factory_by_name(
            &a.controller,
            a.burgess_config.as_deref(),
            a.follower_config.as_deref(),
        )?,
        Arc::new(HeuristicGuidance),
        None,
    ))
}

/// The guidance of the run: the factory's, or with `--guidance dataset:DIR` the reach-filtered
/// dataset grasps (scripted controllers only).
pub(super) fn guidance_of(
    a: &RunArgs,
    from_factory: Arc<dyn GuidanceProvider>,
    env_config: &fastgrasp_env::EnvConfig,
    objects: &[fastgrasp_core::ObjectModel],
) -> anyhow::Result<Arc<dyn GuidanceProvider>> {
    if a.guidance == "heuristic" {
        return Ok(from_factory);
    }
    if a.ckpt.is_some() {
        anyhow::bail!(
            "--guidance {} is for scripted controllers; a --ckpt policy uses its preset's pipeline (--preset)",
            a.guidance
        );
    }
    if let Some(file) = a.guidance.strip_prefix("pipeline:") {
        return pipeline_guidance(Path::new(file), env_config, a.threads);
    }
    let Some(dir) = a.guidance.strip_prefix("dataset:") else {
        anyhow::bail!(
            "--guidance `{}`: use heuristic, dataset:DIR (a `fastgrasp synth --out` folder) or pipeline:PRESET.toml",
            a.guidance
        );
    };
    let grasps = fastgrasp_eval::dataset_guidance::load_dataset(Path::new(dir), objects, 0)?;
    let empty = grasps.values().filter(|g| g.is_empty()).count();
    if empty == objects.len() {
        anyhow::bail!(
            "--guidance {}: the dataset has no validated grasp of any of the {} objects",
            a.guidance,
            objects.len()
        );
    }
    if empty > 0 {
        eprintln!(
            "note: --guidance {}: {empty} of {} objects have no validated grasp (heuristic guidance for them)",
            a.guidance,
            objects.len()
        );
    }
    let bank = Arc::new(fastgrasp_env::ModelBank::for_robot(
        objects.to_vec(),
        Default::default(),
        &env_config.robot,
    )?);
    use fastgrasp_eval::dataset_guidance::ReachableDatasetGuidance;
    // The reach follower is given the grasps its own check (pre-shaped hand) accepts.
    let provider = if a.controller == "reach-follower" {
        let follower = fastgrasp_eval::scripted::follower_params(a.follower_config.as_deref())
            .map_err(|e| anyhow::anyhow!("--follower-config {e}"))?;
        ReachableDatasetGuidance::for_follower(bank, grasps, env_config.clone(), &follower)?
    } else {
        ReachableDatasetGuidance::new(bank, grasps, env_config.clone(), Default::default())?
    };
    Ok(Arc::new(provider))
}

/// `--guidance pipeline:FILE`: the grasp pipeline of the training preset `file`, whose robot
/// must be the run's (its reach filter judges grasps for that robot).
fn pipeline_guidance(
    file: &Path,
    env_config: &fastgrasp_env::EnvConfig,
    threads: usize,
) -> anyhow::Result<Arc<dyn GuidanceProvider>> {
    let preset = TrainPreset::load(file)
        .map_err(|e| anyhow::anyhow!("--guidance pipeline:{}: {e}", file.display()))?;
    if preset.env.robot != env_config.robot {
        anyhow::bail!(
            "--guidance pipeline:{}: the preset's [env.robot] differs from the run's (--config): pass --config with the same robot, or a preset for this robot",
            file.display()
        );
    }
    let threads = if threads == 0 {
        rayon_threads()
    } else {
        threads
    };
    let (g, _) = fastgrasp_train::train::guidance_provider(&preset, threads)
        .map_err(|e| anyhow::anyhow!("--guidance pipeline:{}: {e}", file.display()))?;
    Ok(g)
}

/// The env config of a run: `--config`, else the learned policy's training env, else the
/// defaults; then the speed / time-limit overrides; validated.
pub(super) fn env_config_of(
    a: &RunArgs,
    trained_env: Option<fastgrasp_env::EnvConfig>,
) -> anyhow::Result<fastgrasp_env::EnvConfig> {
    let mut env_config = match (&a.config, trained_env) {
        (None, Some(e)) => e,
        _ => super::sim::load_env_config(&a.config)?,
    };
    if let Some(v) = a.max_forward_speed {
        env_config.robot.max_forward_speed = v;
    }
    if let Some(v) = a.max_yaw_rate {
        env_config.robot.max_yaw_rate = v;
    }
    if let Some(v) = a.time_limit_s {
        env_config.episode.time_limit_s = v;
    }
    env_config.validate()?;
    Ok(env_config)
}

/// A learned controller's observation length must be the env config's (a policy trained
/// with `observation.reach_plan` needs it in `--config` too).
pub(super) fn check_obs_dim(
    factory: &dyn ControllerFactory,
    env_config: &fastgrasp_env::EnvConfig,
) -> anyhow::Result<()> {
    if let Some(d) = factory.obs_dim()
        && d != env_config.observation.obs_dim()
    {
        anyhow::bail!(
            "{}: the policy reads {d} observation entries, the env config gives {} (observation.reach_plan = {}): use the env config it was trained with (omit --config)",
            factory.name(),
            env_config.observation.obs_dim(),
            env_config.observation.reach_plan
        );
    }
    Ok(())
}

/// Worker threads of rayon's default pool.
fn rayon_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// The scripted controller `controller` (`fastgrasp_eval::scripted`) with its parameter
/// file, if given: `--burgess-config` for `burgess`, `--follower-config` for
/// `reach-follower`; either file given to another controller is refused, not ignored.
pub fn factory_by_name(
    controller: &str,
    burgess_config: Option<&Path>,
    follower_config: Option<&Path>,
) -> anyhow::Result<Box<dyn ControllerFactory>> {
    use fastgrasp_eval::scripted::{burgess_params, follower_params, scripted_factory};
    if burgess_config.is_some() && controller != "burgess" {
        anyhow::bail!("--burgess-config is for --controller burgess, not `{controller}`");
    }
    if follower_config.is_some() && controller != "reach-follower" {
        anyhow::bail!("--follower-config is for --controller reach-follower, not `{controller}`");
    }
    let burgess =
        burgess_params(burgess_config).map_err(|e| anyhow::anyhow!("--burgess-config {e}"))?;
    let follower =
        follower_params(follower_config).map_err(|e| anyhow::anyhow!("--follower-config {e}"))?;
    Ok(scripted_factory(controller, burgess, follower)?)
}

pub fn write_tables(dir: &Path, r: &Report) -> anyhow::Result<Vec<PathBuf>> {
    let files = [
        ("report.json", serde_json::to_string_pretty(r)?),
        ("table1.md", table1_markdown(&[r])),
        ("table1.csv", table1_csv(&[r])),
        ("per_object.csv", per_object_csv(r)),
    ];
    let mut out = Vec::new();
    for (name, text) in files {
        let p = dir.join(name);
        fastgrasp_core::write_atomic(&p, text.as_bytes())?;
        out.push(p);
    }
    Ok(out)
}

fn human(r: &Report) -> String {
    let f = |g: &fastgrasp_eval::GroupResult| {
        format!(
            "S.R. {:.2} % [{:.2}, {:.2}]  HO.D. {}",
            100.0 * g.sr,
            100.0 * g.sr_ci[0],
            100.0 * g.sr_ci[1],
            g.hod_cm
                .map(|h| format!("{h:.2} cm"))
                .unwrap_or_else(|| "-".into())
        )
    };
    format!(
        "{} on {} ({} trials, {} per object)\n  easy ({:>2}): {}\n  hard ({:>2}): {}\n  average  : {}\n  end reasons: {:?}",
        r.controller,
        r.objects_source,
        r.trials,
        r.trials_per_object,
        r.easy.objects,
        f(&r.easy),
        r.hard.objects,
        f(&r.hard),
        f(&r.average),
        r.average.reasons
    )
}

fn run_eval(a: RunArgs) -> anyhow::Result<Output> {
    let t0 = Instant::now();
    let point_cloud = CloudKind::parse(&a.pc)?;
    let shard = match &a.shard {
        Some(s) => ShardSpec::parse(s)?,
        None => ShardSpec::default(),
    };
    let (factory, guidance, trained_env) = factory(&a, point_cloud)?;
    let env_config = env_config_of(&a, trained_env)?;
    check_obs_dim(factory.as_ref(), &env_config)?;
    eprintln!("loading objects `{}` ...", a.objects);
    let objects = fastgrasp_eval::objects::load_objects(&a.objects, a.library_seed)?;
    let guidance = guidance_of(&a, guidance, &env_config, &objects)?;
    let spec = EvalSpec {
        env_config,
        objects,
        objects_source: a.objects.clone(),
        trials_per_object: a.trials_per_object,
        seed: a.seed,
        point_cloud,
        bootstrap: BootstrapConfig::default(),
        threads: a.threads,
        checkpoint_every: 32,
    };
    let total = shard
        .trials(spec.objects.len() as u64 * spec.trials_per_object as u64)
        .len();
    let pb = super::progress(total as u64, &format!("trials (shard {shard})"));
    let progress = |done: usize, _total: usize| pb.set_position(done as u64);
    let res = run_shard(
        &spec,
        factory.as_ref(),
        guidance,
        shard,
        a.out.as_deref(),
        &progress,
    )?;
    pb.finish_and_clear();
    if let Some(n) = &res.note {
        eprintln!("{n}");
    }
    let report = report_of(&res.file.header, &res.file.trials);
    let whole = shard.count == 1;
    let mut written = Vec::new();
    if let (Some(dir), true) = (&a.out, whole) {
        written = write_tables(dir, &report)?;
    }
    let mut v = report.summary_json();
    let o = v.as_object_mut().expect("summary is an object");
    o.insert("shard".into(), json!(shard.to_string()));
    o.insert("partial".into(), json!(!whole));
    o.insert(
        "max_forward_speed".into(),
        json!(spec.env_config.robot.max_forward_speed),
    );
    o.insert(
        "max_yaw_rate".into(),
        json!(spec.env_config.robot.max_yaw_rate),
    );
    o.insert(
        "time_limit_s".into(),
        json!(spec.env_config.episode.time_limit_s),
    );
    o.insert("resumed_trials".into(), json!(res.resumed));
    o.insert("ran_trials".into(), json!(res.ran));
    o.insert("wall_s".into(), json!(t0.elapsed().as_secs_f64()));
    o.insert("shard_file".into(), json!(res.path));
    o.insert("written".into(), json!(written));
    let mut h = human(&report);
    if !whole {
        h += &format!(
            "\n  (shard {shard} only: merge all shards with `fastgrasp eval merge DIR` for the run's figures)"
        );
    }
    Ok(Output {
        json: a.json,
        human: h,
        value: v,
    })
}

fn compare(a: &Path, b: &Path, json: bool) -> anyhow::Result<Output> {
    let c = fastgrasp_eval::compare_dirs(&[a.to_path_buf()], &[b.to_path_buf()])?;
    let row = |name: &str, g: &fastgrasp_eval::PairedCounts| {
        format!(
            "{name:>4}: {} trials, A {} / B {} successes ({:+.2} points), only A {} / only B {}, \
             exact sign test p = {:.3}",
            g.trials,
            g.a_successes,
            g.b_successes,
            100.0 * g.delta(),
            g.a_only,
            g.b_only,
            g.p_value
        )
    };
    let human = format!(
        "A = {} ({}), B = {} ({}){}\n{}\n{}\n{}",
        a.display(),
        c.a_controller,
        b.display(),
        c.b_controller,
        if c.same_env {
            ""
        } else {
            "; the env configurations differ"
        },
        row("all", &c.all),
        row("easy", &c.easy),
        row("hard", &c.hard)
    );
    Ok(Output {
        json,
        human,
        value: json!({
            "a": a, "b": b,
            "a_controller": c.a_controller, "b_controller": c.b_controller,
            "same_env": c.same_env,
            "trials": c.all.trials,
            "a_successes": c.all.a_successes, "b_successes": c.all.b_successes,
            "a_only": c.all.a_only, "b_only": c.all.b_only,
            "p_value": c.all.p_value,
            "easy": c.easy, "hard": c.hard,
        }),
    })
}

fn merge(dirs: &[PathBuf], out: Option<PathBuf>, json: bool) -> anyhow::Result<Output> {
    let (header, report) = merge_dirs(dirs)?;
    let out = out.unwrap_or_else(|| dirs[0].clone());
    let out = if out.is_file() {
        out.parent().map(Path::to_path_buf).unwrap_or_default()
    } else {
        out
    };
    let written = write_tables(&out, &report)?;
    let mut v = report.summary_json();
    let o = v.as_object_mut().expect("summary is an object");
    o.insert("partial".into(), json!(false));
    o.insert("written".into(), json!(written));
    o.insert(
        "max_forward_speed".into(),
        header.env_config["robot"]["max_forward_speed"].clone(),
    );
    Ok(Output {
        json,
        human: human(&report),
        value: v,
    })
}

fn keyframes(trial: u64, size: u32, a: RunArgs) -> anyhow::Result<Output> {
    let point_cloud = CloudKind::parse(&a.pc)?;
    let (factory, guidance, trained_env) = factory(&a, point_cloud)?;
    let env_config = env_config_of(&a, trained_env)?;
    check_obs_dim(factory.as_ref(), &env_config)?;
    let objects = fastgrasp_eval::objects::load_objects(&a.objects, a.library_seed)?;
    let guidance = guidance_of(&a, guidance, &env_config, &objects)?;
    let total = objects.len() as u64 * a.trials_per_object as u64;
    if trial >= total {
        anyhow::bail!("--trial {trial}: the run has {total} trials (0..{total})");
    }
    let bank = Arc::new(fastgrasp_env::ModelBank::for_robot(
        objects,
        Default::default(),
        &env_config.robot,
    )?);
    let runner = fastgrasp_eval::trial::TrialRunner {
        env_config: Arc::new(env_config),
        bank: bank.clone(),
        guidance,
        factory: factory.as_ref(),
        point_cloud,
        seed: a.seed,
        trials_per_object: a.trials_per_object,
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/keyframes"));
    let (rec, frames) = fastgrasp_eval::keyframes::trial_keyframes(&runner, trial, &out, size)?;
    let object = bank.object(rec.object).id.clone();
    let human = format!(
        "trial {trial} ({object}, k = {}): {} after {} steps, HO.D. {:?} cm; keyframes: {}",
        rec.k,
        rec.reason,
        rec.length,
        rec.hod_cm,
        frames
            .iter()
            .map(|f| format!("{} (step {}) {}", f.name, f.step, f.png.display()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let v = json!({"trial": trial, "object": object, "record": rec, "keyframes": frames});
    Ok(Output {
        json: a.json,
        human,
        value: v,
    })
}
