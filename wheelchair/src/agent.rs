//! The live wheelchair agent: Zenoh in, [`Decider`] in the middle, Zenoh
//! and recordings out.
//!
//! Every input is handled on arrival, in Zenoh's callback, under one lock:
//! decode (refusals counted by key and reason), hand to the decider, publish
//! whatever decisions come out, queue the event and the decisions for the
//! recorder thread. A timer wakes just after every tick boundary so that
//! ticks without arrivals are decided too and deadlines fire on time. The
//! recorder writes `inputs.jsonl` (every event, in processing order, with
//! its local time: `wheelchair evaluate` replays it to the same decisions)
//! and `decisions.jsonl` (the last decision of every tick).
//!
//! With `--camera` the wheelchair also runs its own camera pipeline (see
//! `camera`), whose estimates enter through the same `Core::measurement`.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{Context, Result};
use common::keys::Keys;
use common::policy::{Decider, DeciderCounters, Decision, Measurement, Mode};
use common::record::{write_line, InputEvent};
use common::session::{wall_now, NetArgs};
use common::units::{TimeNs, TICK_NS};
use common::vision::agent::{CameraSpec, CameraStats, CameraStatus};
use common::wire::{
    self, DecisionMsg, DecodeCounters, DecodeError, DistanceEstimate, RsuReading, TruthSample,
};
use common::Source;
use serde::Serialize;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::sample::SampleKind;
use zenoh::Wait;

use crate::config::AgentConfig;

/// `wheelchair run` options.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    net: NetArgs,
    /// This wheelchair's id (names its liveliness token and status key).
    #[arg(long, default_value = "wheelchair")]
    id: String,
    /// Settings file (TOML); defaults apply without one.
    #[arg(short, long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Directory for inputs.jsonl, decisions.jsonl and status.json.
    #[arg(long, default_value = "wheelchair-record")]
    record: PathBuf,
    /// Stop after this many seconds (default: run until SIGINT/SIGTERM).
    #[arg(long)]
    duration: Option<f64>,
    /// Run the camera pipeline on frames from `zenoh` (the wheelchair frame
    /// key), `video:PATH`, `images:DIR` or `device:N`.
    #[arg(long, value_name = "SPEC")]
    camera: Option<CameraSpec>,
}

/// What the recorder thread writes.
enum RecordLine {
    Input(InputEvent),
    Decision(Decision),
}

/// Counters exposed on the status key and in status.json.
#[derive(Debug, Clone, Default, Serialize)]
struct Status {
    id: String,
    decider: DeciderCounters,
    /// Refused payloads per key, by reason.
    refused: BTreeMap<String, BTreeMap<&'static str, u64>>,
    published: u64,
    publish_errors: u64,
    last_mode: Option<Mode>,
    drone_tokens: i64,
    #[serde(skip_serializing_if = "Option::is_none")]
    camera: Option<CameraStatus>,
}

pub(crate) struct Core {
    decider: Decider,
    publisher: zenoh::pubsub::Publisher<'static>,
    /// `None` once shutting down: the recorder thread then finishes.
    recorder: Option<mpsc::Sender<RecordLine>>,
    refused: BTreeMap<String, DecodeCounters>,
    published: u64,
    publish_errors: u64,
    drone_tokens: i64,
    camera: Option<CameraStats>,
}

impl Core {
    /// Updates the camera statistics (creating them on first use).
    pub(crate) fn camera_stats(&mut self, f: &mut dyn FnMut(&mut CameraStats)) {
        f(self.camera.get_or_insert_with(CameraStats::default));
    }

    fn record(&self, line: RecordLine) {
        if let Some(tx) = &self.recorder {
            let _ = tx.send(line);
        }
    }

    fn emit(&mut self, decisions: Vec<Decision>) {
        for d in decisions {
            let msg = DecisionMsg::new(&d, wall_now().0);
            match self.publisher.put(wire::encode(&msg)).wait() {
                Ok(()) => self.published += 1,
                Err(e) => {
                    self.publish_errors += 1;
                    tracing::warn!("publishing decision failed: {e}");
                }
            }
            self.record(RecordLine::Decision(d));
        }
    }

    fn refuse(&mut self, key: &str, e: DecodeError, bytes: usize, now: TimeNs) {
        self.refused.entry(key.to_owned()).or_default().count(e);
        tracing::debug!(key, reason = e.name(), "refused payload");
        self.record(RecordLine::Input(InputEvent::Refused {
            now_ns: now.0,
            key: key.to_owned(),
            reason: e.name().to_owned(),
            bytes,
        }));
    }

    pub(crate) fn measurement(&mut self, m: Measurement, now: TimeNs) {
        self.record(RecordLine::Input(InputEvent::Measurement {
            now_ns: now.0,
            m,
        }));
        let out = self.decider.on_measurement(&m, now);
        if let Some(r) = out.rejected {
            tracing::debug!(source = %m.source, seq = m.seq, reason = r.name(), "measurement refused");
        }
        self.emit(out.decisions);
    }

