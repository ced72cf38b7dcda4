//! Child-process supervision, the one implementation of it in the
//! workspace: start a child process with its logs going to files,
//! optionally inside a network namespace (an `ip netns exec NAME` prefix),
//! wait — bounded — for a JSON event line (`{"event": "..."}`) on its
//! stdout, stop it (SIGTERM, then SIGKILL after a bound), and kill it
//! whenever its handle is dropped (on error paths and panics too), so that
//! nothing that supervises children can leak one.
//!
//! It is not a process manager: no restarts, no shell, no process groups;
//! every wait takes a timeout.
//!
//! Stdout is drained by a thread from the start (the child never blocks on
//! a full pipe) into `DIR/NAME.out` and an in-memory line buffer that
//! [`Proc::wait_json`] scans; stderr goes to `DIR/NAME.log`. Without a
//! directory both go nowhere and only the event lines are kept.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};

/// How to start a child; see [`Proc::spawn`].
#[derive(Debug, Clone)]
pub struct Spec {
    name: String,
    bin: PathBuf,
    args: Vec<String>,
    dir: Option<PathBuf>,
    netns: Option<String>,
    env: Vec<(String, String)>,
}

impl Spec {
    /// A child called `name` (for messages and log file names) running `bin`.
    /// `RUST_LOG` defaults to `info,zenoh=warn`.
    pub fn new(name: &str, bin: &Path) -> Spec {
        Spec {
            name: name.into(),
            bin: bin.into(),
            args: Vec::new(),
            dir: None,
            netns: None,
            env: vec![("RUST_LOG".into(), "info,zenoh=warn".into())],
        }
    }
    /// Its arguments.
    pub fn args<S: AsRef<str>>(mut self, args: &[S]) -> Spec {
        self.args
            .extend(args.iter().map(|a| a.as_ref().to_string()));
        self
    }
    /// Log directory: stderr to `DIR/NAME.log`, stdout to `DIR/NAME.out`.
    pub fn logs_in(mut self, dir: &Path) -> Spec {
        self.dir = Some(dir.into());
        self
    }
    /// Run inside network namespace `ns` (`ip netns exec ns BIN ...`; the
    /// child's pid is then the program's own: `ip` execs it).
    pub fn netns(mut self, ns: &str) -> Spec {
        self.netns = Some(ns.into());
        self
    }
    /// An environment variable (replaces an earlier one of the same name).
    pub fn env(mut self, key: &str, value: &str) -> Spec {
        self.env.retain(|(k, _)| k != key);
        self.env.push((key.into(), value.into()));
        self
    }
}

/// Stdout lines seen so far (only those that parse as a JSON object with
/// an `event` field are kept), and whether stdout has closed.
#[derive(Default)]
struct Lines {
    events: Vec<serde_json::Value>,
    closed: bool,
}

/// A supervised child process; SIGKILLed (and reaped) when dropped.
pub struct Proc {
    /// What it is, for messages.
    pub name: String,
    /// Where its stderr goes (`DIR/NAME.log`; empty without a directory).
    pub log: PathBuf,
    child: Option<Child>,
    lines: Arc<(Mutex<Lines>, Condvar)>,
    /// Index into `lines.events` of the next event `wait_json` looks at.
    cursor: usize,
}

impl Proc {
    /// Starts `bin args` with stderr to `dir/<name>.log` and stdout to
    /// `dir/<name>.out` (and scanned for events).
    pub fn start(name: &str, bin: &Path, args: &[String], dir: &Path) -> Result<Proc> {
        Proc::spawn(Spec::new(name, bin).args(args).logs_in(dir))
    }

    /// Like [`Proc::start`], inside network namespace `ns`.
    pub fn start_in_netns(
        ns: &str,
        name: &str,
        bin: &Path,
        args: &[String],
        dir: &Path,
    ) -> Result<Proc> {
        Proc::spawn(Spec::new(name, bin).args(args).logs_in(dir).netns(ns))
    }

