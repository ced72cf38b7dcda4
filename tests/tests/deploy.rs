//! The deployment kit (`deploy/`): the operator station's router, `wheelchair
//! status`, the systemd units and the agents' systemd notifications, with
//! the real binaries as processes on loopback (own ports, no multicast).
//!
//! Time in assertions comes from the recorded tick and sample stamps; every
//! wait is bounded. The tests share two cores, so they run one at a time.

use std::os::unix::net::UnixDatagram;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use crossing_core::policy::{Decision, Mode};
use crossing_core::Source;
use crossing_data::segments::read_recording;
use crossing_proc::Spec;
use crossing_tests::rig::{Endpoints, Rig};
use crossing_tests::{
    bin, free_port, run_bounded, serial, strings, temp_dir, wait_until, workspace, Proc, TlsFiles,
};

/// `wheelchair status ARGS` (or `drone status`), bounded.
fn status(binary: &str, args: &[String]) -> Output {
    run_bounded(
        Command::new(bin(binary)).arg("status").args(args),
        Duration::from_secs(30),
    )
}

/// `sim-bridge simulate --publish` of the `passing` scene into the robots
/// (never through the router), started now.
fn feed(ep: &Endpoints, dir: &Path) -> Proc {
    Rig::publish_scene(ep, dir, "passing", 3, 1500).unwrap()
}

