//! `sim-bridge view`: the live view of a crossing for Foxglove. A Zenoh
//! session (a client of the operator station's router, with the operator's
//! certificate: read-only under the access control) subscribes to the
//! decisions, the wheelchair's belief, estimates, RSU ranges, truth and the
//! camera nodes' previews,
//! polls the agents' status, and logs all of it through [`ViewChannels`]
//! to a Foxglove WebSocket server and, with `--record`, to an MCAP file.
//!
//! Images come from the camera nodes' previews (a few a second, each with
//! its detection's box), never from the full frame stream, so the radio
//! link carries only what is shown; `--frame-rate` throttles them further
//! per camera. Every other stream goes through at its rate.
//! Payloads that do not decode are counted, never shown as data.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{anyhow, Result};
use crossing_core::DangerParams;
use crossing_net::session::{wall_now, NetArgs};
use crossing_net::status::query;
use crossing_wire::wire::{
    self, BeliefMsg, DecisionMsg, DistanceEstimate, PreviewMsg, RsuReading, TruthSample,
};
use foxglove::messages::log::Level;
use serde_json::{json, Value};

use super::view_channels::{ClockView, ViewChannels};

/// `sim-bridge view` options.
#[derive(Debug, clap::Args)]
pub struct ViewArgs {
    #[command(flatten)]
    net: NetArgs,
    /// Address the Foxglove WebSocket server listens on.
    #[arg(long, default_value = "0.0.0.0")]
    ws_host: String,
    /// Port of the Foxglove WebSocket server (0: any free port, printed).
    #[arg(long, default_value_t = 8765)]
    ws_port: u16,
    /// Camera previews shown per camera and second at most (Hz).
    #[arg(long, default_value_t = 5.0)]
    frame_rate: f64,
    /// How often the agents' status is asked for (ms).
    #[arg(long, default_value_t = 1000)]
    status_every_ms: u64,
    /// The decision threshold shown beside the danger (the wheelchair's `g*`).
    #[arg(long, default_value_t = DangerParams::default().threshold)]
    danger_threshold: f64,
    /// Also write every channel to this MCAP file.
    #[arg(long)]
    record: Option<PathBuf>,
    /// Stop after this many seconds (default: until SIGINT/SIGTERM).
    #[arg(long)]
    duration: Option<f64>,
}

/// What the subscribers share: the channels and the view's own counters.
struct State {
    ch: ViewChannels,
    /// Capture time of the last preview shown, per camera.
    last_frame_ns: [Option<i64>; 3],
    min_frame_gap_ns: i64,
    /// Verdict and mode of the newest decision, to log their changes.
    shown: Option<(crossing_core::Verdict, crossing_core::policy::Mode)>,
    refused: u64,
    frames_dropped: u64,
    counts: std::collections::BTreeMap<&'static str, u64>,
}

type Shared = Arc<Mutex<State>>;

fn lock(s: &Shared) -> std::sync::MutexGuard<'_, State> {
    s.lock().unwrap_or_else(|p| p.into_inner())
}

impl State {
    fn count(&mut self, what: &'static str) {
        *self.counts.entry(what).or_default() += 1;
    }

    fn on_decision(&mut self, m: &DecisionMsg) {
        let d = m.decision();
        self.ch.decision(&d, Some(m.published_ns));
        self.count("decision");
        if self.shown != Some((d.verdict, d.mode)) {
            self.shown = Some((d.verdict, d.mode));
            let text = format!("tick {}: {} in mode {:?}", d.tick.0, d.verdict, d.mode);
            self.ch.log(d.time.0, Level::Info, "wheelchair", text);
        }
    }

    fn on_estimate(&mut self, e: &DistanceEstimate) {
        self.ch.estimate(e);
        self.count("estimate");
    }

    fn on_preview(&mut self, p: &PreviewMsg) {
        let i = p.source.index();
        let due = self.last_frame_ns[i]
            .is_none_or(|t| p.time_ns < t || p.time_ns - t >= self.min_frame_gap_ns);
        if due {
            self.last_frame_ns[i] = Some(p.time_ns);
            self.ch.preview(p);
            self.count("preview");
            if p.detection.is_some() {
                self.count("preview_with_box");
            }
        } else {
            self.frames_dropped += 1;
        }
    }

    fn on_refused(&mut self, key: &str, e: wire::DecodeError) {
        self.refused += 1;
        // The first of each key and then every 100th, so a flood cannot flood the log.
        if self.refused == 1 || self.refused.is_multiple_of(100) {
            let text = format!(
                "refused payload on {key}: {} ({} so far)",
                e.name(),
                self.refused
            );
            self.ch.log(wall_now().0, Level::Warning, "view", text);
        }
    }
}

/// Subscribes `key`, decoding each payload as `M` and handing it to `f`.
async fn subscribe<M, F>(
    session: &zenoh::Session,
    key: String,
    state: &Shared,
    f: F,
) -> Result<zenoh::pubsub::Subscriber<()>>
where
    M: wire::Message + 'static,
    F: Fn(&mut State, &M) + Send + Sync + 'static,
{
    let s = state.clone();
    let k = key.clone();
    let what = format!("subscribing to {key}");
    session
        .declare_subscriber(key)
        .callback(move |sample| {
            let bytes = sample.payload().to_bytes();
            let mut st = lock(&s);
            match wire::decode::<M>(&bytes) {
                Ok(m) => f(&mut st, &m),
                Err(e) => st.on_refused(&k, e),
            }
        })
        .await
        .map_err(|e| anyhow!("{what}: {e}"))
}

