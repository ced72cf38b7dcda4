//! `sim-bridge inject`: publishes a hand-made script of sensor messages
//! ([`crossing_data::hazard_scripts`]) to the wheelchair at its scripted
//! instants, encoded by the project's own encoder — the test publisher of the
//! hazard tests.
//!
//! The start is a tick boundary `--lead-ms` after launch; it is printed
//! first, as one JSON line (`inject_start`, `start_ns`), so that a test can
//! map the script's `at_ms` to wall time. With `--drone-token` (or a built-in
//! script that needs it) a drone liveliness token is declared before the
//! start and held until the end, so the wheelchair counts the drone alive.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{anyhow, bail, Context, Result};
use crossing_core::units::{TimeNs, TICK_NS};
use crossing_data::hazard_scripts::{builtin, Script, ScriptEvent, ScriptKey, ScriptMsg, BUILTIN};
use crossing_net::process::declare_token;
use crossing_net::session::{wall_now, NetArgs};
use crossing_wire::wire;
use zenoh::qos::{CongestionControl, Priority};

/// `sim-bridge inject` options.
#[derive(Debug, clap::Args)]
pub struct InjectArgs {
    /// The script: a JSON list of events (see `crossing_data::hazard_scripts`).
    #[arg(required_unless_present = "hazard", conflicts_with = "hazard")]
    pub script: Option<PathBuf>,
    /// A built-in script instead of a file.
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(BUILTIN))]
    pub hazard: Option<String>,
    #[command(flatten)]
    pub net: NetArgs,
    /// Declare a drone liveliness token for the whole script.
    #[arg(long)]
    pub drone_token: bool,
    /// Wait this long before the start, so that the wheelchair connects (ms).
    #[arg(long, default_value_t = 1000)]
    pub lead_ms: u64,
}

fn load(a: &InjectArgs) -> Result<Script> {
    let mut s = match (&a.script, &a.hazard) {
        (_, Some(h)) => builtin(h)
            .ok_or_else(|| anyhow!("no built-in script `{h}`; known: {}", BUILTIN.join(", ")))?,
        (Some(p), None) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            let events: Vec<ScriptEvent> =
                serde_json::from_str(&text).with_context(|| format!("in {}", p.display()))?;
            Script::from_events(&p.display().to_string(), false, events)
        }
        (None, None) => bail!("give a script file or --hazard NAME"),
    };
    s.drone_token |= a.drone_token;
    Ok(s)
}

/// Runs the command.
pub async fn run(a: InjectArgs) -> Result<()> {
    let script = load(&a)?;
    let keys = a.net.keys();
    let session = a.net.open().await?;
    let mut pubs = Vec::new();
    for k in ScriptKey::ALL {
        let key = match k {
            ScriptKey::Rsu => keys.rsu_ranges(),
            ScriptKey::WheelchairCamera => keys.wheelchair_camera_estimate(),
            ScriptKey::Drone => keys.drone_estimate(),
            ScriptKey::Truth => keys.truth(),
            ScriptKey::RsuEstimate => keys.rsu_estimate(),
        };
        pubs.push(
            session
                .declare_publisher(key.clone())
                .congestion_control(CongestionControl::Block)
                .priority(Priority::RealTime)
                .express(true)
                .await
                .map_err(|e| anyhow!("declaring publisher {key}: {e}"))?,
        );
    }
    let _token = if script.drone_token {
        Some(declare_token(&session, format!("{}/injector", keys.drone_alive())).await?)
    } else {
        None
    };
    let launch = wall_now().0 + a.lead_ms as i64 * 1_000_000;
    let start = TimeNs(launch.div_euclid(TICK_NS) * TICK_NS + TICK_NS);
    crate::event(serde_json::json!({
        "event": "inject_start",
        "script": script.name,
        "start_ns": start.0,
        "duration_ms": script.duration_ms,
        "drone_token": script.drone_token,
        "messages": script.events.len(),
    }));
    let mut sent = 0usize;
    for (at, msg) in script.messages(start) {
        let wait = at.0 - wall_now().0;
        if wait > 0 {
            tokio::time::sleep(Duration::from_nanos(wait as u64)).await;
        }
        let (key, payload) = match msg {
            ScriptMsg::Rsu(r) => (ScriptKey::Rsu, wire::encode(&r)),
            ScriptMsg::Estimate(mut e) => {
                e.published_ns = wall_now().0;
                let key = match e.source {
                    crossing_core::Source::DroneCamera => ScriptKey::Drone,
                    crossing_core::Source::WheelchairCamera => ScriptKey::WheelchairCamera,
                    crossing_core::Source::Range => ScriptKey::RsuEstimate,
                };
                (key, wire::encode(&e))
            }
            ScriptMsg::Truth(t) => (ScriptKey::Truth, wire::encode(&t)),
        };
        pubs[key.index()]
            .put(payload)
            .await
            .map_err(|e| anyhow!("publishing: {e}"))?;
        sent += 1;
    }
    // Hold the token (and the session) to the script's end.
    let end = start.0 + script.duration_ms * 1_000_000;
    let wait = end - wall_now().0;
    if wait > 0 {
        tokio::time::sleep(Duration::from_nanos(wait as u64)).await;
    }
    crate::event(serde_json::json!({"event": "inject_end", "sent": sent, "end_ns": wall_now().0}));
    drop(_token);
    let _ = session.close().await;
    Ok(())
}
