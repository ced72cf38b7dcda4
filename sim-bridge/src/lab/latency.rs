//! `sim-bridge latency`: how long from the drone's publication of an
//! estimate to the wheelchair's decision that includes it, over loopback,
//! beside the floor set by a bare Zenoh publish -> subscribe of the same
//! payload size between two processes.
//!
//! The wheelchair and the drone run as child processes (the real binaries,
//! found next to this one). This process plays the drone's camera driver,
//! listens to the drone's estimates (their `published_ns` is the start of
//! the measured interval) and to the decisions (arrival is the end). All
//! processes share this machine's clock.
//!
//! With `--tls-dir DIR` (Zenoh files from `crossing-deploy zenoh-config`
//! for identities `wheelchair`, `drone` and `sim-bridge`, with `--prefix`
//! the prefix they were made for) the same path is measured a second time
//! over mutual TLS with access control, in the same run, and the ratio of
//! the two p99s is printed.
//!
//! Then the veto phase ([`super::veto_latency`], `--veto-trials`, over TCP
//! and with `--tls-dir` over mutual TLS): from a dangerous sample's put,
//! and from its arrival at the wheelchair, to the WAIT it causes, beside
//! the same floor.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{anyhow, bail, Context, Result};
use crossing_core::Source;
use crossing_net::session::{process_epoch, wall_now, NetArgs};
use crossing_proc::{Proc, Spec};
use crossing_wire::wire::{self, DecisionMsg, DistanceEstimate};
use zenoh::qos::{CongestionControl, Priority};

use super::veto_latency;

/// `sim-bridge latency` options.
#[derive(Debug, clap::Args)]
pub struct LatencyArgs {
    /// Samples to measure in each of the two runs.
    #[arg(long, default_value_t = 2000)]
    samples: usize,
    /// Samples per second.
    #[arg(long, default_value_t = 100.0)]
    rate: f64,
    /// Veto trials in each transport (0: no veto phase): a car at 0.3 m
    /// from the own camera or the RSU while the wheelchair says CROSS.
    #[arg(long, default_value_t = 100)]
    veto_trials: usize,
    /// First of fourteen consecutive loopback ports to use.
    #[arg(long, default_value_t = 17600)]
    base_port: u16,
    /// Also measure over mutual TLS with the Zenoh files in this directory
    /// (`wheelchair.json5`, `drone.json5`, `sim-bridge.json5`).
    #[arg(long, value_name = "DIR")]
    tls_dir: Option<PathBuf>,
    /// Key prefix (must be the one the --tls-dir files were made for).
    #[arg(long)]
    prefix: Option<String>,
}

/// `sim-bridge probe-pub` options (the floor's publishing process).
#[derive(Debug, clap::Args)]
pub struct ProbePubArgs {
    #[command(flatten)]
    net: NetArgs,
    /// Probes to send.
    #[arg(long)]
    count: usize,
    /// Probes per second.
    #[arg(long)]
    rate: f64,
    /// Payload size in bytes (at least 8: the send time).
    #[arg(long)]
    size: usize,
    /// Wait this long before the first probe (ms).
    #[arg(long, default_value_t = 1000)]
    lead_ms: u64,
}

pub(crate) const PROBE_KEY: &str = "latency/probe";

