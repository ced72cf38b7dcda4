//! `sim-bridge faultlab`: the network-fault laboratory. The one place where
//! the fault harness lives (`crossing_tests::netlab` and the `faultlab`
//! integration test only invoke this command and read its JSON report).
//!
//! **What it is for:** running the real `wheelchair` and `drone` binaries,
//! each in its own network namespace, joined by a veth pair that carries
//! Zenoh between them (the drone connects to the wheelchair's address), fed
//! by a third namespace (this binary in `--feed` mode) over two more veth
//! pairs, and injecting one fault per run on the drone<->wheelchair link
//! only: partitions (both ways, drone->wheelchair only), random loss with
//! nftables `numgen`, a 64 kbit/s `tc tbf` bottleneck, link flapping (nft
//! drop toggled), and killing/restarting either agent. From the agents' own
//! recordings it measures degradation and recovery, counts lost samples,
//! checks the safety invariant (no CROSS from data older than its deadline)
//! and the bounds, and writes a markdown table, a JSON report and a PNG
//! timeline per fault.
//!
//! **What it is not:** a network emulator (no netem on this kernel: no
//! delay or reordering is faked), nor a traffic generator towards anything
//! but its own namespaces: the namespaces have no default route, and every
//! address used (10.200.{1,2,3}.0/24) exists only on its own veth ends.
//! Needs root (CAP_NET_ADMIN, `ip`, `nft`, `tc`).
//!
//! **Input:** a synthetic steady car (constant 3 m, standing), RSU at
//! 10 Hz, both cameras and the tracker at 30 Hz, published through
//! [`crate::replay::publish_streams`]. The recorded run is too short (4.8 s,
//! drone from 7.09 s) and the simulated cameras see only the last metre, so
//! neither keeps the drone delivering through a whole fault window; a steady
//! car does, which makes modes and sample counts exact to read. Its verdict
//! is CROSS whenever fresh data says so, which is what the invariant needs.
//!
//! **Cleanup:** every namespace is named `cfl-<pid>-<role>`; a guard's Drop
//! kills the processes inside and deletes the namespaces (also on error and
//! on SIGINT/SIGTERM), and each run first deletes stale `cfl-*` namespaces
//! whose owning process is gone.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context, Result};
use crossing_core::danger::Kinematics;
use crossing_core::policy::{Deadlines, Decision, Mode};
use crossing_core::units::TICK_NS;
use crossing_core::{Meters, MetersPerSecond, MetersPerSecond2, Source, TimeNs, Verdict};
use crossing_data::record::InputEvent;
use crossing_data::replay_streams::{StreamSample, StreamSource};
use crossing_net::session::{wall_now, NetArgs};
use serde::Serialize;

/// Namespace name prefix of this laboratory.
pub const NS_PREFIX: &str = "cfl-";

/// `sim-bridge faultlab` options.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Faults to run, `name[@tcp|@udp]` (repeatable; default: the whole
    /// matrix over `--transport`, plus loss60 over the other transport).
    /// Names: partition, partition_oneway, loss10, loss30, loss60, bw64k,
    /// kill_drone, kill_wheelchair, flap.
    #[arg(long)]
    pub fault: Vec<String>,
    /// Transport of the drone<->wheelchair link: tcp or udp.
    #[arg(long, default_value = "tcp")]
    pub transport: String,
    /// Report directory (report.md, report.json, <fault>.png, agents' recordings).
    #[arg(long, value_name = "DIR", default_value = "faultlab-report")]
    pub out: PathBuf,
    /// Print the report as one JSON line (`"event": "faultlab_report"`) on stdout.
    #[arg(long)]
    pub json: bool,
    /// Only delete stale `cfl-*` namespaces (those whose faultlab process is
    /// gone) and the processes inside them, then exit.
    #[arg(long)]
    pub cleanup: bool,
    /// (internal) Publish the synthetic steady car and exit.
    #[arg(long, hide = true)]
    pub feed: bool,
    /// (internal, with --feed) Length of the synthetic stream (s).
    #[arg(long, hide = true, default_value_t = 12.0)]
    pub feed_duration: f64,
    /// (internal, with --feed) Lead before the first sample (ms).
    #[arg(long, hide = true, default_value_t = 1500)]
    pub feed_lead_ms: u64,
    #[command(flatten)]
    pub net: NetArgs,
}

static ABORT: AtomicBool = AtomicBool::new(false);

/// Runs the command.
pub async fn run(a: Args) -> Result<()> {
    if a.feed {
        let samples = steady_car(a.feed_duration);
        return crate::replay::publish_streams(&a.net, &samples, 1.0, a.feed_lead_ms, None).await;
    }
    if a.cleanup {
        let n = cleanup_stale(false)?;
        eprintln!("deleted {n} stale namespace(s)");
        return Ok(());
    }
    let mut task = tokio::task::spawn_blocking(move || run_matrix(&a));
    let mut sigterm = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())?;
    tokio::select! {
        r = &mut task => return r.map_err(|e| anyhow!("faultlab task: {e}"))?,
        _ = tokio::signal::ctrl_c() => {}
        _ = sigterm.recv() => {}
    }
    ABORT.store(true, Ordering::SeqCst);
    // The guards clean up as the task unwinds; bounded.
    let _ = tokio::time::timeout(Duration::from_secs(20), task).await;
    bail!("faultlab interrupted (namespaces and processes cleaned up)")
}

// ---------------------------------------------------------------- input