/// Asks every agent for its status and logs the answers and the
/// wheelchair's clock offsets.
async fn poll_status(session: &zenoh::Session, prefix: &str, state: &Shared, budget: Duration) {
    let all = format!("{}/*/status", prefix.trim_end_matches('/'));
    let Ok(got) = query(session, &all, "", budget).await else {
        return;
    };
    let now = wall_now().0;
    let mut st = lock(state);
    for (key, v) in got {
        let id = v.get("id").and_then(Value::as_str).map_or_else(
            || key.rsplit('/').nth(1).unwrap_or("agent").to_owned(),
            str::to_owned,
        );
        st.ch.status(&id, now, &v);
        if let Some(Value::Object(clocks)) = v.get("clock") {
            for (src, c) in clocks {
                let view = ClockView {
                    state: c.get("state").and_then(Value::as_str).map(str::to_owned),
                    offset_ns: c.get("offset_ns").and_then(Value::as_i64),
                    uncertainty_ns: c.get("uncertainty_ns").and_then(Value::as_i64),
                    step: false,
                };
                st.ch.clock(src, now, view);
            }
        }
    }
}

/// Runs the view until SIGINT/SIGTERM or `--duration`.
pub async fn run(a: ViewArgs) -> Result<()> {
    let ctx = foxglove::Context::new();
    let mcap = match &a.record {
        Some(p) => Some(
            ctx.mcap_writer()
                .create_new_buffered_file(p)
                .map_err(|e| anyhow!("creating {}: {e}", p.display()))?,
        ),
        None => None,
    };
    let server = foxglove::WebSocketServer::new()
        .name("crossing")
        .bind(a.ws_host.clone(), a.ws_port)
        .context(&ctx)
        .start()
        .await
        .map_err(|e| {
            anyhow!(
                "starting the WebSocket server on {}:{}: {e}",
                a.ws_host,
                a.ws_port
            )
        })?;
    let gap = if a.frame_rate > 0.0 {
        (1e9 / a.frame_rate) as i64
    } else {
        i64::MAX
    };
    let state: Shared = Arc::new(Mutex::new(State {
        ch: ViewChannels::new(&ctx, a.danger_threshold)?,
        last_frame_ns: [None; 3],
        min_frame_gap_ns: gap,
        shown: None,
        refused: 0,
        frames_dropped: 0,
        counts: Default::default(),
    }));
    crate::event(json!({"event": "view_listening", "port": server.port(),
        "record": a.record.as_ref().map(|p| p.display().to_string())}));
    let mut sigterm = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())?;
    let keys = a.net.keys();
    // Opening may wait long for a router that refuses this host (no
    // certificate): the WebSocket server is up meanwhile, with no data.
    let session = tokio::select! {
        s = a.net.open() => s?,
        _ = tokio::signal::ctrl_c() => return Ok(()),
        _ = sigterm.recv() => return Ok(()),
    };
    tracing::info!("joined the crossing over Zenoh");
    let subs = [
        subscribe(&session, keys.decision(), &state, |s, m: &DecisionMsg| {
            s.on_decision(m)
        })
        .await?,
        subscribe(&session, keys.belief(), &state, |s, b: &BeliefMsg| {
            s.ch.belief(b);
            s.count("belief");
        })
        .await?,
        subscribe(&session, keys.rsu_estimate(), &state, State::on_estimate).await?,
        subscribe(
            &session,
            keys.wheelchair_camera_estimate(),
            &state,
            State::on_estimate,
        )
        .await?,
        subscribe(&session, keys.drone_estimate(), &state, State::on_estimate).await?,
        subscribe(&session, keys.rsu_ranges(), &state, |s, r: &RsuReading| {
            s.ch.rsu(r);
            s.count("rsu");
        })
        .await?,
        subscribe(&session, keys.truth(), &state, |s, t: &TruthSample| {
            s.ch.truth(t);
            s.count("truth");
        })
        .await?,
        subscribe(
            &session,
            keys.wheelchair_camera_preview(),
            &state,
            State::on_preview,
        )
        .await?,
        subscribe(
            &session,
            keys.drone_camera_preview(),
            &state,
            State::on_preview,
        )
        .await?,
    ];
    let stop = async {
        match a.duration {
            Some(d) => tokio::time::sleep(Duration::from_secs_f64(d)).await,
            None => std::future::pending().await,
        }
    };
    let every = Duration::from_millis(a.status_every_ms.max(100));
    let polling = async {
        loop {
            poll_status(
                &session,
                &a.net.prefix,
                &state,
                every.min(Duration::from_millis(500)),
            )
            .await;
            tokio::time::sleep(every).await;
        }
    };
    tokio::select! {
        _ = stop => {}
        _ = tokio::signal::ctrl_c() => {}
        _ = sigterm.recv() => {}
        _ = polling => {}
    }
    drop(subs);
    let _ = session.close().await;
    tokio::time::timeout(Duration::from_secs(2), server.stop().wait())
        .await
        .ok();
    if let Some(w) = mcap {
        w.close()
            .map_err(|e| anyhow!("closing the MCAP file: {e}"))?;
    }
    let st = lock(&state);
    crate::event(json!({"event": "view_end", "forwarded": st.counts,
        "refused": st.refused, "frames_throttled": st.frames_dropped}));
    Ok(())
}
