//! `wheelchair run`: the agent's wiring. Zenoh callbacks and the tick timer
//! hand every input to the [`AgentCore`] under one lock; the core's
//! decisions are queued in its [`Outbox`] and published, in order, once the
//! lock is released, and, with every input event, queued for the recorder
//! thread. While someone subscribes to the belief key, the
//! decider's belief is published too, ten times a second and whenever the
//! verdict changes.
//!
//! The recordings (`inputs/` and `decisions/` under `--record`) are bounded
//! ([`crossing_record::segments`]: rotated, compressed, retention limit from the
//! `[record]` settings). Each has its own writer thread behind a bounded
//! queue: when the disk cannot keep up or is full, the lines that do not fit
//! are counted (`record_dropped`, `record_errors`) and the decisions go on;
//! the decider never waits for the disk, and recording resumes by itself.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use anyhow::{anyhow, Context, Result};
use crossing_core::clock_offset::{Exchange, WINDOW};
use crossing_core::policy::{Belief, Decision};
use crossing_core::units::TICK_NS;
use crossing_core::{Source, Verdict};
use crossing_net::process::{
    declare_status, declare_token, write_json_atomic, Lifetime, Notifier, Wake,
};
use crossing_net::session::{wall_now, NetArgs};
use crossing_record::record::InputEvent;
use crossing_record::segments::{RecordStats, StreamRecorder};
use crossing_wire::keys::Keys;
use crossing_wire::wire::{self, BeliefMsg, ClockQuery, ClockReply, DecisionMsg};
use serde::Serialize;
use wheelchair::agent_core::{AgentCore, CoreStatus, InputKey, Outputs};
use wheelchair::config::AgentConfig;
use wheelchair::outbox::Outbox;
use zenoh::pubsub::Subscriber;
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
    /// Directory for the recordings `inputs/` and `decisions/` (segment
    /// directories, read with `crossing_record::segments::read_recording`) and
    /// status.json.
    #[arg(long, default_value = "wheelchair-record")]
    record: PathBuf,
    /// Stop after this many seconds (default: run until SIGINT/SIGTERM).
    #[arg(long)]
    duration: Option<f64>,
}

/// Lines queued for the recorder thread at most; more are counted and dropped.
const RECORD_QUEUE: usize = 1 << 16;

/// Counters exposed on the status key and in status.json.
#[derive(Debug, Clone, Serialize)]
struct Status {
    id: String,
    #[serde(flatten)]
    core: CoreStatus,
    published: u64,
    publish_errors: u64,
    /// Lines not recorded (queue full or failed write), both streams.
    record_dropped: u64,
    /// Recording I/O errors (disk full, …), both streams.
    record_errors: u64,
    /// Bytes of both recordings on disk.
    record_bytes: u64,
    /// Segments deleted by the retention limit.
    record_deleted: u64,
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
    /// Per remote source: clock offset, uncertainty, round trip, drift, sync state.
    clock: std::collections::BTreeMap<&'static str, wheelchair::agent_core::ClockStatus>,
    /// The tracking fusion's trust in each source (with `fusion = "tracking"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    tracking: Option<wheelchair::agent_core::TrackingStatus>,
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
            // Exchange refusal reasons stay in the local status.json.
            clock: self
                .core
                .clock
                .iter()
                .map(|(k, c)| {
                    let mut c = c.clone();
                    c.refused.clear();
                    (*k, c)
                })
                .collect(),
            tracking: self.core.tracking.clone(),
        }
    }
}

/// A message the core produced, encoded, waiting in the outbox.
enum Outgoing {
    Decision(Vec<u8>),
    Belief(Vec<u8>),
}

/// The publishers, used outside the agent's lock, and what they sent.
struct Senders {
    outbox: Outbox<Outgoing>,
    decision: zenoh::pubsub::Publisher<'static>,
    belief: zenoh::pubsub::Publisher<'static>,
    /// Decisions published.
    published: AtomicU64,
    /// Decisions and beliefs that Zenoh refused.
    publish_errors: AtomicU64,
}

impl Senders {
    /// Publishes what the outbox holds, unless another thread is at it.
    fn send_queued(&self) {
        self.outbox.drain(|m| self.send(m));
    }

