//! `sim-bridge replay`: a recorded run's sensor streams, published on the
//! sensor keys with their original timing: a dataset CSV, or a rosbag2
//! recording converted by [`crate::ros2::bag::convert`] (the converter of
//! the live ROS 2 bridge).
//!
//! Stamps keep the recording's 10 ms grid: the run is shifted by a whole
//! number of ticks onto the wall clock (and, with `--speed N`, compressed
//! by N, which changes the run the agents see: at N != 1 they judge a car N
//! times faster). Each sample is published when the wall clock reaches its
//! stamp. The mapping is printed first, as one JSON line on stdout, so a
//! test can act at a chosen instant of the run.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{anyhow, bail, Result};
use crossing_core::policy::Observed;
use crossing_core::units::{TimeNs, TICK_NS};
use crossing_core::Source;
use crossing_data::dataset;
use crossing_data::replay_streams::{streams, StreamSample, StreamSource};
use crossing_net::session::{process_epoch, wall_now, NetArgs};
use crossing_wire::wire::{self, DistanceEstimate, TruthSample};

use crate::ros2::bag;
use crate::ros2::inputs::{Output, Ros2Config};

/// `sim-bridge replay` options.
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The recorded table (dataset CSV layout), or a rosbag2 recording (directory, .mcap, .db3).
    pub input: PathBuf,
    /// For a rosbag2 recording: TOML file with a `[ros2]` table (topic names); default: robomaster_ros names.
    #[arg(long, value_name = "FILE")]
    pub ros2_config: Option<PathBuf>,
    #[command(flatten)]
    pub net: NetArgs,
    /// Playback speed (1 = real time).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Wait this long before the first sample, so that the agents connect (ms).
    #[arg(long, default_value_t = 1000)]
    pub lead_ms: u64,
    /// Leave these streams out (repeatable).
    #[arg(long, value_enum)]
    pub skip: Vec<Stream>,
    /// Stop publishing after this many seconds of the run (recording time, as in the table).
    #[arg(long)]
    pub stop_at: Option<f64>,
}

/// One stream of a recorded run, as `--skip` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum Stream {
    /// The RSU's range sensor.
    Range,
    /// The wheelchair's camera.
    WheelchairCamera,
    /// The drone's camera.
    DroneCamera,
    /// The tracker's truth.
    Tracker,
}

impl Stream {
    /// The stream source of a dataset's samples.
    fn source(self) -> StreamSource {
        match self {
            Stream::Range => StreamSource::Onboard(Source::Range),
            Stream::WheelchairCamera => StreamSource::Onboard(Source::WheelchairCamera),
            Stream::DroneCamera => StreamSource::Onboard(Source::DroneCamera),
            Stream::Tracker => StreamSource::Tracker,
        }
    }

    /// The stream a converted bag output belongs to.
    fn of_output(o: &Output) -> Stream {
        match o {
            Output::Rsu(_) => Stream::Range,
            Output::Frame(f) if f.source == Source::DroneCamera => Stream::DroneCamera,
            Output::Frame(_) => Stream::WheelchairCamera,
            Output::Truth(_) => Stream::Tracker,
        }
    }
}

/// Publishes `samples` (recording clock) in real time; see the module docs.
pub async fn publish_streams(
    net: &NetArgs,
    samples: &[StreamSample],
    speed: f64,
    lead_ms: u64,
    stop_at: Option<f64>,
) -> Result<()> {
    if !(speed.is_finite() && speed > 0.0) {
        bail!("--speed must be a positive number, not {speed}");
    }
    let keys = net.keys();
    let session = net.open().await?;
    let pubs = crossing_net::session::declare_feed_publishers(
        &session,
        &[
            keys.rsu_estimate(),
            keys.wheelchair_camera_estimate(),
            keys.drone_camera_input(),
            keys.truth(),
        ],
    )
    .await?;
    let Some(first) = samples.first() else {
        bail!("nothing to replay: the run has no samples");
    };
    let t_first = first.time.0;
    let start = wall_now().0 + lead_ms as i64 * 1_000_000;
    let base = (start - t_first).div_euclid(TICK_NS) * TICK_NS + TICK_NS;
    let stamp = |t: TimeNs| -> TimeNs {
        TimeNs(base + t_first + ((t.0 - t_first) as f64 / speed).round() as i64)
    };
    crate::event(serde_json::json!({
        "event": "replay_start",
        "base_ns": base,
        "speed": speed,
        "first_sample_s": t_first as f64 * 1e-9,
        "samples": samples.len(),
    }));
    let epoch = process_epoch();
    let mut sent = 0usize;
    for s in samples {
        if stop_at.is_some_and(|t| s.time.as_secs() > t) {
            break;
        }
        let at = stamp(s.time);
        let wait = at.0 - wall_now().0;
        if wait > 0 {
            tokio::time::sleep(Duration::from_nanos(wait as u64)).await;
        }
        let k = s.state;
        let (idx, payload) = match s.source {
            StreamSource::Onboard(src) => {
                let e = DistanceEstimate {
                    source: src,
                    epoch,
                    seq: s.seq,
                    time_ns: at.0,
                    published_ns: wall_now().0,
                    distance: k.distance.0,
                    rates: (s.observed == Observed::Car).then_some((k.speed.0, k.acceleration.0)),
                    detection: None,
                    observed: s.observed,
                };
                (src.index(), wire::encode(&e))
            }
            StreamSource::Tracker => (
                3,
                wire::encode(&TruthSample {
                    seq: s.seq,
                    time_ns: at.0,
                    distance: k.distance.0,
                    speed: k.speed.0,
                    acceleration: k.acceleration.0,
                }),
            ),
        };
        pubs[idx]
            .put(payload)
            .await
            .map_err(|e| anyhow!("publishing: {e}"))?;
        sent += 1;
    }
    crate::event(serde_json::json!({"event": "replay_end", "sent": sent, "end_ns": wall_now().0}));
    let _ = session.close().await;
    Ok(())
}

