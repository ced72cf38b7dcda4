//! `drone`: the drone's agent. It turns its camera's distance estimates
//! into distance, approach speed and acceleration, and publishes them to
//! the wheelchair with a liveliness token that says it is there.
//!
//! * `drone run` — the live agent;
//! * `drone status` — ask the running agents for their status;
//! * `drone replay inputs.jsonl` — the estimates a recorded run published,
//!   recomputed through the same core, as JSON lines.

mod agent;

use std::path::PathBuf;

use clap::{Parser, Subcommand};
use crossing_record::record::DroneInputEvent;
use crossing_record::segments::read_recording;

#[derive(Parser)]
#[command(version, about = "The drone's agent of the road-crossing system")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the live agent.
    Run(Box<agent::RunArgs>),
    /// Ask the running agents for their status (exit non-zero without the drone's answer).
    Status(crossing_net::status::StatusArgs),
    /// Replay an input recording (`DIR/inputs`, or one `.jsonl` file) and print the estimates.
    Replay {
        /// The drone's input recording (segment directory or file).
        inputs: PathBuf,
    },
}

fn main() -> anyhow::Result<()> {
    crossing_net::init_logging();
    match Cli::parse().command {
        Command::Run(a) => agent::run(*a),
        Command::Status(a) => crossing_net::process::runtime()?.block_on(
            crossing_net::status::run(a, crossing_net::status::Subject::Drone),
        ),
        Command::Replay { inputs } => {
            let events: Vec<DroneInputEvent> = read_recording(&inputs)?.events;
            let (estimates, status) = drone::agent_core::replay(&events, 0);
            for e in &estimates {
                println!("{}", serde_json::to_string(e)?);
            }
            eprintln!("{}", serde_json::to_string(&status)?);
            Ok(())
        }
    }
}
