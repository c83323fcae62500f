//! `fastgrasp`: one binary, one subcommand per job. Every subcommand takes `--json` and then
//! prints exactly one JSON object as its last stdout line (scripts rely on it); human-readable
//! progress goes to stderr. Errors exit non-zero with a message naming the input and the fix.

mod cmd;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "fastgrasp",
    version,
    about = "Fast dexterous grasping with a mobile manipulator (MuJoCo, CPU)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Parsed once per process: the size difference between variants does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// The main job on shipped defaults: objects, evaluation episodes, report (minutes).
    Demo(cmd::demo::Args),
    /// Simulation tools: rollout, bench, snapshot.
    Sim(cmd::sim::Args),
    /// LEAP hand kinematics: `hand fk --qpos ...`.
    Hand(cmd::grasp::HandArgs),
    /// Envelopment quality (GWC, GDC, eq. 4) of one hand pose on a point cloud.
    Quality(cmd::grasp::QualityArgs),
    /// Grasp guidance selection among candidates (es | gdc | gwc | fs | random).
    Select(cmd::grasp::SelectArgs),
    /// Grasp tools: `grasp reach` (whole-body reachability of a pose or a dataset's coverage).
    Grasp(cmd::reach::GraspArgs),
    /// CVAE grasp generator: train on a synthesized dataset, sample candidates, evaluate.
    Cvae(cmd::cvae::Args),
    /// Grasp synthesis: optimised, MuJoCo-validated LEAP grasps per object → npz dataset.
    Synth(cmd::synth::Args),
    /// PPO: train on a known-answer task, evaluate a checkpoint, list tasks.
    Ppo(cmd::ppo::Args),
    /// Object library: generate the set, import meshes, write point clouds.
    Objects(cmd::objects::Args),
    /// Deployment runtime: the 15 Hz loop with LPF, limits and watchdog on the simulator or ROS 2.
    Deploy(cmd::deploy::Args),
    /// Evaluation: trials × held-out objects → S.R. and HO.D. with intervals; `eval merge` for shards.
    Eval(cmd::eval::Args),
    /// Paper tables: run the listed variants and render them beside the paper's figures.
    Tables(cmd::tables::Args),
    /// Train the whole-body policy from a preset (configs/fastgrasp.toml, configs/train/*.toml).
    Train(cmd::train::Args),
}

fn main() {
    fastgrasp_sim::mj_log::route_mujoco_log();
    // Env configs may name a scripted demonstrator (`observation.demonstrator`).
    fastgrasp_eval::priors::register();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo(a) => cmd::demo::run(a),
        Command::Sim(a) => cmd::sim::run(a),
        Command::Hand(a) => cmd::grasp::run_hand(a),
        Command::Quality(a) => cmd::grasp::run_quality(a),
        Command::Select(a) => cmd::grasp::run_select(a),
        Command::Grasp(a) => cmd::reach::run(a),
        Command::Cvae(a) => cmd::cvae::run(a),
        Command::Synth(a) => cmd::synth::run_synth(a),
        Command::Ppo(a) => cmd::ppo::run(a),
        Command::Objects(a) => cmd::objects::run(a),
        Command::Deploy(a) => cmd::deploy::run(a),
        Command::Eval(a) => cmd::eval::run(a),
        Command::Tables(a) => cmd::tables::run(a),
        Command::Train(a) => cmd::train::run(a),
    };
    match result {
        Ok(out) => cmd::emit(&out),
        Err(e) => {
            eprintln!("error: {e:#}");
            if std::env::args().any(|a| a == "--json") {
                println!(
                    "{}",
                    serde_json::json!({"ok": false, "error": format!("{e:#}")})
                );
            }
            std::process::exit(1);
        }
    }
}
