//! One run of the laboratory: build the namespaces, start the wheelchair
//! and the drone inside them (the wheelchair listens, the drone connects
//! over the faulted link) and the feed, apply the fault at its stream time,
//! heal it (or restart the killed agent), stop everything (bounded) and
//! collect the agents' recordings.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{bail, Context, Result};
use crossing_net::session::wall_now;
use crossing_proc::Proc;

use super::analysis::{Instants, RunData};
use super::faults::{Fault, FaultKind, Recovery};
use super::feed::Feed;
use super::lab::{Lab, DRONE_FEED_IP, WC_FEED_IP, WC_LINK_IP};

/// Set on SIGINT/SIGTERM: every wait of a run returns an error, and the
/// guards (namespaces, processes) clean up as it unwinds.
pub static ABORT: AtomicBool = AtomicBool::new(false);

/// Lead before the feed's first sample (ms): the agents connect meanwhile.
pub const LEAD_MS: u64 = 1500;
/// Stream time after the heal (s).
pub const POST_S: f64 = 3.0;

/// An error once [`ABORT`] is set.
pub fn check_abort() -> Result<()> {
    if ABORT.load(Ordering::SeqCst) {
        bail!("aborted");
    }
    Ok(())
}

/// Sleeps until the wall clock reads `t_ns`, in slices, abortable.
fn sleep_until(t_ns: i64) -> Result<()> {
    for _ in 0..100_000 {
        check_abort()?;
        let left = t_ns - wall_now().0;
        if left <= 0 {
            return Ok(());
        }
        std::thread::sleep(Duration::from_nanos(left.min(20_000_000) as u64));
    }
    Ok(())
}

/// The length of the fed stream for `fault` (s).
pub fn stream_s(fault: &Fault) -> f64 {
    // Measured-only faults get a longer tail, to see how long a stall lasts.
    let post = if fault.recovery() == Recovery::Measured {
        2.0 * POST_S
    } else {
        POST_S
    };
    fault.at_s + fault.for_s + post
}

/// Mutual TLS for one run (transport `tls`): a fresh CA and certificates
/// for the three identities, valid for the laboratory's addresses, and each
/// process's Zenoh file (TLS, deny-by-default access control), made by the
/// `crossing-deploy` binary next to this one exactly as for a deployment.
struct LabTls {
    wheelchair: PathBuf,
    drone: PathBuf,
    feed: PathBuf,
}

impl LabTls {
    fn provision(dir: &Path, prefix: &str) -> Result<LabTls> {
        let me = std::env::current_exe()?;
        let deploy = me
            .parent()
            .context("binary directory")?
            .join("crossing-deploy");
        if !deploy.exists() {
            bail!(
                "{} is missing (transport tls makes its certificates with it): \
                 cargo build --release --workspace --bins",
                deploy.display()
            );
        }
        let certs = dir.join("tls").join("certs");
        let files = dir.join("tls").join("zenoh");
        let names = "wheelchair,drone,sim-bridge";
        let run = |args: Vec<String>| -> Result<()> {
            let out = std::process::Command::new(&deploy).args(&args).output()?;
            if !out.status.success() {
                bail!(
                    "crossing-deploy {}: {}",
                    args.join(" "),
                    String::from_utf8_lossy(&out.stderr)
                );
            }
            Ok(())
        };
        let mut certs_args = s(&["certs", "--names", names, "--out"]);
        certs_args.push(certs.display().to_string());
        for ip in [WC_FEED_IP, DRONE_FEED_IP, WC_LINK_IP] {
            certs_args.extend(s(&["--san", ip]));
        }
        run(certs_args)?;
        let mut cfg_args = s(&[
            "zenoh-config",
            "--names",
            names,
            "--prefix",
            prefix,
            "--certs",
        ]);
        cfg_args.push(certs.display().to_string());
        cfg_args.push("--out".into());
        cfg_args.push(files.display().to_string());
        run(cfg_args)?;
        Ok(LabTls {
            wheelchair: files.join("wheelchair.json5"),
            drone: files.join("drone.json5"),
            feed: files.join("sim-bridge.json5"),
        })
    }
}

/// `--zenoh-config FILE` when the run uses TLS.
fn config_arg(file: Option<&PathBuf>) -> Vec<String> {
    file.map(|f| vec!["--zenoh-config".to_string(), f.display().to_string()])
        .unwrap_or_default()
}

/// The binaries next to this one: wheelchair, drone, sim-bridge.
fn bins() -> Result<(PathBuf, PathBuf, PathBuf)> {
    let me = std::env::current_exe()?;
    let dir = me.parent().context("binary directory")?;
    // By name, not `me` itself: a rebuild replaces the file under a running
    // process, whose /proc/self/exe then reads "... (deleted)".
    let (w, d, me) = (
        dir.join("wheelchair"),
        dir.join("drone"),
        dir.join("sim-bridge"),
    );
    for p in [&w, &d, &me] {
        if !p.exists() {
            bail!(
                "{} is missing: cargo build --release --workspace --bins",
                p.display()
            );
        }
    }
    Ok((w, d, me))
}

