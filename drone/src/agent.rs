//! `drone run`: the drone agent's wiring. A Zenoh callback hands every
//! camera estimate to the [`DroneCore`]; what it produces is published on
//! the drone's estimate key, next to a liveliness token that tells the
//! wheelchair the drone is there.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use anyhow::{anyhow, Context, Result};
use crossing_core::TimeNs;
use crossing_net::process::{
    declare_status, declare_token, write_json_atomic, Lifetime, Notifier, Wake,
};
use crossing_net::session::{process_epoch, wall_now, NetArgs};
use crossing_record::record::{write_line, DroneInputEvent};
use crossing_record::segments::{SegmentConfig, StreamRecorder};
use crossing_wire::keys::Keys;
use crossing_wire::wire::{self, ClockQuery, ClockReply, DistanceEstimate};
use drone::agent_core::{DroneCore, DroneStatus, Outputs};
use serde::Serialize;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::query::Queryable;
use zenoh::Wait;

/// `drone run` options.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    net: NetArgs,
    /// This drone's id (names its liveliness token and status key).
    #[arg(long, default_value = "drone")]
    id: String,
    /// Record every input under DIR/inputs/ (a bounded segment directory,
    /// replayable with `drone replay DIR/inputs`) and write status.json
    /// (every second and at exit) here.
    #[arg(long, value_name = "DIR")]
    record: Option<PathBuf>,
    /// Rotate the input recording at this many bytes (uncompressed).
    #[arg(long, default_value_t = SegmentConfig::default().segment_bytes)]
    record_segment_bytes: u64,
    /// Keep at most this many bytes of input recording on disk (oldest
    /// segments deleted first).
    #[arg(long, default_value_t = SegmentConfig::default().retention_bytes)]
    record_retention_bytes: u64,
    /// Stop after this many seconds (default: run until SIGINT/SIGTERM).
    #[arg(long)]
    duration: Option<f64>,
    /// Append every published estimate to FILE as a JSON line.
    #[arg(long, value_name = "FILE")]
    dump: Option<PathBuf>,
    /// TEST ONLY: this drone's clock reads the wall clock plus this offset
    /// (ms), for its stamps and its clock replies.
    #[arg(
        long,
        hide = true,
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    test_clock_offset_ms: f64,
    /// TEST ONLY: ... plus this drift (ppm) times the time since start.
    #[arg(
        long,
        hide = true,
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    test_clock_drift_ppm: f64,
    /// TEST ONLY: the clock steps by `--test-clock-step-ms` this many
    /// seconds after start.
    #[arg(long, hide = true)]
    test_clock_step_after_s: Option<f64>,
    /// TEST ONLY: size of that step (ms).
    #[arg(
        long,
        hide = true,
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    test_clock_step_ms: f64,
}

/// The drone's clock: the wall clock, or (test only) a skewed one that
/// reads `wall + offset + drift x elapsed (+ step once due)`, as a drone
/// whose clock is not synchronised would.
#[derive(Debug, Clone, Copy, Serialize)]
struct DroneClock {
    offset_ns: i64,
    drift_ppm: f64,
    /// Wall time at start (ns): drift counts from here.
    start_ns: i64,
    step_after_ns: Option<i64>,
    step_ns: i64,
}