    fn send(&self, m: Outgoing) {
        let (publisher, bytes, counted) = match m {
            Outgoing::Decision(b) => (&self.decision, b, Some(&self.published)),
            Outgoing::Belief(b) => (&self.belief, b, None),
        };
        match publisher.put(bytes).wait() {
            Ok(()) => {
                counted.map(|n| n.fetch_add(1, Ordering::Relaxed));
            }
            Err(e) => {
                self.publish_errors.fetch_add(1, Ordering::Relaxed);
                tracing::warn!("publishing on {} failed: {e}", publisher.key_expr());
            }
        }
    }
}

/// The live outputs: the outbox for decisions and beliefs, the recorder
/// queue for decisions and inputs.
struct Live {
    senders: Arc<Senders>,
    /// Whether a subscriber matches the belief's key now.
    belief_watched: Arc<AtomicBool>,
    /// A belief is due: a tick of the belief's grid began, or the verdict
    /// changed since the last belief sent.
    belief_due: bool,
    /// The verdict of the decision behind the last belief sent.
    belief_verdict: Option<Verdict>,
    inputs: Option<StreamRecorder<InputEvent>>,
    decisions: Option<StreamRecorder<Decision>>,
    /// The tick's decision so far: only the last of each tick is recorded.
    pending: Option<Decision>,
}

impl Live {
    fn record_stats(&self) -> RecordStats {
        let a = self.inputs.as_ref().map(|r| r.stats()).unwrap_or_default();
        let b = self
            .decisions
            .as_ref()
            .map(|r| r.stats())
            .unwrap_or_default();
        RecordStats {
            written: a.written + b.written,
            dropped: a.dropped + b.dropped,
            errors: a.errors + b.errors,
            segments: a.segments + b.segments,
            deleted: a.deleted + b.deleted,
            disk_bytes: a.disk_bytes + b.disk_bytes,
        }
    }

    /// Records the pending decision and closes both recordings.
    fn finish_recording(&mut self) -> RecordStats {
        if let (Some(p), Some(r)) = (self.pending.take(), &self.decisions) {
            r.record(p);
        }
        let a = self.inputs.take().map(|r| r.finish()).unwrap_or_default();
        let b = self
            .decisions
            .take()
            .map(|r| r.finish())
            .unwrap_or_default();
        RecordStats {
            written: a.written + b.written,
            dropped: a.dropped + b.dropped,
            errors: a.errors + b.errors,
            segments: a.segments + b.segments,
            deleted: a.deleted + b.deleted,
            disk_bytes: a.disk_bytes + b.disk_bytes,
        }
    }
}

/// Beliefs are sent every this many ticks (10 a second), and whenever the
/// verdict changes: an observer's plot, not a control loop.
const BELIEF_EVERY_TICKS: i64 = 10;

impl Outputs for Live {
    fn decision(&mut self, d: &Decision) {
        self.belief_due |= (d.revision == 0 && d.tick.0 % BELIEF_EVERY_TICKS == 0)
            || self.belief_verdict != Some(d.verdict);
        let msg = DecisionMsg::new(d, wall_now().0);
        self.senders
            .outbox
            .push(Outgoing::Decision(wire::encode(&msg)));
        if let Some(p) = self.pending.filter(|p| p.tick != d.tick) {
            if let Some(r) = &self.decisions {
                r.record(p);
            }
        }
        self.pending = Some(*d);
    }
    fn input(&mut self, e: &InputEvent) {
        if let Some(r) = &self.inputs {
            r.record(e.clone());
        }
    }
    fn wants_belief(&self) -> bool {
        self.belief_due && self.belief_watched.load(Ordering::Relaxed)
    }
    fn belief(&mut self, b: &Belief) {
        self.belief_due = false;
        // `pending` is the newest decision, the one the belief stands behind.
        self.belief_verdict = self.pending.map(|p| p.verdict);
        let msg = BeliefMsg::new(b, wall_now().0);
        self.senders
            .outbox
            .push(Outgoing::Belief(wire::encode(&msg)));
    }
}