/// The synthetic steady car: 3 m away, standing, every source delivering at
/// its nominal rate for `duration_s`.
pub fn steady_car(duration_s: f64) -> Vec<StreamSample> {
    let k = Kinematics {
        distance: Meters(3.0),
        speed: MetersPerSecond(0.0),
        acceleration: MetersPerSecond2(0.0),
    };
    let mut out = Vec::new();
    let streams = [
        (StreamSource::Onboard(Source::Range), 100_000_000i64),
        (StreamSource::Onboard(Source::WheelchairCamera), 33_333_333),
        (StreamSource::Onboard(Source::DroneCamera), 33_333_333),
        (StreamSource::Tracker, 33_333_333),
    ];
    let end = (duration_s.clamp(0.0, 3600.0) * 1e9) as i64;
    for (src, period) in streams {
        let mut seq = 0;
        let mut t = 0;
        while t <= end {
            // Keep stamps on whole milliseconds (as a 1 kHz sensor clock would).
            let time = TimeNs(t / 1_000_000 * 1_000_000);
            out.push(StreamSample {
                source: src,
                seq,
                time,
                state: k,
            });
            seq += 1;
            t += period;
        }
    }
    out.sort_by_key(|s| s.time.0);
    out
}

// ---------------------------------------------------------------- faults

/// One fault of the matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Fault {
    /// Drone<->wheelchair link dropped both ways.
    Partition,
    /// Only drone->wheelchair packets dropped.
    PartitionOneway,
    /// Random loss, both directions, percent.
    Loss(u8),
    /// 64 kbit/s token bucket on both ends of the link.
    Bw64k,
    /// Drone SIGKILLed, restarted after the window.
    KillDrone,
    /// Wheelchair SIGKILLed, restarted after the window.
    KillWheelchair,
    /// Link dropped/restored every 500 ms for 5 s.
    Flap,
}

impl Fault {
    fn parse(s: &str) -> Result<Fault> {
        Ok(match s {
            "partition" => Fault::Partition,
            "partition_oneway" => Fault::PartitionOneway,
            "loss10" => Fault::Loss(10),
            "loss30" => Fault::Loss(30),
            "loss60" => Fault::Loss(60),
            "bw64k" => Fault::Bw64k,
            "kill_drone" => Fault::KillDrone,
            "kill_wheelchair" => Fault::KillWheelchair,
            "flap" => Fault::Flap,
            _ => bail!("unknown fault `{s}`"),
        })
    }
    /// Stable name.
    pub fn name(self) -> String {
        match self {
            Fault::Partition => "partition".into(),
            Fault::PartitionOneway => "partition_oneway".into(),
            Fault::Loss(p) => format!("loss{p}"),
            Fault::Bw64k => "bw64k".into(),
            Fault::KillDrone => "kill_drone".into(),
            Fault::KillWheelchair => "kill_wheelchair".into(),
            Fault::Flap => "flap".into(),
        }
    }
    const ALL: [Fault; 9] = [
        Fault::Partition,
        Fault::PartitionOneway,
        Fault::Loss(10),
        Fault::Loss(30),
        Fault::Loss(60),
        Fault::Bw64k,
        Fault::KillDrone,
        Fault::KillWheelchair,
        Fault::Flap,
    ];
    /// How long the fault lasts (s).
    fn duration_s(self) -> f64 {
        match self {
            Fault::Partition | Fault::PartitionOneway => 4.0,
            Fault::Loss(_) | Fault::Bw64k | Fault::Flap => 5.0,
            Fault::KillDrone | Fault::KillWheelchair => 2.0,
        }
    }
    /// Whether the fault cuts the drone off (the degradation bound applies).
    fn cuts_drone_off(self) -> bool {
        matches!(
            self,
            Fault::Partition | Fault::PartitionOneway | Fault::Flap | Fault::KillDrone
        )
    }
    /// Whether the 1 s recovery bound applies.
    fn recovery_bounded(self) -> bool {
        matches!(
            self,
            Fault::Partition
                | Fault::PartitionOneway
                | Fault::Flap
                | Fault::Loss(10)
                | Fault::Loss(30)
                | Fault::KillDrone
        )
    }
}

/// Stream time of the fault's start (s): the drone has delivered for 3 s.
const FAULT_AT_S: f64 = 3.0;
/// Stream time after the heal (s).
const POST_S: f64 = 3.0;
const LEAD_MS: u64 = 1500;
const DRONE_DEADLINE_NS: i64 = 100_000_000;
const RECOVERY_BOUND_NS: i64 = 1_000_000_000;

// ---------------------------------------------------------------- namespaces