impl DroneClock {
    fn from_args(a: &RunArgs) -> Self {
        DroneClock {
            offset_ns: (a.test_clock_offset_ms * 1e6).round() as i64,
            drift_ppm: a.test_clock_drift_ppm,
            start_ns: wall_now().0,
            step_after_ns: a.test_clock_step_after_s.map(|s| (s * 1e9).round() as i64),
            step_ns: (a.test_clock_step_ms * 1e6).round() as i64,
        }
    }
    fn skewed(&self) -> bool {
        self.offset_ns != 0 || self.drift_ppm != 0.0 || self.step_after_ns.is_some()
    }
    /// What this clock read when the wall clock read `wall`.
    fn at(&self, wall: TimeNs) -> TimeNs {
        if !self.skewed() {
            return wall;
        }
        let el = wall.0.saturating_sub(self.start_ns);
        let drift = (el as f64 * self.drift_ppm * 1e-6).round() as i64;
        let step = match self.step_after_ns {
            Some(after) if el >= after => self.step_ns,
            _ => 0,
        };
        TimeNs(
            wall.0
                .saturating_add(self.offset_ns)
                .saturating_add(drift)
                .saturating_add(step),
        )
    }
    fn now(&self) -> TimeNs {
        self.at(wall_now())
    }
    /// An input stamped on the true clock (sim-bridge), re-stamped as this
    /// clock would have stamped it; undecodable bytes are passed on as they
    /// are (the core counts them).
    fn restamp(&self, bytes: Vec<u8>) -> Vec<u8> {
        if !self.skewed() {
            return bytes;
        }
        match wire::decode::<DistanceEstimate>(&bytes) {
            Ok(e) => wire::encode(&DistanceEstimate {
                time_ns: self.at(TimeNs(e.time_ns)).0,
                published_ns: self.at(TimeNs(e.published_ns)).0,
                ..e
            }),
            Err(_) => bytes,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
struct Status {
    id: String,
    #[serde(flatten)]
    core: DroneStatus,
    published: u64,
    publish_errors: u64,
    /// Recording I/O errors (input recording and --dump).
    record_errors: u64,
    /// Input lines not recorded (queue full, failed write).
    record_dropped: u64,
    /// Bytes of the input recording on disk.
    record_bytes: u64,
    /// Clock queries answered.
    clock_replies: u64,
    /// Clock queries refused (no or undecodable payload).
    clock_refused: u64,
    /// TEST ONLY: the skewed clock in force, if any.
    test_clock: Option<DroneClock>,
}

/// What the status queryable answers: counters only, no refusal reasons
/// (those are in the local status.json); see the wheelchair's.
#[derive(Debug, Clone, Serialize)]
struct PublicStatus {
    id: String,
    received: u64,
    produced: u64,
    refused_total: u64,
    published: u64,
    publish_errors: u64,
    clock_replies: u64,
}

impl Status {
    fn public(&self) -> PublicStatus {
        PublicStatus {
            id: self.id.clone(),
            received: self.core.received,
            produced: self.core.produced,
            refused_total: self.core.refused.values().sum::<u64>()
                + self.core.estimator_refused
                + self.core.out_of_order,
            published: self.published,
            publish_errors: self.publish_errors,
            clock_replies: self.clock_replies,
        }
    }
}

struct Live {
    publisher: zenoh::pubsub::Publisher<'static>,
    inputs: Option<StreamRecorder<DroneInputEvent>>,
    dump: Option<BufWriter<File>>,
    published: u64,
    publish_errors: u64,
    record_errors: u64,
    clock: DroneClock,
    clock_replies: u64,
    clock_refused: u64,
}

impl Live {
    fn append<T: Serialize>(w: &mut Option<BufWriter<File>>, v: &T, errors: &mut u64) {
        if let Some(f) = w {
            if let Err(e) = write_line(f, v) {
                *errors += 1;
                tracing::error!("recording failed ({e}); this file is closed");
                *w = None;
            }
        }
    }
}

impl Outputs for Live {
    fn estimate(&mut self, e: &DistanceEstimate) {
        let out = DistanceEstimate {
            published_ns: self.clock.now().0,
            ..*e
        };
        match self.publisher.put(wire::encode(&out)).wait() {
            Ok(()) => self.published += 1,
            Err(err) => {
                self.publish_errors += 1;
                tracing::warn!("publishing estimate failed: {err}");
            }
        }
        Live::append(&mut self.dump, &out, &mut self.record_errors);
    }
    fn input(&mut self, e: &DroneInputEvent) {
        if let Some(r) = &self.inputs {
            r.record(e.clone());
        }
    }
}

struct Agent {
    core: DroneCore,
    live: Live,
}

impl Agent {
    fn status(&self, id: &str) -> Status {
        let rec = self
            .live
            .inputs
            .as_ref()
            .map(|r| r.stats())
            .unwrap_or_default();
        Status {
            id: id.to_owned(),
            core: self.core.status(),
            published: self.live.published,
            publish_errors: self.live.publish_errors,
            record_errors: self.live.record_errors + rec.errors,
            record_dropped: rec.dropped,
            record_bytes: rec.disk_bytes,
            clock_replies: self.live.clock_replies,
            clock_refused: self.live.clock_refused,
            test_clock: self.live.clock.skewed().then_some(self.live.clock),
        }
    }
}

fn lock(a: &Mutex<Agent>) -> MutexGuard<'_, Agent> {
    a.lock().unwrap_or_else(|p| p.into_inner())
}

fn create(p: &Path) -> Result<BufWriter<File>> {
    if let Some(dir) = p.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    Ok(BufWriter::new(
        File::create(p).with_context(|| format!("creating {}", p.display()))?,
    ))
}

/// Runs the agent until a signal or `--duration`.
pub fn run(args: RunArgs) -> Result<()> {
    crossing_net::process::runtime()?.block_on(run_async(args))
}

async fn run_async(args: RunArgs) -> Result<()> {
    let (inputs, dump) = open_outputs(&args)?;
    let clock = DroneClock::from_args(&args);
    if clock.skewed() {
        tracing::warn!(?clock, "TEST ONLY: the drone's clock is skewed on purpose");
    }
    let keys = args.net.keys();
    let session = args.net.open().await?;
    let publisher = session
        .declare_publisher(keys.drone_estimate())
        .congestion_control(CongestionControl::Drop)
        .priority(Priority::RealTime)
        .express(true)
        .await
        .map_err(|e| anyhow!("declaring the estimate publisher: {e}"))?;
    let agent = Arc::new(Mutex::new(Agent {
        core: DroneCore::new(process_epoch()),
        live: Live {
            publisher,
            inputs,
            dump,
            published: 0,
            publish_errors: 0,
            record_errors: 0,
            clock,
            clock_replies: 0,
            clock_refused: 0,
        },
    }));
    let a = agent.clone();
    let _sub = session
        .declare_subscriber(keys.drone_camera_input())
        .callback(move |sample| {
            let now = clock.now();
            let bytes = clock.restamp(sample.payload().to_bytes().into_owned());
            let a = &mut *lock(&a);
            a.core.on_payload(&bytes, now, &mut a.live);
        })
        .await
        .map_err(|e| anyhow!("subscribing to {}: {e}", keys.drone_camera_input()))?;
    let _clock = declare_clock_queryable(&session, &keys, &agent, clock).await?;
    let _token = declare_token(&session, format!("{}/{}", keys.drone_alive(), args.id)).await?;
    let sa = agent.clone();
    let id = args.id.clone();
    let _status = declare_status(&session, keys.status(&args.id), move || {
        lock(&sa).status(&id).public()
    })
    .await?;
    tracing::info!(prefix = %args.net.prefix, id = %args.id, "drone agent up");

    let mut notifier = watch_until_stopped(&agent, &args).await?;
    notifier.stopping();
    shut_down(&agent, &args);
    let _ = session.close().await;
    Ok(())
}

/// The input recording (`--record DIR`: DIR/inputs/) and the `--dump` file.
#[allow(clippy::type_complexity)]
fn open_outputs(
    args: &RunArgs,
) -> Result<(
    Option<StreamRecorder<DroneInputEvent>>,
    Option<BufWriter<File>>,
)> {
    let seg = SegmentConfig {
        segment_bytes: args.record_segment_bytes,
        retention_bytes: args.record_retention_bytes,
        ..SegmentConfig::default()
    };
    seg.validate().map_err(anyhow::Error::msg)?;
    let inputs = match &args.record {
        Some(dir) => {
            let d = dir.join("inputs");
            Some(
                StreamRecorder::start(&d, seg, 1 << 16)
                    .with_context(|| format!("starting the recording in {}", d.display()))?,
            )
        }
        None => None,
    };
    let dump = match &args.dump {
        Some(p) => Some(create(p)?),
        None => None,
    };
    Ok((inputs, dump))
}

/// The clock exchange: t2 on arrival, t3 just before the reply leaves,
/// both on this drone's clock; the wheelchair estimates the offset.
async fn declare_clock_queryable(
    session: &zenoh::Session,
    keys: &Keys,
    agent: &Arc<Mutex<Agent>>,
    clock: DroneClock,
) -> Result<Queryable<()>> {
    let ca = agent.clone();
    session
        .declare_queryable(keys.drone_clock())
        .callback(move |q| {
            let t2 = clock.now();
            let query = q
                .payload()
                .map(|p| p.to_bytes())
                .ok_or(wire::DecodeError::Empty)
                .and_then(|b| wire::decode::<ClockQuery>(&b));
            let Ok(query) = query else {
                lock(&ca).live.clock_refused += 1;
                return;
            };
            let reply = |t3: TimeNs| {
                wire::encode(&ClockReply {
                    t1_ns: query.t1_ns,
                    t2_ns: t2.0,
                    t3_ns: t3.0,
                })
            };
            match q.reply(q.key_expr().clone(), reply(clock.now())).wait() {
                Ok(()) => lock(&ca).live.clock_replies += 1,
                Err(e) => tracing::debug!("clock reply failed: {e}"),
            }
        })
        .await
        .map_err(|e| anyhow!("declaring the clock queryable: {e}"))
}

/// Waits for a signal or `--duration`, writing status.json every second.
/// Returns the systemd notifier (Type=notify): ready once every key is
/// declared. The drone's work runs in the estimate callback under the
/// agent lock, so the watchdog is fed by this loop only after it took that
/// lock: a wedged callback stops the pings.
async fn watch_until_stopped(agent: &Arc<Mutex<Agent>>, args: &RunArgs) -> Result<Notifier> {
    let mut lifetime = Lifetime::new(args.duration)?;
    let mut notifier = Notifier::from_env();
    notifier.ready();
    let mut passes = 0u64;
    while lifetime.wait(Duration::from_millis(250)).await == Wake::Timer {
        let status = lock(agent).status(&args.id);
        notifier.loop_alive();
        passes += 1;
        if let Some(dir) = args.record.as_ref().filter(|_| passes.is_multiple_of(4)) {
            write_json_atomic(&dir.join("status.json"), &status);
        }
    }
    Ok(notifier)
}

/// The dump flushed, the recording closed, the final status.json.
fn shut_down(agent: &Arc<Mutex<Agent>>, args: &RunArgs) {
    let status = {
        let a = &mut *lock(agent);
        if let Some(w) = &mut a.live.dump {
            let _ = w.flush();
        }
        let mut status = a.status(&args.id);
        if let Some(r) = a.live.inputs.take() {
            let rec = r.finish();
            status.record_errors = a.live.record_errors + rec.errors;
            (status.record_dropped, status.record_bytes) = (rec.dropped, rec.disk_bytes);
        }
        status
    };
    if let Some(dir) = &args.record {
        write_json_atomic(&dir.join("status.json"), &status);
    }
    tracing::info!(status = %serde_json::to_string(&status).unwrap_or_default(), "drone agent stopping");
}
