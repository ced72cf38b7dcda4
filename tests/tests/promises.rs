//! The README's promises about the binaries, each checked on the real
//! `wheelchair`, `drone` and `sim-bridge` processes over loopback Zenoh:
//! settings files (a non-default value changes behaviour, an unknown key
//! is refused naming the file, `variant = "published"` is refused by
//! `wheelchair run`), `--zenoh-config`, `--mode client`, the status
//! queryable (`sim-bridge status`), liveliness loss, the WAIT hold, the
//! `local` degraded policy, `fusion = "danger"` / `"voting"` live,
//! `sim-bridge record --follow` / `score` / `replay --speed --stop-at` /
//! `latency` (and its veto phase), the drone's input recording, and that the deciding binaries
//! link no OpenCV.
//!
//! Each test has its own ports and key prefix and bounds every wait. Tests
//! that start agents run one at a time (a lock): they share two cores.
//! Timing assertions use the recorded stamps, never how long a test ran.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crossing_core::policy::{Decision, Mode};
use crossing_core::{Source, Verdict};
use crossing_data::record::{read_jsonl, DroneInputEvent, InputEvent};
use crossing_net::session::{wall_now, NetArgs, ZenohMode};
use crossing_tests::rig::{Endpoints, Recording, Rig};
use crossing_tests::{
    bin, dataset_path, free_port, run_bounded, serial, sleep_until_wall, strings, temp_dir,
    wait_until, Proc,
};
use crossing_wire::wire::{self, DistanceEstimate, RsuReading};

