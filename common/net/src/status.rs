//! Asking the agents of a deployment for their status: a bounded Zenoh get
//! on `<prefix>/*/status`, and the human-readable report of `wheelchair
//! status` / `drone status` (`sim-bridge status` prints the raw JSON).
//!
//! Not here: what an agent puts in its status (each agent's own public
//! status struct); unknown fields are printed generically, so a field added
//! later (a clock offset, say) shows up without a change here.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Result};
use serde_json::Value;

use crate::session::NetArgs;

/// Replies by status key (`<prefix>/<id>/status`), each the agent's JSON.
pub type Replies = BTreeMap<String, Value>;

/// Queries `key_expr` repeatedly until `wanted` has answered or `budget`
/// is spent, collecting every reply by key (a later reply replaces an
/// earlier one of the same key). Repeated because a session that has just
/// opened may not yet see every queryable. A reply that is not JSON is kept
/// as a string, so it is shown rather than hidden.
pub async fn query(
    session: &zenoh::Session,
    key_expr: &str,
    wanted: &str,
    budget: Duration,
) -> Result<Replies> {
    let t0 = Instant::now();
    let mut got = Replies::new();
    loop {
        let left = budget.saturating_sub(t0.elapsed());
        let replies = session
            .get(key_expr)
            .timeout(left.clamp(Duration::from_millis(50), Duration::from_millis(500)))
            .await
            .map_err(|e| anyhow!("querying {key_expr}: {e}"))?;
        while let Ok(reply) = replies.recv_async().await {
            let Ok(sample) = reply.result() else { continue };
            let bytes = sample.payload().to_bytes();
            let v = serde_json::from_slice(&bytes)
                .unwrap_or_else(|_| Value::String(String::from_utf8_lossy(&bytes).into_owned()));
            got.insert(sample.key_expr().to_string(), v);
        }
        if got.contains_key(wanted) || t0.elapsed() >= budget {
            return Ok(got);
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// `wheelchair status` / `drone status` options.
#[derive(Debug, Clone, clap::Args)]
pub struct StatusArgs {
    /// The network options of `run` (`--connect` to an agent or a router,
    /// `--zenoh-config` with this host's certificate, `--prefix`).
    #[command(flatten)]
    pub net: NetArgs,
    /// The wheelchair's id (its status key is `<prefix>/<id>/status`).
    #[arg(long, default_value = "wheelchair")]
    pub wheelchair_id: String,
    /// The drone's id.
    #[arg(long, default_value = "drone")]
    pub drone_id: String,
    /// Give up waiting for the agent asked about after this long (ms).
    #[arg(long, default_value_t = 3000)]
    pub timeout_ms: u64,
    /// Print the raw answers (one JSON object keyed by status key) instead.
    #[arg(long)]
    pub json: bool,
}

/// Which agent a status command is about: its exit code says whether that
/// one answered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Subject {
    /// `wheelchair status`.
    Wheelchair,
    /// `drone status`.
    Drone,
}

/// Runs `wheelchair status` / `drone status`: prints every answer and
/// fails when `subject` did not answer within the timeout.
pub async fn run(a: StatusArgs, subject: Subject) -> Result<()> {
    let keys = a.net.keys();
    let (w_key, d_key) = (keys.status(&a.wheelchair_id), keys.status(&a.drone_id));
    let (wanted, name) = match subject {
        Subject::Wheelchair => (&w_key, "wheelchair"),
        Subject::Drone => (&d_key, "drone"),
    };
    let session = a.net.open().await?;
    let all = format!("{}/*/status", a.net.prefix.trim_end_matches('/'));
    let got = query(&session, &all, wanted, Duration::from_millis(a.timeout_ms)).await;
    let _ = session.close().await;
    let got = got?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&got)?);
    } else {
        print!("{}", render(&got, &w_key, &d_key));
    }
    if !got.contains_key(wanted) {
        bail!(
            "no answer on {wanted} within {} ms. Check: is `{name} run` up on its host \
             (`systemctl status crossing-{name}`)? Does --connect name its listen endpoint \
             (or a router connected to it)? Is --prefix `{}` the one it runs with? With TLS, \
             does --zenoh-config hold this host's certificate from the same CA?",
            a.timeout_ms,
            a.net.prefix
        );
    }
    Ok(())
}

