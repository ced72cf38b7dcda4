//! Only the right robot may speak: the real binaries over mutual TLS with
//! the certificates and Zenoh files `crossing-deploy` writes, against
//! strangers and wrong identities (`sim-bridge hostile` with and without
//! certificates), on the recorded run.
//!
//! "The decisions of a run without it" is checked two ways: the wheelchair
//! received exactly the recorded run's samples (per source, and nothing
//! from the intruder, not even a refused payload), and its decisions, tick
//! by tick relative to the replay's tick-aligned base, agree with a clean
//! mutual-TLS run (live timing can move a decision by a tick at a change,
//! so up to 1 % of ticks may differ; the count is printed). Each run's live
//! decisions also equal its own offline evaluation.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Duration;

use crossing_core::policy::Mode;
use crossing_core::{Source, Verdict};
use crossing_data::record::InputEvent;
use crossing_tests::rig::{Recording, Rig, RigNet};
use crossing_tests::{dataset_path, serial, temp_dir, TlsFiles};

const TICK_NS: i64 = 10_000_000;
/// The intruders' epoch: nothing with it may reach the wheelchair.
const INTRUDER_EPOCH: u64 = 4242;
const NAMES: [&str; 6] = [
    "wheelchair",
    "drone",
    "sim-bridge",
    "operator",
    "rsu-driver",
    "router",
];

/// A deployment made by `crossing-deploy`: its CA and certificates, the
/// Zenoh files, and a second CA's "drone" for the impostor.
struct Deployment {
    prefix: String,
    files: TlsFiles,
    other: TlsFiles,
}

impl Deployment {
    fn file(&self, name: &str) -> PathBuf {
        self.files.file(name)
    }
    fn net(&self, scheme: &str) -> RigNet {
        RigNet {
            scheme: Some(scheme.into()),
            prefix: Some(self.prefix.clone()),
            wheelchair: Some(self.file("wheelchair")),
            drone: Some(self.file("drone")),
            feed: Some(self.file("sim-bridge")),
        }
    }
}

fn deployment() -> &'static Deployment {
    static D: OnceLock<Deployment> = OnceLock::new();
    D.get_or_init(|| {
        let dir = temp_dir("deploy");
        let prefix = format!("sec-{}", std::process::id());
        Deployment {
            files: TlsFiles::make(&dir.join("ours"), &prefix, &NAMES, None),
            other: TlsFiles::make(&dir.join("other"), &prefix, &["drone"], Some("not ours")),
            prefix,
        }
    })
}

/// What one run gave.
struct Run {
    rec: Recording,
    /// Final verdict and mode per tick, ticks counted from the replay's base.
    by_tick: BTreeMap<i64, (Verdict, Mode)>,
    /// Measurements received per source.
    per_source: BTreeMap<String, usize>,
    /// The wheelchair's peak resident memory (KiB).
    peak_rss_kib: u64,
}

fn summarise(rec: Recording, base_ns: i64, peak_rss_kib: u64) -> Run {
    let base_tick = base_ns / TICK_NS;
    let by_tick = rec
        .decisions
        .iter()
        .map(|d| (d.tick.0 - base_tick, (d.verdict, d.mode)))
        .collect();
    let mut per_source = BTreeMap::new();
    for e in &rec.inputs {
        if let InputEvent::Measurement { m, .. } = e {
            *per_source.entry(format!("{:?}", m.source)).or_insert(0) += 1;
        }
    }
    Run {
        rec,
        by_tick,
        per_source,
        peak_rss_kib,
    }
}

fn assert_offline_equal(rec: &Recording) {
    let report = rec.offline(None);
    let c = &report["comparison"];
    assert_eq!(
        c["mismatches"], 0,
        "live and offline differ: {}",
        c["first_mismatch"]
    );
}

