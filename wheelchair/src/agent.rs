//! `wheelchair run`: the agent's wiring. Zenoh callbacks and the tick timer
//! hand every input to the [`AgentCore`] under one lock; the core's
//! decisions are published and, with every input event, queued for the
//! recorder thread.
//!
//! The queue to the recorder is bounded: when the disk cannot keep up the
//! lines that do not fit are counted (`record_dropped`) and the decisions go
//! on; the decider never waits for the disk.

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use anyhow::{anyhow, Context, Result};
use crossing_core::policy::Decision;
use crossing_core::units::TICK_NS;
use crossing_core::Source;
use crossing_data::record::{write_line, InputEvent};
use crossing_net::agent::{declare_status, declare_token, write_json_atomic, Lifetime, Wake};
use crossing_net::session::{wall_now, NetArgs};
use crossing_wire::wire::{self, DecisionMsg};
use serde::Serialize;
use wheelchair::agent_core::{AgentCore, CoreStatus, InputKey, Outputs};
use wheelchair::config::AgentConfig;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::sample::SampleKind;
use zenoh::Wait;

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
}

/// Lines queued for the recorder thread at most; more are counted and dropped.
const RECORD_QUEUE: usize = 1 << 16;

/// What the recorder thread writes.
enum RecordLine {
    Input(InputEvent),
    Decision(Decision),
}

/// Counters exposed on the status key and in status.json.
#[derive(Debug, Clone, Serialize)]
struct Status {
    id: String,
    #[serde(flatten)]
    core: CoreStatus,
    published: u64,
    publish_errors: u64,
    record_dropped: u64,
}

/// What the status queryable answers anyone who may query it: counters
/// and modes, never which payloads were refused for what reason (that
/// would tell a stranger how to get past the checks). The detailed
/// [`Status`] is written only to the local status.json.
#[derive(Debug, Clone, Serialize)]
struct PublicStatus {
    id: String,
    last_mode: Option<crossing_core::policy::Mode>,
    decisions: u64,
    revisions: u64,
    mode_changes: u64,
    drone_tokens: i64,
    published: u64,
    publish_errors: u64,
    record_dropped: u64,
    refused_total: u64,
    rate_limited_total: u64,
}

impl Status {
    fn public(&self) -> PublicStatus {
        PublicStatus {
            id: self.id.clone(),
            last_mode: self.core.last_mode,
            decisions: self.core.decider.decisions,
            revisions: self.core.decider.revisions,
            mode_changes: self.core.decider.mode_changes,
            drone_tokens: self.core.drone_tokens,
            published: self.published,
            publish_errors: self.publish_errors,
            record_dropped: self.record_dropped,
            refused_total: self.core.refused_total(),
            rate_limited_total: self.core.rate_limited_total(),
        }
    }
}

/// The live outputs: Zenoh for decisions, the recorder queue for both.
struct Live {
    publisher: zenoh::pubsub::Publisher<'static>,
    recorder: Option<mpsc::SyncSender<RecordLine>>,
    record_dropped: Arc<AtomicU64>,
    published: u64,
    publish_errors: u64,
}