struct Agent {
    core: AgentCore,
    live: Live,
}

impl Agent {
    fn status(&self, id: &str) -> Status {
        let rec = self.live.record_stats();
        Status {
            id: id.to_owned(),
            core: self.core.status(),
            published: self.live.senders.published.load(Ordering::Relaxed),
            publish_errors: self.live.senders.publish_errors.load(Ordering::Relaxed),
            record_dropped: rec.dropped,
            record_errors: rec.errors,
            record_bytes: rec.disk_bytes,
            record_deleted: rec.deleted,
        }
    }
}

/// The agent behind its lock, and its publishers beside it.
struct Shared {
    agent: Mutex<Agent>,
    senders: Arc<Senders>,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, Agent> {
        self.agent.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Runs `f` on the agent under its lock, then publishes what it queued.
    fn run<R>(&self, f: impl FnOnce(&mut AgentCore, &mut Live) -> R) -> R {
        let r = {
            let a = &mut *self.lock();
            f(&mut a.core, &mut a.live)
        };
        self.senders.send_queued();
        r
    }
}

/// Starts the bounded recording `dir/name/`.
fn open_stream<T: Serialize + Send + 'static>(
    dir: &std::path::Path,
    name: &str,
    cfg: &AgentConfig,
) -> Result<StreamRecorder<T>> {
    let d = dir.join(name);
    StreamRecorder::start(&d, cfg.record, RECORD_QUEUE)
        .with_context(|| format!("starting the recording in {}", d.display()))
}

/// Runs the agent until a signal or `--duration`.
pub fn run(args: RunArgs) -> Result<()> {
    let cfg = AgentConfig::load(args.config.as_deref())?;
    cfg.check_live()?;
    // On a worker, not the main thread: the worker that a tick's timer
    // wakes runs the tick itself, with no hand-off to a blocked thread.
    // A panic in it is the process's, as if it had run on the main thread.
    crossing_net::process::runtime()?.block_on(async {
        match tokio::spawn(run_async(args, cfg)).await {
            Ok(result) => result,
            Err(e) if e.is_panic() => std::panic::resume_unwind(e.into_panic()),
            Err(e) => Err(anyhow!("the agent's task was cancelled: {e}")),
        }
    })
}

async fn run_async(args: RunArgs, cfg: AgentConfig) -> Result<()> {
    let keys = args.net.keys();
    let session = args.net.open().await?;
    let agent = start_agent(&session, &keys, &args, &cfg).await?;
    let subscribers = subscribe_inputs(&session, &keys, &agent).await?;
    let _drone_liveliness = subscribe_drone_liveliness(&session, &keys, &agent).await?;
    let _token =
        declare_token(&session, format!("{}/{}", keys.wheelchair_alive(), args.id)).await?;
    let status_agent = agent.clone();
    let id = args.id.clone();
    let _status = declare_status(&session, keys.status(&args.id), move || {
        status_agent.lock().status(&id).public()
    })
    .await?;

    let clock_task = tokio::spawn(clock_exchange(
        session.clone(),
        keys.drone_clock(),
        agent.clone(),
    ));

    let status_path = args.record.join("status.json");
    let mut notifier = tick_until_stopped(&agent, &args, &cfg, &status_path).await?;
    notifier.stopping();
    shut_down(&agent, &args.id, &status_path);
    clock_task.abort();
    drop(subscribers);
    let _ = session.close().await;
    Ok(())
}

