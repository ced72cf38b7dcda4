//! Hosts the upstream `zenoh-plugin-ros2dds` plugin as a bridge process, the
//! way upstream's own `zenoh-bridge-ros2dds` binary does (a Zenoh runtime
//! built with a static-plugins-only `PluginsManager`), for the DDS interop
//! test (tests/tests/dds_bridge.rs).
//!
//! Differences from upstream's binary: own endpoints only (multicast
//! scouting is always off), no REST plugin, no ROS command-line section.
//! The DDS side is configured by `CYCLONEDDS_URI` in the environment, as
//! for upstream's bridge.

use anyhow::{anyhow, Context};
use clap::Parser;
use zenoh::config::Config;
use zenoh::internal::{plugins::PluginsManager, runtime::RuntimeBuilder};
use zenoh_plugin_trait::Plugin;

/// The upstream ROS 2 DDS bridge plugin, hosted statically.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// A Zenoh configuration file (JSON5); the options below override it.
    #[arg(short, long)]
    config: Option<std::path::PathBuf>,
    /// Zenoh endpoints to connect to (repeatable), e.g. tcp/127.0.0.1:7447.
    #[arg(short = 'e', long)]
    connect: Vec<String>,
    /// Zenoh endpoints to listen on (repeatable).
    #[arg(short, long)]
    listen: Vec<String>,
    /// The DDS domain id.
    #[arg(short, long, default_value_t = 0)]
    domain: u32,
    /// The ROS 2 namespace of the bridge's node (the plugin's `namespace`).
    #[arg(short, long, default_value = "/")]
    namespace: String,
}

impl Args {
    /// The Zenoh configuration of the bridge: router mode (upstream's
    /// default), timestamping and the admin space on (upstream sets both),
    /// static plugins loading, the plugin's own section.
    fn config(&self) -> anyhow::Result<Config> {
        let mut config = match &self.config {
            Some(path) => {
                Config::from_file(path).map_err(|e| anyhow!("{}: {e}", path.display()))?
            }
            None => Config::default(),
        };
        if config.mode().is_none() {
            insert(&mut config, "mode", &"router")?;
        }
        if !self.connect.is_empty() {
            insert(&mut config, "connect/endpoints", &self.connect)?;
        }
        if !self.listen.is_empty() {
            insert(&mut config, "listen/endpoints", &self.listen)?;
        }
        insert(&mut config, "scouting/multicast/enabled", &false)?;
        insert(&mut config, "timestamping/enabled", &true)?;
        insert(&mut config, "adminspace/enabled", &true)?;
        insert(&mut config, "plugins_loading/enabled", &true)?;
        insert(&mut config, "plugins/ros2dds/domain", &self.domain)?;
        insert(&mut config, "plugins/ros2dds/namespace", &self.namespace)?;
        Ok(config)
    }
}

fn insert<T: serde::Serialize>(config: &mut Config, key: &str, v: &T) -> anyhow::Result<()> {
    let json = serde_json::to_string(v)?;
    config
        .insert_json5(key, &json)
        .map_err(|e| anyhow!("{key}: {e}"))
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let args = Args::parse();
    let config = args.config()?;
    tracing::info!(
        version = zenoh_plugin_ros2dds::ROS2Plugin::PLUGIN_LONG_VERSION,
        domain = args.domain,
        "crossing-dds-bridge: hosting zenoh-plugin-ros2dds"
    );
    let mut plugins = PluginsManager::static_plugins_only();
    plugins.declare_static_plugin::<zenoh_plugin_ros2dds::ROS2Plugin, &str>("ros2dds", true);
    let mut runtime = RuntimeBuilder::new(config)
        .plugins_manager(plugins)
        .build()
        .await
        .map_err(|e| anyhow!("zenoh runtime: {e}"))?;
    runtime
        .start()
        .await
        .map_err(|e| anyhow!("zenoh runtime start: {e}"))
        .context("crossing-dds-bridge")?;
    let zid = runtime.zid().to_string();
    tracing::info!(zid, "crossing-dds-bridge: running");
    println!(
        "{}",
        serde_json::json!({"event": "dds_bridge_ready", "zid": zid, "domain": args.domain})
    );
    stop_signal().await?;
    tracing::info!("crossing-dds-bridge: stopping");
    let closed = tokio::time::timeout(std::time::Duration::from_secs(5), runtime.close()).await;
    if !matches!(closed, Ok(Ok(()))) {
        tracing::warn!("crossing-dds-bridge: the runtime did not close within 5 s");
    }
    Ok(())
}

/// Resolves on SIGTERM or SIGINT.
async fn stop_signal() -> anyhow::Result<()> {
    use tokio::signal::unix::{signal, SignalKind};
    let mut term = signal(SignalKind::terminate())?;
    tokio::select! {
        _ = term.recv() => {}
        r = tokio::signal::ctrl_c() => r?,
    }
    Ok(())
}
