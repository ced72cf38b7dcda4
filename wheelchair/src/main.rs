//! `wheelchair`: the wheelchair's agent, and the offline evaluator.
//!
//! * `wheelchair run` — subscribe to the RSU, the camera and the drone,
//!   decide every 10 ms, publish and record every decision.
//! * `wheelchair evaluate FILE` — the paper's table from a recorded CSV
//!   table, or the live policy applied to an input recording.
//! * `wheelchair calibrate` — fit the camera's focal length.

mod agent;
mod camera;
mod config;
mod evaluate;
mod plot;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    version,
    about = "Road-crossing decisions for an autonomous wheelchair"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the live agent.
    Run(agent::RunArgs),
    /// Evaluate a recorded run (dataset CSV) or an input recording (JSONL).
    Evaluate(evaluate::EvaluateArgs),
    /// Fit the camera's focal length from box widths and true distances.
    Calibrate(common::vision::agent::CalibrateArgs),
}

fn main() -> anyhow::Result<()> {
    common::session::init_logging();
    match Cli::parse().command {
        Command::Run(a) => agent::run(a),
        Command::Evaluate(a) => evaluate::run(a),
        Command::Calibrate(a) => {
            let cfg = config::AgentConfig::load(a.config.as_deref())?;
            common::vision::agent::calibrate_command(&a, &cfg.vision)
        }
    }
}