fn s(v: &[&str]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

/// Waits (bounded, abortable) for `p` to exit; a failure status is an error.
fn wait_exit(p: &mut Proc, timeout: Duration) -> Result<()> {
    let slices = (timeout.as_millis() / 20).max(1) as u64;
    for _ in 0..slices {
        check_abort()?;
        if let Some(st) = p.try_wait()? {
            if !st.success() {
                bail!("{} exited with {st} (log {})", p.name, p.log.display());
            }
            return Ok(());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    bail!("{} still running after {timeout:?}", p.name)
}

/// The command lines of one run's agents and feeder.
struct Launch<'a> {
    dir: &'a Path,
    prefix: String,
    /// The drone<->wheelchair link's endpoint.
    link: String,
    /// Scheme of the feed's links (`tls` over TLS, else `tcp`).
    feed_scheme: &'static str,
    tls: Option<LabTls>,
    drone_clock_offset_ms: Option<i64>,
}

impl Launch<'_> {
    /// A wheelchair recording into `dir/rec`.
    fn wheelchair(&self, rec: &str) -> Vec<String> {
        let mut a = s(&[
            "run",
            "--listen",
            &format!("{}/{WC_FEED_IP}:7447", self.feed_scheme),
            "--listen",
            &self.link,
            "--prefix",
            &self.prefix,
            "--record",
        ]);
        a.push(self.dir.join(rec).display().to_string());
        a.extend(config_arg(self.tls.as_ref().map(|t| &t.wheelchair)));
        a
    }

    /// A drone recording into `dir/rec`, its clock offset if any.
    fn drone(&self, rec: &str) -> Vec<String> {
        let mut a = s(&[
            "run",
            "--listen",
            &format!("{}/{DRONE_FEED_IP}:7447", self.feed_scheme),
            "--connect",
            &self.link,
            "--prefix",
            &self.prefix,
            "--record",
        ]);
        a.push(self.dir.join(rec).display().to_string());
        if let Some(ms) = self.drone_clock_offset_ms {
            a.push(format!("--test-clock-offset-ms={ms}"));
        }
        a.extend(config_arg(self.tls.as_ref().map(|t| &t.drone)));
        a
    }

    /// The feeder (`sim-bridge faultlab --serve-feed`) for `stream_s` seconds.
    fn feeder(&self, feed: &Feed, stream_s: f64) -> Vec<String> {
        let scheme = self.feed_scheme;
        let mut a = s(&[
            "faultlab",
            "--serve-feed",
            "--feed",
            &feed.arg(),
            "--seed",
            &match feed {
                Feed::Scene { seed, .. } => seed.to_string(),
                _ => "1".into(),
            },
            "--feed-duration",
            &stream_s.to_string(),
            "--feed-lead-ms",
            &LEAD_MS.to_string(),
            "--connect",
            &format!("{scheme}/{WC_FEED_IP}:7447"),
            "--connect",
            &format!("{scheme}/{DRONE_FEED_IP}:7447"),
            "--prefix",
            &self.prefix,
        ]);
        a.extend(config_arg(self.tls.as_ref().map(|t| &t.feed)));
        a
    }
}

/// Stops every process still running (bounded); any failure is an error.
fn stop_all<'a>(procs: impl IntoIterator<Item = &'a mut Proc>) -> Result<()> {
    let mut stop_errors = Vec::new();
    for p in procs {
        if p.running() {
            if let Err(e) = p.stop(Duration::from_secs(10)) {
                stop_errors.push(e.to_string());
            }
        }
    }
    if !stop_errors.is_empty() {
        bail!("{}", stop_errors.join("; "));
    }
    Ok(())
}

/// Every wheelchair's recording (decisions, inputs) in `dir`, and every
/// drone's `published` count (its status.json), in process order.
type Recordings = (
    Vec<(
        Vec<crossing_core::policy::Decision>,
        Vec<crossing_data::record::InputEvent>,
    )>,
    Vec<u64>,
);

/// Reads [`Recordings`] from `dir`.
fn read_recordings(dir: &Path) -> Result<Recordings> {
    let mut wheelchairs = Vec::new();
    for name in ["wheelchair", "wheelchair2"] {
        let d = dir.join(name);
        if d.exists() {
            wheelchairs.push((
                crossing_data::segments::read_recording(&d.join("decisions"))?.events,
                crossing_data::segments::read_recording(&d.join("inputs"))?.events,
            ));
        }
    }
    let mut drone_published = Vec::new();
    for name in ["drone", "drone2"] {
        let p = dir.join(name).join("status.json");
        if let Ok(b) = std::fs::read(&p) {
            let v: serde_json::Value = serde_json::from_slice(&b)?;
            drone_published.push(v["published"].as_u64().unwrap_or(0));
        }
    }
    Ok((wheelchairs, drone_published))
}

