//! `drone`: the drone's agent. It turns its camera's distance estimates
//! into distance, approach speed and acceleration, and publishes them to
//! the wheelchair with a liveliness token that says it is there.

mod agent;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(version, about = "The drone's agent of the road-crossing system")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the live agent.
    Run(agent::RunArgs),
}

fn main() -> anyhow::Result<()> {
    common::session::init_logging();
    match Cli::parse().command {
        Command::Run(a) => agent::run(a),
    }
}
