//! `sim-bridge simulate` (being written).

use anyhow::Result;

/// `sim-bridge simulate` options.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub async fn run(_a: Args) -> Result<()> {
    anyhow::bail!("sim-bridge simulate is not implemented yet")
}