/// `sim-bridge status --id ID`, connected to `connect`: the agent's JSON counters.
fn query_status(connect: &str, prefix: &str, id: &str, extra: &[&str]) -> serde_json::Value {
    let mut c = Command::new(bin("sim-bridge"));
    c.args([
        "status",
        "--connect",
        connect,
        "--prefix",
        prefix,
        "--id",
        id,
    ])
    .args(["--timeout-ms", "8000", "--json"])
    .args(extra);
    let out = run_bounded(&mut c, Duration::from_secs(20));
    assert!(
        out.status.success(),
        "sim-bridge status --id {id}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("status is one JSON object")
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A scenario written by `sim-bridge simulate` (no recorded run needed).
fn scenario_csv(dir: &Path, kind: &str, seed: u64) -> PathBuf {
    let csv = dir.join(format!("{kind}-{seed}.csv"));
    let out = run_bounded(
        Command::new(bin("sim-bridge"))
            .args(["simulate", "--scenario", kind, "--seed", &seed.to_string()])
            .arg("--write")
            .arg(&csv),
        Duration::from_secs(30),
    );
    assert!(out.status.success());
    csv
}

/// `sim-bridge simulate --publish` of `kind`/3 into a rig, to completion.
fn publish_scenario(ep: &Endpoints, dir: &Path, kind: &str) {
    let args = strings(&[
        "simulate",
        "--scenario",
        kind,
        "--seed",
        "3",
        "--publish",
        "--lead-ms",
        "1500",
        "--connect",
        &ep.wheelchair,
        "--connect",
        &ep.drone,
        "--prefix",
        &ep.prefix,
    ]);
    let mut sb = Proc::start("simulate", &bin("sim-bridge"), &args, dir).unwrap();
    sb.wait_json("replay_start", Duration::from_secs(15))
        .unwrap();
    assert!(sb.wait_exit(Duration::from_secs(40)).unwrap().success());
}

// ---- binaries, settings files ------------------------------------------------

#[test]
fn deciding_binaries_link_no_opencv() {
    for name in ["wheelchair", "drone"] {
        let out = run_bounded(Command::new("ldd").arg(bin(name)), Duration::from_secs(20));
        assert!(out.status.success(), "ldd {name}");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("libc.so"), "ldd lists libraries: {text}");
        let cv: Vec<&str> = text.lines().filter(|l| l.contains("opencv")).collect();
        assert!(cv.is_empty(), "{name} links OpenCV: {cv:?}");
    }
}

#[test]
fn wheelchair_run_refuses_the_published_variant() {
    let dir = temp_dir("refuse-published");
    let cfg = write(
        &dir,
        "published.toml",
        "[policy]\nvariant = \"published\"\n",
    );
    let out = run_bounded(
        Command::new(bin("wheelchair"))
            .args(["run", "--duration", "5", "--listen"])
            .arg(format!("tcp/127.0.0.1:{}", free_port()))
            .arg("--config")
            .arg(&cfg)
            .arg("--record")
            .arg(dir.join("rec")),
        Duration::from_secs(15),
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "refused with a non-zero exit");
    assert!(
        err.contains("published") && err.contains("guarded"),
        "a clear error: {err}"
    );
    assert!(
        !dir.join("rec/decisions").exists() && !dir.join("rec/decisions.jsonl").exists(),
        "never decided"
    );
    // Offline, the same file is accepted: reproducing the paper.
    let csv = scenario_csv(&dir, "passing", 1);
    let out = run_bounded(
        Command::new(bin("wheelchair"))
            .arg("evaluate")
            .arg(&csv)
            .arg("--config")
            .arg(&cfg),
        Duration::from_secs(30),
    );
    assert!(out.status.success());
}

#[test]
fn settings_file_with_an_unknown_key_is_refused_naming_the_file() {
    let dir = temp_dir("unknown-key");
    let cfg = write(&dir, "typo.toml", "[policy]\nhold_wait_tiks = 20\n");
    let run = run_bounded(
        Command::new(bin("wheelchair"))
            .args(["run", "--duration", "5", "--listen"])
            .arg(format!("tcp/127.0.0.1:{}", free_port()))
            .arg("--config")
            .arg(&cfg)
            .arg("--record")
            .arg(dir.join("rec")),
        Duration::from_secs(15),
    );
    let csv = scenario_csv(&dir, "passing", 1);
    let eval = run_bounded(
        Command::new(bin("wheelchair"))
            .arg("evaluate")
            .arg(&csv)
            .arg("--config")
            .arg(&cfg),
        Duration::from_secs(30),
    );
    for (what, out) in [("run", run), ("evaluate", eval)] {
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{what}: refused");
        assert!(
            err.contains(&cfg.display().to_string()) && err.contains("hold_wait_tiks"),
            "{what}: the error names the file and the key: {err}"
        );
    }
}

#[test]
fn a_non_default_setting_in_a_file_changes_the_evaluation() {
    let dir = temp_dir("config-value");
    let csv = scenario_csv(&dir, "passing", 2);
    let eval = |cfg: Option<&Path>| -> serde_json::Value {
        let mut c = Command::new(bin("wheelchair"));
        c.arg("evaluate")
            .arg(&csv)
            .args(["--variant", "guarded", "--format", "json", "--series"]);
        if let Some(p) = cfg {
            c.arg("--config").arg(p);
        }
        let out = run_bounded(&mut c, Duration::from_secs(30));
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let default = eval(None);
    let cfg = write(&dir, "low.toml", "[policy.danger]\nthreshold = 0.5\n");
    let low = eval(Some(&cfg));
    assert_eq!(default["threshold"].as_f64(), Some(1.0));
    assert_eq!(low["threshold"].as_f64(), Some(0.5));
    let waits = |v: &serde_json::Value| {
        v["verdicts"]["danger_fusion"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|x| *x == "Wait")
            .count()
    };
    assert!(
        waits(&low) > waits(&default),
        "a lower threshold waits more: {} vs {}",
        waits(&low),
        waits(&default)
    );
}

// ---- Zenoh options, status, liveliness -----------------------------------------

#[test]
fn zenoh_config_file_sets_the_session() {
    let _g = serial();
    let dir = temp_dir("zenoh-config");
    let port = free_port();
    let prefix = format!("test-zcfg-{}", std::process::id());
    let zc = write(
        &dir,
        "zenoh.json5",
        &format!(
            "{{ mode: \"peer\", listen: {{ endpoints: [\"tcp/127.0.0.1:{port}\"] }}, \
             scouting: {{ multicast: {{ enabled: false }} }} }}"
        ),
    );
    let args = vec![
        "run".to_string(),
        "--zenoh-config".into(),
        zc.display().to_string(),
        "--prefix".into(),
        prefix.clone(),
        "--record".into(),
        dir.join("rec").display().to_string(),
    ];
    let mut w = Proc::start("wheelchair", &bin("wheelchair"), &args, &dir).unwrap();
    // Reachable only on the port the file names.
    let st = query_status(&format!("tcp/127.0.0.1:{port}"), &prefix, "wheelchair", &[]);
    assert_eq!(st["id"], "wheelchair");
    w.stop(Duration::from_secs(10)).unwrap();
    // A broken file is refused, naming it.
    let bad = write(&dir, "bad.json5", "{ listen: ");
    let out = run_bounded(
        Command::new(bin("wheelchair"))
            .args(["run", "--duration", "3", "--zenoh-config"])
            .arg(&bad)
            .arg("--record")
            .arg(dir.join("rec2")),
        Duration::from_secs(15),
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("bad.json5"), "{err}");
}

#[test]
fn status_queryable_and_liveliness_loss_end_to_end() {
    let _g = serial();
    let mut rig = Rig::start("status", &[]).unwrap();
    let ep = rig.ep.clone();
    let up = wait_until(Duration::from_secs(10), || {
        query_status(&ep.wheelchair, &ep.prefix, "wheelchair", &[])["drone_tokens"] == 1
    });
    assert!(up, "the drone's liveliness token reached the wheelchair");
    let st = query_status(&ep.wheelchair, &ep.prefix, "wheelchair", &[]);
    // The public status (issue 10): counters and modes, no refusal details.
    assert_eq!(st["id"], "wheelchair");
    assert!(st["decisions"].as_u64().unwrap() > 0, "{st}");
    assert!(st["published"].as_u64().unwrap() > 0, "{st}");
    assert!(st["refused_total"].is_u64(), "{st}");
    assert!(st.get("refused").is_none(), "no refusal details: {st}");
    let drone = query_status(&ep.drone, &ep.prefix, "drone", &[]);
    assert_eq!(drone["id"], "drone");
    assert_eq!(drone["received"], 0, "{drone}");
    // Counters are live: a later query sees more decisions.
    let n0 = st["decisions"].as_u64().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let n1 = query_status(&ep.wheelchair, &ep.prefix, "wheelchair", &[])["decisions"]
        .as_u64()
        .unwrap();
    assert!(n1 > n0, "{n0} then {n1}");
    // The drone dies: its token vanishes.
    rig.drone.kill();
    let killed_at = wall_now().0;
    let gone = wait_until(Duration::from_secs(10), || {
        query_status(&ep.wheelchair, &ep.prefix, "wheelchair", &[])["drone_tokens"] == 0
    });
    assert!(
        gone,
        "the drone's token vanished from the wheelchair's view"
    );
    std::thread::sleep(Duration::from_millis(200));
    let rec = rig.finish().unwrap();
    let live: Vec<(i64, bool)> = rec
        .inputs
        .iter()
        .filter_map(|e| match e {
            InputEvent::Liveliness {
                now_ns,
                source: Source::DroneCamera,
                alive,
            } => Some((*now_ns, *alive)),
            _ => None,
        })
        .collect();
    assert_eq!(live.first().map(|x| x.1), Some(true), "{live:?}");
    let (lost_at, alive) = *live.last().unwrap();
    assert!(!alive, "{live:?}");
    assert!(lost_at >= killed_at - 5_000_000, "lost after the kill");
    assert_eq!(rec.status["drone_tokens"], 0);
}

#[test]
fn client_mode_through_a_listening_peer() {
    let _g = serial();
    let ep = Endpoints::new("client");
    let dir = temp_dir("client");
    let wa = strings(&[
        "run",
        "--listen",
        &ep.wheelchair,
        "--prefix",
        &ep.prefix,
        "--record",
        &dir.join("rec").display().to_string(),
    ]);
    let mut w = Proc::start("wheelchair", &bin("wheelchair"), &wa, &dir).unwrap();
    let da = strings(&[
        "run",
        "--mode",
        "client",
        "--connect",
        &ep.wheelchair,
        "--prefix",
        &ep.prefix,
    ]);
    let mut d = Proc::start("drone", &bin("drone"), &da, &dir).unwrap();
    // The client drone's token and the client query both go through the peer.
    let client = ["--mode", "client"];
    let seen = wait_until(Duration::from_secs(10), || {
        query_status(&ep.wheelchair, &ep.prefix, "wheelchair", &client)["drone_tokens"] == 1
    });
    assert!(seen, "a client drone is seen by the peer it connected to");
    let drone = query_status(&ep.wheelchair, &ep.prefix, "drone", &client);
    assert_eq!(drone["id"], "drone", "client -> peer -> client query");
    let bad = run_bounded(
        Command::new(bin("drone")).args(["run", "--mode", "router", "--duration", "1"]),
        Duration::from_secs(10),
    );
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--mode"));
    d.stop(Duration::from_secs(10)).unwrap();
    w.stop(Duration::from_secs(10)).unwrap();
}

// ---- the WAIT hold, live -------------------------------------------------------

/// Publishes RSU readings into a running wheelchair from this test's own
/// Zenoh session: 5 m every 100 ms for 3 s, except one reading of 0.3 m at
/// 1.9 s and none at 2.0 s. Returns the wall time of the close reading.
fn publish_rsu_with_one_close_reading(ep: &Endpoints) -> i64 {
    let net = NetArgs {
        mode: ZenohMode::Peer,
        listen: vec![],
        connect: vec![ep.wheelchair.clone()],
        zenoh_config: None,
        multicast: false,
        prefix: ep.prefix.clone(),
    };
    let key = net.keys().rsu_ranges();
    let rt = crossing_net::process::runtime().unwrap();
    rt.block_on(async {
        let session = net.open().await.unwrap();
        std::thread::sleep(Duration::from_millis(1000));
        let t0 = wall_now().0;
        let mut close_at = 0;
        for (seq, k) in (0..=30i64).enumerate() {
            sleep_until_wall(t0 + k * 100_000_000);
            if k == 20 {
                continue;
            }
            let now = wall_now().0;
            let d = if k == 19 { 0.3 } else { 5.0 };
            if k == 19 {
                close_at = now;
            }
            let r = RsuReading {
                epoch: 77,
                seq: seq as u64,
                time_ns: now,
                ranges: [d; 4],
            };
            session.put(&key, wire::encode(&r)).await.unwrap();
        }
        std::thread::sleep(Duration::from_millis(300));
        let _ = session.close().await;
        close_at
    })
}

fn hold_after_close_reading(label: &str, config: Option<&str>, hold_ms: i64) {
    let dir = temp_dir(label);
    let mut extra = vec![];
    if let Some(text) = config {
        extra = vec![
            "--config".to_string(),
            write(&dir, "hold.toml", text).display().to_string(),
        ];
    }
    let extra: Vec<&str> = extra.iter().map(String::as_str).collect();
    let mut rig = Rig::start(label, &extra).unwrap();
    let close_at = publish_rsu_with_one_close_reading(&rig.ep);
    let rec = rig.finish().unwrap();
    let arrived = rec
        .measurements(Source::Range)
        .iter()
        .find(|(_, m)| m.distance.0 < 1.0)
        .map(|(now, _)| *now)
        .expect("the close reading arrived");
    assert!(arrived >= close_at);
    let before: Vec<&Decision> = rec
        .decisions
        .iter()
        .filter(|d| d.time.0 < arrived && d.time.0 > arrived - 300_000_000)
        .collect();
    assert!(
        before.iter().any(|d| d.verdict == Verdict::Cross),
        "CROSS on the far car before the close reading"
    );
    let held: Vec<&Decision> = rec
        .decisions
        .iter()
        .filter(|d| d.time.0 >= arrived && d.time.0 <= arrived + hold_ms * 1_000_000)
        .collect();
    assert!(
        held.len() as i64 >= hold_ms / 10 - 2,
        "{} ticks",
        held.len()
    );
    for d in held {
        assert_eq!(d.verdict, Verdict::Wait, "within the hold: {d:?}");
    }
    assert!(
        rec.decisions
            .iter()
            .any(|d| d.time.0 > arrived + hold_ms * 1_000_000 && d.verdict == Verdict::Cross),
        "CROSS again after the hold"
    );
    if config.is_some() {
        let report = rec.offline(Some(&dir.join("hold.toml")));
        assert_eq!(report["comparison"]["mismatches"], 0);
    }
}

#[test]
fn wait_hold_lasts_at_least_the_rsu_deadline_live() {
    let _g = serial();
    // Default settings: the RSU vetoed, so the hold is its deadline (350 ms),
    // although hold_wait_ticks is only 10.
    hold_after_close_reading("hold-default", None, 350);
}

#[test]
fn wait_hold_from_the_settings_file_live() {
    let _g = serial();
    hold_after_close_reading("hold-file", Some("[policy]\nhold_wait_ticks = 80\n"), 800);
}

// ---- settings that change the live decisions (recorded run) -----------------

/// Replays the recorded run through a wheelchair started with `config`;
/// returns the recording (checked against the offline replay with the same
/// file, and shown to differ from the defaults' replay of the same inputs).
fn live_with(label: &str, config: &str, kill_drone_at_s: Option<f64>) -> Option<Recording> {
    let csv = dataset_path()?;
    let dir = temp_dir(label);
    let cfg = write(&dir, "w.toml", config);
    let mut rig = Rig::start(label, &["--config", &cfg.display().to_string()]).unwrap();
    let mut sb = rig.replay(&csv, &[]).unwrap();
    let start = sb
        .wait_json("replay_start", Duration::from_secs(10))
        .unwrap();
    if let Some(t) = kill_drone_at_s {
        sleep_until_wall(start["base_ns"].as_i64().unwrap() + (t * 1e9) as i64);
        rig.drone.kill();
    }
    assert!(sb.wait_exit(Duration::from_secs(30)).unwrap().success());
    std::thread::sleep(Duration::from_millis(300));
    let rec = rig.finish().unwrap();
    rec.assert_every_tick();
    let same = rec.offline(Some(&cfg));
    assert_eq!(
        same["comparison"]["mismatches"], 0,
        "{label}: live vs offline with the same file: {}",
        same["comparison"]["first_mismatch"]
    );
    let defaults = rec.offline(None);
    assert!(
        defaults["comparison"]["mismatches"].as_u64().unwrap() > 0,
        "{label}: the file changed nothing"
    );
    Some(rec)
}

#[test]
fn danger_fusion_live() {
    let _g = serial();
    let Some(rec) = live_with("fusion-danger", "[policy]\nfusion = \"danger\"\n", None) else {
        return;
    };
    assert!(rec.decisions.iter().any(|d| d.mode == Mode::Full));
    assert!(rec.decisions.iter().any(|d| d.verdict == Verdict::Cross));
}

#[test]
fn voting_fusion_live() {
    let _g = serial();
    let Some(rec) = live_with("fusion-voting", "[policy]\nfusion = \"voting\"\n", None) else {
        return;
    };
    assert!(rec.decisions.iter().any(|d| d.mode == Mode::Full));
    assert!(rec.decisions.iter().any(|d| d.verdict == Verdict::Wait));
}

#[test]
fn tracking_fusion_live() {
    let _g = serial();
    let Some(rec) = live_with("fusion-tracking", "[policy]\nfusion = \"tracking\"\n", None) else {
        return;
    };
    assert!(rec.decisions.iter().any(|d| d.mode == Mode::Full));
    assert!(rec.decisions.iter().any(|d| d.verdict == Verdict::Wait));
    // Its trust in each source and its counters are in status.json.
    let t = &rec.status["tracking"];
    assert!(
        t["sources"]["range"]["accepted"].as_u64().unwrap_or(0) > 0,
        "{}",
        rec.status
    );
    for s in ["range", "wheelchair_camera", "drone_camera"] {
        let h = t["sources"][s]["health"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&h), "{s}: {h}");
    }
}

#[test]
fn local_degraded_policy_live() {
    let _g = serial();
    let Some(rec) = live_with(
        "degraded-local",
        "[policy.degraded]\npolicy = \"local\"\n",
        Some(7.6),
    ) else {
        return;
    };
    let last_drone = rec
        .measurements(Source::DroneCamera)
        .iter()
        .map(|(_, m)| m.time.0)
        .max()
        .expect("the drone delivered before the kill");
    let after: Vec<&Decision> = rec
        .decisions
        .iter()
        .filter(|d| d.time.0 > last_drone + 110_000_000)
        .collect();
    assert!(after.len() > 50);
    for d in &after {
        assert!(
            matches!(d.mode, Mode::LocalFusion | Mode::NoFreshSource),
            "{d:?}"
        );
        assert!(d.used[Source::DroneCamera].is_none());
    }
    assert!(
        after.iter().filter(|d| d.mode == Mode::LocalFusion).count() > 10,
        "local fusion took over"
    );
    assert!(!rec.decisions.iter().any(|d| d.mode == Mode::SingleSensor));
}

#[test]
fn killed_drone_loses_its_token_and_the_wheelchair_degrades_at_once() {
    let _g = serial();
    let Some(csv) = dataset_path() else { return };
    let mut rig = Rig::start("liveliness-kill", &[]).unwrap();
    let mut sb = rig.replay(&csv, &[]).unwrap();
    let start = sb
        .wait_json("replay_start", Duration::from_secs(10))
        .unwrap();
    sleep_until_wall(start["base_ns"].as_i64().unwrap() + 7_600_000_000);
    rig.drone.kill();
    assert!(sb.wait_exit(Duration::from_secs(30)).unwrap().success());
    let rec = rig.finish().unwrap();
    rec.assert_every_tick();
    let lost = rec
        .inputs
        .iter()
        .find_map(|e| match e {
            InputEvent::Liveliness {
                now_ns,
                alive: false,
                ..
            } => Some(*now_ns),
            _ => None,
        })
        .expect("the token vanished");
    let last_drone = rec
        .measurements(Source::DroneCamera)
        .iter()
        .map(|(now, _)| *now)
        .max()
        .unwrap();
    // The token goes with the process (its TCP link closes), well before
    // the drone's 100 ms staleness deadline would have degraded the mode.
    assert!(
        lost < last_drone + 100_000_000,
        "token lost {} ms after the last drone sample",
        (lost - last_drone) / 1_000_000
    );
    let first_after = rec
        .decisions
        .iter()
        .find(|d| d.time.0 >= lost)
        .expect("decisions after the loss");
    // (A still-fresh drone sample may still veto, so `used` may list it.)
    assert_ne!(first_after.mode, Mode::Full, "{first_after:?}");
    assert!(rec
        .decisions
        .iter()
        .any(|d| d.time.0 > lost && d.mode == Mode::SingleSensor));
}

// ---- sim-bridge commands -------------------------------------------------------

#[test]
fn replay_speed_and_stop_at_shape_the_published_streams() {
    let _g = serial();
    let Some(csv) = dataset_path() else { return };
    let mut rig = Rig::start("replay-speed", &[]).unwrap();
    let mut sb = rig
        .replay(&csv, &["--speed", "2", "--stop-at", "8.0"])
        .unwrap();
    let start = sb
        .wait_json("replay_start", Duration::from_secs(10))
        .unwrap();
    assert!(sb.wait_exit(Duration::from_secs(30)).unwrap().success());
    std::thread::sleep(Duration::from_millis(300));
    let rec = rig.finish().unwrap();
    assert_eq!(start["speed"].as_f64(), Some(2.0));
    let base = start["base_ns"].as_i64().unwrap();
    let run = crossing_data::dataset::load(&csv).unwrap();
    let streams = crossing_data::replay_streams::streams(&run);
    let t_first = streams[0].time.0;
    let sent: Vec<_> = streams.iter().filter(|x| x.time.as_secs() <= 8.0).collect();
    assert!(sent.len() < streams.len(), "--stop-at cut the run");
    use crossing_data::replay_streams::StreamSource;
    let want: Vec<i64> = sent
        .iter()
        .filter(|x| x.source == StreamSource::Onboard(Source::Range))
        .map(|x| base + t_first + ((x.time.0 - t_first) as f64 / 2.0).round() as i64)
        .collect();
    let got: Vec<i64> = rec
        .measurements(Source::Range)
        .iter()
        .map(|(_, m)| m.time.0)
        .collect();
    assert_eq!(got, want, "RSU stamps at twice the speed, up to 8 s");
}

#[test]
fn record_follow_and_score_see_the_wheelchairs_decisions() {
    let _g = serial();
    let mut rig = Rig::start("record", &[]).unwrap();
    let out = rig.dir.join("sb-record");
    let ra = strings(&[
        "record",
        "--follow",
        "--connect",
        &rig.ep.wheelchair,
        "--prefix",
        &rig.ep.prefix,
        "--out",
        &out.display().to_string(),
    ]);
    let mut recorder = Command::new(bin("sim-bridge"));
    recorder
        .args(&ra)
        .stdout(Stdio::piped())
        .stderr(Stdio::null());
    let mut child = recorder.spawn().unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut t = String::new();
        let _ = stdout.read_to_string(&mut t);
        t
    });
    publish_scenario(&rig.ep, &rig.dir, "braking");
    std::thread::sleep(Duration::from_millis(300));
    let _ = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status();
    let t0 = Instant::now();
    let st = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        if t0.elapsed() > Duration::from_secs(15) {
            let _ = child.kill();
            panic!("sim-bridge record did not stop");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(st.success());
    let text = reader.join().unwrap();
    let rec = rig.finish().unwrap();
    // --follow: a line at every change of verdict or mode.
    let follow: Vec<&str> = text.lines().filter(|l| l.starts_with("tick ")).collect();
    assert!(follow.iter().any(|l| l.contains("WAIT")), "{text}");
    assert!(follow.iter().any(|l| l.contains("CROSS")), "{text}");
    let changes = rec
        .decisions
        .windows(2)
        .filter(|w| (w[0].verdict, w[0].mode) != (w[1].verdict, w[1].mode))
        .count();
    assert!(
        follow.len() > changes / 2,
        "{} lines, {changes} changes",
        follow.len()
    );
    // What it stored is what the wheelchair decided (all but the cause of
    // a WAIT, which the wire does not carry).
    let stored: Vec<Decision> = read_jsonl(&out.join("decisions.jsonl")).unwrap();
    assert!(stored.len() > 300, "{}", stored.len());
    let by_tick: std::collections::HashMap<i64, &Decision> =
        rec.decisions.iter().map(|d| (d.tick.0, d)).collect();
    let mut matched = 0;
    for d in &stored {
        if let Some(w) = by_tick.get(&d.tick.0) {
            assert_eq!(d.cause, None, "tick {}", d.tick.0);
            assert_eq!(*d, Decision { cause: None, ..**w }, "tick {}", d.tick.0);
            matched += 1;
        }
    }
    assert!(
        matched * 10 >= stored.len() * 9,
        "{matched} of {}",
        stored.len()
    );
    // score: the recorder's files and the wheelchair's own give one score.
    let score = |dec: &Path, truth: &Path| -> serde_json::Value {
        let o = run_bounded(
            Command::new(bin("sim-bridge"))
                .arg("score")
                .arg(dec)
                .arg("--truth")
                .arg(truth),
            Duration::from_secs(30),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        serde_json::from_str(text.lines().last().unwrap()).unwrap()
    };
    // The recorder joins after the wheelchair and leaves before it, so
    // the wheelchair's own decisions are cut to the ticks the recorder
    // stored: the same decisions against the same truth give the same score.
    let stored_ticks: std::collections::HashSet<i64> = stored.iter().map(|d| d.tick.0).collect();
    let own_cut = out.join("own-decisions.jsonl");
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&own_cut).unwrap());
        for d in rec
            .decisions
            .iter()
            .filter(|d| stored_ticks.contains(&d.tick.0))
        {
            crossing_data::record::write_line(&mut f, d).unwrap();
        }
    }
    let own_truth = rec.dir.join("inputs.jsonl");
    let recorded = score(&out.join("decisions.jsonl"), &out.join("truth.jsonl"));
    let own = score(&own_cut, &own_truth);
    assert!(recorded["ticks"].as_u64().unwrap() > 100, "{recorded}");
    assert!(
        recorded["dangerous_ticks"].as_u64().unwrap() > 0,
        "{recorded}"
    );
    // The recorder's files give the score of the wheelchair's own.
    for k in ["ticks", "unsafe_cross_ticks", "cross_in_danger_ticks"] {
        assert_eq!(recorded[k], own[k], "{k}: {recorded} vs {own}");
    }
}