    fn status(&self, id: &str) -> Status {
        Status {
            id: id.to_owned(),
            decider: *self.decider.counters(),
            refused: self
                .refused
                .iter()
                .map(|(k, c)| {
                    let by = DecodeError::ALL
                        .iter()
                        .filter(|e| c.get(**e) > 0)
                        .map(|e| (e.name(), c.get(*e)))
                        .collect();
                    (k.clone(), by)
                })
                .collect(),
            published: self.published,
            publish_errors: self.publish_errors,
            last_mode: self.decider.last_decision().map(|d| d.mode),
            drone_tokens: self.drone_tokens,
            camera: self.camera.as_ref().map(CameraStats::status),
        }
    }
}

/// An input key and how to read it.
#[derive(Clone, Copy)]
enum Input {
    RsuRanges,
    Estimate(Source),
    Truth,
}

fn recorder(dir: PathBuf, rx: mpsc::Receiver<RecordLine>) -> Result<std::thread::JoinHandle<()>> {
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let open = |name: &str| -> Result<BufWriter<File>> {
        let p = dir.join(name);
        Ok(BufWriter::new(
            File::create(&p).with_context(|| format!("creating {}", p.display()))?,
        ))
    };
    let (mut inputs, mut decisions) = (open("inputs.jsonl")?, open("decisions.jsonl")?);
    Ok(std::thread::spawn(move || {
        let mut pending: Option<Decision> = None;
        let mut failed = false;
        let mut fail = |e: std::io::Error| {
            if !failed {
                tracing::error!("recording failed: {e}");
                failed = true;
            }
        };
        for line in rx {
            match line {
                RecordLine::Input(e) => write_line(&mut inputs, &e).unwrap_or_else(&mut fail),
                RecordLine::Decision(d) => {
                    if let Some(p) = pending.filter(|p| p.tick != d.tick) {
                        write_line(&mut decisions, &p).unwrap_or_else(&mut fail);
                    }
                    pending = Some(d);
                }
            }
        }
        if let Some(p) = pending {
            write_line(&mut decisions, &p).unwrap_or_else(&mut fail);
        }
    }))
}

/// Runs the agent until a signal or `--duration`.
pub fn run(args: RunArgs) -> Result<()> {
    let cfg = AgentConfig::load(args.config.as_deref())?;
    cfg.check_live()?;
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?
        .block_on(run_async(args, cfg))
}

