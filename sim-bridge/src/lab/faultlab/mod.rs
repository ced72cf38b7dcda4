//! `sim-bridge faultlab`: the network-fault laboratory command. The one
//! place where the fault harness lives (`crossing_tests::netlab` and the
//! `faultlab` integration test only invoke this command and read its JSON
//! report).
//!
//! **What it is for:** running the real `wheelchair` and `drone` binaries,
//! each in its own network namespace, joined by a veth pair that carries
//! Zenoh between them (the drone connects to the wheelchair's address over
//! tcp or udp), fed by a third namespace (this binary serving a
//! [`feed`]) over two more veth pairs, and injecting one fault per run on
//! the drone<->wheelchair link only ([`faults`]: partitions, random loss,
//! a bandwidth limit, flapping, killing/restarting either agent), each with
//! its parameters, start and length, repeated `--repeat N` times. From the
//! agents' own recordings it decides every bound ([`analysis`]), and writes
//! per run a markdown row, a JSON report and a PNG timeline, and per fault
//! the distribution over repeats as markdown, JSON, CSV and a PNG
//! ([`report`]). docs/faultlab.md walks through an experiment.
//!
//! **What it is not:** a network emulator (no netem on this kernel: no
//! delay or reordering is faked), nor a traffic generator towards anything
//! but its own namespaces ([`lab`]). Needs root (CAP_NET_ADMIN, `ip`,
//! `nft`, `tc`).
//!
//! **Cleanup:** every namespace is named `cfl-<pid>-<role>`; a guard's Drop
//! kills the processes inside and deletes the namespaces (also on error and
//! on SIGINT/SIGTERM), and each run first deletes stale `cfl-*` namespaces
//! whose owning process is gone.

use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context, Result};
use crossing_net::session::NetArgs;

pub mod analysis;
pub mod faults;
pub mod feed;
pub mod lab;
pub mod one_run;
pub mod report;

use faults::{Fault, FaultKind};
use feed::{Feed, FeedSpec};

/// `sim-bridge faultlab` options.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Named faults to run, `name[@tcp|@udp]` (repeatable; default,
    /// without any fault option: the whole matrix over `--transport`, plus
    /// loss60 over another transport). Names: partition, partition_oneway,
    /// loss10, loss30, loss60, bw64k, kill_drone, kill_wheelchair, flap.
    #[arg(long, value_name = "NAME[@TRANSPORT]")]
    pub fault: Vec<FaultArg>,
    /// A random-loss fault of this many percent, both directions (1-100).
    #[arg(long, value_name = "PCT", value_parser = loss_pct)]
    pub loss: Option<u8>,
    /// A bandwidth-limit fault: token bucket of this many kbit/s (8-1000000).
    #[arg(long, value_name = "KBIT", value_parser = bandwidth_kbit)]
    pub bandwidth: Option<u32>,
    /// A partition (both ways) of this many seconds (0.1-60).
    #[arg(long, value_name = "S", value_parser = partition_s)]
    pub partition: Option<f64>,
    /// A flapping link with this period (ms, 100-10000): down half, up half.
    #[arg(long, value_name = "MS", value_parser = flap_period_ms)]
    pub flap_period: Option<u32>,
    /// Stream time of every fault's start (s, 0.5-60; default 3).
    #[arg(long, value_name = "S", value_parser = fault_at_s)]
    pub fault_at: Option<f64>,
    /// Length of every fault (s, 0.1-60; default: the fault's own).
    #[arg(long, value_name = "S", value_parser = fault_for_s)]
    pub fault_for: Option<f64>,
    /// Transport of the drone<->wheelchair link: tcp, udp, or tls (mutual
    /// TLS with deny-by-default access control on every link of the run,
    /// certificates made fresh by `crossing-deploy`); quic is refused.
    #[arg(long, value_name = "tcp|udp|tls", default_value = "tcp")]
    pub transport: Transport,
    /// What the agents are fed: passing or braking (the simulator's
    /// moving-car scenes), steady (a standing car: staleness only), or a
    /// recorded FILE.csv.
    #[arg(
        long,
        value_name = "passing|braking|steady|FILE.csv",
        default_value = "passing"
    )]
    pub feed: FeedSpec,
    /// Seed of a scene feed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Run the drone with its clock this far ahead (ms, -10000..=10000;
    /// the drone's test-only `--test-clock-offset-ms`): the report then
    /// holds the wheelchair's offset estimates against it, and the bound
    /// `clock_within_2ms` applies.
    #[arg(long, value_name = "MS", allow_negative_numbers = true, value_parser = clock_offset_ms)]
    pub drone_clock_offset_ms: Option<i64>,
    /// Run every fault this many times (1-50); the summary gives the
    /// distribution over the repeats.
    #[arg(long, default_value_t = 1, value_parser = repeats)]
    pub repeat: u32,
    /// Report directory (report.md, report.json, summary.csv, repeats.png,
    /// <fault>.png, the agents' recordings).
    #[arg(long, value_name = "DIR", default_value = "faultlab-report")]
    pub out: PathBuf,
    /// Print the report as one JSON line (`"event": "faultlab_report"`) on stdout.
    #[arg(long)]
    pub json: bool,
    /// Only delete stale `cfl-*` namespaces (those whose faultlab process is
    /// gone) and the processes inside them, then exit.
    #[arg(long)]
    pub cleanup: bool,
    /// (internal) Publish the feed and exit.
    #[arg(long, hide = true)]
    pub serve_feed: bool,
    /// (internal, with --serve-feed) Length of the stream (s).
    #[arg(long, hide = true, default_value_t = 12.0)]
    pub feed_duration: f64,
    /// (internal, with --serve-feed) Lead before the first sample (ms).
    #[arg(long, hide = true, default_value_t = 1500)]
    pub feed_lead_ms: u64,
    #[command(flatten)]
    pub net: NetArgs,
}

