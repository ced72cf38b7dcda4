//! `sim-bridge hostile`: malformed and hostile payloads on the agents'
//! input keys, to check that they are refused and counted.
//!
//! The battery (each payload once, in this order, on the chosen key):
//! garbage bytes, an empty payload, a wrong wire version, a truncated body,
//! trailing bytes, a NaN distance, a negative distance, an infinite speed,
//! a message of another kind, a duplicate of a valid sample and an older
//! sequence number. A JSON line on stdout says what was sent.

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
    /// Which input to attack: drone (the wheelchair's drone key), drone_input
    /// (the drone's camera key), range or wheelchair_camera.
    #[arg(long, default_value = "drone")]
    target: String,
    /// Wait this long first so the session connects (ms).
    #[arg(long, default_value_t = 500)]
    lead_ms: u64,
    /// Epoch used by the duplicate / out-of-order samples (pass the victim
    /// stream's epoch to attack its ordering; default: a fixed epoch).
    #[arg(long, default_value_t = 1)]
    epoch: u64,
}

/// Runs the command.
pub async fn run(a: HostileArgs) -> Result<()> {
    let keys = a.net.keys();
    let (key, source) = match a.target.as_str() {
        "drone" => (keys.drone_estimate(), Source::DroneCamera),
        "drone_input" => (keys.drone_camera_input(), Source::DroneCamera),
        "range" => (keys.rsu_estimate(), Source::Range),
        "wheelchair_camera" => (keys.wheelchair_camera_estimate(), Source::WheelchairCamera),
        t => {
            return Err(anyhow!(
                "--target {t}: expected drone, drone_input, range or wheelchair_camera"
            ))
        }
    };
    let session = a.net.open().await?;
    let publisher = session
        .declare_publisher(key.clone())
        .await
        .map_err(|e| anyhow!("declaring {key}: {e}"))?;
    tokio::time::sleep(Duration::from_millis(a.lead_ms)).await;
    let now = wall_now().0;
    let good = DistanceEstimate {
        source,
        epoch: a.epoch,
        seq: 1_000_000,
        time_ns: now,
        published_ns: now,
        distance: 2.0,
        rates: Some((0.0, 0.0)),
        detection: None,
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
    let battery: Vec<(&str, Vec<u8>)> = vec![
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
    ];
    let names: Vec<&str> = battery.iter().map(|(n, _)| *n).collect();
    for (_, payload) in battery {
        publisher
            .put(payload)
            .await
            .map_err(|e| anyhow!("publishing: {e}"))?;
        tokio::time::sleep(Duration::from_millis(2)).await;
    }
    crate::event(
        serde_json::json!({"event": "hostile_sent", "key": key, "payloads": names, "valid_time_ns": now}),
    );
    tokio::time::sleep(Duration::from_millis(200)).await;
    let _ = session.close().await;
    Ok(())
}
