//! `sim-bridge record` and `sim-bridge score`: the wheelchair's decisions,
//! stored and scored against the truth with the core's metrics.
//!
//! The wheelchair publishes one decision per 10 ms tick with congestion
//! control `Drop` (the decider never waits for the network), so a lost
//! decision is visible only to the consumer: `record` counts the ticks
//! missing between the first and the last tick it received (`--follow`
//! prints each gap as it appears) and the decisions that arrived after their
//! own `valid_until` (already to be treated as WAIT), and prints both at the
//! end, in text and as one JSON line (`record_end`).

use std::io::BufWriter;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{anyhow, Context, Result};
use crossing_core::policy::Decision;
use crossing_core::{DangerParams, Kinematics, TimeNs};
use crossing_data::record::{last_per_tick, write_line, InputEvent};
use crossing_data::score::score;
use crossing_data::segments::read_recording;
use crossing_net::session::{wall_now, NetArgs};
use crossing_wire::wire::{self, DecisionMsg, DecodeCounters, TruthSample};

/// `sim-bridge record` options.
#[derive(Debug, clap::Args)]
pub struct RecordArgs {
    #[command(flatten)]
    net: NetArgs,
    /// Directory for decisions.jsonl and truth.jsonl.
    #[arg(long, default_value = "sim-bridge-record")]
    out: PathBuf,
    /// Stop after this many seconds (default: until SIGINT/SIGTERM).
    #[arg(long)]
    duration: Option<f64>,
    /// Print a line whenever the verdict or the mode changes.
    #[arg(long)]
    follow: bool,
    /// Print a `record_stats` JSON line this often (s): decisions heard,
    /// ticks missing between them, worst lateness (published_ns - tick time).
    #[arg(long, value_name = "SECONDS")]
    stats_every: Option<f64>,
}

/// `sim-bridge score` options.
#[derive(Debug, clap::Args)]
pub struct ScoreArgs {
    /// decisions.jsonl (from `sim-bridge record`) or the wheelchair's `decisions/` recording.
    decisions: PathBuf,
    /// Truth: truth.jsonl from `sim-bridge record`, or a wheelchair's `inputs/` recording.
    #[arg(long)]
    truth: PathBuf,
}

#[derive(Default)]
struct Store {
    decisions: Vec<Decision>,
    shown: Option<(crossing_core::Verdict, crossing_core::policy::Mode)>,
    truth: Vec<(TimeNs, Kinematics)>,
    refused: DecodeCounters,
    gaps: GapCount,
    /// Largest published_ns - tick time of a first revision (ns).
    worst_late_ns: i64,
}

/// The consumer's view of decision losses.
#[derive(Debug, Default, Clone, Copy, serde::Serialize)]
pub struct GapCount {
    /// Newest tick received.
    pub newest: Option<i64>,
    /// First tick received.
    pub first: Option<i64>,
    /// Ticks skipped between consecutive newest ticks (lost or not yet arrived).
    pub missing_ticks: u64,
    /// Separate gaps.
    pub gaps: u64,
    /// Decisions received after their `valid_until` (ns, receiver's clock).
    pub expired_on_arrival: u64,
    /// Decisions received for a tick older than the newest (late arrivals, revisions).
    pub late_or_revised: u64,
}

impl GapCount {
    /// Accounts one decision of `tick` arriving at `now_ns`; returns the
    /// gap it reveals (first missing tick, count), if any.
    pub fn on_decision(
        &mut self,
        tick: i64,
        valid_until_ns: i64,
        now_ns: i64,
    ) -> Option<(i64, u64)> {
        if now_ns > valid_until_ns {
            self.expired_on_arrival += 1;
        }
        self.first.get_or_insert(tick);
        match self.newest {
            None => {
                self.newest = Some(tick);
                None
            }
            Some(n) if tick > n => {
                self.newest = Some(tick);
                let skipped = (tick - n - 1) as u64;
                if skipped > 0 {
                    self.missing_ticks += skipped;
                    self.gaps += 1;
                    return Some((n + 1, skipped));
                }
                None
            }
            Some(_) => {
                self.late_or_revised += 1;
                None
            }
        }
    }
}

impl Store {
    /// Stores one decision payload (refusals counted); with `follow`,
    /// prints each gap and each change of verdict or mode.
    fn on_decision(&mut self, payload: &[u8], follow: bool) {
        let m = match wire::decode::<DecisionMsg>(payload) {
            Ok(m) => m,
            Err(e) => {
                self.refused.count(e);
                return;
            }
        };
        if m.revision == 0 {
            self.worst_late_ns = self.worst_late_ns.max(m.published_ns - m.time_ns);
        }
        let d = m.decision();
        let gap = self
            .gaps
            .on_decision(m.tick, m.valid_until_ns, wall_now().0);
        if let (true, Some((from, n))) = (follow, gap) {
            println!("gap: {n} tick(s) missing from tick {from}");
        }
        if follow && self.shown != Some((d.verdict, d.mode)) {
            self.shown = Some((d.verdict, d.mode));
            let g = d
                .danger
                .level()
                .map_or("unknown".into(), |g| format!("{g:.2}"));
            println!(
                "tick {}  {:<5}  mode {:<16}  danger {g:<8}  sources {}",
                d.tick.0,
                d.verdict.to_string(),
                format!("{:?}", d.mode),
                d.sources()
            );
        }
        self.decisions.push(d);
    }

    fn stats_line(&self) -> serde_json::Value {
        serde_json::json!({
            "event": "record_stats",
            "decisions": self.decisions.len(),
            "gaps": self.gaps.missing_ticks,
            "worst_late_ms": self.worst_late_ns as f64 / 1e6,
        })
    }
}

