//! `sim-bridge status --id ID`: what an agent is doing, for a person (a
//! short summary) or a script (`--json`, the agent's JSON counters), once
//! or refreshed in the terminal (`--watch`).
//!
//! The counters come from a Zenoh get on `<prefix>/<id>/status`, retried
//! until `--timeout-ms` because a session that has just opened may not yet
//! see the agent's queryable. The last verdict and each source's age come
//! from the newest decision heard on `<prefix>/wheelchair/decision` (the
//! status answer carries counters and modes only).

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{anyhow, bail, Result};
use crossing_core::Source;
use crossing_net::session::{wall_now, NetArgs};
use crossing_net::status::query;
use crossing_wire::wire::{self, DecisionMsg};
use serde_json::Value;

/// `sim-bridge status` options.
#[derive(Debug, clap::Args)]
pub struct StatusArgs {
    #[command(flatten)]
    net: NetArgs,
    /// Whose status: the agent's id (`wheelchair`, `drone`, or the `--id` it was started with).
    #[arg(long, default_value = "wheelchair")]
    id: String,
    /// Give up (exit non-zero) when no reply came within this long (ms).
    #[arg(long, default_value_t = 5000)]
    timeout_ms: u64,
    /// Print the agent's answer as one line of JSON (for scripts) instead of the summary.
    #[arg(long)]
    json: bool,
    /// Refresh the report every `--interval-ms` until Ctrl-C (or `--count` reports).
    #[arg(long)]
    watch: bool,
    /// With `--watch`: time between two reports (ms).
    #[arg(long, default_value_t = 1000)]
    interval_ms: u64,
    /// With `--watch`: stop after this many reports.
    #[arg(long)]
    count: Option<u64>,
}

/// The newest decision heard and the local time it arrived (ns).
type Heard = Arc<Mutex<Option<(DecisionMsg, i64)>>>;

/// Runs the command: one report, or reports until Ctrl-C / `--count`.
pub async fn run(a: StatusArgs) -> Result<()> {
    let keys = a.net.keys();
    let key = keys.status(&a.id);
    let session = a.net.open().await?;
    let heard: Heard = Arc::default();
    let h = heard.clone();
    let _sub = session
        .declare_subscriber(keys.decision())
        .callback(move |s| {
            if let Ok(m) = wire::decode::<DecisionMsg>(&s.payload().to_bytes()) {
                let mut slot = h.lock().unwrap_or_else(|p| p.into_inner());
                if slot.is_none_or(|(old, _)| (m.tick, m.revision) >= (old.tick, old.revision)) {
                    *slot = Some((m, wall_now().0));
                }
            }
        })
        .await
        .map_err(|e| anyhow!("subscribing to decisions: {e}"))?;
    let result = if a.watch {
        watch(&a, &session, &key, &heard).await
    } else {
        report(&a, &session, &key, &heard).await
    };
    let _ = session.close().await;
    result
}

/// Prints one report; fails when the agent did not answer.
async fn report(a: &StatusArgs, session: &zenoh::Session, key: &str, heard: &Heard) -> Result<()> {
    let timeout = Duration::from_millis(a.timeout_ms);
    let Some(v) = query(session, key, key, timeout).await?.remove(key) else {
        bail!("no reply on {key} within {} ms", a.timeout_ms);
    };
    if a.json {
        println!("{v}");
        return Ok(());
    }
    // Decisions come every 10 ms: a short wait is enough to hear one.
    for _ in 0..20 {
        if last(heard).is_some() {
            break;
        }
        tokio::time::sleep(Duration::from_millis(25)).await;
    }
    print!("{}", summary(&a.id, &v, last(heard), wall_now().0));
    Ok(())
}

/// Reports every `--interval-ms` until Ctrl-C or `--count`; a missing
/// answer is shown and the watch goes on.
async fn watch(a: &StatusArgs, session: &zenoh::Session, key: &str, heard: &Heard) -> Result<()> {
    let clear = std::io::stdout().is_terminal() && !a.json;
    let interval = Duration::from_millis(a.interval_ms.max(50));
    let mut shown = 0u64;
    loop {
        let got = query(session, key, key, interval).await?.remove(key);
        let text = match (&got, a.json) {
            (Some(v), true) => format!("{v}\n"),
            (Some(v), false) => summary(&a.id, v, last(heard), wall_now().0),
            (None, _) => format!("{}: NOT ANSWERING ({key})\n", a.id),
        };
        if clear {
            print!("\x1b[2J\x1b[H");
        }
        print!("{text}");
        shown += 1;
        if a.count.is_some_and(|n| shown >= n) {
            return Ok(());
        }
        tokio::select! {
            _ = tokio::time::sleep(interval) => {}
            _ = tokio::signal::ctrl_c() => return Ok(()),
        }
    }
}

/// The mode's name as the wire and the status JSON spell it (`full`, ...).
fn mode_name(m: crossing_core::policy::Mode) -> String {
    serde_json::to_value(m)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_else(|| format!("{m:?}"))
}

fn last(heard: &Heard) -> Option<(DecisionMsg, i64)> {
    *heard.lock().unwrap_or_else(|p| p.into_inner())
}

/// Milliseconds of a nanosecond count, for a person.
fn ms(ns: i64) -> String {
    format!("{:.1} ms", ns as f64 / 1e6)
}

