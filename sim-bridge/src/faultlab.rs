//! `sim-bridge faultlab` (being written).

use anyhow::Result;

/// `sim-bridge faultlab` options.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub async fn run(_a: Args) -> Result<()> {
    anyhow::bail!("sim-bridge faultlab is not implemented yet")
}