/// The agent with its decision publisher and its two recordings open.
async fn start_agent(
    session: &zenoh::Session,
    keys: &Keys,
    args: &RunArgs,
    cfg: &AgentConfig,
) -> Result<Arc<Shared>> {
    let (inputs_rec, decisions_rec) = (
        open_stream::<InputEvent>(&args.record, "inputs", cfg)?,
        open_stream::<Decision>(&args.record, "decisions", cfg)?,
    );
    let decision = session
        .declare_publisher(keys.decision())
        .congestion_control(CongestionControl::Drop)
        .priority(Priority::RealTime)
        .express(true)
        .await
        .map_err(|e| anyhow!("declaring the decision publisher: {e}"))?;
    let (belief, belief_watched) = declare_belief(session, keys).await?;
    let senders = Arc::new(Senders {
        outbox: Outbox::default(),
        decision,
        belief,
        published: AtomicU64::new(0),
        publish_errors: AtomicU64::new(0),
    });
    let agent = Arc::new(Shared {
        agent: Mutex::new(Agent {
            core: AgentCore::new(cfg.policy),
            live: Live {
                senders: senders.clone(),
                belief_watched,
                belief_due: false,
                belief_verdict: None,
                inputs: Some(inputs_rec),
                decisions: Some(decisions_rec),
                pending: None,
            },
        }),
        senders,
    });
    tracing::info!(
        prefix = %args.net.prefix,
        fusion = ?cfg.policy.fusion,
        degraded = ?cfg.policy.degraded,
        record = %args.record.display(),
        "wheelchair agent up"
    );
    Ok(agent)
}

/// The belief's publisher and a flag that follows whether any subscriber
/// matches it: the belief is computed and sent only while watched.
async fn declare_belief(
    session: &zenoh::Session,
    keys: &Keys,
) -> Result<(zenoh::pubsub::Publisher<'static>, Arc<AtomicBool>)> {
    let publisher = session
        .declare_publisher(keys.belief())
        .congestion_control(CongestionControl::Drop)
        .priority(Priority::DataLow)
        .await
        .map_err(|e| anyhow!("declaring the belief publisher: {e}"))?;
    let watched = Arc::new(AtomicBool::new(false));
    let flag = watched.clone();
    publisher
        .matching_listener()
        .callback(move |m| flag.store(m.matching(), Ordering::Relaxed))
        .background()
        .await
        .map_err(|e| anyhow!("watching the belief's subscribers: {e}"))?;
    Ok((publisher, watched))
}

/// One subscriber per input key, each handing its payloads to the core.
async fn subscribe_inputs(
    session: &zenoh::Session,
    keys: &Keys,
    agent: &Arc<Shared>,
) -> Result<Vec<Subscriber<()>>> {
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
                agent.run(|core, live| core.on_payload(input, &k, &bytes, now, live));
            })
            .await
            .map_err(|e| anyhow!("subscribing to {key}: {e}"))?;
        subscribers.push(sub);
    }
    Ok(subscribers)
}

/// The drone's liveliness tokens (with history) handed to the core.
async fn subscribe_drone_liveliness(
    session: &zenoh::Session,
    keys: &Keys,
    agent: &Arc<Shared>,
) -> Result<Subscriber<()>> {
    let live_agent = agent.clone();
    session
        .liveliness()
        .declare_subscriber(format!("{}/**", keys.drone_alive()))
        .history(true)
        .callback(move |sample| {
            let now = wall_now();
            let present = sample.kind() == SampleKind::Put;
            tracing::info!(token = %sample.key_expr(), present, "drone liveliness");
            live_agent.run(|core, live| core.on_liveliness(present, now, live));
        })
        .await
        .map_err(|e| anyhow!("subscribing to drone liveliness: {e}"))
}

/// The tick timer until a signal or `--duration`: wakes just after each
/// tick boundary plus the grace period, lets the core decide, writes
/// status.json every second. Returns the systemd notifier (Type=notify):
/// ready once every key is declared, its watchdog fed only by a timer pass
/// that made the core decide.
async fn tick_until_stopped(
    agent: &Arc<Shared>,
    args: &RunArgs,
    cfg: &AgentConfig,
    status_path: &Path,
) -> Result<Notifier> {
    let grace = i64::from(cfg.policy.tick_grace_ms) * 1_000_000;
    let mut lifetime = Lifetime::new(args.duration)?;
    let mut last_status = wall_now();
    let mut notifier = Notifier::from_env();
    notifier.ready();
    let mut decided = 0u64;
    loop {
        let now = wall_now();
        let next = (now.0 - grace).div_euclid(TICK_NS) * TICK_NS + TICK_NS + grace;
        let sleep = Duration::from_nanos(next.saturating_sub(now.0).max(0) as u64);
        if lifetime.wait(sleep).await == Wake::Stop {
            break;
        }
        let now = wall_now();
        let decisions = agent.run(|core, live| {
            core.on_timer(now, live);
            core.decider().counters().decisions
        });
        if decisions > decided {
            decided = decisions;
            notifier.loop_alive();
        }
        if now.0.saturating_sub(last_status.0) >= 1_000_000_000 {
            last_status = now;
            let status = agent.lock().status(&args.id);
            write_json_atomic(status_path, &status);
        }
    }
    Ok(notifier)
}

