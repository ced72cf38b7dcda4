//! `drone`: the drone's agent. It turns its camera's distance estimates
//! into distance, approach speed and acceleration, and publishes them to
//! the wheelchair with a liveliness token that says it is there; with
//! `--camera` it measures those distances itself from camera frames.
//! `drone calibrate` fits the camera's focal length.

mod agent;
mod camera;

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
    /// Fit the camera's focal length from box widths and true distances.
    Calibrate(common::vision::agent::CalibrateArgs),
}

fn main() -> anyhow::Result<()> {
    common::session::init_logging();
    match Cli::parse().command {
        Command::Run(a) => agent::run(a),
        Command::Calibrate(a) => {
            let cfg = camera::DroneConfig::load(a.config.as_deref())?;
            common::vision::agent::calibrate_command(&a, &cfg.vision)
        }
    }
}