    /// Starts a child as `spec` says.
    pub fn spawn(spec: Spec) -> Result<Proc> {
        let mut cmd = match &spec.netns {
            Some(ns) => {
                let mut c = Command::new("ip");
                c.args(["netns", "exec", ns]).arg(&spec.bin);
                c
            }
            None => Command::new(&spec.bin),
        };
        cmd.args(&spec.args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped());
        for (k, v) in &spec.env {
            cmd.env(k, v);
        }
        let (log, out_file) = match &spec.dir {
            Some(dir) => {
                let log = dir.join(format!("{}.log", spec.name));
                let err = std::fs::File::create(&log)
                    .with_context(|| format!("creating {}", log.display()))?;
                cmd.stderr(err);
                let out = dir.join(format!("{}.out", spec.name));
                let out = std::fs::File::create(&out)
                    .with_context(|| format!("creating {}", out.display()))?;
                (log, Some(out))
            }
            None => {
                cmd.stderr(Stdio::null());
                (PathBuf::new(), None)
            }
        };
        let where_ = spec
            .netns
            .as_deref()
            .map_or(String::new(), |ns| format!(" in namespace {ns}"));
        let mut child = cmd
            .spawn()
            .with_context(|| format!("starting {} ({}){where_}", spec.name, spec.bin.display()))?;
        let lines: Arc<(Mutex<Lines>, Condvar)> = Arc::default();
        if let Some(stdout) = child.stdout.take() {
            let l = lines.clone();
            let mut out_file = out_file;
            std::thread::spawn(move || {
                // Keeps draining to the end, so the child never writes to a closed pipe.
                for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                    if let Some(f) = out_file.as_mut() {
                        let _ = writeln!(f, "{line}");
                    }
                    if let Ok(v) = serde_json::from_str::<serde_json::Value>(&line) {
                        if v.get("event").is_some() {
                            let (m, c) = &*l;
                            m.lock().unwrap_or_else(|p| p.into_inner()).events.push(v);
                            c.notify_all();
                        }
                    }
                }
                let (m, c) = &*l;
                m.lock().unwrap_or_else(|p| p.into_inner()).closed = true;
                c.notify_all();
            });
        }
        Ok(Proc {
            name: spec.name,
            log,
            child: Some(child),
            lines,
            cursor: 0,
        })
    }

    /// Waits at most `timeout` for the next stdout line that is a JSON
    /// object with `"event": event` (earlier events of other names are
    /// skipped; each call continues after the previous match).
    pub fn wait_json(&mut self, event: &str, timeout: Duration) -> Result<serde_json::Value> {
        let deadline = Instant::now() + timeout;
        let (m, c) = &*self.lines;
        let mut g = m.lock().unwrap_or_else(|p| p.into_inner());
        loop {
            while self.cursor < g.events.len() {
                let v = &g.events[self.cursor];
                self.cursor += 1;
                if v["event"] == event {
                    return Ok(v.clone());
                }
            }
            let now = Instant::now();
            if g.closed || now >= deadline {
                let why = if g.closed {
                    "its stdout closed"
                } else {
                    "timed out"
                };
                bail!(
                    "{}: no `{event}` line within {timeout:?} ({why}; log {})",
                    self.name,
                    self.log.display()
                );
            }
            g = c
                .wait_timeout(g, deadline - now)
                .unwrap_or_else(|p| p.into_inner())
                .0;
        }
    }

    /// The process id, while it runs.
    pub fn pid(&self) -> Option<u32> {
        self.child.as_ref().map(Child::id)
    }

    /// Peak resident memory (`VmHWM` of /proc/PID/status) in KiB, while it runs.
    pub fn peak_rss_kib(&self) -> Option<u64> {
        let s = std::fs::read_to_string(format!("/proc/{}/status", self.pid()?)).ok()?;
        let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
        line.split_whitespace().nth(1)?.parse().ok()
    }
    /// Whether this handle still owns an unreaped child.
    pub fn running(&self) -> bool {
        self.child.is_some()
    }

    /// Whether it is still running (reaps it if it has exited).
    pub fn alive(&mut self) -> bool {
        matches!(self.try_wait(), Ok(None))
    }

    /// Its exit status if it has exited (then the handle lets go of it).
    pub fn try_wait(&mut self) -> Result<Option<ExitStatus>> {
        let Some(c) = self.child.as_mut() else {
            bail!("{}: not running", self.name);
        };
        let st = c.try_wait()?;
        if st.is_some() {
            self.child = None;
        }
        Ok(st)
    }

    /// SIGKILL now, and reap.
    pub fn kill(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }

    /// SIGTERM, then wait (bounded by `timeout`) for a clean exit; SIGKILL
    /// if it hangs. An exit with a failure status is an error too.
    pub fn stop(&mut self, timeout: Duration) -> Result<()> {
        let Some(c) = self.child.as_ref() else {
            return Ok(());
        };
        signal(c.id(), libc::SIGTERM);
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            if let Some(st) = self.try_wait()? {
                if !st.success() {
                    bail!(
                        "{} exited with {st}; log: {}",
                        self.name,
                        self.log.display()
                    );
                }
                return Ok(());
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        self.kill();
        bail!("{} did not stop within {timeout:?}", self.name)
    }

    /// Waits (bounded) for the process to exit on its own.
    pub fn wait_exit(&mut self, timeout: Duration) -> Result<ExitStatus> {
        let t0 = Instant::now();
        loop {
            if let Some(st) = self.try_wait()? {
                return Ok(st);
            }
            if t0.elapsed() >= timeout {
                bail!("{} still running after {timeout:?}", self.name);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        self.kill();
    }
}

/// Sends `sig` to `pid` (a child of ours; errors are ignored: it may have exited).
fn signal(pid: u32, sig: libc::c_int) {
    if let Ok(pid) = libc::pid_t::try_from(pid) {
        // SAFETY: kill(2) has no memory-safety preconditions; the pid is a
        // child this handle has not reaped yet, so it cannot be reused.
        unsafe {
            libc::kill(pid, sig);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sh(script: &str) -> Spec {
        Spec::new("sh", Path::new("/bin/sh")).args(&["-c", script])
    }

    #[test]
    fn waits_for_events_in_order_and_times_out() {
        let dir = std::env::temp_dir().join(format!("crossing-proc-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut p = Proc::spawn(
            sh(r#"echo noise; echo '{"event":"a","n":1}'; echo '{"event":"b"}'; echo err >&2; sleep 5"#)
                .logs_in(&dir),
        )
        .unwrap();
        assert_eq!(p.wait_json("a", Duration::from_secs(5)).unwrap()["n"], 1);
        p.wait_json("b", Duration::from_secs(5)).unwrap();
        let t0 = Instant::now();
        assert!(p.wait_json("a", Duration::from_millis(200)).is_err());
        assert!(t0.elapsed() < Duration::from_secs(2));
        p.stop(Duration::from_secs(2)).unwrap_err(); // SIGTERM: not a clean exit for sh
        assert!(!p.running());
        let out = std::fs::read_to_string(dir.join("sh.out")).unwrap();
        assert!(out.starts_with("noise\n"), "{out}");
        assert!(std::fs::read_to_string(&p.log).unwrap().contains("err"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_closed_stdout_ends_the_wait_and_drop_kills() {
        let mut p = Proc::spawn(sh("exit 0")).unwrap();
        let t0 = Instant::now();
        assert!(p.wait_json("x", Duration::from_secs(10)).is_err());
        assert!(t0.elapsed() < Duration::from_secs(5));
        assert!(p.wait_exit(Duration::from_secs(5)).unwrap().success());
        let p = Proc::spawn(sh("sleep 30")).unwrap();
        let pid = p.pid().unwrap();
        drop(p);
        assert!(
            !Path::new(&format!("/proc/{pid}")).exists() || {
                // A zombie would still be listed; reaped means gone.
                let s = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
                !s.contains(" Z ")
            }
        );
    }

    #[test]
    fn a_hanging_child_is_killed_within_the_bound() {
        let mut p = Proc::spawn(sh("trap '' TERM; sleep 3")).unwrap();
        std::thread::sleep(Duration::from_millis(100));
        let t0 = Instant::now();
        let e = p.stop(Duration::from_millis(300)).unwrap_err();
        assert!(e.to_string().contains("did not stop"), "{e}");
        assert!(t0.elapsed() < Duration::from_secs(3));
        assert!(!p.running());
    }
}
