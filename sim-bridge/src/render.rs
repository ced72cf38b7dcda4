//! `sim-bridge render` (being written).

use anyhow::Result;

/// `sim-bridge render` options.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub async fn run(_a: Args) -> Result<()> {
    anyhow::bail!("sim-bridge render is not implemented yet")
}
