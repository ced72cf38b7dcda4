//! `wheelchair`: the wheelchair's agent, and the offline evaluator.
//!
//! * `wheelchair run` — subscribe to the RSU, the camera and the drone,
//!   decide every 10 ms, publish and record every decision.
//! * `wheelchair status` — ask the running agents for their status.
//! * `wheelchair evaluate FILE` — the paper's table from a recorded CSV
//!   table, or the live policy applied to an input recording.

mod agent;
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
    /// Ask the running agents for their status (link, mode, counters).
    Status(crossing_net::status::StatusArgs),
    /// Evaluate a recorded run (dataset CSV) or an input recording (JSONL).
    Evaluate(evaluate::EvaluateArgs),
}

fn main() -> anyhow::Result<()> {
    crossing_net::init_logging();
    match Cli::parse().command {
        Command::Run(a) => agent::run(a),
        Command::Evaluate(a) => evaluate::run(a),
        Command::Status(a) => crossing_net::process::runtime()?.block_on(
            crossing_net::status::run(a, crossing_net::status::Subject::Wheelchair),
        ),
    }
}