/// Publishes timestamped probes.
pub async fn probe_pub(a: ProbePubArgs) -> Result<()> {
    let session = a.net.open().await?;
    let publisher = session
        .declare_publisher(PROBE_KEY)
        .congestion_control(CongestionControl::Drop)
        .priority(Priority::RealTime)
        .express(true)
        .await
        .map_err(|e| anyhow!("{e}"))?;
    tokio::time::sleep(Duration::from_millis(a.lead_ms)).await;
    let period = Duration::from_secs_f64(1.0 / a.rate);
    for _ in 0..a.count {
        let mut payload = vec![0u8; a.size.max(8)];
        payload[..8].copy_from_slice(&wall_now().0.to_le_bytes());
        publisher.put(payload).await.map_err(|e| anyhow!("{e}"))?;
        tokio::time::sleep(period).await;
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
    let _ = session.close().await;
    Ok(())
}

fn sibling(name: &str) -> Result<PathBuf> {
    let exe = std::env::current_exe()?;
    let p = exe.with_file_name(name);
    if !p.exists() {
        bail!(
            "{} not found: build the workspace first (cargo build --release)",
            p.display()
        );
    }
    Ok(p)
}

/// A sibling binary as a supervised child (logs discarded; killed on drop).
pub(crate) fn spawn(bin: &str, args: &[String]) -> Result<Proc> {
    Proc::spawn(Spec::new(bin, &sibling(bin)?).args(args))
        .with_context(|| format!("starting {bin}"))
}

fn net(listen: u16, connect: &[u16], prefix: &str) -> NetArgs {
    net_on("tcp", None, listen, connect, prefix)
}

pub(crate) fn net_on(
    scheme: &str,
    config: Option<PathBuf>,
    listen: u16,
    connect: &[u16],
    prefix: &str,
) -> NetArgs {
    NetArgs {
        mode: crossing_net::session::ZenohMode::Peer,
        listen: vec![format!("{scheme}/127.0.0.1:{listen}")],
        connect: connect
            .iter()
            .map(|p| format!("{scheme}/127.0.0.1:{p}"))
            .collect(),
        zenoh_config: config,
        multicast: false,
        prefix: prefix.into(),
    }
}

fn net_args(n: &NetArgs) -> Vec<String> {
    let mut v = vec!["--prefix".into(), n.prefix.clone()];
    if let Some(c) = &n.zenoh_config {
        v.extend(["--zenoh-config".into(), c.display().to_string()]);
    }
    for l in &n.listen {
        v.extend(["--listen".into(), l.clone()]);
    }
    for c in &n.connect {
        v.extend(["--connect".into(), c.clone()]);
    }
    v
}

/// A child's arguments: `head` (its subcommand and own options), then the
/// network options of a peer on `scheme` listening on `listen` and
/// connecting to `connect`, with the Zenoh file `config`.
pub(crate) fn agent_args(
    head: &[&str],
    scheme: &str,
    config: Option<PathBuf>,
    listen: u16,
    connect: &[u16],
    prefix: &str,
) -> Vec<String> {
    let mut v: Vec<String> = head.iter().map(|s| s.to_string()).collect();
    v.extend(net_args(&net_on(scheme, config, listen, connect, prefix)));
    v
}

/// p50, p99, max in microseconds.
pub(crate) fn percentiles(mut v: Vec<f64>) -> Option<(f64, f64, f64)> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    Some((at(0.5), at(0.99), *v.last().unwrap_or(&0.0)))
}

/// Prints one row of percentiles (µs); returns its p99.
fn row(name: &str, v: &[f64]) -> Option<f64> {
    match percentiles(v.to_vec()) {
        Some((p50, p99, max)) => {
            println!(
                "{name:<52} n={:>5}  p50 {p50:>8.1} us  p99 {p99:>8.1} us  max {max:>8.1} us",
                v.len()
            );
            Some(p99)
        }
        None => {
            println!("{name:<52} no samples received");
            None
        }
    }
}

/// Prints the floor's, the system's and (with TLS) the mutual-TLS system's
/// percentiles, and their p99 ratios against the targets.
fn print_figures(size_line: &str, floor: &[f64], plain: &[f64], tls: Option<&[f64]>) {
    println!("{size_line}, loopback");
    let f99 = row("bare zenoh pub -> sub, TCP (floor)", floor);
    let s99 = row("drone publish -> wheelchair decision, TCP", plain);
    if let (Some(f), Some(s)) = (f99, s99) {
        println!(
            "p99 ratio system / floor: {:.2}x (target < 3x; p99 target < 2000 us)",
            s / f
        );
    }
    if let Some(t) = tls {
        let t99 = row("drone publish -> wheelchair decision, mTLS+ACL", t);
        if let (Some(s), Some(t)) = (s99, t99) {
            println!(
                "p99 ratio mutual TLS / TCP: {:.2}x (target <= 1.5x; p99 target < 2000 us)",
                t / s
            );
        }
    }
}

