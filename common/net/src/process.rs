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

/// The end of an agent's run: a signal, or the optional duration. Its
/// signal streams live as long as it does, so a wait (100 a second in the
/// wheelchair's tick loop) arms one timer and registers nothing.
pub struct Lifetime {
    sigint: tokio::signal::unix::Signal,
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
        use tokio::signal::unix::{signal, SignalKind};
        Ok(Lifetime {
            sigint: signal(SignalKind::interrupt())?,
            sigterm: signal(SignalKind::terminate())?,
            deadline,
        })
    }

    /// Sleeps for `d`, or less if the run ends first.
    pub async fn wait(&mut self, d: Duration) -> Wake {
        let now = tokio::time::Instant::now();
        let nap = self
            .deadline
            .map_or(d, |end| d.min(end.saturating_duration_since(now)));
        tokio::select! {
            _ = tokio::time::sleep(nap) => self.after_sleep(),
            _ = self.sigint.recv() => Wake::Stop,
            _ = self.sigterm.recv() => Wake::Stop,
        }
    }

    /// [`Wake::Stop`] once the duration is over.
    fn after_sleep(&self) -> Wake {
        match self.deadline {
            Some(end) if tokio::time::Instant::now() >= end => Wake::Stop,
            _ => Wake::Timer,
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
/// `status()` as JSON, on `key` itself.
pub async fn declare_status<S: serde::Serialize>(
    session: &zenoh::Session,
    key: String,
    status: impl Fn() -> S + Send + Sync + 'static,
) -> Result<zenoh::query::Queryable<()>> {
    let own = key.clone();
    session
        .declare_queryable(key.clone())
        .callback(move |q| {
            let body = serde_json::to_vec(&status()).unwrap_or_default();
            // Replied on the agent's own key, not the query's: a query on
            // `<prefix>/*/status` must tell the answers apart.
            if let Err(e) = q.reply(own.clone(), body).wait() {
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

/// systemd's service notifications (`sd_notify(3)`), spoken directly over
/// the `NOTIFY_SOCKET` unix datagram socket: `READY=1` once the agent's
/// session is up, `WATCHDOG=1` from the decision loop only, `STOPPING=1` on
/// the way out. Without `NOTIFY_SOCKET` (not started by systemd, tests)
/// every call does nothing.
///
/// The watchdog ping is sent by the loop that does the agent's work, never
/// by a helper thread, so a wedged decision loop stops the pings and systemd
/// (`WatchdogSec=`) restarts the agent.
pub struct Notifier {
    socket: Option<(
        std::os::unix::net::UnixDatagram,
        std::os::unix::net::SocketAddr,
    )>,
    /// Time between watchdog pings: a third of `WATCHDOG_USEC`, or
    /// [`Notifier::DEFAULT_PING`] without it.
    ping_every: Duration,
    last_ping: Option<std::time::Instant>,
    /// Datagrams that could not be sent (counted, never fatal).
    pub errors: u64,
}

impl Notifier {
    /// Ping interval when systemd gave no `WATCHDOG_USEC`.
    pub const DEFAULT_PING: Duration = Duration::from_secs(1);

    /// From the environment systemd gives a `Type=notify` service:
    /// `NOTIFY_SOCKET` (a path, or `@name` for an abstract socket),
    /// `WATCHDOG_USEC` and `WATCHDOG_PID` (pings are for that pid only).
    /// A malformed value is logged and notifications are off.
    pub fn from_env() -> Notifier {
        let socket = std::env::var_os("NOTIFY_SOCKET").and_then(|p| match open_notify_socket(&p) {
            Ok(s) => Some(s),
            Err(e) => {
                tracing::warn!(
                    "NOTIFY_SOCKET {}: {e}; no systemd notifications",
                    p.to_string_lossy()
                );
                None
            }
        });
        let for_us = std::env::var("WATCHDOG_PID")
            .ok()
            .and_then(|p| p.parse::<u32>().ok())
            .is_none_or(|pid| pid == std::process::id());
        let usec = std::env::var("WATCHDOG_USEC")
            .ok()
            .and_then(|u| u.parse::<u64>().ok())
            .filter(|u| *u > 0 && for_us);
        Notifier {
            socket,
            ping_every: usec.map_or(Self::DEFAULT_PING, |u| Duration::from_micros(u / 3)),
            last_ping: None,
            errors: 0,
        }
    }

    /// Whether a notification socket is in use.
    pub fn enabled(&self) -> bool {
        self.socket.is_some()
    }

    /// Sends one notification (`KEY=VALUE` lines); a failure is counted.
    pub fn notify(&mut self, msg: &str) {
        if let Some((s, addr)) = &self.socket {
            if let Err(e) = s.send_to_addr(msg.as_bytes(), addr) {
                self.errors += 1;
                tracing::debug!("sd_notify {msg:?}: {e}");
            }
        }
    }

    /// `READY=1`: the session is open and the agent is deciding.
    pub fn ready(&mut self) {
        self.notify("READY=1");
    }

    /// `STOPPING=1`: shutting down; no watchdog pings follow.
    pub fn stopping(&mut self) {
        self.notify("STOPPING=1");
        self.socket = None;
    }

    /// Called on every pass of the decision loop that did its work: sends
    /// `WATCHDOG=1` when the last ping is older than the ping interval.
    pub fn loop_alive(&mut self) {
        if self.socket.is_none() {
            return;
        }
        let now = std::time::Instant::now();
        if self
            .last_ping
            .is_some_and(|t| now.duration_since(t) < self.ping_every)
        {
            return;
        }
        self.last_ping = Some(now);
        self.notify("WATCHDOG=1");
    }
}

fn open_notify_socket(
    p: &std::ffi::OsStr,
) -> std::io::Result<(
    std::os::unix::net::UnixDatagram,
    std::os::unix::net::SocketAddr,
)> {
    use std::os::unix::ffi::OsStrExt;
    let bytes = p.as_bytes();
    let addr = match bytes.strip_prefix(b"@") {
        Some(name) => {
            use std::os::linux::net::SocketAddrExt;
            std::os::unix::net::SocketAddr::from_abstract_name(name)?
        }
        None => std::os::unix::net::SocketAddr::from_pathname(p)?,
    };
    let s = std::os::unix::net::UnixDatagram::unbound()?;
    // The decision loop must never block on systemd.
    s.set_nonblocking(true)?;
    Ok((s, addr))
}

#[cfg(test)]
mod notify_tests {
    use super::*;

    #[test]
    fn notifications_arrive_on_the_socket_and_pings_are_rate_limited() {
        let dir = std::env::temp_dir().join(format!("crossing-notify-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        let path = dir.join("notify.sock");
        let _ = std::fs::remove_file(&path);
        let rx = std::os::unix::net::UnixDatagram::bind(&path).unwrap();
        rx.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
        let (s, addr) = open_notify_socket(path.as_os_str()).unwrap();
        let mut n = Notifier {
            socket: Some((s, addr)),
            ping_every: Duration::from_secs(3600),
            last_ping: None,
            errors: 0,
        };
        n.ready();
        n.loop_alive();
        n.loop_alive(); // within the interval: not sent
        n.stopping();
        n.loop_alive(); // after STOPPING: never sent
        let mut got = Vec::new();
        let mut buf = [0u8; 64];
        rx.set_nonblocking(true).unwrap();
        while let Ok(k) = rx.recv(&mut buf) {
            got.push(String::from_utf8_lossy(&buf[..k]).into_owned());
        }
        assert_eq!(got, ["READY=1", "WATCHDOG=1", "STOPPING=1"]);
        assert_eq!(n.errors, 0);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[cfg(test)]
mod lifetime_tests {
    use super::*;

    /// Bounds every wait of these tests: a hang is a failure, not a stuck run.
    const BOUND: Duration = Duration::from_secs(10);

    fn runtime() -> tokio::runtime::Runtime {
        tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap()
    }

    #[test]
    fn a_wait_inside_the_duration_is_a_timer_and_the_duration_ends_the_run() {
        runtime().block_on(async {
            let mut life = Lifetime::new(Some(0.2)).unwrap();
            assert_eq!(life.wait(Duration::from_millis(1)).await, Wake::Timer);
            let started = std::time::Instant::now();
            let end = tokio::time::timeout(BOUND, life.wait(Duration::from_secs(3600))).await;
            assert_eq!(
                end,
                Ok(Wake::Stop),
                "the 0.2 s duration did not end a one-hour wait"
            );
            assert!(started.elapsed() < Duration::from_secs(5));
        });
    }

    #[test]
    fn a_negative_or_endless_duration_is_refused() {
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(Lifetime::new(Some(bad)).is_err(), "{bad} was accepted");
        }
    }

    #[test]
    fn sigint_and_sigterm_each_end_the_run() {
        for signal in ["-INT", "-TERM"] {
            runtime().block_on(async {
                let mut life = Lifetime::new(None).unwrap();
                assert_eq!(life.wait(Duration::from_millis(1)).await, Wake::Timer);
                let sent = std::process::Command::new("kill")
                    .args([signal, &std::process::id().to_string()])
                    .status()
                    .unwrap();
                assert!(sent.success(), "kill {signal} failed");
                let end = tokio::time::timeout(BOUND, life.wait(Duration::from_secs(3600))).await;
                assert_eq!(end, Ok(Wake::Stop), "{signal} did not end the run");
            });
        }
    }
}