/// The short report: the last decision (verdict, mode, danger, how old),
/// each source's freshness and age in it, the drone link, the clock
/// offsets, refusals and drops since start.
pub fn summary(id: &str, v: &Value, decision: Option<(DecisionMsg, i64)>, now_ns: i64) -> String {
    let mut out = format!("{id}: answering\n");
    let mode = v
        .get("last_mode")
        .and_then(Value::as_str)
        .unwrap_or("none yet");
    match decision {
        Some((d, at)) => {
            let danger = d.danger.map_or("unknown".into(), |g| format!("{g:.2}"));
            let left = d.valid_until_ns - now_ns;
            let validity = if left >= 0 {
                format!("valid {} more", ms(left))
            } else {
                format!("EXPIRED {} ago (treat as WAIT)", ms(-left))
            };
            let _ = writeln!(
                out,
                "  last decision: {} (mode {}, danger {danger}, tick {}, heard {} ago, {validity})",
                d.verdict,
                mode_name(d.mode),
                d.tick,
                ms(now_ns - at),
            );
            for s in Source::ALL {
                let line = match d.used[s.index()] {
                    Some(u) => format!("fresh, seq {}, age {}", u.seq, ms(u.age_ns)),
                    None => "not used (stale or absent)".to_string(),
                };
                let _ = writeln!(out, "  {:<18} {line}", s.name());
            }
        }
        None => {
            let _ = writeln!(out, "  last decision: none heard (mode {mode})");
        }
    }
    if let Some(n) = v.get("drone_tokens").and_then(Value::as_i64) {
        let link = if n > 0 { "up" } else { "DOWN" };
        let _ = writeln!(out, "  drone link: {link} ({n} liveliness token(s))");
    }
    if let Some(Value::Object(clocks)) = v.get("clock") {
        for (src, c) in clocks {
            let _ = writeln!(out, "  clock {src}: {}", clock_line(c));
        }
    }
    let n = |k: &str| v.get(k).and_then(Value::as_u64).unwrap_or(0);
    let _ = writeln!(
        out,
        "  since start: {} decisions, {} revisions, {} mode changes; refused {}, rate-limited {}, \
         record dropped {}, publish errors {}",
        n("decisions"),
        n("revisions"),
        n("mode_changes"),
        n("refused_total"),
        n("rate_limited_total"),
        n("record_dropped"),
        n("publish_errors"),
    );
    out
}

/// One remote clock: its sync state, offset ± uncertainty, round trip, steps.
fn clock_line(c: &Value) -> String {
    let state = c.get("state").and_then(Value::as_str).unwrap_or("unknown");
    let ns = |k: &str| c.get(k).and_then(Value::as_i64);
    let offset = match (ns("offset_ns"), ns("uncertainty_ns")) {
        (Some(o), Some(u)) => format!("offset {} ± {}", ms(o), ms(u)),
        (Some(o), None) => format!("offset {}", ms(o)),
        _ => "offset unknown".to_string(),
    };
    let rtt = ns("rtt_ns").map_or(String::new(), |r| format!(", rtt {}", ms(r)));
    let steps = c.get("steps").and_then(Value::as_u64).unwrap_or(0);
    format!("{state}, {offset}{rtt}, {steps} step(s)")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crossing_core::policy::{Mode, SourceUse};
    use crossing_core::Verdict;
    use serde_json::json;

    fn decision() -> DecisionMsg {
        DecisionMsg {
            tick: 7,
            time_ns: 1_000_000_000,
            danger: Some(0.25),
            verdict: Verdict::Cross,
            mode: Mode::Full,
            used: [
                Some(SourceUse {
                    seq: 3,
                    age_ns: 40_000_000,
                }),
                None,
                Some(SourceUse {
                    seq: 9,
                    age_ns: 12_000_000,
                }),
            ],
            revision: 0,
            valid_until_ns: 1_030_000_000,
            published_ns: 1_000_100_000,
        }
    }

    #[test]
    fn the_summary_names_verdict_sources_link_clock_and_drops() {
        let v = json!({"id": "wheelchair", "last_mode": "full", "drone_tokens": 1,
            "decisions": 12, "refused_total": 4, "rate_limited_total": 2, "record_dropped": 1,
            "clock": {"drone_camera": {"state": "synced", "offset_ns": -2_500_000,
                "uncertainty_ns": 300_000, "rtt_ns": 900_000, "steps": 1}}});
        let s = summary(
            "wheelchair",
            &v,
            Some((decision(), 1_001_000_000)),
            1_010_000_000,
        );
        assert!(
            s.contains("last decision: CROSS (mode full, danger 0.25, tick 7"),
            "{s}"
        );
        assert!(s.contains("heard 9.0 ms ago, valid 20.0 ms more"), "{s}");
        assert!(s.contains("range "), "{s}");
        assert!(s.contains("fresh, seq 3, age 40.0 ms"), "{s}");
        assert!(s.contains("not used"), "{s}");
        assert!(s.contains("drone link: up (1 liveliness token(s))"), "{s}");
        assert!(
            s.contains(
                "clock drone_camera: synced, offset -2.5 ms ± 0.3 ms, rtt 0.9 ms, 1 step(s)"
            ),
            "{s}"
        );
        assert!(s.contains("12 decisions"), "{s}");
        assert!(
            s.contains("refused 4, rate-limited 2, record dropped 1"),
            "{s}"
        );
    }

    #[test]
    fn an_expired_decision_and_a_down_link_are_said() {
        let v = json!({"last_mode": null, "drone_tokens": 0});
        let s = summary("wheelchair", &v, Some((decision(), 0)), 1_050_000_000);
        assert!(s.contains("EXPIRED 20.0 ms ago (treat as WAIT)"), "{s}");
        assert!(s.contains("drone link: DOWN"), "{s}");
        let s = summary("wheelchair", &v, None, 0);
        assert!(
            s.contains("last decision: none heard (mode none yet)"),
            "{s}"
        );
    }
}
