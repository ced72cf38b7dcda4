//! `sim-bridge record` and `sim-bridge score`: the wheelchair's decisions,
//! stored and scored against the truth with the core's metrics.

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
    /// Newest tick heard.
    last_tick: Option<i64>,
    /// Ticks skipped between consecutive new ticks heard.
    gaps: u64,
    /// Largest published_ns - tick time of a first revision (ns).
    worst_late_ns: i64,
}

impl Store {
    fn stats_line(&self) -> serde_json::Value {
        serde_json::json!({
            "event": "record_stats",
            "decisions": self.decisions.len(),
            "gaps": self.gaps,
            "worst_late_ms": self.worst_late_ns as f64 / 1e6,
        })
    }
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
            let mut st = s.lock().unwrap_or_else(|p| p.into_inner());
            match wire::decode::<DecisionMsg>(&sample.payload().to_bytes()) {
                Ok(m) => {
                    if m.revision == 0 {
                        st.worst_late_ns = st.worst_late_ns.max(m.published_ns - m.time_ns);
                    }
                    match st.last_tick {
                        Some(l) if m.tick > l + 1 => st.gaps += (m.tick - l - 1) as u64,
                        _ => {}
                    }
                    st.last_tick = Some(st.last_tick.map_or(m.tick, |l| l.max(m.tick)));
                    let d = m.decision();
                    if follow && st.shown != Some((d.verdict, d.mode)) {
                        st.shown = Some((d.verdict, d.mode));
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
                    st.decisions.push(d);
                }
                Err(e) => st.refused.count(e),
            }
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
    println!(
        "{}",
        store.lock().unwrap_or_else(|p| p.into_inner()).stats_line()
    );
    let st = std::mem::take(&mut *store.lock().unwrap_or_else(|p| p.into_inner()));
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut decisions = st.decisions;
    // Decisions of one tick can arrive in any order across revisions.
    decisions.sort_by_key(|d| (d.tick, d.revision));
    let decisions = last_per_tick(decisions);
    let mut w = BufWriter::new(std::fs::File::create(a.out.join("decisions.jsonl"))?);
    for d in &decisions {
        write_line(&mut w, d)?;
    }
    let mut w = BufWriter::new(std::fs::File::create(a.out.join("truth.jsonl"))?);
    for (i, (t, k)) in st.truth.iter().enumerate() {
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