/// Runs the command.
pub async fn run(a: Args) -> Result<()> {
    if a.serve_feed {
        let samples = Feed::new(a.feed.clone(), a.seed).samples(a.feed_duration)?;
        return crate::feed::replay::publish_streams(&a.net, &samples, 1.0, a.feed_lead_ms, None)
            .await;
    }
    if a.cleanup {
        let n = lab::cleanup_stale(false)?;
        eprintln!("deleted {n} stale namespace(s)");
        return Ok(());
    }
    // Every parameter is checked before anything is built.
    let plan = plan(&a)?;
    let mut task = tokio::task::spawn_blocking(move || run_plan(&a, &plan));
    let mut sigterm = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())?;
    tokio::select! {
        r = &mut task => return r.map_err(|e| anyhow!("faultlab task: {e}"))?,
        _ = tokio::signal::ctrl_c() => {}
        _ = sigterm.recv() => {}
    }
    one_run::ABORT.store(true, Ordering::SeqCst);
    // The guards clean up as the task unwinds; bounded.
    let _ = tokio::time::timeout(Duration::from_secs(20), task).await;
    bail!("faultlab interrupted (namespaces and processes cleaned up)")
}

/// What to run: faults with their transports, the feed, the repeats.
#[derive(Debug)]
pub struct Plan {
    cases: Vec<(Fault, Transport)>,
    feed: Feed,
    repeat: u32,
    drone_clock_offset_ms: Option<i64>,
}

/// The transport of the drone<->wheelchair link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transport {
    /// Zenoh over TCP.
    Tcp,
    /// Zenoh over UDP.
    Udp,
    /// Zenoh over TCP with mutual TLS and deny-by-default access control.
    Tls,
}

impl Transport {
    /// The endpoint scheme (`tcp`, `udp`, `tls`).
    pub fn as_str(self) -> &'static str {
        match self {
            Transport::Tcp => "tcp",
            Transport::Udp => "udp",
            Transport::Tls => "tls",
        }
    }
}