/// The human-readable report: the wheelchair and the drone (present or
/// not), then any other agent that answered (camera nodes).
pub fn render(got: &Replies, wheelchair_key: &str, drone_key: &str) -> String {
    let mut out = String::new();
    let mut section = |title: &str, key: &str, v: Option<&Value>| match v {
        None => out.push_str(&format!("{title}: NOT ANSWERING ({key})\n")),
        Some(v) => {
            out.push_str(&format!("{title}: present ({key})\n"));
            if key == wheelchair_key {
                out.push_str(&wheelchair_lines(v));
            }
            let mut fields = Vec::new();
            flatten("", v, &mut fields);
            for (k, val) in fields {
                out.push_str(&format!("  {k}: {val}\n"));
            }
        }
    };
    section("wheelchair", wheelchair_key, got.get(wheelchair_key));
    section("drone", drone_key, got.get(drone_key));
    for (k, v) in got {
        if k != wheelchair_key && k != drone_key {
            let id = v.get("id").and_then(Value::as_str).unwrap_or(k);
            section(id, k, Some(v));
        }
    }
    out
}

/// The wheelchair's two headline lines: the drone link as the wheelchair
/// sees it (its count of the drone's liveliness tokens) and the mode of
/// its last decision.
fn wheelchair_lines(v: &Value) -> String {
    let link = match v.get("drone_tokens").and_then(Value::as_i64) {
        Some(n) if n > 0 => format!("up (the wheelchair sees {n} drone liveliness token(s))"),
        Some(_) => "DOWN (the wheelchair sees no drone liveliness token)".to_string(),
        None => "unknown (no drone_tokens in the answer)".to_string(),
    };
    let mode = match v.get("last_mode") {
        Some(Value::String(m)) => m.clone(),
        Some(Value::Null) | None => "none yet".to_string(),
        Some(other) => other.to_string(),
    };
    format!("  link to the drone: {link}\n  mode of the last decision: {mode}\n")
}

/// Every leaf of `v` as `a.b.c: value`, in key order; `id` and the fields
/// of the headline lines are left out at the top level.
fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, String)>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                if prefix.is_empty() && matches!(k.as_str(), "id" | "last_mode" | "drone_tokens") {
                    continue;
                }
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&p, x, out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                flatten(&format!("{prefix}[{i}]"), x, out);
            }
        }
        Value::String(s) => out.push((prefix.to_owned(), s.clone())),
        other => out.push((prefix.to_owned(), other.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_report_names_the_link_the_mode_and_unknown_fields_and_who_is_missing() {
        let mut got = Replies::new();
        got.insert(
            "p/wheelchair/status".into(),
            json!({"id": "wheelchair", "last_mode": "full", "drone_tokens": 1,
                   "decisions": 12, "clock": {"offset_ns": -250, "rtt_ns": 900}}),
        );
        let r = render(&got, "p/wheelchair/status", "p/drone/status");
        assert!(r.contains("wheelchair: present"), "{r}");
        assert!(r.contains("link to the drone: up"), "{r}");
        assert!(r.contains("mode of the last decision: full"), "{r}");
        assert!(r.contains("decisions: 12"), "{r}");
        assert!(r.contains("clock.offset_ns: -250"), "{r}");
        assert!(r.contains("drone: NOT ANSWERING"), "{r}");
        got.insert(
            "p/wheelchair/status".into(),
            json!({"last_mode": null, "drone_tokens": 0}),
        );
        let r = render(&got, "p/wheelchair/status", "p/drone/status");
        assert!(r.contains("link to the drone: DOWN"), "{r}");
        assert!(r.contains("none yet"), "{r}");
    }
}
