//! Opening a Zenoh session the way every binary of the project does.
//!
//! One set of command-line options ([`NetArgs`]) for all three binaries:
//! `--listen` / `--connect` endpoints, `--mode`, `--zenoh-config FILE` in
//! Zenoh's own JSON5 format for anything else, and multicast scouting off
//! unless `--multicast` asks for it (parallel tests and neighbouring
//! deployments must never find each other by accident).

use std::path::PathBuf;

use anyhow::{anyhow, Context, Result};

/// The Zenoh mode of an agent's session (a router is `sim-bridge router`'s
/// alone, so it is no choice here).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ZenohMode {
    /// Talks to its peers directly.
    Peer,
    /// Talks through a router.
    Client,
}

impl ZenohMode {
    /// The mode's name in Zenoh's configuration.
    pub fn as_str(self) -> &'static str {
        match self {
            ZenohMode::Peer => "peer",
            ZenohMode::Client => "client",
        }
    }
}

/// Network options shared by every binary.
#[derive(Debug, Clone, clap::Args)]
pub struct NetArgs {
    /// Zenoh mode.
    #[arg(long, value_enum, default_value_t = ZenohMode::Peer)]
    pub mode: ZenohMode,
    /// Endpoint(s) to listen on, e.g. `tcp/0.0.0.0:7447` (repeatable).
    #[arg(short, long)]
    pub listen: Vec<String>,
    /// Endpoint(s) to connect to, e.g. `tcp/192.168.1.10:7447` (repeatable).
    #[arg(short = 'e', long)]
    pub connect: Vec<String>,
    /// A Zenoh configuration file (JSON5); the options above override it.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// Enable multicast scouting (off by default).
    #[arg(long)]
    pub multicast: bool,
    /// Key-expression prefix of this deployment.
    #[arg(long, default_value = crossing_wire::keys::DEFAULT_PREFIX)]
    pub prefix: String,
}

/// Zenoh's own limit on one (reassembled) message, in bytes: the largest
/// message of the project (a camera frame, [`crossing_wire::wire::MAX_FRAME_BYTES`])
/// plus room for its header. Zenoh's default is 1 GiB, which lets any peer
/// make every receiver buffer a gigabyte before our own size checks run.
pub const MAX_ZENOH_MESSAGE_BYTES: usize = crossing_wire::wire::MAX_FRAME_BYTES + 64 * 1024;

/// The settings every session gets when no `--zenoh-config` file is given
/// (the deployment files written by `crossing-deploy zenoh-config` hold the
/// same ones): Zenoh key path and JSON5 value. See
/// [`NetArgs::zenoh_config`] for why these values.
pub const DEFAULT_SETTINGS: [(&str, &str); 8] = [
    ("transport/link/tx/lease", "2000"),
    ("transport/link/tx/keep_alive", "4"),
    (
        "connect/retry",
        "{ period_init_ms: 50, period_max_ms: 100, period_increase_factor: 2 }",
    ),
    // One connection attempt (TCP, TLS and Zenoh's handshakes) is given up
    // after this, so the next one starts; it still holds a TLS handshake
    // (about five round trips) over a 100 ms radio link.
    ("transport/unicast/open_timeout", "500"),
    ("connect/timeout_ms", "-1"),
    ("connect/exit_on_failure", "false"),
    // MAX_ZENOH_MESSAGE_BYTES (1 MiB + 64 KiB), spelled out for a const.
    ("transport/link/rx/max_message_size", "1114112"),
    // REAL_TIME_QUEUE_BATCHES, spelled out for a const.
    (REAL_TIME_QUEUE_KEY, "16"),
];

/// Batches in each link's real-time send queue, at least: Zenoh's maximum
/// (its default is 2). Decisions and estimates are real-time and express,
/// a batch each: with 2, a third message put before Zenoh's `tx` task
/// emptied the queue waited 1 ms (`wait_before_drop`) and was dropped
/// (docs/experiments/2026-12-24-zenoh-runtimes.md). Zenoh allocates a
/// queue's batches up front but writes only what it sends.
pub const REAL_TIME_QUEUE_BATCHES: usize = 16;

