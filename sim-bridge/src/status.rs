//! `sim-bridge status --id ID`: asks an agent for its status (a Zenoh get
//! on `<prefix>/<id>/status`) and prints the JSON counters it replies.
//!
//! The agent's queryable answers from its live counters; this is the
//! operator's "wheelchair status". Retried until `--timeout-ms`, because a
//! session that has just opened may not yet see the agent's queryable.

use std::time::Duration;

use anyhow::{anyhow, bail, Context, Result};
use crossing_net::session::NetArgs;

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
    let t0 = std::time::Instant::now();
    let budget = Duration::from_millis(a.timeout_ms);
    loop {
        let left = budget.saturating_sub(t0.elapsed());
        let replies = session
            .get(key.clone())
            .timeout(
                left.min(Duration::from_millis(500))
                    .max(Duration::from_millis(50)),
            )
            .await
            .map_err(|e| anyhow!("querying {key}: {e}"))?;
        if let Ok(reply) = replies.recv_async().await {
            let sample = reply
                .result()
                .map_err(|e| anyhow!("{key} replied with an error: {e:?}"))?;
            let bytes = sample.payload().to_bytes();
            let v: serde_json::Value = serde_json::from_slice(&bytes)
                .with_context(|| format!("{key}: the reply is not JSON"))?;
            println!("{v}");
            let _ = session.close().await;
            return Ok(());
        }
        if t0.elapsed() >= budget {
            let _ = session.close().await;
            bail!("no reply on {key} within {} ms", a.timeout_ms);
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}