/// Runs the command.
pub async fn run(a: ReplayArgs) -> Result<()> {
    if crossing_ros2::bag::is_bag(&a.input) {
        return replay_bag(a).await;
    }
    let run = dataset::load(&a.input)?;
    let skip: Vec<StreamSource> = a.skip.iter().map(|s| s.source()).collect();
    let samples: Vec<StreamSample> = streams(&run)
        .into_iter()
        .filter(|s| !skip.contains(&s.source))
        .collect();
    tracing::info!(samples = samples.len(), input = %a.input.display(), "replaying");
    publish_streams(&a.net, &samples, a.speed, a.lead_ms, a.stop_at).await
}

/// `sim-bridge replay BAG`: the bag's inputs on the project's keys, at
/// their recorded timing shifted by whole ticks onto the wall clock (as
/// the CSV replay does). The first JSON line gives the mapping: a sample
/// stamped `t` is published stamped `base_ns + (t - origin_ns)`.
async fn replay_bag(a: ReplayArgs) -> Result<()> {
    if !(a.speed.is_finite() && a.speed > 0.0) {
        bail!("--speed must be a positive number, not {}", a.speed);
    }
    let cfg = match &a.ros2_config {
        Some(p) => Ros2Config::load(p)?,
        None => Ros2Config::default(),
    };
    let c = bag::convert(&a.input, &cfg)?;
    let outputs: Vec<(i64, Output)> = c
        .outputs
        .into_iter()
        .filter(|(_, o)| !a.skip.contains(&Stream::of_output(o)))
        .collect();
    let Some((t_first, _)) = outputs.first() else {
        bail!("nothing to replay: {} gives no input", a.input.display());
    };
    let t_first = *t_first;
    // The origin: the first sample's stamp, down to a whole 10 ms tick.
    let origin = t_first.div_euclid(TICK_NS) * TICK_NS;
    let keys = a.net.keys();
    let session = a.net.open().await?;
    let pubs = crossing_net::session::declare_feed_publishers(
        &session,
        &[
            keys.rsu_ranges(),
            keys.wheelchair_camera_frame(),
            keys.drone_camera_frame(),
            keys.truth(),
        ],
    )
    .await?;
    let start = wall_now().0 + a.lead_ms as i64 * 1_000_000;
    let base = start.div_euclid(TICK_NS) * TICK_NS + TICK_NS;
    let speed = a.speed;
    let stamp = |t: i64| base + ((t - origin) as f64 / speed).round() as i64;
    crate::event(serde_json::json!({
        "event": "replay_start",
        "base_ns": base,
        "origin_ns": origin,
        "speed": speed,
        "samples": outputs.len(),
        "bag_messages": c.messages,
        "refusals": c.converter.refusals.to_json(),
    }));
    let mut sent = 0usize;
    for (t, o) in outputs {
        if a.stop_at.is_some_and(|s| (t - origin) as f64 * 1e-9 > s) {
            break;
        }
        let at = stamp(t);
        let wait = at - wall_now().0;
        if wait > 0 {
            tokio::time::sleep(Duration::from_nanos(wait as u64)).await;
        }
        let (i, bytes) = match o {
            Output::Rsu(mut r) => {
                r.time_ns = at;
                (0, wire::encode(&r))
            }
            Output::Frame(mut f) => {
                f.time_ns = at;
                (
                    if f.source == Source::DroneCamera {
                        2
                    } else {
                        1
                    },
                    wire::encode(&f),
                )
            }
            Output::Truth(mut tr) => {
                tr.time_ns = at;
                (3, wire::encode(&tr))
            }
        };
        pubs[i]
            .put(bytes)
            .await
            .map_err(|e| anyhow!("publishing: {e}"))?;
        sent += 1;
    }
    crate::event(serde_json::json!({"event": "replay_end", "sent": sent, "end_ns": wall_now().0}));
    let _ = session.close().await;
    Ok(())
}