#[test]
fn latency_runs_and_prints_sane_figures() {
    let _g = serial();
    let base = free_port().min(31_000);
    let out = run_bounded(
        Command::new(bin("sim-bridge")).args([
            "latency",
            "--samples",
            "200",
            "--rate",
            "100",
            "--veto-trials",
            "0",
            "--base-port",
            &base.to_string(),
        ]),
        Duration::from_secs(60),
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut rows = 0;
    for l in text.lines().filter(|l| l.contains(" n=")) {
        let num = |tag: &str| -> f64 {
            let i = l.find(tag).unwrap_or_else(|| panic!("{tag} in {l}")) + tag.len();
            l[i..].split_whitespace().next().unwrap().parse().unwrap()
        };
        let n = num("n=");
        let (p50, p99, max) = (num("p50"), num("p99"), num("max"));
        assert!(n >= 180.0, "most samples arrived: {l}");
        assert!(0.0 < p50 && p50 <= p99 && p99 <= max, "{l}");
        assert!(p99 < 100_000.0, "p99 below 100 ms on loopback: {l}");
        rows += 1;
    }
    assert_eq!(rows, 2, "floor and system rows: {text}");
    assert!(text.contains("ratio"), "{text}");
}

/// `sim-bridge latency`'s veto phase, briefly: every dangerous sample put
/// while the real wheelchair says CROSS ends in a WAIT that used it, no
/// CROSS uses one, and each trial gives its three intervals (from the put,
/// and from the arrival in the wheelchair's input recording).
#[test]
fn latency_veto_trials_all_end_in_wait() {
    let _g = serial();
    let base = free_port().min(31_000);
    let trials = 20;
    let out = run_bounded(
        Command::new(bin("sim-bridge")).args([
            "latency",
            "--samples",
            "20",
            "--veto-trials",
            &trials.to_string(),
            "--base-port",
            &base.to_string(),
        ]),
        Duration::from_secs(120),
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary = text
        .lines()
        .find(|l| l.starts_with("veto trials over TCP:"))
        .unwrap_or_else(|| panic!("no veto summary: {text}"));
    let after = |tag: &str| -> u64 {
        let i = summary
            .find(tag)
            .unwrap_or_else(|| panic!("{tag} in {summary}"))
            + tag.len();
        summary[i..]
            .trim_start()
            .split(|c: char| !c.is_ascii_digit())
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert_eq!(after("over TCP:"), trials, "{summary}");
    assert_eq!(after("ended in WAIT:"), trials, "every trial: {summary}");
    assert_eq!(after("CROSS on a dangerous sample:"), 0, "{summary}");
    let veto_rows: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("veto, ") && l.contains(" n="))
        .collect();
    assert_eq!(veto_rows.len(), 3, "put and two arrival rows: {text}");
    for l in veto_rows {
        let num = |tag: &str| -> f64 {
            let i = l.find(tag).unwrap_or_else(|| panic!("{tag} in {l}")) + tag.len();
            l[i..].split_whitespace().next().unwrap().parse().unwrap()
        };
        assert_eq!(num("n="), trials as f64, "a sample per trial: {l}");
        let (p50, p99, max) = (num("p50"), num("p99"), num("max"));
        assert!(0.0 < p50 && p50 <= p99 && p99 <= max, "{l}");
    }
}

// ---- the drone's input recording ---------------------------------------------

#[test]
fn drone_input_recording_replays_to_its_published_estimates() {
    let _g = serial();
    let ep = Endpoints::new("drone-replay");
    let dir = temp_dir("drone-replay");
    let rec_dir = dir.join("drone");
    let dump = dir.join("dump.jsonl");
    let da = strings(&[
        "run",
        "--listen",
        &ep.drone,
        "--prefix",
        &ep.prefix,
        "--record",
        &rec_dir.display().to_string(),
        "--dump",
        &dump.display().to_string(),
    ]);
    let mut drone = Proc::start("drone", &bin("drone"), &da, &dir).unwrap();
    // No wheelchair: the scenario goes to the drone alone.
    let wa = strings(&[
        "run",
        "--listen",
        &ep.wheelchair,
        "--prefix",
        &ep.prefix,
        "--record",
        &dir.join("w").display().to_string(),
    ]);
    let mut w = Proc::start("wheelchair", &bin("wheelchair"), &wa, &dir).unwrap();
    // two_cars/3: the scenario with the most drone camera samples (33).
    publish_scenario(&ep, &dir, "two_cars");
    std::thread::sleep(Duration::from_millis(300));
    drone.stop(Duration::from_secs(10)).unwrap();
    w.stop(Duration::from_secs(10)).unwrap();
    let inputs: Vec<DroneInputEvent> =
        crossing_data::segments::read_recording(&rec_dir.join("inputs.jsonl"))
            .unwrap()
            .events;
    assert!(inputs.len() >= 30, "{} inputs", inputs.len());
    let live: Vec<DistanceEstimate> = read_jsonl(&dump).unwrap();
    assert!(live.len() >= 20, "{} estimates", live.len());
    let out = run_bounded(
        Command::new(bin("drone"))
            .arg("replay")
            .arg(rec_dir.join("inputs.jsonl")),
        Duration::from_secs(30),
    );
    assert!(out.status.success());
    let replayed: Vec<DistanceEstimate> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(replayed.len(), live.len());
    // Everything but the process epoch and the publication instant.
    let key = |e: &DistanceEstimate| (e.source, e.seq, e.time_ns, e.distance, e.rates, e.detection);
    for (i, (r, l)) in replayed.iter().zip(&live).enumerate() {
        assert_eq!(key(r), key(l), "estimate #{i}");
    }
    assert!(live.iter().any(|e| e.rates.is_some_and(|(v, _)| v > 0.0)));
}