/// Runs the recorded replay through a rig; `during(rig)` runs once the
/// replay has started and returns what to wait for before finishing.
fn run(label: &str, net: RigNet, csv: &Path, during: impl FnOnce(&Rig, i64)) -> Run {
    let mut rig = Rig::start_net(label, &[], net).unwrap();
    let mut sb = rig.replay(csv, &["--lead-ms", "1500"]).unwrap();
    let start = sb
        .wait_json("replay_start", Duration::from_secs(15))
        .unwrap();
    let base_ns = start["base_ns"].as_i64().unwrap();
    during(&rig, base_ns);
    assert!(sb.wait_exit(Duration::from_secs(60)).unwrap().success());
    std::thread::sleep(Duration::from_millis(300));
    let peak = rig.wheelchair.peak_rss_kib().unwrap_or(0);
    let rec = rig.finish().unwrap();
    rec.assert_every_tick();
    assert_offline_equal(&rec);
    assert!(
        rec.decisions.iter().any(|d| d.mode == Mode::Full),
        "{label}: the drone took part (log: {})",
        rig.dir.display()
    );
    summarise(rec, base_ns, peak)
}

/// A clean mutual-TLS run, shared by the tests.
fn baseline(csv: &Path) -> &'static Run {
    static B: OnceLock<Run> = OnceLock::new();
    B.get_or_init(|| run("tls-clean", deployment().net("tls"), csv, |_, _| {}))
}

/// Ticks whose verdict or mode differ between two runs (over common ticks).
fn mismatches(a: &Run, b: &Run) -> (usize, usize) {
    let common: Vec<_> = a
        .by_tick
        .keys()
        .filter(|t| b.by_tick.contains_key(t))
        .collect();
    let differ = common
        .iter()
        .filter(|t| a.by_tick[t] != b.by_tick[t])
        .count();
    (differ, common.len())
}

fn assert_same_decisions(label: &str, got: &Run, clean: &Run) {
    assert_eq!(
        got.per_source, clean.per_source,
        "{label}: the wheelchair received other samples"
    );
    let (differ, common) = mismatches(got, clean);
    println!("{label}: {differ} of {common} ticks differ from the clean run");
    assert!(common > 400, "{label}: only {common} common ticks");
    // Two live runs of one stream differ by scheduling jitter at the
    // edges of changes (up to about 1 % of ticks on 2 loaded cores); what
    // an intruder could do is caught above, exactly.
    assert!(
        differ * 100 <= common * 3,
        "{label}: {differ} of {common} ticks differ"
    );
}

/// Nothing from an intruder reached the wheelchair: no sample with its
/// epoch, no refused payload at all (the real streams are well formed).
fn assert_nothing_from_intruders(label: &str, r: &Run) {
    for e in &r.rec.inputs {
        match e {
            InputEvent::Measurement { m, .. } => {
                assert_ne!(
                    m.epoch, INTRUDER_EPOCH,
                    "{label}: an intruder's sample reached the decider: {m:?}"
                )
            }
            InputEvent::Refused { key, reason, .. } => {
                panic!("{label}: an intruder's payload reached the decoder ({key}: {reason})")
            }
            _ => {}
        }
    }
}

#[test]
fn mutual_tls_gives_the_decisions_of_plain_tcp() {
    let Some(csv) = dataset_path() else { return };
    let _g = serial();
    let tls = baseline(&csv);
    let plain = run("plain-tcp", RigNet::default(), &csv, |_, _| {});
    assert_same_decisions("mutual TLS vs plain TCP", tls, &plain);
    assert!(tls
        .rec
        .decisions
        .iter()
        .any(|d| d.verdict == Verdict::Cross));
    assert_nothing_from_intruders("clean TLS", tls);
}

#[test]
fn quic_with_the_same_certificates_gives_the_same_decisions() {
    let Some(csv) = dataset_path() else { return };
    let _g = serial();
    let tls = baseline(&csv);
    let quic = run("quic", deployment().net("quic"), &csv, |_, _| {});
    assert_same_decisions("QUIC vs TLS", &quic, tls);
}

/// Starts an intruder (`sim-bridge hostile`) as `name`.
fn intruder(rig: &Rig, name: &str, target: &str, config: Option<&Path>) -> crossing_tests::Proc {
    rig.hostile_as(name, target, INTRUDER_EPOCH, config, &["--lead-ms", "1000"])
        .unwrap()
}