impl std::str::FromStr for Transport {
    type Err = anyhow::Error;
    fn from_str(t: &str) -> Result<Transport> {
        match t {
            "tcp" => Ok(Transport::Tcp),
            "udp" => Ok(Transport::Udp),
            "tls" => Ok(Transport::Tls),
            // QUIC would use the same certificates as tls, but the
            // laboratory's faults (nftables on TCP/UDP port 7447) are not
            // checked against it: refused, not faked.
            "quic" => bail!(
                "transport quic is not supported by the fault laboratory yet: use tcp, udp or tls"
            ),
            _ => bail!("transport must be tcp, udp, tls or quic, not `{t}`"),
        }
    }
}

/// A `--fault` value: a named fault of the matrix, optionally on its own
/// transport (`loss30@udp`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultArg {
    /// The fault.
    pub kind: FaultKind,
    /// Its transport; `None`: `--transport`'s.
    pub transport: Option<Transport>,
}

impl std::str::FromStr for FaultArg {
    type Err = anyhow::Error;
    fn from_str(f: &str) -> Result<FaultArg> {
        let (name, tr) = match f.split_once('@') {
            Some((n, t)) => (n, Some(t.parse().map_err(|e| anyhow!("--fault {f}: {e}"))?)),
            None => (f, None),
        };
        Ok(FaultArg {
            kind: FaultKind::parse(name)?,
            transport: tr,
        })
    }
}

// The option parsers: each checks its range with [`faults`]' checks, whose
// errors name the option and the range.

/// A number of the option's type.
fn number<T: std::str::FromStr>(s: &str) -> Result<T>
where
    T::Err: std::fmt::Display,
{
    s.parse().map_err(|e| anyhow!("`{s}`: {e}"))
}
fn loss_pct(s: &str) -> Result<u8> {
    faults::check_loss(number(s)?)
}
fn bandwidth_kbit(s: &str) -> Result<u32> {
    faults::check_bandwidth(number(s)?)
}
fn partition_s(s: &str) -> Result<f64> {
    faults::check_for("--partition", number(s)?)
}
fn flap_period_ms(s: &str) -> Result<u32> {
    faults::check_flap_period(number(s)?)
}
fn fault_at_s(s: &str) -> Result<f64> {
    faults::check_at(number(s)?)
}
fn fault_for_s(s: &str) -> Result<f64> {
    faults::check_for("--fault-for", number(s)?)
}
fn repeats(s: &str) -> Result<u32> {
    faults::check_repeat(number(s)?)
}
fn clock_offset_ms(s: &str) -> Result<i64> {
    let ms: i64 = number(s)?;
    if !(-10_000..=10_000).contains(&ms) {
        bail!("--drone-clock-offset-ms must be within -10000..=10000, not {ms}");
    }
    Ok(ms)
}

/// Checks every option and lists the runs.
pub fn plan(a: &Args) -> Result<Plan> {
    let t = a.transport;
    let timed = |kind: FaultKind| {
        let mut f = Fault::standard(kind);
        if let Some(at) = a.fault_at {
            f.at_s = at;
        }
        if let Some(len) = a.fault_for {
            f.for_s = len;
        }
        f
    };
    let mut cases: Vec<(Fault, Transport)> = Vec::new();
    if let Some(pct) = a.loss {
        cases.push((timed(FaultKind::Loss { pct }), t));
    }
    if let Some(kbit) = a.bandwidth {
        cases.push((timed(FaultKind::Bandwidth { kbit }), t));
    }
    if let Some(s) = a.partition {
        let mut f = timed(FaultKind::Partition);
        f.for_s = s;
        cases.push((f, t));
    }
    if let Some(period_ms) = a.flap_period {
        let f = timed(FaultKind::Flap { period_ms });
        if f64::from(period_ms) / 1e3 > f.for_s {
            bail!(
                "--flap-period {period_ms} ms is longer than the fault ({} s): not one flap",
                f.for_s
            );
        }
        cases.push((f, t));
    }
    for f in &a.fault {
        cases.push((timed(f.kind), f.transport.unwrap_or(t)));
    }
    if cases.is_empty() {
        cases = FaultKind::MATRIX.iter().map(|k| (timed(*k), t)).collect();
        let other = if t == Transport::Tcp {
            Transport::Udp
        } else {
            Transport::Tcp
        };
        cases.push((timed(FaultKind::Loss { pct: 60 }), other));
    }
    Ok(Plan {
        cases,
        feed: Feed::new(a.feed.clone(), a.seed),
        repeat: a.repeat,
        drone_clock_offset_ms: a.drone_clock_offset_ms,
    })
}