fn sh(args: &[&str]) -> Result<()> {
    let out = Command::new(args[0])
        .args(&args[1..])
        .stdin(Stdio::null())
        .output()
        .with_context(|| format!("running {}", args.join(" ")))?;
    if !out.status.success() {
        bail!(
            "`{}` failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    Ok(())
}

fn sh_stdin(args: &[&str], input: &str) -> Result<()> {
    use std::io::Write;
    let mut c = Command::new(args[0])
        .args(&args[1..])
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .with_context(|| format!("running {}", args.join(" ")))?;
    c.stdin
        .take()
        .context("stdin")?
        .write_all(input.as_bytes())?;
    let out = c.wait_with_output()?;
    if !out.status.success() {
        bail!(
            "`{}` failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    Ok(())
}

/// The network namespaces currently present.
pub fn netns_list() -> Result<Vec<String>> {
    let out = Command::new("ip").args(["netns", "list"]).output()?;
    Ok(String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_owned))
        .collect())
}

fn kill_ns_processes(ns: &str) {
    if let Ok(out) = Command::new("ip").args(["netns", "pids", ns]).output() {
        for pid in String::from_utf8_lossy(&out.stdout).split_whitespace() {
            if pid.parse::<u32>().is_ok() {
                // Only processes inside our own namespace: ones we started.
                let _ = Command::new("kill").args(["-KILL", pid]).status();
            }
        }
    }
}

fn delete_ns(ns: &str) {
    kill_ns_processes(ns);
    for _ in 0..20 {
        if Command::new("ip")
            .args(["netns", "del", ns])
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
        {
            return;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Deletes `cfl-<pid>-*` namespaces whose owner is gone (all of them with
/// `all`), killing the processes inside first. Returns how many.
pub fn cleanup_stale(all: bool) -> Result<usize> {
    let mut n = 0;
    for ns in netns_list()? {
        let Some(rest) = ns.strip_prefix(NS_PREFIX) else {
            continue;
        };
        let owner: Option<u32> = rest.split('-').next().and_then(|p| p.parse().ok());
        let alive = owner
            .is_some_and(|p| p != std::process::id() && Path::new(&format!("/proc/{p}")).exists());
        if all || !alive {
            delete_ns(&ns);
            n += 1;
        }
    }
    Ok(n)
}

/// Three namespaces: feed `f`, wheelchair `w`, drone `d`.
///
/// | link | f side | w side | d side |
/// |------|--------|--------|--------|
/// | f-w  | 10.200.1.1 (`fw`) | 10.200.1.2 (`wf`) | |
/// | f-d  | 10.200.2.1 (`fd`) | | 10.200.2.2 (`df`) |
/// | w-d  | | 10.200.3.1 (`wd`) | 10.200.3.2 (`dw`) |
struct Lab {
    f: String,
    w: String,
    d: String,
}

const WC_FEED_IP: &str = "10.200.1.2";
const DRONE_FEED_IP: &str = "10.200.2.2";
const WC_LINK_IP: &str = "10.200.3.1";

impl Lab {
    fn new(n: usize) -> Result<Lab> {
        let p = std::process::id();
        let lab = Lab {
            f: format!("{NS_PREFIX}{p}-{n}f"),
            w: format!("{NS_PREFIX}{p}-{n}w"),
            d: format!("{NS_PREFIX}{p}-{n}d"),
        };
        for ns in [&lab.f, &lab.w, &lab.d] {
            sh(&["ip", "netns", "add", ns])?;
        }
        // From here on the guard deletes whatever was made.
        for (a, an, aip, b, bn, bip) in [
            (&lab.f, "fw", "10.200.1.1", &lab.w, "wf", WC_FEED_IP),
            (&lab.f, "fd", "10.200.2.1", &lab.d, "df", DRONE_FEED_IP),
            (&lab.w, "wd", WC_LINK_IP, &lab.d, "dw", "10.200.3.2"),
        ] {
            sh(&[
                "ip", "link", "add", "name", an, "netns", a, "type", "veth", "peer", "name", bn,
                "netns", b,
            ])?;
            for (ns, dev, ip) in [(a, an, aip), (b, bn, bip)] {
                sh(&[
                    "ip",
                    "-n",
                    ns,
                    "addr",
                    "add",
                    &format!("{ip}/24"),
                    "dev",
                    dev,
                ])?;
                sh(&["ip", "-n", ns, "link", "set", dev, "up"])?;
            }
        }
        for ns in [&lab.f, &lab.w, &lab.d] {
            sh(&["ip", "-n", ns, "link", "set", "lo", "up"])?;
        }
        // The drone namespace filters the w-d link: input and output hooks.
        sh_stdin(
            &["ip", "netns", "exec", &lab.d, "nft", "-f", "-"],
            "table inet cfl {\n chain in { type filter hook input priority 0; policy accept; }\n \
             chain out { type filter hook output priority 0; policy accept; }\n}\n",
        )?;
        Ok(lab)
    }

    fn nft(&self, rule: &str) -> Result<()> {
        sh_stdin(&["ip", "netns", "exec", &self.d, "nft", "-f", "-"], rule)
    }

    /// Drops drone->wheelchair (`out`) and/or wheelchair->drone (`inp`) packets,
    /// all of them (`pct` = 100) or a random share.
    fn drop(&self, out: bool, inp: bool, pct: u8) -> Result<()> {
        let cond = if pct >= 100 {
            String::new()
        } else {
            format!("numgen random mod 100 < {pct} ")
        };
        let mut r = String::new();
        if out {
            r += &format!("add rule inet cfl out oifname \"dw\" {cond}drop\n");
        }
        if inp {
            r += &format!("add rule inet cfl in iifname \"dw\" {cond}drop\n");
        }
        self.nft(&r)
    }

    fn heal_nft(&self) -> Result<()> {
        self.nft("flush chain inet cfl in\nflush chain inet cfl out\n")
    }

    fn tbf(&self, on: bool) -> Result<()> {
        for (ns, dev) in [(&self.d, "dw"), (&self.w, "wd")] {
            if on {
                sh(&[
                    "tc", "-n", ns, "qdisc", "add", "dev", dev, "root", "tbf", "rate", "64kbit",
                    "burst", "1600", "latency", "200ms",
                ])?;
            } else {
                sh(&["tc", "-n", ns, "qdisc", "del", "dev", dev, "root"])?;
            }
        }
        Ok(())
    }
}

impl Drop for Lab {
    fn drop(&mut self) {
        for ns in [&self.f, &self.w, &self.d] {
            delete_ns(ns);
        }
    }
}

// ---------------------------------------------------------------- processes

/// A process in a namespace; SIGKILLed when dropped.
struct NsProc {
    name: String,
    child: Option<Child>,
    log: PathBuf,
}

impl NsProc {
    fn start(ns: &str, name: &str, bin: &Path, args: &[String], dir: &Path) -> Result<NsProc> {
        let log = dir.join(format!("{name}.log"));
        let child = Command::new("ip")
            .args(["netns", "exec", ns])
            .arg(bin)
            .args(args)
            .env("RUST_LOG", "info,zenoh=warn")
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(&log)?)
            .spawn()
            .with_context(|| format!("starting {name} in {ns}"))?;
        Ok(NsProc {
            name: name.into(),
            child: Some(child),
            log,
        })
    }

    /// Waits (bounded) for a JSON line `"event": event` on stdout.
    fn wait_json(&mut self, event: &str, timeout: Duration) -> Result<serde_json::Value> {
        let out = self
            .child
            .as_mut()
            .and_then(|c| c.stdout.take())
            .context("stdout taken")?;
        let (tx, rx) = std::sync::mpsc::channel();
        let ev = event.to_owned();
        std::thread::spawn(move || {
            for line in BufReader::new(out).lines().map_while(Result::ok) {
                if let Ok(v) = serde_json::from_str::<serde_json::Value>(&line) {
                    if v["event"] == ev.as_str() {
                        let _ = tx.send(v);
                    }
                }
            }
        });
        rx.recv_timeout(timeout)
            .with_context(|| format!("{}: no `{event}` within {timeout:?}", self.name))
    }

    fn kill(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }

    /// SIGTERM and a bounded wait; SIGKILL if it hangs.
    fn stop(&mut self, timeout: Duration) -> Result<()> {
        let Some(mut c) = self.child.take() else {
            return Ok(());
        };
        let _ = Command::new("kill")
            .args(["-TERM", &c.id().to_string()])
            .status();
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            if let Some(st) = c.try_wait()? {
                if !st.success() {
                    bail!(
                        "{} exited with {st} (log {})",
                        self.name,
                        self.log.display()
                    );
                }
                return Ok(());
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = c.kill();
        let _ = c.wait();
        bail!("{} did not stop within {timeout:?}", self.name)
    }

    fn wait_exit(&mut self, timeout: Duration) -> Result<()> {
        let c = self.child.as_mut().context("not running")?;
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            check_abort()?;
            if let Some(st) = c.try_wait()? {
                self.child = None;
                if !st.success() {
                    bail!(
                        "{} exited with {st} (log {})",
                        self.name,
                        self.log.display()
                    );
                }
                return Ok(());
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        bail!("{} still running after {timeout:?}", self.name)
    }
}

impl Drop for NsProc {
    fn drop(&mut self) {
        self.kill();
    }
}

fn check_abort() -> Result<()> {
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

// ---------------------------------------------------------------- one run

/// Wall-clock instants of one run (UNIX ns).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Instants {
    /// Stream time 0.
    pub base_ns: i64,
    /// The fault applied.
    pub fault_ns: i64,
    /// The fault removed (or the killed agent restarted).
    pub heal_ns: i64,
}

struct RunData {
    at: Instants,
    /// Wheelchair recordings, in process order.
    wheelchairs: Vec<(Vec<Decision>, Vec<InputEvent>)>,
    /// `published` of each drone process (status.json).
    drone_published: Vec<u64>,
}

fn s(v: &[&str]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

fn run_one(n: usize, fault: Fault, transport: &str, dir: &Path) -> Result<RunData> {
    let (wbin, dbin, me) = bins()?;
    std::fs::create_dir_all(dir)?;
    let lab = Lab::new(n)?;
    let prefix = format!("faultlab-{}-{n}", std::process::id());
    let link = format!("{transport}/{WC_LINK_IP}:7447");
    let wc_args = |rec: &str| -> Vec<String> {
        let mut a = s(&[
            "run",
            "--listen",
            &format!("tcp/{WC_FEED_IP}:7447"),
            "--listen",
            &link,
            "--prefix",
            &prefix,
            "--record",
        ]);
        a.push(dir.join(rec).display().to_string());
        a
    };
    let drone_args = |rec: &str| -> Vec<String> {
        let mut a = s(&[
            "run",
            "--listen",
            &format!("tcp/{DRONE_FEED_IP}:7447"),
            "--connect",
            &link,
            "--prefix",
            &prefix,
            "--record",
        ]);
        a.push(dir.join(rec).display().to_string());
        a
    };
    let mut wc = NsProc::start(&lab.w, "wheelchair", &wbin, &wc_args("wheelchair"), dir)?;
    let mut drone = NsProc::start(&lab.d, "drone", &dbin, &drone_args("drone"), dir)?;
    // 60 % loss gets a longer tail, to see how long a stall lasts.
    let post = if fault == Fault::Loss(60) {
        2.0 * POST_S
    } else {
        POST_S
    };
    let stream_s = FAULT_AT_S + fault.duration_s() + post;
    let mut feed_args = s(&[
        "faultlab",
        "--feed",
        "--feed-duration",
        &stream_s.to_string(),
        "--feed-lead-ms",
        &LEAD_MS.to_string(),
        "--connect",
        &format!("tcp/{WC_FEED_IP}:7447"),
        "--connect",
        &format!("tcp/{DRONE_FEED_IP}:7447"),
        "--prefix",
        &prefix,
    ]);
    feed_args.shrink_to_fit();
    let mut feed = NsProc::start(&lab.f, "feed", &me, &feed_args, dir)?;
    let start = feed.wait_json("replay_start", Duration::from_secs(15))?;
    let base = start["base_ns"].as_i64().context("base_ns")?;
    let fault_at = base + (FAULT_AT_S * 1e9) as i64;
    let heal_at = fault_at + (fault.duration_s() * 1e9) as i64;
    let mut drone2: Option<NsProc> = None;
    let mut wc2: Option<NsProc> = None;
    sleep_until(fault_at)?;
    let fault_ns = wall_now().0;
    let heal_ns;
    match fault {
        Fault::Partition => lab.drop(true, true, 100)?,
        Fault::PartitionOneway => lab.drop(true, false, 100)?,
        Fault::Loss(p) => lab.drop(true, true, p)?,
        Fault::Bw64k => lab.tbf(true)?,
        Fault::KillDrone => drone.kill(),
        Fault::KillWheelchair => wc.kill(),
        Fault::Flap => {}
    }
    if fault == Fault::Flap {
        // Down 500 ms, up 500 ms, five times; healed at the last "up".
        for k in 0..5 {
            sleep_until(fault_ns + k * 1_000_000_000)?;
            lab.drop(true, true, 100)?;
            sleep_until(fault_ns + k * 1_000_000_000 + 500_000_000)?;
            lab.heal_nft()?;
        }
        heal_ns = wall_now().0;
    } else {
        sleep_until(heal_at)?;
        match fault {
            Fault::Partition | Fault::PartitionOneway | Fault::Loss(_) => lab.heal_nft()?,
            Fault::Bw64k => lab.tbf(false)?,
            Fault::KillDrone => {
                drone2 = Some(NsProc::start(
                    &lab.d,
                    "drone2",
                    &dbin,
                    &drone_args("drone2"),
                    dir,
                )?)
            }
            Fault::KillWheelchair => {
                wc2 = Some(NsProc::start(
                    &lab.w,
                    "wheelchair2",
                    &wbin,
                    &wc_args("wheelchair2"),
                    dir,
                )?)
            }
            Fault::Flap => {}
        }
        heal_ns = wall_now().0;
    }
    let stream_end = base + (stream_s * 1e9) as i64;
    feed.wait_exit(Duration::from_nanos(
        (stream_end - wall_now().0).max(0) as u64 + 10_000_000_000,
    ))?;
    std::thread::sleep(Duration::from_millis(200));
    let mut stop_errors = Vec::new();
    for p in [Some(&mut drone), drone2.as_mut()].into_iter().flatten() {
        if p.child.is_some() {
            if let Err(e) = p.stop(Duration::from_secs(10)) {
                stop_errors.push(e.to_string());
            }
        }
    }
    for p in [Some(&mut wc), wc2.as_mut()].into_iter().flatten() {
        if p.child.is_some() {
            if let Err(e) = p.stop(Duration::from_secs(10)) {
                stop_errors.push(e.to_string());
            }
        }
    }
    if !stop_errors.is_empty() {
        bail!("{}", stop_errors.join("; "));
    }
    drop(lab);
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
    Ok(RunData {
        at: Instants {
            base_ns: base,
            fault_ns,
            heal_ns,
        },
        wheelchairs,
        drone_published,
    })
}

// ---------------------------------------------------------------- analysis

/// What one fault did, and whether the bounds held.
#[derive(Debug, Clone, Serialize)]
pub struct FaultReport {
    /// Fault name.
    pub fault: String,
    /// Transport of the drone<->wheelchair link.
    pub transport: String,
    /// Instants (UNIX ns).
    pub at: Instants,
    /// Fault applied -> first non-full decision (ms).
    pub fault_to_degraded_ms: Option<f64>,
    /// Newest drone sample received before the fault -> first non-full decision (ms).
    pub last_drone_to_degraded_ms: Option<f64>,
    /// Heal -> start of a sustained (500 ms) full-fusion stretch (ms).
    pub heal_to_full_ms: Option<f64>,
    /// For restarts of the drone: its first estimate's arrival -> full fusion (ms).
    pub first_estimate_to_full_ms: Option<f64>,
    /// Decisions during the fault, by `mode/verdict`.
    pub during_fault: BTreeMap<String, u64>,
    /// Drone estimates published (status.json of every drone process;
    /// a SIGKILLed drone's count is its last once-a-second status).
    pub drone_published: u64,
    /// Drone estimates received by the wheelchair(s).
    pub drone_received: u64,
    /// Published - received.
    pub drone_lost: i64,
    /// CROSS decisions resting on data older than its deadline.
    pub invariant_violations: u64,
    /// Largest step between consecutive recorded ticks, per wheelchair process.
    pub max_tick_step: Vec<i64>,
    /// The restarted wheelchair's first decisions (`mode/verdict`).
    pub first_after_restart: Vec<String>,
    /// Bounds checked on this fault: name -> held.
    pub checks: BTreeMap<String, bool>,
    /// Failed bounds, explained.
    pub failures: Vec<String>,
}

fn mode_name(m: Mode) -> &'static str {
    match m {
        Mode::Full => "full",
        Mode::SingleSensor => "single",
        Mode::LocalFusion => "local",
        Mode::NoFreshSource => "none",
        Mode::ClockFault => "clock_fault",
    }
}

fn verdict_name(v: Verdict) -> &'static str {
    match v {
        Verdict::Cross => "CROSS",
        Verdict::Wait => "WAIT",
    }
}

fn drone_arrivals(inputs: &[InputEvent]) -> Vec<(i64, crossing_core::policy::Measurement)> {
    inputs
        .iter()
        .filter_map(|e| match e {
            InputEvent::Measurement { now_ns, m } if m.source == Source::DroneCamera => {
                Some((*now_ns, *m))
            }
            _ => None,
        })
        .collect()
}

/// First decision at or after `from` that starts 50 consecutive full ticks.
fn sustained_full(d: &[Decision], from: i64) -> Option<&Decision> {
    let i0 = d.iter().position(|x| x.time.0 >= from)?;
    (i0..d.len().saturating_sub(49))
        .find(|&i| d[i..i + 50].iter().all(|y| y.mode == Mode::Full))
        .map(|i| &d[i])
}

fn ms(ns: i64) -> f64 {
    ns as f64 / 1e6
}

fn analyse(fault: Fault, transport: &str, r: &RunData) -> FaultReport {
    let at = r.at;
    let dl = Deadlines::default();
    let mut checks = BTreeMap::new();
    let mut failures = Vec::new();
    let (d1, in1) = r
        .wheelchairs
        .first()
        .map(|(d, i)| (d.as_slice(), i.as_slice()))
        .unwrap_or((&[], &[]));
    let all_decisions: Vec<&Decision> = r.wheelchairs.iter().flat_map(|(d, _)| d).collect();
    let arrivals: Vec<(i64, crossing_core::policy::Measurement)> = r
        .wheelchairs
        .iter()
        .flat_map(|(_, i)| drone_arrivals(i))
        .collect();

    // Safety invariant.
    let mut violations = 0;
    for d in all_decisions.iter().filter(|d| d.verdict == Verdict::Cross) {
        for s in Source::ALL {
            if let Some(u) = d.used[s] {
                if u.age_ns > dl.of(s) {
                    violations += 1;
                    if failures.len() < 5 {
                        failures.push(format!("CROSS on stale {s} (age {} ns): {d:?}", u.age_ns));
                    }
                }
            }
        }
        if d.used.0.iter().all(Option::is_none) {
            violations += 1;
            failures.push(format!("CROSS without any source: {d:?}"));
        }
    }
    checks.insert("invariant".into(), violations == 0);

    // Decisions never stop.
    let steps: Vec<i64> = r
        .wheelchairs
        .iter()
        .map(|(d, _)| {
            d.windows(2)
                .map(|w| w[1].tick.0 - w[0].tick.0)
                .max()
                .unwrap_or(0)
        })
        .collect();
    let enough = r.wheelchairs.iter().all(|(d, _)| d.len() > 100);
    let gaps_ok = enough && steps.iter().all(|s| *s <= 2);
    if !gaps_ok {
        failures.push(format!(
            "decision gaps: max steps {steps:?} (or too few decisions)"
        ));
    }
    checks.insert("no_decision_gap".into(), gaps_ok);

    // Degradation.
    // Only a degradation caused by the fault counts: before the heal (the
    // end of the stream degrades every run).
    let degraded = d1
        .iter()
        .find(|d| d.time.0 >= at.fault_ns && d.time.0 <= at.heal_ns && d.mode != Mode::Full);
    let fault_to_degraded_ms = degraded
        .filter(|_| fault != Fault::KillWheelchair)
        .map(|d| ms(d.time.0 - at.fault_ns));
    let last_before = drone_arrivals(in1)
        .iter()
        .filter(|(now, _)| *now <= at.fault_ns + 20_000_000)
        .map(|(_, m)| m.time.0)
        .max();
    let mut last_drone_to_degraded_ms = None;
    if fault.cuts_drone_off() {
        let ok = match last_before {
            Some(reference) => {
                let first = d1
                    .iter()
                    .find(|d| d.time.0 > reference && d.mode != Mode::Full);
                match first {
                    Some(d) => {
                        last_drone_to_degraded_ms = Some(ms(d.time.0 - reference));
                        d.time.0 <= reference + DRONE_DEADLINE_NS + TICK_NS
                    }
                    None => false,
                }
            }
            None => false,
        };
        if !ok {
            failures.push(format!(
                "degraded mode not within deadline + 1 tick of the last drone sample \
                 ({last_drone_to_degraded_ms:?} ms)"
            ));
        }
        checks.insert("degraded_in_time".into(), ok);
    }

    // Recovery.
    let last_d: &[Decision] = r
        .wheelchairs
        .last()
        .map(|(d, _)| d.as_slice())
        .unwrap_or(&[]);
    let full = sustained_full(last_d, at.heal_ns);
    let heal_to_full_ms = full.map(|d| ms((d.time.0 - at.heal_ns).max(0)));
    let mut first_estimate_to_full_ms = None;
    if fault == Fault::KillDrone {
        let first_epoch = arrivals.first().map(|(_, m)| m.epoch);
        let first_new = arrivals
            .iter()
            .find(|(_, m)| Some(m.epoch) != first_epoch)
            .copied();
        if let (Some((arrived, m)), Some(_)) = (first_new, full) {
            let from = arrived.max(m.time.0);
            first_estimate_to_full_ms =
                sustained_full(last_d, from).map(|d| ms((d.time.0 - from).max(0)));
        }
    }
    if fault.recovery_bounded() {
        let v = if fault == Fault::KillDrone {
            first_estimate_to_full_ms
        } else {
            heal_to_full_ms
        };
        let ok = v.is_some_and(|v| v <= ms(RECOVERY_BOUND_NS));
        if !ok {
            failures.push(format!("full fusion not within 1 s: {v:?} ms"));
        }
        checks.insert("recovered_within_1s".into(), ok);
    } else if fault != Fault::Loss(60) {
        // 60 % loss is measured, not bounded: it may stall past the run.
        let ok = full.is_some();
        if !ok {
            failures.push("full fusion never resumed".into());
        }
        checks.insert("recovered".into(), ok);
    }

    // The restarted wheelchair starts by waiting.
    let mut first_after_restart = Vec::new();
    if fault == Fault::KillWheelchair {
        let ok = match r.wheelchairs.get(1) {
            Some((d2, in2)) => {
                first_after_restart = d2
                    .iter()
                    .take(12)
                    .map(|d| format!("{}/{}", mode_name(d.mode), verdict_name(d.verdict)))
                    .collect();
                let first_input = in2
                    .iter()
                    .filter_map(|e| match e {
                        InputEvent::Measurement { now_ns, .. } => Some(*now_ns),
                        _ => None,
                    })
                    .min()
                    .unwrap_or(i64::MAX);
                let starts_waiting = d2.first().is_some_and(|d| d.verdict == Verdict::Wait);
                let no_early_cross = d2
                    .iter()
                    .filter(|d| d.time.0 < first_input)
                    .all(|d| d.verdict == Verdict::Wait);
                let unsourced_wait = d2
                    .iter()
                    .filter(|d| d.used.0.iter().all(Option::is_none))
                    .all(|d| d.verdict == Verdict::Wait);
                starts_waiting && no_early_cross && unsourced_wait
            }
            None => false,
        };
        if !ok {
            failures.push(format!(
                "restarted wheelchair did not start by waiting: {first_after_restart:?}"
            ));
        }
        checks.insert("restart_waits_until_fresh".into(), ok);
    }

    let mut during_fault = BTreeMap::new();
    for d in all_decisions
        .iter()
        .filter(|d| d.time.0 >= at.fault_ns && d.time.0 < at.heal_ns)
    {
        *during_fault
            .entry(format!("{}/{}", mode_name(d.mode), verdict_name(d.verdict)))
            .or_insert(0) += 1;
    }
    let drone_published: u64 = r.drone_published.iter().sum();
    let drone_received = arrivals.len() as u64;
    FaultReport {
        fault: fault.name(),
        transport: transport.into(),
        at,
        fault_to_degraded_ms,
        last_drone_to_degraded_ms,
        heal_to_full_ms,
        first_estimate_to_full_ms,
        during_fault,
        drone_published,
        drone_received,
        drone_lost: drone_published as i64 - drone_received as i64,
        invariant_violations: violations,
        max_tick_step: steps,
        first_after_restart,
        checks,
        failures,
    }
}

// ---------------------------------------------------------------- report

fn opt(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{v:.0}"))
}

/// The report as a markdown table.
pub fn markdown(reports: &[FaultReport]) -> String {
    let mut t = String::from(
        "| fault | link | fault→degraded (ms) | last drone sample→degraded (ms) | heal→full (ms) | \
         decisions during fault (mode/verdict) | drone published / received / lost | \
         invariant | bounds |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in reports {
        let heal = match r.first_estimate_to_full_ms {
            Some(v) => format!("{} ({v:.0} from first estimate)", opt(r.heal_to_full_ms)),
            None => opt(r.heal_to_full_ms),
        };
        let during: Vec<String> = r
            .during_fault
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        let bounds: Vec<String> = r
            .checks
            .iter()
            .map(|(k, v)| format!("{k} {}", if *v { "ok" } else { "FAIL" }))
            .collect();
        t += &format!(
            "| {} | {} | {} | {} | {} | {} | {} / {} / {} | {} | {} |\n",
            r.fault,
            r.transport,
            opt(r.fault_to_degraded_ms),
            opt(r.last_drone_to_degraded_ms),
            heal,
            during.join(", "),
            r.drone_published,
            r.drone_received,
            r.drone_lost,
            if r.invariant_violations == 0 {
                "holds".to_string()
            } else {
                format!("{} VIOLATIONS", r.invariant_violations)
            },
            bounds.join(", "),
        );
    }
    for r in reports.iter().filter(|r| !r.first_after_restart.is_empty()) {
        t += &format!(
            "\n{} ({}): the restarted wheelchair's first decisions: {}\n",
            r.fault,
            r.transport,
            r.first_after_restart.join(", ")
        );
    }
    t
}

const FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

fn fonts() -> bool {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ONCE.get_or_init(|| match std::fs::read(FONT) {
        Ok(bytes) => {
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, bytes)
                .is_ok()
        }
        Err(_) => {
            tracing::warn!("{FONT} not found: timeline without labels");
            false
        }
    })
}

/// One timeline panel: title, y range, points.
type Panel<'a> = (&'a str, f64, Vec<(f64, f64)>);
/// Danger, verdict and mode over time, the fault shaded.
fn timeline(path: &Path, r: &FaultReport, data: &RunData) -> Result<()> {
    use plotters::prelude::*;
    let labels = fonts();
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing {}: {e}", path.display());
    let root = BitMapBackend::new(path, (1100, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let t = |ns: i64| (ns - r.at.base_ns) as f64 / 1e9;
    let decisions: Vec<&Decision> = data.wheelchairs.iter().flat_map(|(d, _)| d).collect();
    let t0 = decisions.first().map_or(0.0, |d| t(d.time.0)).min(0.0);
    let t1 = decisions.last().map_or(1.0, |d| t(d.time.0)).max(t0 + 1.0);
    let panels = root.split_evenly((3, 1));
    let fault = (t(r.at.fault_ns), t(r.at.heal_ns));
    let max_danger = decisions
        .iter()
        .filter_map(|d| d.danger.level())
        .fold(1.0f64, f64::max)
        .min(5.0)
        * 1.1;
    let specs: [Panel; 3] = [
        (
            "danger (decision)",
            max_danger,
            decisions
                .iter()
                .filter_map(|d| d.danger.level().map(|g| (t(d.time.0), g.min(max_danger))))
                .collect(),
        ),
        (
            "verdict (1 = WAIT)",
            1.2,
            decisions
                .iter()
                .map(|d| (t(d.time.0), f64::from(u8::from(d.verdict == Verdict::Wait))))
                .collect(),
        ),
        (
            "mode (0 full, 1 single, 2 local, 3 none)",
            3.3,
            decisions
                .iter()
                .map(|d| (t(d.time.0), f64::from(d.mode.code())))
                .collect(),
        ),
    ];
    for (i, (panel, (name, ymax, pts))) in panels.iter().zip(specs).enumerate() {
        let mut b = ChartBuilder::on(panel);
        b.margin(8).x_label_area_size(30).y_label_area_size(45);
        if labels {
            let cap = if i == 0 {
                format!("{} over {} (fault shaded) — {}", r.fault, r.transport, name)
            } else {
                name.to_string()
            };
            b.caption(cap, ("sans-serif", 16));
        }
        let mut c = b
            .build_cartesian_2d(t0..t1, -0.1..ymax)
            .map_err(|e| err(&e))?;
        if labels {
            c.configure_mesh()
                .x_desc("t (s, stream time)")
                .draw()
                .map_err(|e| err(&e))?;
        } else {
            c.configure_mesh()
                .x_labels(0)
                .y_labels(0)
                .draw()
                .map_err(|e| err(&e))?;
        }
        c.draw_series(std::iter::once(Rectangle::new(
            [(fault.0, -0.1), (fault.1, ymax)],
            RED.mix(0.15).filled(),
        )))
        .map_err(|e| err(&e))?;
        // Break the line where the wheelchair was not deciding.
        let mut seg: Vec<(f64, f64)> = Vec::new();
        let colour = [BLUE, BLACK, RGBColor(0, 140, 0)][i];
        for p in pts {
            if seg.last().is_some_and(|l| p.0 - l.0 > 0.05) {
                c.draw_series(LineSeries::new(
                    std::mem::take(&mut seg),
                    colour.stroke_width(2),
                ))
                .map_err(|e| err(&e))?;
            }
            seg.push(p);
        }
        c.draw_series(LineSeries::new(seg, colour.stroke_width(2)))
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

// ---------------------------------------------------------------- matrix

fn matrix(a: &Args) -> Result<Vec<(Fault, String)>> {
    let t = a.transport.as_str();
    if t != "tcp" && t != "udp" {
        bail!("--transport must be tcp or udp, not {t}");
    }
    if a.fault.is_empty() {
        let other = if t == "tcp" { "udp" } else { "tcp" };
        let mut m: Vec<(Fault, String)> = Fault::ALL.iter().map(|f| (*f, t.to_string())).collect();
        m.push((Fault::Loss(60), other.to_string()));
        return Ok(m);
    }
    a.fault
        .iter()
        .map(|f| {
            let (name, tr) = f.split_once('@').unwrap_or((f.as_str(), t));
            if tr != "tcp" && tr != "udp" {
                bail!("transport of `{f}` must be tcp or udp");
            }
            Ok((Fault::parse(name)?, tr.to_string()))
        })
        .collect()
}

fn run_matrix(a: &Args) -> Result<()> {
    let cases = matrix(a)?;
    if !nix_is_root() {
        bail!("faultlab needs root (network namespaces, nft, tc)");
    }
    let stale = cleanup_stale(false)?;
    if stale > 0 {
        eprintln!("faultlab: deleted {stale} stale namespace(s)");
    }
    std::fs::create_dir_all(&a.out)?;
    let t0 = Instant::now();
    let mut reports = Vec::new();
    for (n, (fault, tr)) in cases.iter().enumerate() {
        check_abort()?;
        let label = format!("{}-{tr}", fault.name());
        let dir = a.out.join(&label);
        let _ = std::fs::remove_dir_all(&dir);
        eprintln!("faultlab: {label} ...");
        let data = run_one(n, *fault, tr, &dir).with_context(|| format!("fault {label}"))?;
        let rep = analyse(*fault, tr, &data);
        if let Err(e) = timeline(&a.out.join(format!("{label}.png")), &rep, &data) {
            eprintln!("faultlab: timeline of {label}: {e:#}");
        }
        eprintln!(
            "faultlab: {label}: degraded {:?} ms, full again {:?} ms, failures {:?}",
            rep.fault_to_degraded_ms, rep.heal_to_full_ms, rep.failures
        );
        reports.push(rep);
    }
    let elapsed = t0.elapsed().as_secs_f64();
    let leftover: Vec<String> = netns_list()?
        .into_iter()
        .filter(|n| n.starts_with(&format!("{NS_PREFIX}{}-", std::process::id())))
        .collect();
    let md = format!(
        "# Fault laboratory\n\nSynthetic steady car (3 m, standing); fault at stream t = {FAULT_AT_S} s; \
         matrix ran in {elapsed:.1} s.\n\n{}",
        markdown(&reports)
    );
    println!("{md}");
    std::fs::write(a.out.join("report.md"), &md)?;
    let json = serde_json::json!({
        "event": "faultlab_report",
        "elapsed_s": elapsed,
        "leftover_namespaces": leftover,
        "faults": reports,
    });
    std::fs::write(a.out.join("report.json"), serde_json::to_vec_pretty(&json)?)?;
    if a.json {
        crate::event(json);
    }
    Ok(())
}

fn nix_is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("Uid:"))
                .and_then(|l| l.split_whitespace().nth(2).map(|u| u == "0"))
        })
        .unwrap_or(false)
}