/// Runs the benchmark and prints its figures.
pub async fn run(a: LatencyArgs) -> Result<()> {
    let p = a.base_port;
    let prefix = a
        .prefix
        .clone()
        .unwrap_or_else(|| format!("latency{}", std::process::id()));
    let probe = DistanceEstimate {
        source: Source::DroneCamera,
        epoch: 1,
        seq: 0,
        time_ns: 0,
        published_ns: 0,
        distance: 2.0,
        rates: Some((0.3, 0.0)),
        detection: None,
        observed: crossing_core::policy::Observed::Car,
    };
    let size = wire::encode(&probe).len();

    // 1. The floor: bare Zenoh between two processes.
    let floor = bare_zenoh(p, &prefix, a.samples, a.rate, size).await?;

    // 2. The system: drone process -> wheelchair process -> this process.
    let size_line = format!(
        "payload {size} bytes, {} samples at {} Hz",
        a.samples, a.rate
    );
    let plain = system(&a, probe, "tcp", None, p + 4, &prefix).await?;
    let tls = match &a.tls_dir {
        Some(d) => {
            let f = |n: &str| Some(d.join(format!("{n}.json5")));
            let files = (f("sim-bridge"), f("wheelchair"), f("drone"));
            Some(system(&a, probe, "tls", Some(files), p + 7, &prefix).await?)
        }
        None => None,
    };

    print_figures(&size_line, &floor, &plain, tls.as_deref());
    if a.veto_trials > 0 {
        let v = veto_latency::measure(a.veto_trials, "tcp", (None, None), p + 10, &prefix).await?;
        print_veto("TCP", &v);
        if let Some(d) = &a.tls_dir {
            let f = |n: &str| Some(d.join(format!("{n}.json5")));
            let files = (f("sim-bridge"), f("wheelchair"));
            let v = veto_latency::measure(a.veto_trials, "tls", files, p + 12, &prefix).await?;
            print_veto("mTLS+ACL", &v);
        }
    }
    Ok(())
}

/// Prints one transport's veto trials: how many ended in WAIT, and the
/// intervals from the sample's put and from its arrival at the wheelchair
/// (the floor above is one put -> receive hop).
fn print_veto(transport: &str, v: &veto_latency::VetoRun) {
    println!(
        "veto trials over {transport}: {}, ended in WAIT: {}, CROSS on a dangerous sample: {} \
         (a car at {} m from the own camera or the RSU, alternately, while the wheelchair says CROSS)",
        v.trials,
        v.waited,
        v.cross_on_danger,
        veto_latency::NEAR
    );
    row(
        &format!("veto, sample put -> WAIT received, {transport}"),
        &v.put_to_received,
    );
    row(
        &format!("veto, sample arrival -> WAIT published, {transport}"),
        &v.arrival_to_published,
    );
    if let Some(p99) = row(
        &format!("veto, sample arrival -> WAIT received, {transport}"),
        &v.arrival_to_received,
    ) {
        println!("veto p99 from the sample's arrival: {p99:.1} us (target < 2000 us)");
    }
}