fn run_plan(a: &Args, plan: &Plan) -> Result<()> {
    if !is_root() {
        bail!("faultlab needs root (network namespaces, nft, tc)");
    }
    let stale = lab::cleanup_stale(false)?;
    if stale > 0 {
        eprintln!("faultlab: deleted {stale} stale namespace(s)");
    }
    std::fs::create_dir_all(&a.out)?;
    let t0 = Instant::now();
    let mut reports = Vec::new();
    let feed_label = plan.feed.label();
    let mut n = 0;
    for (fault, tr) in &plan.cases {
        for rep in 0..plan.repeat {
            one_run::check_abort()?;
            let tr = tr.as_str();
            let mut label = format!("{}-{tr}", fault.name());
            if plan.repeat > 1 {
                label += &format!("-r{rep}");
            }
            let dir = a.out.join(&label);
            let _ = std::fs::remove_dir_all(&dir);
            eprintln!("faultlab: {label} ({feed_label}) ...");
            let data = one_run::run_one(n, fault, tr, &plan.feed, plan.drone_clock_offset_ms, &dir)
                .with_context(|| format!("fault {label}"))?;
            n += 1;
            let rep = analysis::analyse(fault, tr, rep, &feed_label, &data);
            if let Err(e) = report::timeline(&a.out.join(format!("{label}.png")), &rep, &data) {
                eprintln!("faultlab: timeline of {label}: {e:#}");
            }
            eprintln!(
                "faultlab: {label}: degraded {:?} ms, recovered {:?} ms, unsafe CROSS {:?}, failures {:?}",
                rep.fault_to_degraded_ms, rep.time_to_recover_ms, rep.unsafe_cross, rep.failures
            );
            reports.push(rep);
        }
    }
    let elapsed = t0.elapsed().as_secs_f64();
    let leftover: Vec<String> = lab::netns_list()?
        .into_iter()
        .filter(|n| n.starts_with(&format!("{}{}-", lab::NS_PREFIX, std::process::id())))
        .collect();
    let summary = report::summarise(&reports);
    let md = format!(
        "# Fault laboratory\n\nFeed: {feed_label}; {} run(s) in {elapsed:.1} s.\n\n## Over repeats\n\n{}\n## Every run\n\n{}",
        reports.len(),
        report::summary_markdown(&summary),
        report::markdown(&reports)
    );
    println!("{md}");
    std::fs::write(a.out.join("report.md"), &md)?;
    std::fs::write(a.out.join("summary.csv"), report::summary_csv(&summary))?;
    if let Err(e) = report::repeats_plot(&a.out.join("repeats.png"), &summary, &reports) {
        eprintln!("faultlab: repeats plot: {e:#}");
    }
    let json = serde_json::json!({
        "event": "faultlab_report",
        "elapsed_s": elapsed,
        "feed": feed_label,
        "repeat": plan.repeat,
        "leftover_namespaces": leftover,
        "summary": summary,
        "faults": reports,
    });
    std::fs::write(a.out.join("report.json"), serde_json::to_vec_pretty(&json)?)?;
    if a.json {
        crate::event(json);
    }
    Ok(())
}

fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("Uid:"))
                .and_then(|l| l.split_whitespace().nth(2).map(|u| u == "0"))
        })
        .unwrap_or(false)
}