fn read_decisions(p: &Path) -> Vec<Decision> {
    read_recording(p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        .events
}

// ---- the router ---------------------------------------------------------------

/// An operator in client mode through `sim-bridge router` sees every
/// decision the wheelchair recorded while the router ran; killing the
/// router mid-run leaves the wheelchair's decisions untouched: no gap, the
/// drone's samples arriving as promptly as before, no mode change that the
/// scene's own drone stream does not explain, and the decisions equal the
/// offline replay of the same inputs tick by tick.
///
/// (The scene, `passing` seed 3, has one drone dropout of its own 200 ms
/// after the kill: stamps 3.20 s and 3.33 s, a 130 ms gap over the drone's
/// 100 ms deadline. Full mode is left there in every run, router or not,
/// so the test judges mode changes against the stamps, not against
/// "never".)
#[test]
fn an_operator_through_the_router_sees_every_decision_and_its_loss_changes_none() {
    let _g = serial();
    let mut rig = Rig::start("router", &[]).unwrap();
    let router_ep = format!("tcp/127.0.0.1:{}", free_port());
    let mut router = Proc::start(
        "router",
        &bin("sim-bridge"),
        &strings(&[
            "router",
            "--listen",
            &router_ep,
            "--connect",
            &rig.ep.wheelchair,
        ]),
        &rig.dir,
    )
    .unwrap();
    router
        .wait_json("router_up", Duration::from_secs(15))
        .unwrap();
    let client = strings(&[
        "--mode",
        "client",
        "--connect",
        &router_ep,
        "--prefix",
        &rig.ep.prefix,
    ]);
    // The operator's path works (and the router has the wheelchair) before
    // anything is fed.
    let mut st_args = client.clone();
    st_args.extend(strings(&["--timeout-ms", "15000"]));
    let out = status("wheelchair", &st_args);
    assert!(
        out.status.success(),
        "wheelchair status through the router: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let op_dir = rig.dir.join("operator");
    let mut rec_args = strings(&["record", "--out"]);
    rec_args.push(op_dir.display().to_string());
    rec_args.extend(client.clone());
    let mut operator = Proc::start("operator", &bin("sim-bridge"), &rec_args, &rig.dir).unwrap();
    // The operator's subscription reaches the wheelchair through the router.
    std::thread::sleep(Duration::from_secs(2));

    let mut sim = feed(&rig.ep, &rig.dir);
    let start = sim
        .wait_json("replay_start", Duration::from_secs(20))
        .unwrap();
    let base_ns = start["base_ns"].as_i64().expect("base_ns");
    // Mid-scene: 3 s into the scene (the car is still far, all sources fresh).
    crossing_tests::sleep_until_wall(base_ns + 3_000_000_000);
    let kill_ns = crossing_net::session::wall_now().0;
    router.kill();
    assert!(sim.wait_exit(Duration::from_secs(60)).unwrap().success());
    std::thread::sleep(Duration::from_millis(300));
    operator.stop(Duration::from_secs(15)).unwrap();
    let rec = rig.finish().unwrap();

    // The wheelchair: a decision every tick, and equal to the offline replay
    // of its own inputs (so the router's loss changed no input either way).
    rec.assert_every_tick();
    let report = rec.offline(None);
    assert_eq!(
        report["comparison"]["mismatches"], 0,
        "live and offline differ: {}",
        report["comparison"]["first_mismatch"]
    );
    // Around the kill the drone's link never drops: a step out of full mode
    // only where the scene's own drone stamps leave a gap over the drone's
    // deadline (every drone sample the wheelchair received, late or not,
    // counts: one held back by the router would fill the gap and fail
    // this), and full mode after the kill.
    let drone_stamps: Vec<i64> = rec
        .measurements(Source::DroneCamera)
        .iter()
        .map(|(_, m)| m.time.0)
        .collect();
    let deadline = crossing_core::policy::Deadlines::default().of(Source::DroneCamera);
    let around: Vec<&Decision> = rec
        .decisions
        .iter()
        .filter(|d| d.time.0 >= kill_ns - 500_000_000 && d.time.0 <= kill_ns + 1_500_000_000)
        .collect();
    assert!(
        around.len() >= 150,
        "{} decisions around the kill",
        around.len()
    );
    let drone_times: Vec<i64> = rec
        .measurements(Source::DroneCamera)
        .iter()
        .map(|(now, _)| *now)
        .filter(|t| *t >= kill_ns - 500_000_000 && *t <= kill_ns + 1_500_000_000)
        .collect();
    eprintln!(
        "kill at {kill_ns}; drone arrivals (ms from kill): {:?}; modes: {:?}",
        drone_times
            .iter()
            .map(|t| (t - kill_ns) / 1_000_000)
            .collect::<Vec<_>>(),
        around
            .windows(2)
            .filter(|w| w[0].mode != w[1].mode)
            .map(|w| ((w[1].time.0 - kill_ns) / 1_000_000, w[1].mode))
            .collect::<Vec<_>>()
    );
    for w in around.windows(2) {
        if w[0].mode == Mode::Full && w[1].mode != Mode::Full {
            let t = w[1].time.0;
            let newest = drone_stamps.iter().filter(|s| **s <= t).max().copied();
            let age = newest.map_or(i64::MAX, |s| t - s);
            assert!(
                age > deadline - crossing_core::units::TICK_NS,
                "full mode lost at tick {:?} near the router's kill ({:?}) although the \
                 scene's newest drone stamp was only {} ms old",
                w[1].tick,
                w[1].mode,
                age / 1_000_000
            );
        }
    }
    assert!(
        around
            .iter()
            .any(|d| d.time.0 > kill_ns && d.mode == Mode::Full),
        "the drone takes part after the router's kill"
    );
    // The drone's estimates kept arriving directly: every sample of the
    // scene's own table around the kill arrived, each one promptly after
    // its stamp (well inside its deadline).
    let table = rig.dir.join("scene.csv");
    let table_arg = table.display().to_string();
    crossing_tests::run_ok(
        "sim-bridge",
        &[
            "simulate",
            "--scenario",
            "passing",
            "--seed",
            "3",
            "--write",
            &table_arg,
        ],
    );
    let scene = crossing_data::dataset::load(&table).unwrap();
    let in_window = |t: i64| t >= kill_ns - 500_000_000 && t <= kill_ns + 1_500_000_000;
    let scene_drone: Vec<i64> = scene
        .rows
        .iter()
        .filter(|r| r.sources[Source::DroneCamera].flag)
        .map(|r| base_ns + r.time().0)
        .filter(|t| in_window(*t))
        .collect();
    assert!(
        scene_drone.len() >= 10,
        "{} scene samples",
        scene_drone.len()
    );
    let lost: Vec<i64> = scene_drone
        .iter()
        .filter(|t| !drone_stamps.iter().any(|s| (*s - **t).abs() <= 1_000_000))
        .map(|t| (t - kill_ns) / 1_000_000)
        .collect();
    assert!(
        lost.is_empty(),
        "drone samples lost at (ms from kill): {lost:?}"
    );
    let delays: Vec<i64> = rec
        .measurements(Source::DroneCamera)
        .iter()
        .filter(|(now, _)| in_window(*now))
        .map(|(now, m)| now - m.time.0)
        .collect();
    let worst = delays.iter().max().copied().unwrap();
    assert!(
        worst < deadline * 8 / 10,
        "a drone sample arrived {} ms after its stamp near the router's kill",
        worst / 1_000_000
    );

    // The operator: every tick the wheelchair recorded between the
    // operator's first decision and the kill, the same decision.
    let seen: Vec<Decision> = read_decisions(&op_dir.join("decisions.jsonl"));
    let first = seen.first().expect("the operator saw decisions").tick.0;
    let by_tick: std::collections::HashMap<i64, &Decision> =
        seen.iter().map(|d| (d.tick.0, d)).collect();
    // The kill's own tick may or may not have made it out.
    let window: Vec<&Decision> = rec
        .decisions
        .iter()
        .filter(|d| d.tick.0 >= first && d.time.0 < kill_ns - 50_000_000)
        .collect();
    assert!(window.len() > 300, "{} ticks compared", window.len());
    let missing: Vec<i64> = window
        .iter()
        .filter(|d| !by_tick.contains_key(&d.tick.0))
        .map(|d| d.tick.0)
        .collect();
    assert!(
        missing.is_empty(),
        "the operator missed {} of {} ticks, first {:?}",
        missing.len(),
        window.len(),
        missing.first()
    );
    for d in &window {
        let o = by_tick[&d.tick.0];
        assert_eq!(
            (o.verdict, o.mode, o.revision),
            (d.verdict, d.mode, d.revision),
            "tick {:?}",
            d.tick
        );
    }
    // And nothing after the router died (it is the operator's only path).
    let last_seen = seen.last().unwrap().time.0;
    assert!(
        last_seen < kill_ns + 200_000_000,
        "the operator saw decisions after the router's kill"
    );
}

// ---- wheelchair status ------------------------------------------------------------

#[test]
fn wheelchair_status_prints_link_and_modes_and_fails_clearly_against_nothing() {
    let _g = serial();
    let rig = Rig::start("status", &[]).unwrap();
    let args = strings(&[
        "--connect",
        &rig.ep.wheelchair,
        "--prefix",
        &rig.ep.prefix,
        "--timeout-ms",
        "10000",
    ]);
    // The drone's token reaches the wheelchair within a few seconds.
    let mut last = String::new();
    let up = wait_until(Duration::from_secs(30), || {
        let out = status("wheelchair", &args);
        last = format!(
            "{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        out.status.success()
            && last.contains("link to the drone: up")
            && last.contains("drone: present")
    });
    assert!(up, "no link reported: {last}");
    assert!(last.contains("wheelchair: present"), "{last}");
    // Nothing is fed: the last decision's mode is no_fresh_source.
    assert!(
        last.contains("mode of the last decision: no_fresh_source"),
        "{last}"
    );
    assert!(last.contains("decisions: "), "counters printed: {last}");

    let mut j = args.clone();
    j.push("--json".into());
    let out = status("wheelchair", &j);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("--json is JSON");
    let w = &v[format!("{}/wheelchair/status", rig.ep.prefix)];
    assert!(w["decisions"].as_u64().unwrap() > 0, "{v}");
    assert!(w["drone_tokens"].as_i64().unwrap() >= 1, "{v}");
    let out = status("drone", &args);
    assert!(out.status.success(), "drone status exits 0");

    // Against nothing: non-zero within its timeout, saying what to check.
    let nothing = format!("tcp/127.0.0.1:{}", free_port());
    let t0 = Instant::now();
    let out = status(
        "wheelchair",
        &strings(&[
            "--connect",
            &nothing,
            "--prefix",
            "nobody-here",
            "--timeout-ms",
            "1500",
        ]),
    );
    let took = t0.elapsed();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "exit non-zero without a wheelchair");
    assert!(took < Duration::from_secs(15), "gave up after {took:?}");
    assert!(
        err.contains("no answer") && err.contains("--connect") && err.contains("--prefix"),
        "says what to check: {err}"
    );
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("wheelchair: NOT ANSWERING"),
        "the report names the absent agent"
    );
}

// ---- systemd units and notifications -------------------------------------------

fn units() -> Vec<PathBuf> {
    let dir = workspace().join("deploy/systemd");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "service"))
        .collect();
    v.sort();
    v
}