/// The Zenoh key of [`REAL_TIME_QUEUE_BATCHES`].
const REAL_TIME_QUEUE_KEY: &str = "transport/link/tx/queue/size/real_time";

/// Sets the real-time queue to [`REAL_TIME_QUEUE_BATCHES`] if `c` has fewer.
fn raise_real_time_queue(c: &mut zenoh::Config) -> Result<()> {
    let now = c
        .get_json(REAL_TIME_QUEUE_KEY)
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .unwrap_or(0);
    if now < REAL_TIME_QUEUE_BATCHES {
        tracing::warn!(
            "the Zenoh configuration's {REAL_TIME_QUEUE_KEY} is {now}: raised to \
             {REAL_TIME_QUEUE_BATCHES} (fewer batches drop decisions in bursts)"
        );
        c.insert_json5(REAL_TIME_QUEUE_KEY, &REAL_TIME_QUEUE_BATCHES.to_string())
            .map_err(|e| anyhow!("zenoh config {REAL_TIME_QUEUE_KEY}: {e}"))?;
    }
    Ok(())
}

fn json_list(v: &[String]) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "[]".into())
}

impl NetArgs {
    /// The Zenoh configuration these options describe: the file of
    /// `--zenoh-config`, or else [`DEFAULT_SETTINGS`] (a 2 s lease with 4
    /// keep-alives; reconnection retried from 50 ms, at most every 100 ms,
    /// each attempt given up after 500 ms), then `--mode`, `--listen`,
    /// `--connect` and `--multicast` over it.
    ///
    /// Why: a healed radio link is used again within about 0.6 s, while a
    /// lossy but healthy link keeps its session (the decider's own 100 ms
    /// deadline, not the lease, detects a silent peer); evidence in
    /// docs/faultlab.md.
    ///
    /// Zenoh's receive limit is [`MAX_ZENOH_MESSAGE_BYTES`]: a larger
    /// message is dropped by Zenoh's defragmenter before it is copied whole.
    /// A file's real-time queue smaller than [`REAL_TIME_QUEUE_BATCHES`] is
    /// raised to it, with a warning.
    pub fn zenoh_config(&self) -> Result<zenoh::Config> {
        let mut c = match &self.zenoh_config {
            Some(p) => zenoh::Config::from_file(p)
                .map_err(|e| anyhow!("{e}"))
                .with_context(|| format!("reading Zenoh configuration {}", p.display()))?,
            None => {
                let mut c = zenoh::Config::default();
                for (k, v) in DEFAULT_SETTINGS {
                    c.insert_json5(k, v)
                        .map_err(|e| anyhow!("zenoh config {k}: {e}"))?;
                }
                c
            }
        };
        let set = |c: &mut zenoh::Config, k: &str, v: String| {
            c.insert_json5(k, &v)
                .map_err(|e| anyhow!("zenoh config {k} = {v}: {e}"))
        };
        set(&mut c, "mode", format!("\"{}\"", self.mode.as_str()))?;
        if !self.listen.is_empty() {
            set(&mut c, "listen/endpoints", json_list(&self.listen))?;
        }
        if !self.connect.is_empty() {
            set(&mut c, "connect/endpoints", json_list(&self.connect))?;
        }
        set(
            &mut c,
            "scouting/multicast/enabled",
            self.multicast.to_string(),
        )?;
        raise_real_time_queue(&mut c)?;
        Ok(c)
    }

    /// The configuration of a Zenoh router with these options (the operator
    /// station's `sim-bridge router`): [`NetArgs::zenoh_config`] with mode
    /// `router`. `--mode client` is refused: a router is never a client.
    pub fn router_config(&self) -> Result<zenoh::Config> {
        if self.mode != ZenohMode::Peer {
            anyhow::bail!("a router takes no --mode (it is always `router`)");
        }
        let mut c = self.zenoh_config()?;
        c.insert_json5("mode", "\"router\"")
            .map_err(|e| anyhow!("zenoh config mode = router: {e}"))?;
        Ok(c)
    }