/// Applies `fault` at `fault_ns`: a kill, the whole flap schedule (healed
/// at its last "up"), or the network fault (healed by the caller).
fn inflict(fault: &Fault, lab: &Lab, fault_ns: i64, drone: &mut Proc, wc: &mut Proc) -> Result<()> {
    match fault.kind {
        FaultKind::KillDrone => drone.kill(),
        FaultKind::KillWheelchair => wc.kill(),
        FaultKind::Flap { .. } => {
            for (down, up) in fault.flap_schedule() {
                sleep_until(fault_ns + down)?;
                fault.apply(lab)?;
                sleep_until(fault_ns + up)?;
                fault.heal(lab)?;
            }
        }
        _ => fault.apply(lab)?,
    }
    Ok(())
}

/// Runs `fault` once (run number `n` of this process), recordings in `dir`;
/// every drone process with its clock `drone_clock_offset_ms` ahead.
pub fn run_one(
    n: usize,
    fault: &Fault,
    transport: &str,
    feed: &Feed,
    drone_clock_offset_ms: Option<i64>,
    dir: &Path,
) -> Result<RunData> {
    let (wbin, dbin, me) = bins()?;
    std::fs::create_dir_all(dir)?;
    let lab = Lab::new(n)?;
    let prefix = format!("faultlab-{}-{n}", std::process::id());
    // Over TLS every link is TLS (the access control admits only
    // certificate identities); otherwise the feed's links are plain TCP.
    let tls = (transport == "tls")
        .then(|| LabTls::provision(dir, &prefix))
        .transpose()?;
    let launch = Launch {
        dir,
        link: format!("{transport}/{WC_LINK_IP}:7447"),
        feed_scheme: if tls.is_some() { "tls" } else { "tcp" },
        prefix,
        tls,
        drone_clock_offset_ms,
    };
    let mut wc = Proc::start_in_netns(
        &lab.w,
        "wheelchair",
        &wbin,
        &launch.wheelchair("wheelchair"),
        dir,
    )?;
    let mut drone = Proc::start_in_netns(&lab.d, "drone", &dbin, &launch.drone("drone"), dir)?;
    let stream_s = stream_s(fault);
    let mut feeder =
        Proc::start_in_netns(&lab.f, "feed", &me, &launch.feeder(feed, stream_s), dir)?;
    let start = feeder.wait_json("replay_start", Duration::from_secs(15))?;
    let base = start["base_ns"].as_i64().context("base_ns")?;
    let fault_at = base + (fault.at_s * 1e9) as i64;
    let heal_at = fault_at + (fault.for_s * 1e9) as i64;
    let mut drone2: Option<Proc> = None;
    let mut wc2: Option<Proc> = None;
    sleep_until(fault_at)?;
    let fault_ns = wall_now().0;
    inflict(fault, &lab, fault_ns, &mut drone, &mut wc)?;
    if !matches!(fault.kind, FaultKind::Flap { .. }) {
        sleep_until(heal_at)?;
        match fault.kind {
            FaultKind::KillDrone => {
                let args = launch.drone("drone2");
                drone2 = Some(Proc::start_in_netns(&lab.d, "drone2", &dbin, &args, dir)?)
            }
            FaultKind::KillWheelchair => {
                let args = launch.wheelchair("wheelchair2");
                wc2 = Some(Proc::start_in_netns(
                    &lab.w,
                    "wheelchair2",
                    &wbin,
                    &args,
                    dir,
                )?)
            }
            _ => fault.heal(&lab)?,
        }
    }
    // A flap is healed at its last "up".
    let heal_ns = wall_now().0;
    let stream_end = base + (stream_s * 1e9) as i64;
    wait_exit(
        &mut feeder,
        Duration::from_nanos((stream_end - wall_now().0).max(0) as u64 + 10_000_000_000),
    )?;
    std::thread::sleep(Duration::from_millis(200));
    stop_all(
        [
            Some(&mut drone),
            drone2.as_mut(),
            Some(&mut wc),
            wc2.as_mut(),
        ]
        .into_iter()
        .flatten(),
    )?;
    drop(lab);
    let (wheelchairs, drone_published) = read_recordings(dir)?;
    Ok(RunData {
        at: Instants {
            base_ns: base,
            fault_ns,
            heal_ns,
        },
        wheelchairs,
        drone_published,
        drone_always_delivers: feed.drone_always_delivers(),
        drone_clock_offset_ns: drone_clock_offset_ms.map(|ms| ms * 1_000_000),
    })
}