/// Every unit, with the install path `/usr/local/bin/` replaced by the
/// built binaries, passes `systemd-analyze verify` without a word about it.
#[test]
fn the_systemd_units_pass_systemd_analyze_verify() {
    let units = units();
    assert!(units.len() >= 4, "units: {units:?}");
    let dir = temp_dir("units");
    let bin_dir = format!("{}/", bin("wheelchair").parent().unwrap().display());
    for u in &units {
        let text = std::fs::read_to_string(u).unwrap();
        assert!(
            text.contains("/usr/local/bin/"),
            "{}: install path",
            u.display()
        );
        let name = u.file_name().unwrap().to_str().unwrap();
        std::fs::write(dir.join(name), text.replace("/usr/local/bin/", &bin_dir)).unwrap();
        if text.contains("Type=notify") {
            assert!(text.contains("WatchdogSec="), "{name}: a watchdog");
        }
        for opt in [
            "NoNewPrivileges=yes",
            "ProtectSystem=strict",
            "Restart=on-failure",
        ] {
            assert!(text.contains(opt), "{name}: {opt}");
        }
    }
    for u in &units {
        let name = u.file_name().unwrap().to_str().unwrap();
        // A template is verified as one of its instances.
        let target = if name.ends_with("@.service") {
            name.replace("@.service", "@wheelchair.service")
        } else {
            name.to_string()
        };
        if target != name {
            std::fs::copy(dir.join(name), dir.join(&target)).unwrap();
        }
        let out = run_bounded(
            Command::new("systemd-analyze")
                .args(["verify", "--man=no"])
                .arg(dir.join(&target)),
            Duration::from_secs(60),
        );
        let err = String::from_utf8_lossy(&out.stderr);
        let about: Vec<&str> = err
            .lines()
            .filter(|l| l.contains(name.trim_end_matches(".service")))
            .collect();
        assert!(
            out.status.success() && about.is_empty(),
            "systemd-analyze verify {target}: {err}"
        );
    }
}