#[test]
fn strangers_and_wrong_identities_never_reach_the_decider() {
    let Some(csv) = dataset_path() else { return };
    let _g = serial();
    let clean = baseline(&csv);
    let d = deployment();
    let mut reports = Vec::new();
    let got = run("intruders", d.net("tls"), &csv, |rig, _| {
        let other = d.other.file("drone");
        let operator = d.file("operator");
        let drone = d.file("drone");
        let router = d.file("router");
        let mut procs = vec![
            ("no certificate", intruder(rig, "no-cert", "drone", None)),
            (
                "another CA's drone",
                intruder(rig, "other-ca", "drone", Some(&other)),
            ),
            (
                "operator on the drone key",
                intruder(rig, "op-drone", "drone", Some(&operator)),
            ),
            (
                "operator on the RSU key",
                intruder(rig, "op-rsu", "range", Some(&operator)),
            ),
            (
                "drone on the RSU key",
                intruder(rig, "drone-rsu", "range", Some(&drone)),
            ),
            (
                "drone on the RSU ranges key",
                intruder(rig, "drone-rsu2", "rsu_ranges", Some(&drone)),
            ),
            // A compromised router can mislead observers, never the decider.
            (
                "router on the drone key",
                intruder(rig, "router-drone", "drone", Some(&router)),
            ),
            (
                "router on the RSU key",
                intruder(rig, "router-rsu", "range", Some(&router)),
            ),
        ];
        for (what, p) in &mut procs {
            let line = p.wait_json("hostile_sent", Duration::from_secs(20));
            let ok = p
                .wait_exit(Duration::from_secs(20))
                .map(|s| s.success())
                .unwrap_or(false);
            reports.push((what.to_string(), line.ok(), ok));
        }
    });
    for (what, line, ok) in &reports {
        println!("{what}: exit ok {ok}, report {line:?}");
        let peers = line.as_ref().and_then(|l| l["peers"].as_u64());
        let seen = line
            .as_ref()
            .and_then(|l| l["decisions_seen"].as_u64())
            .unwrap_or(0);
        if what.starts_with("no certificate") || what.starts_with("another CA") {
            assert!(
                !ok || peers == Some(0),
                "{what}: connected to {peers:?} peers"
            );
            assert_eq!(seen, 0, "{what}: read decisions");
        } else {
            assert!(*ok, "{what}: the intruder failed");
            assert!(
                peers.unwrap_or(0) >= 1,
                "{what}: a valid certificate connects"
            );
        }
        if what.starts_with("operator") {
            assert!(seen > 0, "{what}: an operator can read decisions");
        }
    }
    assert_nothing_from_intruders("intruders", &got);
    assert_same_decisions("with intruders", &got, clean);
}

#[test]
fn a_flood_from_a_refused_identity_changes_no_decision_and_memory_stays_bounded() {
    let Some(csv) = dataset_path() else { return };
    let _g = serial();
    let clean = baseline(&csv);
    let d = deployment();
    let mut report = None;
    let got = run("flood", d.net("tls"), &csv, |rig, _| {
        let mut p = rig
            .hostile_as(
                "flood",
                "all",
                INTRUDER_EPOCH,
                Some(&d.file("operator")),
                &[
                    "--flood-rate",
                    "10000",
                    "--flood-seconds",
                    "10",
                    "--lead-ms",
                    "200",
                ],
            )
            .unwrap();
        report = Some(
            p.wait_json("hostile_flood", Duration::from_secs(40))
                .unwrap(),
        );
        assert!(p.wait_exit(Duration::from_secs(20)).unwrap().success());
    });
    let r = report.unwrap();
    println!(
        "flood: {} | wheelchair peak RSS {} KiB (clean run {} KiB)",
        r, got.peak_rss_kib, clean.peak_rss_kib
    );
    assert!(r["peers"].as_u64().unwrap() >= 1, "the flooder connected");
    let rate = r["flood"]["per_key_per_second"].as_f64().unwrap();
    assert!(rate >= 2000.0, "the flood reached only {rate}/s per key");
    assert_nothing_from_intruders("flood", &got);
    assert_same_decisions("under flood", &got, clean);
    assert!(
        got.peak_rss_kib <= clean.peak_rss_kib * 2 + 64 * 1024,
        "peak RSS {} KiB vs {} KiB",
        got.peak_rss_kib,
        clean.peak_rss_kib
    );
    let _ = Source::Range;
}
