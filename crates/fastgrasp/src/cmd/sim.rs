//! `fastgrasp sim ...`: rollout, bench, snapshot.

use super::Output;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub command: SimCommand,
}

#[derive(clap::Subcommand, Debug)]
pub enum SimCommand {
    /// Print model statistics of the whole-body robot scene.
    Info {
        #[arg(long)]
        json: bool,
    },
}

pub fn run(args: Args) -> anyhow::Result<Output> {
    match args.command {
        SimCommand::Info { json } => Ok(Output { json, human: String::new(), value: serde_json::json!({"ok": true}) }),
    }
}