/// The files under deploy/*/zenoh/ are exactly what `deploy/make-configs.sh`
/// (i.e. `crossing-deploy zenoh-config`) writes with its default addresses.
#[test]
fn the_checked_in_zenoh_configs_are_what_crossing_deploy_writes() {
    let dir = temp_dir("make-configs");
    let out = run_bounded(
        Command::new(workspace().join("deploy/make-configs.sh"))
            .arg(dir.join("certs"))
            .arg(dir.join("out"))
            .env("CROSSING_DEPLOY", bin("crossing-deploy")),
        Duration::from_secs(60),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut compared = 0;
    for host in ["wheelchair", "drone", "operator"] {
        let made = dir.join("out").join(host).join("zenoh");
        for e in std::fs::read_dir(&made).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap();
            let ours = workspace()
                .join("deploy")
                .join(host)
                .join("zenoh")
                .join(name);
            let want = std::fs::read_to_string(&p).unwrap();
            let got = std::fs::read_to_string(&ours)
                .unwrap_or_else(|_| panic!("{} is missing", ours.display()));
            assert_eq!(got, want, "{} differs from make-configs.sh", ours.display());
            assert!(got.contains("/etc/crossing/certs/"), "installed cert paths");
            compared += 1;
        }
    }
    assert_eq!(compared, 7, "every identity's file");
}

/// Datagrams received on `sock` until `until` says stop or `timeout` passes.
fn collect(
    sock: &UnixDatagram,
    timeout: Duration,
    mut until: impl FnMut(&[String]) -> bool,
) -> Vec<String> {
    let t0 = Instant::now();
    let mut got = Vec::new();
    let mut buf = [0u8; 256];
    sock.set_read_timeout(Some(Duration::from_millis(100)))
        .unwrap();
    while t0.elapsed() < timeout && !until(&got) {
        if let Ok(n) = sock.recv(&mut buf) {
            got.push(String::from_utf8_lossy(&buf[..n]).into_owned());
        }
    }
    got
}