impl Live {
    fn record(&self, line: RecordLine) {
        if let Some(tx) = &self.recorder {
            if tx.try_send(line).is_err() {
                self.record_dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
}

impl Outputs for Live {
    fn decision(&mut self, d: &Decision) {
        let msg = DecisionMsg::new(d, wall_now().0);
        match self.publisher.put(wire::encode(&msg)).wait() {
            Ok(()) => self.published += 1,
            Err(e) => {
                self.publish_errors += 1;
                tracing::warn!("publishing decision failed: {e}");
            }
        }
        self.record(RecordLine::Decision(*d));
    }
    fn input(&mut self, e: &InputEvent) {
        self.record(RecordLine::Input(e.clone()));
    }
}

struct Agent {
    core: AgentCore,
    live: Live,
}

impl Agent {
    fn status(&self, id: &str) -> Status {
        Status {
            id: id.to_owned(),
            core: self.core.status(),
            published: self.live.published,
            publish_errors: self.live.publish_errors,
            record_dropped: self.live.record_dropped.load(Ordering::Relaxed),
        }
    }
}

fn lock(a: &Mutex<Agent>) -> MutexGuard<'_, Agent> {
    a.lock().unwrap_or_else(|p| p.into_inner())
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
    crossing_net::agent::runtime()?.block_on(run_async(args, cfg))
}

async fn run_async(args: RunArgs, cfg: AgentConfig) -> Result<()> {
    let keys = args.net.keys();
    let session = args.net.open().await?;
    let (tx, rx) = mpsc::sync_channel(RECORD_QUEUE);
    let rec = recorder(args.record.clone(), rx)?;
    let publisher = session
        .declare_publisher(keys.decision())
        .congestion_control(CongestionControl::Drop)
        .priority(Priority::RealTime)
        .express(true)
        .await
        .map_err(|e| anyhow!("declaring the decision publisher: {e}"))?;
    let agent = Arc::new(Mutex::new(Agent {
        core: AgentCore::new(cfg.policy),
        live: Live {
            publisher,
            recorder: Some(tx),
            record_dropped: Arc::new(AtomicU64::new(0)),
            published: 0,
            publish_errors: 0,
        },
    }));
    tracing::info!(
        prefix = %args.net.prefix,
        fusion = ?cfg.policy.fusion,
        degraded = ?cfg.policy.degraded,
        record = %args.record.display(),
        "wheelchair agent up"
    );

    let inputs = [
        (keys.rsu_ranges(), InputKey::RsuRanges),
        (keys.rsu_estimate(), InputKey::Estimate(Source::Range)),
        (
            keys.wheelchair_camera_estimate(),
            InputKey::Estimate(Source::WheelchairCamera),
        ),
        (
            keys.drone_estimate(),
            InputKey::Estimate(Source::DroneCamera),
        ),
        (keys.truth(), InputKey::Truth),
    ];
    let mut subscribers = Vec::new();
    for (key, input) in inputs {
        let agent = agent.clone();
        let k = key.clone();
        let sub = session
            .declare_subscriber(&key)
            .callback(move |sample| {
                let now = wall_now();
                let bytes = sample.payload().to_bytes();
                let a = &mut *lock(&agent);
                a.core.on_payload(input, &k, &bytes, now, &mut a.live);
            })
            .await
            .map_err(|e| anyhow!("subscribing to {key}: {e}"))?;
        subscribers.push(sub);
    }

    let live_agent = agent.clone();
    let _drone_liveliness = session
        .liveliness()
        .declare_subscriber(format!("{}/**", keys.drone_alive()))
        .history(true)
        .callback(move |sample| {
            let now = wall_now();
            let present = sample.kind() == SampleKind::Put;
            tracing::info!(token = %sample.key_expr(), present, "drone liveliness");
            let a = &mut *lock(&live_agent);
            a.core.on_liveliness(present, now, &mut a.live);
        })
        .await
        .map_err(|e| anyhow!("subscribing to drone liveliness: {e}"))?;
    let _token =
        declare_token(&session, format!("{}/{}", keys.wheelchair_alive(), args.id)).await?;
    let status_agent = agent.clone();
    let id = args.id.clone();
    let _status = declare_status(&session, keys.status(&args.id), move || {
        lock(&status_agent).status(&id).public()
    })
    .await?;

    // The tick timer: wake just after each boundary plus the grace period.
    let grace = i64::from(cfg.policy.tick_grace_ms) * 1_000_000;
    let status_path = args.record.join("status.json");
    let mut lifetime = Lifetime::new(args.duration)?;
    let mut last_status = wall_now();
    loop {
        let now = wall_now();
        let next = (now.0 - grace).div_euclid(TICK_NS) * TICK_NS + TICK_NS + grace;
        let sleep = Duration::from_nanos(next.saturating_sub(now.0).max(0) as u64);
        if lifetime.wait(sleep).await == Wake::Stop {
            break;
        }
        let now = wall_now();
        let a = &mut *lock(&agent);
        a.core.on_timer(now, &mut a.live);
        if now.0.saturating_sub(last_status.0) >= 1_000_000_000 {
            last_status = now;
            write_json_atomic(&status_path, &a.status(&args.id));
        }
    }

    {
        let a = &mut *lock(&agent);
        a.core.on_shutdown(wall_now(), &mut a.live);
        let status = a.status(&args.id);
        write_json_atomic(&status_path, &status);
        tracing::info!(status = %serde_json::to_string(&status).unwrap_or_default(), "wheelchair agent stopping");
        a.live.recorder = None;
    }
    let _ = rec.join();
    drop(subscribers);
    let _ = session.close().await;
    Ok(())
}