/// Writes `decisions.jsonl` and `truth.jsonl` into `out`.
fn write_recording(
    out: &std::path::Path,
    decisions: &[Decision],
    truth: &[(TimeNs, Kinematics)],
) -> Result<()> {
    let mut w = BufWriter::new(std::fs::File::create(out.join("decisions.jsonl"))?);
    for d in decisions {
        write_line(&mut w, d)?;
    }
    let mut w = BufWriter::new(std::fs::File::create(out.join("truth.jsonl"))?);
    for (i, (t, k)) in truth.iter().enumerate() {
        let truth = TruthSample {
            seq: i as u64,
            time_ns: t.0,
            distance: k.distance.0,
            speed: k.speed.0,
            acceleration: k.acceleration.0,
        };
        write_line(
            &mut w,
            &InputEvent::Truth {
                now_ns: wall_now().0,
                truth,
            },
        )?;
    }
    Ok(())
}

/// Runs `record`.
pub async fn run(a: RecordArgs) -> Result<()> {
    let keys = a.net.keys();
    let session = a.net.open().await?;
    let store = Arc::new(Mutex::new(Store::default()));
    let s = store.clone();
    let follow = a.follow;
    let _d = session
        .declare_subscriber(keys.decision())
        .callback(move |sample| {
            let payload = sample.payload().to_bytes();
            s.lock()
                .unwrap_or_else(|p| p.into_inner())
                .on_decision(&payload, follow);
        })
        .await
        .map_err(|e| anyhow!("subscribing to decisions: {e}"))?;
    let s = store.clone();
    let _t = session
        .declare_subscriber(keys.truth())
        .callback(move |sample| {
            let mut st = s.lock().unwrap_or_else(|p| p.into_inner());
            match wire::decode::<TruthSample>(&sample.payload().to_bytes()) {
                Ok(t) => st.truth.push((TimeNs(t.time_ns), t.kinematics())),
                Err(e) => st.refused.count(e),
            }
        })
        .await
        .map_err(|e| anyhow!("subscribing to truth: {e}"))?;
    tracing::info!(out = %a.out.display(), "recording decisions");
    let stop = async {
        match a.duration {
            Some(d) => tokio::time::sleep(Duration::from_secs_f64(d)).await,
            None => std::future::pending().await,
        }
    };
    let mut sigterm = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())?;
    let stats_store = store.clone();
    let stats_every = a.stats_every;
    let stats = async move {
        let Some(every) = stats_every.filter(|s| s.is_finite() && *s > 0.0) else {
            return std::future::pending().await;
        };
        let mut t = tokio::time::interval(Duration::from_secs_f64(every));
        t.tick().await;
        loop {
            t.tick().await;
            let line = stats_store
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .stats_line();
            println!("{line}");
        }
    };
    tokio::select! {
        _ = stop => {}
        _ = tokio::signal::ctrl_c() => {}
        _ = sigterm.recv() => {}
        _ = stats => {}
    }
    let st = std::mem::take(&mut *store.lock().unwrap_or_else(|p| p.into_inner()));
    println!("{}", st.stats_line());
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut decisions = st.decisions;
    // A tick counts as lost only if no decision of it ever arrived.
    let mut ticks: Vec<i64> = decisions.iter().map(|d| d.tick.0).collect();
    ticks.sort_unstable();
    ticks.dedup();
    let lost = match (ticks.first(), ticks.last()) {
        (Some(a), Some(b)) => (b - a + 1) as u64 - ticks.len() as u64,
        _ => 0,
    };
    println!(
        "decisions: {} ticks received, {lost} missing, {} expired on arrival, {} gaps seen live",
        ticks.len(),
        st.gaps.expired_on_arrival,
        st.gaps.gaps
    );
    crate::event(serde_json::json!({
        "event": "record_end",
        "ticks": ticks.len(),
        "first_tick": ticks.first(),
        "last_tick": ticks.last(),
        "missing_ticks": lost,
        "live": st.gaps,
        "refused": st.refused.total(),
    }));
    // Decisions of one tick can arrive in any order across revisions.
    decisions.sort_by_key(|d| (d.tick, d.revision));
    let decisions = last_per_tick(decisions);
    write_recording(&a.out, &decisions, &st.truth)?;
    let s = score(&decisions, &st.truth, &DangerParams::default());
    println!("{}", s.to_text());
    if st.refused.total() > 0 {
        println!("refused payloads: {}", st.refused.total());
    }
    let _ = session.close().await;
    Ok(())
}

/// Runs `score`.
pub fn score_cmd(a: ScoreArgs) -> Result<()> {
    let decisions: Vec<Decision> = read_recording(&a.decisions)?.events;
    let events: Vec<InputEvent> = read_recording(&a.truth)?.events;
    let truth: Vec<(TimeNs, Kinematics)> = events
        .iter()
        .filter_map(|e| match e {
            InputEvent::Truth { truth, .. } => Some((TimeNs(truth.time_ns), truth.kinematics())),
            _ => None,
        })
        .collect();
    let decisions = last_per_tick(decisions);
    let s = score(&decisions, &truth, &DangerParams::default());
    println!("{}", s.to_text());
    println!("{}", serde_json::to_string(&s)?);
    // The truth-based safety metric (unsafe CROSS), as the safety cases judge.
    let safety = crossing_core::safety::assess(
        "recording",
        &decisions,
        &truth,
        &DangerParams::default(),
        &crossing_core::safety::SafetyConfig::default(),
    );
    println!("{}", safety.to_text());
    println!("{}", serde_json::to_string(&safety)?);
    Ok(())
}