/// A running wheelchair, under a fake systemd (NOTIFY_SOCKET bound by the
/// test, WATCHDOG_USEC 300 ms), says READY=1, then WATCHDOG=1 about every
/// 100 ms while it decides; after SIGTERM stops its decision loop it says
/// STOPPING=1 and no WATCHDOG follows.
#[test]
fn the_wheelchair_notifies_ready_and_feeds_the_watchdog_only_while_deciding() {
    let _g = serial();
    let dir = temp_dir("notify");
    let path = dir.join("notify.sock");
    let sock = UnixDatagram::bind(&path).unwrap();
    let mut args = strings(&["run", "--listen"]);
    args.push(format!("tcp/127.0.0.1:{}", free_port()));
    args.extend(strings(&["--prefix", "test-notify", "--record"]));
    args.push(dir.join("rec").display().to_string());
    let mut w = Proc::spawn(
        Spec::new("wheelchair", &bin("wheelchair"))
            .args(&args)
            .logs_in(&dir)
            .env("NOTIFY_SOCKET", path.to_str().unwrap())
            .env("WATCHDOG_USEC", "300000"),
    )
    .unwrap();
    let got = collect(&sock, Duration::from_secs(30), |g| {
        g.iter().filter(|m| *m == "WATCHDOG=1").count() >= 10
    });
    assert_eq!(got.first().map(String::as_str), Some("READY=1"), "{got:?}");
    let pings = got.iter().filter(|m| *m == "WATCHDOG=1").count();
    assert!(pings >= 10, "repeated WATCHDOG=1: {got:?}");
    // Ten pings take about a second (one per 100 ms), not one per tick.
    let t0 = Instant::now();
    let more = collect(&sock, Duration::from_secs(1), |_| false);
    let rate = more.iter().filter(|m| *m == "WATCHDOG=1").count();
    assert!(
        (3..=15).contains(&rate),
        "{rate} pings in {:?}: {more:?}",
        t0.elapsed()
    );

    w.stop(Duration::from_secs(15)).unwrap();
    let rest = collect(&sock, Duration::from_secs(1), |_| false);
    let stop = rest
        .iter()
        .position(|m| m == "STOPPING=1")
        .unwrap_or_else(|| panic!("STOPPING=1 at shutdown: {rest:?}"));
    assert!(
        !rest[stop..].iter().any(|m| m == "WATCHDOG=1"),
        "a watchdog ping after the decision loop stopped: {rest:?}"
    );
}

// ---- the router under mutual TLS and access control -------------------------------

/// With the files `crossing-deploy zenoh-config` writes, an operator joins
/// the router as a client and gets the agents' status and the decisions;
/// a router holding an operator's identity (`lookout`) instead relays
/// nothing the operator accepts: the `router` role is what lets it through.
#[test]
fn through_a_tls_router_with_its_own_identity_the_operator_gets_status_and_decisions() {
    let _g = serial();
    let dir = temp_dir("tls-router");
    let prefix = format!("tlsr-{}", std::process::id());
    let tls = TlsFiles::make(
        &dir,
        &prefix,
        &[
            "wheelchair",
            "drone",
            "router",
            "operator",
            "lookout=operator",
        ],
        None,
    );
    let rig = Rig::start_net(
        "tls-router",
        &[],
        crossing_tests::rig::RigNet {
            scheme: Some("tls".into()),
            prefix: Some(prefix.clone()),
            wheelchair: Some(tls.file("wheelchair")),
            drone: Some(tls.file("drone")),
            feed: None,
        },
    )
    .unwrap();
    let start_router = |name: &str| {
        let ep = format!("tls/127.0.0.1:{}", free_port());
        let mut r = Proc::start(
            name,
            &bin("sim-bridge"),
            &strings(&[
                "router",
                "--zenoh-config",
                &tls.file(name).display().to_string(),
                "--listen",
                &ep,
                "--connect",
                &rig.ep.wheelchair,
            ]),
            &rig.dir,
        )
        .unwrap();
        r.wait_json("router_up", Duration::from_secs(15)).unwrap();
        (r, ep)
    };
    let operator = |ep: &str, timeout_ms: &str| {
        strings(&[
            "--mode",
            "client",
            "--zenoh-config",
            &tls.file("operator").display().to_string(),
            "--connect",
            ep,
            "--prefix",
            &prefix,
            "--timeout-ms",
            timeout_ms,
        ])
    };
    let (_router, ep) = start_router("router");
    let mut last = String::new();
    let ok = wait_until(Duration::from_secs(40), || {
        let out = status("wheelchair", &operator(&ep, "10000"));
        last = String::from_utf8_lossy(&out.stdout).into_owned();
        out.status.success() && last.contains("link to the drone: up")
    });
    assert!(ok, "status through the TLS router: {last}");
    let mut rec = strings(&["record", "--duration", "3", "--out"]);
    rec.push(dir.join("operator").display().to_string());
    rec.extend(operator(&ep, "0").into_iter().take(8));
    let mut r = Proc::start("operator-record", &bin("sim-bridge"), &rec, &rig.dir).unwrap();
    let end = r.wait_json("record_end", Duration::from_secs(30)).unwrap();
    assert!(
        end["ticks"].as_u64().unwrap() > 100,
        "decisions through the TLS router: {end}"
    );

    let (_lookout, lookout_ep) = start_router("lookout");
    let out = status("wheelchair", &operator(&lookout_ep, "4000"));
    assert!(
        !out.status.success(),
        "an operator's identity relays no status: {}",
        String::from_utf8_lossy(&out.stdout)
    );
}