/// The bare-Zenoh floor: `samples` probes of `size` bytes at `rate` from a
/// `sim-bridge probe-pub` child (ports `p + 3`) to this process (port
/// `p`), over TCP; the intervals in microseconds.
pub(crate) async fn bare_zenoh(
    p: u16,
    prefix: &str,
    samples: usize,
    rate: f64,
    size: usize,
) -> Result<Vec<f64>> {
    let me = net(p, &[], prefix);
    let session = me.open().await?;
    let floor: Arc<Mutex<Vec<f64>>> = Arc::default();
    let f = floor.clone();
    let probe_sub = session
        .declare_subscriber(PROBE_KEY)
        .callback(move |s| {
            let now = wall_now().0;
            let b = s.payload().to_bytes();
            if b.len() >= 8 {
                let sent = i64::from_le_bytes(b[..8].try_into().unwrap_or([0; 8]));
                f.lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .push((now - sent) as f64 / 1e3);
            }
        })
        .await
        .map_err(|e| anyhow!("{e}"))?;
    let mut child_args = agent_args(&["probe-pub"], "tcp", None, p + 3, &[p], prefix);
    child_args.extend([
        "--count".into(),
        samples.to_string(),
        "--rate".into(),
        rate.to_string(),
        "--size".into(),
        size.to_string(),
    ]);
    let mut pubber = spawn("sim-bridge", &child_args)?;
    let budget = Duration::from_secs_f64(samples as f64 / rate + 15.0);
    let t0 = std::time::Instant::now();
    while pubber.alive() {
        if t0.elapsed() > budget {
            pubber.kill();
            bail!("the probe publisher did not finish in {budget:?}");
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let floor = std::mem::take(&mut *floor.lock().unwrap_or_else(|p| p.into_inner()));
    drop(probe_sub);
    let _ = session.close().await;
    Ok(floor)
}

/// Zenoh files of (this process, the wheelchair, the drone).
type Files = (Option<PathBuf>, Option<PathBuf>, Option<PathBuf>);

/// The lab's shared state, poisoned or not: a panicked listener must not
/// hide what the others measured.
pub(crate) fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// Start -> first decision (ns), in sequence order, for every sequence
/// number both maps hold: `start` from one process (the stamp of a sample
/// or a frame), `first_use` the arrival of the first decision that used
/// it, from another. Joined after the run because the decision may arrive
/// first.
pub(crate) fn first_decision_ns(
    start: &HashMap<u64, i64>,
    first_use: &HashMap<u64, i64>,
) -> Vec<i64> {
    let mut v: Vec<(u64, i64)> = first_use
        .iter()
        .filter_map(|(seq, &used)| Some((*seq, used - start.get(seq)?)))
        .collect();
    v.sort_by_key(|&(seq, _)| seq);
    v.into_iter().map(|(_, ns)| ns).collect()
}

/// One measurement of drone publish -> wheelchair decision over `scheme`
/// on ports `p..p+3`; returns the intervals in microseconds.
async fn system(
    a: &LatencyArgs,
    probe: DistanceEstimate,
    scheme: &str,
    files: Option<Files>,
    p: u16,
    prefix: &str,
) -> Result<Vec<f64>> {
    let (mine, wcf, drf) = files.unwrap_or((None, None, None));
    let me = net_on(scheme, mine, p, &[], prefix);
    let session = me.open().await?;
    let rec = std::env::temp_dir().join(format!("latency-wheelchair-{}-{p}", std::process::id()));
    let rec_s = rec.display().to_string();
    let wc = agent_args(
        &["run", "--record", &rec_s],
        scheme,
        wcf,
        p + 1,
        &[p],
        prefix,
    );
    let dr = agent_args(&["run"], scheme, drf, p + 2, &[p, p + 1], prefix);
    let _children = [spawn("wheelchair", &wc)?, spawn("drone", &dr)?];
    let keys = me.keys();
    // Sequence -> the drone's publication, and sequence -> the arrival of
    // the first decision that used it, joined after the run: the decision
    // may reach this process before the drone's estimate does.
    let published: Arc<Mutex<HashMap<u64, i64>>> = Arc::default();
    let first_use: Arc<Mutex<HashMap<u64, i64>>> = Arc::default();
    let pb = published.clone();
    let _est = session
        .declare_subscriber(keys.drone_estimate())
        .callback(move |s| {
            if let Ok(e) = wire::decode::<DistanceEstimate>(&s.payload().to_bytes()) {
                lock(&pb).insert(e.seq, e.published_ns);
            }
        })
        .await
        .map_err(|e| anyhow!("{e}"))?;
    let fu = first_use.clone();
    let _dec = session
        .declare_subscriber(keys.decision())
        .callback(move |s| {
            let now = wall_now().0;
            let Ok(d) = wire::decode::<DecisionMsg>(&s.payload().to_bytes()) else {
                return;
            };
            if let Some(u) = d.used[Source::DroneCamera.index()] {
                lock(&fu).entry(u.seq).or_insert(now);
            }
        })
        .await
        .map_err(|e| anyhow!("{e}"))?;
    let input = session
        .declare_publisher(keys.drone_camera_input())
        .express(true)
        .await
        .map_err(|e| anyhow!("{e}"))?;
    tokio::time::sleep(Duration::from_millis(2000)).await;
    let period = Duration::from_secs_f64(1.0 / a.rate);
    let epoch = process_epoch();
    for i in 0..a.samples {
        let now = wall_now().0;
        let e = DistanceEstimate {
            epoch,
            seq: i as u64,
            time_ns: now,
            published_ns: now,
            distance: 3.0,
            ..probe
        };
        input
            .put(wire::encode(&e))
            .await
            .map_err(|e| anyhow!("{e}"))?;
        tokio::time::sleep(period).await;
    }
    tokio::time::sleep(Duration::from_millis(500)).await;
    let sys = first_decision_ns(&lock(&published), &lock(&first_use))
        .into_iter()
        .map(|ns| ns as f64 / 1e3)
        .collect();
    let _ = std::fs::remove_dir_all(&rec);
    let _ = session.close().await;
    Ok(sys)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sample_whose_decision_came_first_is_still_measured() {
        // Sample 1's decision arrived (at 1_500 ns) before this process
        // heard the drone's estimate; sample 3 was never published here.
        let published = HashMap::from([(0, 1_000), (1, 1_200), (2, 2_000)]);
        let first_use = HashMap::from([(1, 1_500), (0, 1_100), (2, 2_600), (3, 3_000)]);
        assert_eq!(
            first_decision_ns(&published, &first_use),
            vec![100, 300, 600]
        );
    }
}