async fn run_async(args: RunArgs, cfg: AgentConfig) -> Result<()> {
    let camera = cfg.vision.spec(args.camera.as_ref())?;
    let keys: Keys = args.net.keys();
    let session = args.net.open().await?;
    let (tx, rx) = mpsc::channel();
    let rec = recorder(args.record.clone(), rx)?;
    let publisher = session
        .declare_publisher(keys.decision())
        .congestion_control(CongestionControl::Drop)
        .priority(Priority::RealTime)
        .express(true)
        .await
        .map_err(|e| anyhow::anyhow!("declaring the decision publisher: {e}"))?;
    let core = Arc::new(Mutex::new(Core {
        decider: Decider::new(cfg.policy),
        publisher,
        recorder: Some(tx),
        refused: BTreeMap::new(),
        published: 0,
        publish_errors: 0,
        drone_tokens: 0,
        camera: None,
    }));
    tracing::info!(
        prefix = %args.net.prefix,
        fusion = ?cfg.policy.fusion,
        degraded = ?cfg.policy.degraded,
        record = %args.record.display(),
        "wheelchair agent up"
    );

    let inputs = [
        (keys.rsu_ranges(), Input::RsuRanges),
        (keys.rsu_estimate(), Input::Estimate(Source::Range)),
        (
            keys.wheelchair_camera_estimate(),
            Input::Estimate(Source::WheelchairCamera),
        ),
        (keys.drone_estimate(), Input::Estimate(Source::DroneCamera)),
        (keys.truth(), Input::Truth),
    ];
    let mut subscribers = Vec::new();
    for (key, kind) in inputs {
        let core = core.clone();
        let k = key.clone();
        let sub = session
            .declare_subscriber(&key)
            .callback(move |sample| {
                let now = wall_now();
                let bytes = sample.payload().to_bytes();
                let mut c = match core.lock() {
                    Ok(c) => c,
                    Err(p) => p.into_inner(),
                };
                let decoded: Result<Option<Measurement>, DecodeError> = match kind {
                    Input::RsuRanges => {
                        wire::decode::<RsuReading>(&bytes).map(|r| Some(r.measurement()))
                    }
                    Input::Estimate(src) => {
                        wire::decode::<DistanceEstimate>(&bytes).and_then(|e| {
                            if e.source == src {
                                Ok(Some(e.measurement()))
                            } else {
                                Err(DecodeError::WrongKind)
                            }
                        })
                    }
                    Input::Truth => wire::decode::<TruthSample>(&bytes).map(|truth| {
                        c.record(RecordLine::Input(InputEvent::Truth {
                            now_ns: now.0,
                            truth,
                        }));
                        None
                    }),
                };
                match decoded {
                    Ok(Some(m)) => c.measurement(m, now),
                    Ok(None) => {}
                    Err(e) => c.refuse(&k, e, bytes.len(), now),
                }
            })
            .await
            .map_err(|e| anyhow::anyhow!("subscribing to {key}: {e}"))?;
        subscribers.push(sub);
    }

    let camera = match &camera {
        Some(spec) => {
            Some(crate::camera::start(&session, &keys, spec, &cfg.vision, core.clone()).await?)
        }
        None => None,
    };

    let live_core = core.clone();
    let _drone_liveliness = session
        .liveliness()
        .declare_subscriber(format!("{}/**", keys.drone_alive()))
        .history(true)
        .callback(move |sample| {
            let now = wall_now();
            let mut c = match live_core.lock() {
                Ok(c) => c,
                Err(p) => p.into_inner(),
            };
            c.drone_tokens += if sample.kind() == SampleKind::Put {
                1
            } else {
                -1
            };
            let alive = c.drone_tokens > 0;
            tracing::info!(token = %sample.key_expr(), alive, "drone liveliness");
            c.record(RecordLine::Input(InputEvent::Liveliness {
                now_ns: now.0,
                source: Source::DroneCamera,
                alive,
            }));
            let out = c.decider.on_drone_liveliness(alive, now);
            c.emit(out);
        })
        .await
        .map_err(|e| anyhow::anyhow!("subscribing to drone liveliness: {e}"))?;
    let _token = session
        .liveliness()
        .declare_token(format!("{}/{}", keys.wheelchair_alive(), args.id))
        .await
        .map_err(|e| anyhow::anyhow!("declaring liveliness: {e}"))?;
    let status_core = core.clone();
    let id = args.id.clone();
    let _status = session
        .declare_queryable(keys.status(&args.id))
        .callback(move |q| {
            let s = match status_core.lock() {
                Ok(c) => c.status(&id),
                Err(p) => p.into_inner().status(&id),
            };
            let _ = q
                .reply(
                    q.key_expr().clone(),
                    serde_json::to_vec(&s).unwrap_or_default(),
                )
                .wait();
        })
        .await
        .map_err(|e| anyhow::anyhow!("declaring the status queryable: {e}"))?;

    // The tick timer: wake just after each boundary plus the grace period.
    let grace = i64::from(cfg.policy.tick_grace_ms) * 1_000_000;
    let status_path = args.record.join("status.json");
    let deadline = args
        .duration
        .map(|s| tokio::time::Instant::now() + Duration::from_secs_f64(s));
    let mut sigterm = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())?;
    let mut last_status = wall_now();
    let mut last_clock_record = wall_now();
    loop {
        let now = wall_now();
        let next = (now.0 - grace).div_euclid(TICK_NS) * TICK_NS + TICK_NS + grace;
        let sleep = Duration::from_nanos((next - now.0).max(0) as u64);
        tokio::select! {
            _ = tokio::time::sleep(sleep) => {}
            _ = tokio::signal::ctrl_c() => break,
            _ = sigterm.recv() => break,
            _ = async { match deadline { Some(d) => tokio::time::sleep_until(d).await, None => std::future::pending().await } } => break,
        }
        let now = wall_now();
        let mut c = core.lock().unwrap_or_else(|p| p.into_inner());
        let jumps = c.decider.counters().clock_jumps;
        let out = c.decider.on_clock(now);
        // Clock readings that shape the tick grid are recorded, so that the
        // offline replay steps the same ticks: the first (it starts the
        // grid), any that restarted the history after a gap, and one a
        // second (so the replay never sees a silent stretch long enough to
        // look like a gap).
        let once_a_second = now.0 - last_clock_record.0 >= 1_000_000_000;
        if c.decider.counters().decisions == out.len() as u64
            || c.decider.counters().clock_jumps != jumps
            || once_a_second
        {
            c.record(RecordLine::Input(InputEvent::Clock { now_ns: now.0 }));
            last_clock_record = now;
        }
        c.emit(out);
        if now.0 - last_status.0 >= 1_000_000_000 {
            last_status = now;
            common::record::write_json_atomic(&status_path, &c.status(&args.id));
        }
    }

    // The camera thread stops feeding the decider first.
    drop(camera);
    {
        let mut c = core.lock().unwrap_or_else(|p| p.into_inner());
        // The last clock reading is recorded and applied alike, so the offline
        // replay ends on the same tick as the live run.
        let now = wall_now();
        c.record(RecordLine::Input(InputEvent::Clock { now_ns: now.0 }));
        let out = c.decider.on_clock(now);
        c.emit(out);
        let status = c.status(&args.id);
        common::record::write_json_atomic(&status_path, &status);
        tracing::info!(status = %serde_json::to_string(&status).unwrap_or_default(), "wheelchair agent stopping");
        c.recorder = None;
    }
    let _ = rec.join();
    drop(subscribers);
    let _ = session.close().await;
    Ok(())
}
