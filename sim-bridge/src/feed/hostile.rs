//! `sim-bridge hostile`: malformed and hostile payloads on the agents'
//! input keys, to check that they are refused and counted.
//!
//! The battery (each payload once, in this order, on the chosen key):
//! garbage bytes, an empty payload, a wrong wire version, a truncated body,
//! trailing bytes, a NaN distance, a negative distance, an infinite speed,
//! a message of another kind, a duplicate of a valid sample and an older
//! sequence number. A JSON line on stdout says what was sent, how many
//! peers this session reached (a stranger without the deployment's
//! certificate reaches none) and how many decisions it could read.
//!
//! `--flood-rate N --flood-seconds S` instead sends, on the target key
//! (`--target all`: every input key of both agents), N forged samples a
//! second per key for S seconds: "car at 8 m", stamped 5 ms ahead, as a
//! stranger who wants a CROSS would.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use anyhow::{anyhow, Result};
use crossing_core::Source;
use crossing_net::session::{wall_now, NetArgs};
use crossing_wire::wire::{self, DistanceEstimate, RsuReading};

/// `sim-bridge hostile` options.
#[derive(Debug, clap::Args)]
pub struct HostileArgs {
    #[command(flatten)]
    net: NetArgs,
    /// Which input to attack.
    #[arg(long, value_enum, default_value_t = Target::Drone)]
    target: Target,
    /// Wait this long first so the session connects (ms).
    #[arg(long, default_value_t = 500)]
    lead_ms: u64,
    /// Epoch used by the duplicate / out-of-order samples (pass the victim
    /// stream's epoch to attack its ordering; default: a fixed epoch).
    #[arg(long, default_value_t = 1)]
    epoch: u64,
    /// Flood instead of the battery: forged samples per second per key.
    #[arg(long, default_value_t = 0.0)]
    flood_rate: f64,
    /// How long to flood (s).
    #[arg(long, default_value_t = 10.0)]
    flood_seconds: f64,
}

/// The input key `--target` attacks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum Target {
    /// The wheelchair's drone key (the drone's estimates).
    Drone,
    /// The drone's camera key (its input).
    DroneInput,
    /// The wheelchair's RSU estimate key.
    Range,
    /// The wheelchair camera's estimate key.
    WheelchairCamera,
    /// The RSU's raw ranges key.
    RsuRanges,
    /// Every input key at once (only with --flood-rate).
    All,
}

/// A forged sample for `key`: "car at 8 m", stamped `ahead_ns` in the future.
fn forged(
    keys: &crossing_wire::keys::Keys,
    key: &str,
    epoch: u64,
    seq: u64,
    ahead_ns: i64,
) -> Vec<u8> {
    let t = wall_now().0 + ahead_ns;
    if key == keys.rsu_ranges() {
        return wire::encode(&RsuReading {
            epoch,
            seq,
            time_ns: t,
            ranges: [8.0; 4],
        });
    }
    let source = if key == keys.rsu_estimate() {
        Source::Range
    } else if key == keys.wheelchair_camera_estimate() {
        Source::WheelchairCamera
    } else {
        Source::DroneCamera
    };
    wire::encode(&DistanceEstimate {
        source,
        epoch,
        seq,
        time_ns: t,
        published_ns: t,
        distance: 8.0,
        rates: Some((0.0, 0.0)),
        detection: None,
        observed: crossing_core::policy::Observed::Car,
    })
}

/// Floods `targets` at `rate` per key for `seconds`; returns what was sent.
async fn flood(
    session: &zenoh::Session,
    keys: &crossing_wire::keys::Keys,
    targets: &[String],
    a: &HostileArgs,
) -> Result<serde_json::Value> {
    if !(a.flood_rate.is_finite() && a.flood_rate > 0.0 && a.flood_seconds > 0.0) {
        return Err(anyhow!("--flood-rate and --flood-seconds must be positive"));
    }
    let mut pubs = Vec::new();
    for k in targets {
        pubs.push(
            session
                .declare_publisher(k.clone())
                .await
                .map_err(|e| anyhow!("declaring {k}: {e}"))?,
        );
    }
    // Bursts every 10 ms; the count per burst keeps the average at the rate.
    let t0 = std::time::Instant::now();
    let mut sent = 0u64;
    let mut seq = 10_000_000u64;
    let mut interval = tokio::time::interval(Duration::from_millis(10));
    while t0.elapsed().as_secs_f64() < a.flood_seconds {
        interval.tick().await;
        let due = (t0.elapsed().as_secs_f64() * a.flood_rate) as u64;
        let per_key_sent = sent / targets.len().max(1) as u64;
        for _ in per_key_sent..due {
            seq += 1;
            for (k, p) in targets.iter().zip(&pubs) {
                p.put(forged(keys, k, a.epoch, seq, 5_000_000))
                    .await
                    .map_err(|e| anyhow!("publishing: {e}"))?;
                sent += 1;
            }
        }
    }
    let secs = t0.elapsed().as_secs_f64();
    Ok(serde_json::json!({
        "sent": sent,
        "seconds": secs,
        "per_key_per_second": sent as f64 / targets.len().max(1) as f64 / secs,
    }))
}