    /// Opens the session.
    pub async fn open(&self) -> Result<zenoh::Session> {
        let c = self.zenoh_config()?;
        zenoh::open(c).await.map_err(|e| {
            anyhow!(
                "cannot open the Zenoh session ({e}); check --listen/--connect \
                 endpoints (is the port free? is the peer's address right?)"
            )
        })
    }

    /// The key expressions under `--prefix`.
    pub fn keys(&self) -> crossing_wire::keys::Keys {
        crossing_wire::keys::Keys::new(&self.prefix)
    }
}

/// Wall-clock time on the robots' shared clock, as nanoseconds since the UNIX epoch.
pub fn wall_now() -> crossing_core::units::TimeNs {
    let d = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap_or_default();
    crossing_core::units::TimeNs(d.as_nanos() as i64)
}

/// A process epoch: distinguishes this run's sequence numbers from a previous run's.
pub fn process_epoch() -> u64 {
    wall_now().0 as u64
}

/// Initialises `tracing` logging to stderr (`RUST_LOG` sets the level; default `info`).
pub fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info,zenoh=warn"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .try_init();
}

/// Declares one publisher per key for a feed that stands in for sensors
/// (replay, bag playback, the ROS 2 bridge): blocking congestion control,
/// because a feed must deliver every sample a sensor would have, and
/// real-time express delivery, because the agents judge each sample's age.
pub async fn declare_feed_publishers(
    session: &zenoh::Session,
    keys: &[String],
) -> Result<Vec<zenoh::pubsub::Publisher<'static>>> {
    let mut pubs = Vec::with_capacity(keys.len());
    for key in keys {
        pubs.push(
            session
                .declare_publisher(key.clone())
                .congestion_control(zenoh::qos::CongestionControl::Block)
                .priority(zenoh::qos::Priority::RealTime)
                .express(true)
                .await
                .map_err(|e| anyhow!("declaring publisher {key}: {e}"))?,
        );
    }
    Ok(pubs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_receive_limit_is_the_frame_limit_plus_a_header() {
        let (_, v) = DEFAULT_SETTINGS
            .iter()
            .find(|(k, _)| *k == "transport/link/rx/max_message_size")
            .expect("limit set");
        assert_eq!(v.parse::<usize>().unwrap(), MAX_ZENOH_MESSAGE_BYTES);
        let c = args_with_file(None).zenoh_config().unwrap();
        let got = c.get_json("transport/link/rx/max_message_size").unwrap();
        assert_eq!(got, MAX_ZENOH_MESSAGE_BYTES.to_string());
    }

    fn args_with_file(file: Option<PathBuf>) -> NetArgs {
        NetArgs {
            mode: ZenohMode::Peer,
            listen: vec![],
            connect: vec![],
            zenoh_config: file,
            multicast: false,
            prefix: "p".into(),
        }
    }

    fn real_time_queue(a: &NetArgs) -> String {
        a.zenoh_config()
            .unwrap()
            .get_json(REAL_TIME_QUEUE_KEY)
            .unwrap()
    }

    #[test]
    fn the_real_time_queue_is_sixteen_batches_by_default_and_from_a_file_that_says_less() {
        let (_, v) = DEFAULT_SETTINGS
            .iter()
            .find(|(k, _)| *k == REAL_TIME_QUEUE_KEY)
            .expect("queue set");
        assert_eq!(v.parse::<usize>().unwrap(), REAL_TIME_QUEUE_BATCHES);
        assert_eq!(real_time_queue(&args_with_file(None)), "16");
        let dir = std::env::temp_dir().join(format!("rtq-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let few = dir.join("few.json5");
        std::fs::write(
            &few,
            "{ transport: { link: { tx: { queue: { size: { real_time: 2 } } } } } }",
        )
        .unwrap();
        let none = dir.join("none.json5");
        std::fs::write(&none, "{ mode: \"peer\" }").unwrap();
        assert_eq!(real_time_queue(&args_with_file(Some(few))), "16");
        assert_eq!(real_time_queue(&args_with_file(Some(none))), "16");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
