//! `fastgrasp deploy`: the 15 Hz deployment loop (paper §III Real-world Setup, §V-D) on the
//! in-process simulator (`--transport sim`, lock step) or over ROS 2 (`--transport ros2`, real
//! time; needs the `ros2` cargo feature and a robot or `fastgrasp-bridge` on the topics of
//! `configs/deploy.toml`). Controller: `--ckpt DIR`, else the shipped policy at
//! `models/policy-default/` (the modifiers policy, run with its follower) when present, else the scripted baseline (docs/deploy.md).

use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use fastgrasp_deploy::{
    Controller, DeployConfig, DeployLoop, RobotModel, ScriptedBaseline, SimRobot,
};
use fastgrasp_env::{CloudGuidance, HeuristicGuidance};
use fastgrasp_pipeline::GraspPipeline;
use fastgrasp_train::GuidanceSource;
use serde_json::json;

use super::Output;

/// Where the shipped policy lives (relative to the working directory).
pub const DEFAULT_POLICY_DIR: &str = "models/policy-default";

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Transport {
    /// The simulator in this process, stepped in lock step with the loop.
    Sim,
    /// ROS 2 over DDS (feature `ros2`): a robot or `fastgrasp-bridge`.
    Ros2,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Robot transport.
    #[arg(long, value_enum, default_value = "sim")]
    pub transport: Transport,
    /// Policy checkpoint directory (`fastgrasp_rl::Policy::load`).
    #[arg(long)]
    pub ckpt: Option<PathBuf>,
    /// Deployment config (TOML, configs/deploy.toml format); default: built-in defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Override `loop.episodes`.
    #[arg(long)]
    pub episodes: Option<u32>,
    /// Use the scripted baseline even if a shipped policy exists.
    #[arg(long)]
    pub scripted: bool,
    /// For a modifiers policy: run its demonstrator alone (modifiers zero), the paired
    /// baseline of what the policy's corrections add.
    #[arg(long)]
    pub demonstrator_only: bool,
    /// Print one JSON object as the last stdout line.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> anyhow::Result<Output> {
    let mut cfg = match &a.config {
        Some(p) => DeployConfig::from_toml_file(p).map_err(|e| anyhow!("--config: {e}"))?,
        None => DeployConfig::default(),
    };
    if let Some(n) = a.episodes {
        cfg.control.episodes = n;
    }
    cfg.validate().map_err(|e| anyhow!("--episodes: {e}"))?;
    let env_cfg = cfg.env_config().map_err(|e| anyhow!("{e}"))?;
    let mut model = RobotModel::from_env_config(&env_cfg).map_err(|e| anyhow!("{e}"))?;
    let policy_dir = match (&a.ckpt, a.scripted) {
        (Some(dir), _) => Some(dir.clone()),
        (None, false) if Path::new(DEFAULT_POLICY_DIR).is_dir() => {
            Some(PathBuf::from(DEFAULT_POLICY_DIR))
        }
        _ => None,
    };
    // A learned policy's run preset (when it has one) fixes what the policy was trained on:
    // its observation switches (the w/o Tactile_obs ablation sees zeros) and its action
    // mapping (arm home and ranges, speed limits); the deploy config's clamps still apply.
    let preset = policy_dir
        .as_ref()
        .map(|dir| fastgrasp_train::preset_of(dir, None));
    if let Some(Ok(p)) = &preset {
        model.observation = p.env.observation.clone();
        model.robot = p.env.robot.clone();
    }
    let trained_env = match &preset {
        Some(Ok(p)) => &p.env,
        _ => &env_cfg,
    };
    cfg.check_rate(trained_env)
        .map_err(|e| anyhow!("--config: {e}"))?;
    if a.demonstrator_only && policy_dir.is_none() {
        bail!(
            "--demonstrator-only runs a modifiers policy's demonstrator: pass --ckpt DIR (and not --scripted)"
        );
    }
    let mut notes = Vec::new();
    let mut demonstrator = None;
    let mut controller: Box<dyn Controller> = match &policy_dir {
        Some(dir) => {
            let trained = match &preset {
                Some(Ok(p)) => Some(&p.env),
                _ => None,
            };
            let d = fastgrasp_train::deployed_controller(dir, trained, a.demonstrator_only)
                .with_context(|| format!("--ckpt {}", dir.display()))?;
            notes = d.notes;
            demonstrator = d.demonstrator;
            d.controller
        }
        None => Box::new(ScriptedBaseline::new(&model, Default::default())),
    };
    // The guidance: a learned policy gets the grasp pipeline it was trained with (its run's
    // preset.toml: CVAE candidates → filters → selection), the same functions as training.
    let mut guidance: Box<dyn CloudGuidance> = match &preset {
        Some(Ok(preset)) if preset.pipeline.guidance == GuidanceSource::Cvae => {
            let sampler =
                fastgrasp_train::train::candidate_sampler(preset).map_err(anyhow::Error::msg)?;
            // What runs on the robot: the camera's cloud is a partial view, and the refinement
            // (against the object's mesh) cannot run; the pipeline's name says so.
            let mut select = preset.pipeline.select.clone();
            select.cloud = fastgrasp_pipeline::CloudKind::Partial;
            if select.refine.enabled {
                select.refine.enabled = false;
                notes.push(
                    "the guidance is not refined on the robot: the refinement needs the \
                     object's mesh (pipeline.select.refine)"
                        .into(),
                );
            }
            Box::new(
                GraspPipeline::new(select, sampler, 1)
                    .and_then(|p| p.with_reach(&preset.env))
                    .map_err(anyhow::Error::msg)?,
            )
        }
        Some(Ok(_)) | None => Box::new(HeuristicGuidance),
        Some(Err(e)) => {
            eprintln!(
                "note: {e:#}; using the heuristic guidance and the deploy config's observation"
            );
            Box::new(HeuristicGuidance)
        }
    };
    for n in &notes {
        eprintln!("note: {n}");
    }
    let guidance_name = guidance.name().to_string();
    let io = match a.transport {
        Transport::Sim => SimRobot::new(&cfg).map_err(|e| anyhow!("{e}"))?.io(),
        Transport::Ros2 => ros2_io(&cfg)?,
    };
    let report = DeployLoop {
        cfg: &cfg,
        model: &model,
        controller: controller.as_mut(),
        guidance: guidance.as_mut(),
        record: false,
    }
    .run(io)
    .map_err(|e| anyhow!("deploy: {e}"))?;
    let transport = match a.transport {
        Transport::Sim => "sim",
        Transport::Ros2 => "ros2",
    };
    let mut value = serde_json::to_value(&report)?;
    value["transport"] = json!(transport);
    value["guidance"] = json!(guidance_name);
    value["demonstrator"] = json!(demonstrator);
    value["notes"] = json!(notes);
    value["ok"] = json!(true);
    let human = format!(
        "deploy ({transport}, {}): {}/{} successes, {} deadline misses, {} watchdog trips, control tick p50 {:.3} ms p99 {:.3} ms, guidance {:.1} ms per episode (whole tick p99 {:.3} ms)",
        report.controller,
        report.successes,
        report.episodes,
        report.deadline_misses,
        report.watchdog_trips,
        report.p50_control_ms,
        report.p99_control_ms,
        report.guidance_ms,
        report.p99_step_ms
    );
    Ok(Output {
        json: a.json,
        human,
        value,
    })
}

#[cfg(feature = "ros2")]
fn ros2_io(cfg: &DeployConfig) -> anyhow::Result<fastgrasp_deploy::RobotIo> {
    fastgrasp_deploy::ros2::Ros2Robot::connect(&cfg.topics)
        .map(|r| r.io())
        .map_err(|e| anyhow!("ros2: {e}"))
}

#[cfg(not(feature = "ros2"))]
fn ros2_io(_cfg: &DeployConfig) -> anyhow::Result<fastgrasp_deploy::RobotIo> {
    bail!(
        "--transport ros2: this binary was built without ROS 2 support; rebuild with `cargo build --release -p fastgrasp --features ros2` (or use --transport sim)"
    )
}