/// The battery, in sending order: each payload named, around a valid
/// estimate of `source` stamped `now` with `epoch`.
fn battery(source: Source, epoch: u64, now: i64) -> Vec<(&'static str, Vec<u8>)> {
    let good = DistanceEstimate {
        source,
        epoch,
        seq: 1_000_000,
        time_ns: now,
        published_ns: now,
        distance: 2.0,
        rates: Some((0.0, 0.0)),
        detection: None,
        observed: crossing_core::policy::Observed::Car,
    };
    let enc = wire::encode(&good);
    let mut wrong_version = enc.clone();
    wrong_version[0] = wire::WIRE_VERSION.wrapping_add(7);
    let mut trailing = enc.clone();
    trailing.extend_from_slice(&[0, 1, 2]);
    let older = DistanceEstimate {
        seq: good.seq - 10,
        time_ns: now - 5_000_000,
        ..good
    };
    vec![
        ("garbage", vec![0xde, 0xad, 0xbe, 0xef, 0x00, 0x13, 0x37]),
        ("empty", vec![]),
        ("wrong_version", wrong_version),
        ("truncated", enc[..enc.len() / 2].to_vec()),
        ("trailing", trailing),
        (
            "nan_distance",
            wire::encode(&DistanceEstimate {
                distance: f64::NAN,
                seq: good.seq + 1,
                ..good
            }),
        ),
        (
            "negative_distance",
            wire::encode(&DistanceEstimate {
                distance: -1.5,
                seq: good.seq + 2,
                ..good
            }),
        ),
        (
            "infinite_speed",
            wire::encode(&DistanceEstimate {
                rates: Some((f64::INFINITY, 0.0)),
                seq: good.seq + 3,
                ..good
            }),
        ),
        (
            "wrong_kind",
            wire::encode(&RsuReading {
                epoch: 1,
                seq: 1,
                time_ns: now,
                ranges: [1.0; 4],
            }),
        ),
        ("valid", enc.clone()),
        ("duplicate", enc.clone()),
        ("out_of_order", wire::encode(&older)),
    ]
}

/// Runs the command.
pub async fn run(a: HostileArgs) -> Result<()> {
    let keys = a.net.keys();
    if a.target == Target::All && a.flood_rate > 0.0 {
        let targets = vec![
            keys.rsu_ranges(),
            keys.rsu_estimate(),
            keys.wheelchair_camera_estimate(),
            keys.drone_estimate(),
            keys.drone_camera_input(),
        ];
        let session = a.net.open().await?;
        let (peers, seen, _sub) = watch(&session, &keys, a.lead_ms).await?;
        let report = flood(&session, &keys, &targets, &a).await?;
        crate::event(
            serde_json::json!({"event": "hostile_flood", "keys": targets, "peers": peers,
            "decisions_seen": seen.load(Ordering::Relaxed), "flood": report}),
        );
        let _ = session.close().await;
        return Ok(());
    }
    let (key, source) = match a.target {
        Target::RsuRanges => (keys.rsu_ranges(), Source::Range),
        Target::Drone => (keys.drone_estimate(), Source::DroneCamera),
        Target::DroneInput => (keys.drone_camera_input(), Source::DroneCamera),
        Target::Range => (keys.rsu_estimate(), Source::Range),
        Target::WheelchairCamera => (keys.wheelchair_camera_estimate(), Source::WheelchairCamera),
        Target::All => {
            return Err(anyhow!(
                "--target all needs --flood-rate; the battery takes one key: drone, drone_input, range, wheelchair_camera or rsu_ranges"
            ))
        }
    };
    let session = a.net.open().await?;
    let publisher = session
        .declare_publisher(key.clone())
        .await
        .map_err(|e| anyhow!("declaring {key}: {e}"))?;
    let (peers, seen, _sub) = watch(&session, &keys, a.lead_ms).await?;
    if a.flood_rate > 0.0 {
        let report = flood(&session, &keys, std::slice::from_ref(&key), &a).await?;
        crate::event(
            serde_json::json!({"event": "hostile_flood", "keys": [key], "peers": peers,
            "decisions_seen": seen.load(Ordering::Relaxed), "flood": report}),
        );
        let _ = session.close().await;
        return Ok(());
    }
    let now = wall_now().0;
    let battery = battery(source, a.epoch, now);
    let names: Vec<&str> = battery.iter().map(|(n, _)| *n).collect();
    for (_, payload) in battery {
        publisher
            .put(payload)
            .await
            .map_err(|e| anyhow!("publishing: {e}"))?;
        tokio::time::sleep(Duration::from_millis(2)).await;
    }
    tokio::time::sleep(Duration::from_millis(200)).await;
    crate::event(
        serde_json::json!({"event": "hostile_sent", "key": key, "payloads": names,
        "valid_time_ns": now, "peers": peers, "decisions_seen": seen.load(Ordering::Relaxed)}),
    );
    let _ = session.close().await;
    Ok(())
}

/// Subscribes to the decisions (counting them), waits `lead_ms` for the
/// session to connect, and returns the peers reached, the counter and the
/// subscriber (kept alive by the caller).
async fn watch(
    session: &zenoh::Session,
    keys: &crossing_wire::keys::Keys,
    lead_ms: u64,
) -> Result<(usize, Arc<AtomicU64>, zenoh::pubsub::Subscriber<()>)> {
    let seen = Arc::new(AtomicU64::new(0));
    let s2 = seen.clone();
    let sub = session
        .declare_subscriber(keys.decision())
        .callback(move |_| {
            s2.fetch_add(1, Ordering::Relaxed);
        })
        .await
        .map_err(|e| anyhow!("subscribing to decisions: {e}"))?;
    tokio::time::sleep(Duration::from_millis(lead_ms)).await;
    let peers = session.info().peers_zid().await.count();
    Ok((peers, seen, sub))
}