/// The core's last decision, the recordings closed, the final status.json.
fn shut_down(agent: &Arc<Shared>, id: &str, status_path: &Path) {
    agent.run(|core, live| core.on_shutdown(wall_now(), live));
    let a = &mut *agent.lock();
    let rec = a.live.finish_recording();
    let mut status = a.status(id);
    (status.record_dropped, status.record_errors) = (rec.dropped, rec.errors);
    (status.record_bytes, status.record_deleted) = (rec.disk_bytes, rec.deleted);
    write_json_atomic(status_path, &status);
    tracing::info!(status = %serde_json::to_string(&status).unwrap_or_default(), "wheelchair agent stopping");
}

/// Clock queries while the estimate converges (and after a step).
const CLOCK_FAST_PERIOD: Duration = Duration::from_millis(100);
/// Clock queries once converged.
const CLOCK_PERIOD: Duration = Duration::from_secs(1);
/// A clock reply later than this is not waited for (counted unanswered).
const CLOCK_TIMEOUT: Duration = Duration::from_millis(500);

/// Counts a query unanswered when Zenoh drops its reply callback (all
/// replies in, or the timeout) without a usable reply.
struct Pending {
    answered: AtomicBool,
    agent: Arc<Shared>,
}

impl Drop for Pending {
    fn drop(&mut self) {
        if !self.answered.load(Ordering::SeqCst) {
            self.agent
                .lock()
                .core
                .on_clock_unanswered(Source::DroneCamera);
        }
    }
}

/// The clock exchange with the drone: a Zenoh get on `<p>/drone/clock`
/// carrying `t1` (our clock), answered with the drone's `t2`/`t3`; `t4` is
/// read the moment the reply arrives. About once a second, ten times as
/// often until the estimator's window is half full.
async fn clock_exchange(session: zenoh::Session, key: String, agent: Arc<Shared>) {
    loop {
        let pending = Arc::new(Pending {
            answered: AtomicBool::new(false),
            agent: agent.clone(),
        });
        let t1 = wall_now();
        let payload = wire::encode(&ClockQuery { t1_ns: t1.0 });
        let p = pending.clone();
        let r = session
            .get(key.as_str())
            .payload(payload)
            .timeout(CLOCK_TIMEOUT)
            .callback(move |reply| {
                let t4 = wall_now();
                let Ok(sample) = reply.result() else { return };
                let Ok(r) = wire::decode::<ClockReply>(&sample.payload().to_bytes()) else {
                    return;
                };
                // Only the first reply to this very query (a stale or a
                // second drone's reply is not ours).
                if r.t1_ns != t1.0 || p.answered.swap(true, Ordering::SeqCst) {
                    return;
                }
                let x = Exchange {
                    t1,
                    t2: crossing_core::TimeNs(r.t2_ns),
                    t3: crossing_core::TimeNs(r.t3_ns),
                    t4,
                };
                p.agent
                    .run(|core, live| core.on_clock_exchange(Source::DroneCamera, &x, t4, live));
            })
            .await;
        if let Err(e) = r {
            tracing::debug!("clock query on {key} failed: {e}");
        }
        drop(pending);
        // Whether to slow down is read after this query's reply had the
        // fast period to arrive: the reply that reveals a step of the
        // drone's clock restarts the window, and the re-estimate then needs
        // two more exchanges at the fast period, not a whole slow one first
        // (the drone is veto-only until then).
        tokio::time::sleep(CLOCK_FAST_PERIOD).await;
        if agent.lock().core.clock_samples(Source::DroneCamera) >= WINDOW / 2 {
            tokio::time::sleep(CLOCK_PERIOD.saturating_sub(CLOCK_FAST_PERIOD)).await;
        }
    }
}
