//! `sim-bridge router`: a Zenoh router in this process, for the operator
//! station. Observers (an operator laptop, a logger, `sim-bridge record`,
//! `wheelchair status`, the live view) join it in client mode; the router
//! connects to the robots as one more peer. Zenoh peers relay nothing for
//! each other, so the router hears only the sessions linked to it: the
//! robots (decisions, the drone's estimates, status) and the sensor nodes
//! that connect to it too (estimates, frames, truth).
//!
//! The robots stay peers of each other and keep their direct link: the
//! decision path (drone -> wheelchair) never goes through this router, so
//! stopping or losing it changes no decision, only what observers see.

use anyhow::{anyhow, Result};
use crossing_net::process::{Lifetime, Notifier, Wake};
use crossing_net::session::NetArgs;
use std::time::Duration;

/// `sim-bridge router` options.
#[derive(Debug, clap::Args)]
pub struct RouterArgs {
    /// `--listen` for the observers and the sensor nodes (e.g.
    /// `tcp/0.0.0.0:7448`), `--connect` to the robots' endpoints;
    /// `--zenoh-config` for TLS (the router's file from `crossing-deploy
    /// zenoh-config`).
    #[command(flatten)]
    net: NetArgs,
    /// Stop after this many seconds (default: until SIGINT/SIGTERM).
    #[arg(long)]
    duration: Option<f64>,
}

/// Runs the router until a signal or `--duration`.
pub async fn run(a: RouterArgs) -> Result<()> {
    let c = a.net.router_config()?;
    let session = zenoh::open(c).await.map_err(|e| {
        anyhow!("cannot start the router ({e}); check --listen (is the port free?) and --connect")
    })?;
    crate::event(serde_json::json!({
        "event": "router_up",
        "zid": session.zid().to_string(),
        "listen": a.net.listen,
        "connect": a.net.connect,
    }));
    let mut notifier = Notifier::from_env();
    notifier.ready();
    let mut lifetime = Lifetime::new(a.duration)?;
    while lifetime.wait(Duration::from_secs(1)).await == Wake::Timer {
        notifier.loop_alive();
    }
    notifier.stopping();
    let _ = session.close().await;
    Ok(())
}
