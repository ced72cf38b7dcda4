//! `sim-bridge status --id ID`: asks an agent for its status (a Zenoh get
//! on `<prefix>/<id>/status`) and prints the JSON counters it replies.
//!
//! The agent's queryable answers from its live counters; `wheelchair
//! status` prints the same answers for a person (crossing_net::status).
//! Retried until `--timeout-ms`, because a
//! session that has just opened may not yet see the agent's queryable.

use std::time::Duration;

use anyhow::{bail, Result};
use crossing_net::session::NetArgs;
use crossing_net::status::query;

/// `sim-bridge status` options.
#[derive(Debug, clap::Args)]
pub struct StatusArgs {
    #[command(flatten)]
    net: NetArgs,
    /// Whose status: the agent's id (`wheelchair`, `drone`, or the `--id` it was started with).
    #[arg(long, default_value = "wheelchair")]
    id: String,
    /// Give up (exit non-zero) when no reply came within this long (ms).
    #[arg(long, default_value_t = 5000)]
    timeout_ms: u64,
}

/// Runs the command: prints the first reply as one line of JSON.
pub async fn run(a: StatusArgs) -> Result<()> {
    let key = a.net.keys().status(&a.id);
    let session = a.net.open().await?;
    let got = query(&session, &key, &key, Duration::from_millis(a.timeout_ms)).await;
    let _ = session.close().await;
    match got?.remove(&key) {
        Some(v) => {
            println!("{v}");
            Ok(())
        }
        None => bail!("no reply on {key} within {} ms", a.timeout_ms),
    }
}
