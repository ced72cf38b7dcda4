//! What every agent process does the same way around its Zenoh-free core:
//! a small runtime, a wait that ends on a timer, a signal or the run's
//! duration, a liveliness token, a status queryable.
//!
//! Not here: anything an agent decides, decodes or records.

use std::path::Path;

use serde::Serialize;
use std::time::Duration;

use anyhow::{anyhow, Result};
use zenoh::Wait;

/// The agents' runtime: two worker threads (the robots' computers are small;
/// the work is in Zenoh's callbacks, not in tasks).
pub fn runtime() -> Result<tokio::runtime::Runtime> {
    Ok(tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?)
}

/// Why [`Lifetime::wait`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wake {
    /// The requested sleep elapsed.
    Timer,
    /// SIGINT, SIGTERM or the end of `--duration`: shut down.
    Stop,
}

/// The end of an agent's run: a signal, or the optional duration.
pub struct Lifetime {
    sigterm: tokio::signal::unix::Signal,
    deadline: Option<tokio::time::Instant>,
}

impl Lifetime {
    /// Runs until SIGINT/SIGTERM or, with `duration_s`, that many seconds.
    pub fn new(duration_s: Option<f64>) -> Result<Self> {
        let deadline = match duration_s {
            Some(s) if !(s.is_finite() && s >= 0.0) => {
                return Err(anyhow!(
                    "--duration must be a non-negative number of seconds"
                ))
            }
            Some(s) => Some(tokio::time::Instant::now() + Duration::from_secs_f64(s)),
            None => None,
        };
        let sigterm = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())?;
        Ok(Lifetime { sigterm, deadline })
    }

    /// Sleeps for `d`, or less if the run ends first.
    pub async fn wait(&mut self, d: Duration) -> Wake {
        let deadline = self.deadline;
        tokio::select! {
            _ = tokio::time::sleep(d) => Wake::Timer,
            _ = tokio::signal::ctrl_c() => Wake::Stop,
            _ = self.sigterm.recv() => Wake::Stop,
            _ = async { match deadline { Some(d) => tokio::time::sleep_until(d).await, None => std::future::pending().await } } => Wake::Stop,
        }
    }
}

/// Declares the liveliness token `key` ("this agent is up").
pub async fn declare_token(
    session: &zenoh::Session,
    key: String,
) -> Result<zenoh::liveliness::LivelinessToken> {
    session
        .liveliness()
        .declare_token(key.clone())
        .await
        .map_err(|e| anyhow!("declaring the liveliness token {key}: {e}"))
}

/// Declares the status queryable on `key`: every query is answered with
/// `status()` as JSON.
pub async fn declare_status<S: serde::Serialize>(
    session: &zenoh::Session,
    key: String,
    status: impl Fn() -> S + Send + Sync + 'static,
) -> Result<zenoh::query::Queryable<()>> {
    session
        .declare_queryable(key.clone())
        .callback(move |q| {
            let body = serde_json::to_vec(&status()).unwrap_or_default();
            if let Err(e) = q.reply(q.key_expr().clone(), body).wait() {
                tracing::debug!("status reply failed: {e}");
            }
        })
        .await
        .map_err(|e| anyhow!("declaring the status queryable {key}: {e}"))
}

/// Replaces `path` with `v` as pretty JSON, atomically (write, then rename),
/// so a reader never sees half a file. Failures are logged, not fatal: a
/// status file must never stop an agent.
pub fn write_json_atomic<T: Serialize>(path: &Path, v: &T) {
    if let Some(dir) = path.parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    let tmp = path.with_extension("json.tmp");
    let ok = serde_json::to_vec_pretty(v)
        .ok()
        .and_then(|b| std::fs::write(&tmp, b).ok())
        .and_then(|_| std::fs::rename(&tmp, path).ok());
    if ok.is_none() {
        tracing::warn!("cannot write {}", path.display());
    }
}
