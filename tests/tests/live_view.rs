//! The live view (`sim-bridge view`) and the readable status, with the
//! real binaries: the wheelchair and the drone deciding on a simulated
//! scene, the view joined to the wheelchair over Zenoh, and a Foxglove
//! WebSocket client written here from the protocol
//! (`foxglove.sdk.v1`, the successor of `foxglove.websocket.v1`: serverInfo, advertise, subscribe, binary
//! message data). What the client receives is compared with the
//! wheelchair's own recording; the view's MCAP is read back by the
//! independent `mcap` Python package (`tools/view/mcap_check.py`).

use std::collections::BTreeMap;
use std::net::TcpStream;
use std::process::Command;
use std::time::{Duration, Instant};

use crossing_core::Verdict;
use crossing_tests::rig::Rig;
use crossing_tests::{bin, free_port, run_bounded, serial, strings, workspace, Proc, TlsFiles};
use serde_json::{json, Value};
use tungstenite::client::IntoClientRequest;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

type Ws = WebSocket<MaybeTlsStream<TcpStream>>;

/// Opens a Foxglove WebSocket session on `port`; returns the socket and
/// the server's negotiated subprotocol.
fn connect(port: u16) -> (Ws, String) {
    let mut req = format!("ws://127.0.0.1:{port}")
        .into_client_request()
        .unwrap();
    req.headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let (mut ws, resp) = tungstenite::connect(req).expect("the view accepts a WebSocket");
    if let MaybeTlsStream::Plain(s) = ws.get_mut() {
        s.set_read_timeout(Some(Duration::from_millis(200)))
            .unwrap();
    }
    let proto = resp
        .headers()
        .get("Sec-WebSocket-Protocol")
        .map(|v| v.to_str().unwrap().to_owned())
        .unwrap_or_default();
    (ws, proto)
}

/// The next message, or `None` after the read timeout.
fn next(ws: &mut Ws) -> Option<Message> {
    match ws.read() {
        Ok(m) => Some(m),
        Err(tungstenite::Error::Io(e))
            if matches!(
                e.kind(),
                std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
            ) =>
        {
            None
        }
        Err(e) => panic!("WebSocket read: {e}"),
    }
}

/// A binary `message data` frame: opcode 1, subscription id (u32 LE),
/// log time (u64 LE), payload.
fn message_data(b: &[u8]) -> Option<(u32, u64, &[u8])> {
    if b.len() < 13 || b[0] != 1 {
        return None;
    }
    let sub = u32::from_le_bytes(b[1..5].try_into().ok()?);
    let t = u64::from_le_bytes(b[5..13].try_into().ok()?);
    Some((sub, t, &b[13..]))
}

fn start_view(rig: &Rig, record: &std::path::Path) -> (Proc, u16) {
    let args = strings(&[
        "view",
        "--connect",
        &rig.ep.wheelchair,
        "--prefix",
        &rig.ep.prefix,
        "--ws-host",
        "127.0.0.1",
        "--ws-port",
        "0",
        "--status-every-ms",
        "300",
        "--record",
        record.to_str().unwrap(),
    ]);
    let mut view = Proc::start("view", &bin("sim-bridge"), &args, &rig.dir).unwrap();
    let ev = view
        .wait_json("view_listening", Duration::from_secs(20))
        .unwrap();
    (view, ev["port"].as_u64().unwrap() as u16)
}

fn mcap_check(file: &std::path::Path, dump: &[&str]) -> Option<Value> {
    let mut c = Command::new("python3");
    c.arg(workspace().join("tools/view/mcap_check.py"))
        .arg(file);
    for d in dump {
        c.args(["--dump", d]);
    }
    let out = run_bounded(&mut c, Duration::from_secs(60));
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        if err.contains("ModuleNotFoundError") && std::env::var_os("CI").is_none() {
            println!("SKIPPED: mcap_check: {err}");
            return None;
        }
        panic!("mcap_check failed: {err}");
    }
    Some(serde_json::from_slice(&out.stdout).unwrap())
}

#[test]
fn a_foxglove_client_sees_the_decisions_the_wheelchair_recorded() {
    let _g = serial();
    let mut rig = Rig::start("view", &[]).unwrap();
    let mcap = rig.dir.join("view.mcap");
    let (mut view, port) = start_view(&rig, &mcap);
    let (mut ws, proto) = connect(port);
    assert_eq!(proto, "foxglove.sdk.v1");

    // serverInfo first, then the advertised channels.
    let mut channels: BTreeMap<String, Value> = BTreeMap::new();
    let mut server_info = None;
    let t0 = Instant::now();
    while (server_info.is_none() || !channels.contains_key("/decision"))
        && t0.elapsed() < Duration::from_secs(10)
    {
        if let Some(Message::Text(t)) = next(&mut ws) {
            let v: Value = serde_json::from_str(t.as_str()).unwrap();
            match v["op"].as_str() {
                Some("serverInfo") => server_info = Some(v),
                Some("advertise") => {
                    for c in v["channels"].as_array().unwrap() {
                        channels.insert(c["topic"].as_str().unwrap().to_owned(), c.clone());
                    }
                }
                _ => {}
            }
        }
    }
    assert!(server_info.is_some(), "no serverInfo");
    for topic in [
        "/decision",
        "/belief",
        "/estimate/range",
        "/estimate/wheelchair_camera",
        "/estimate/drone_camera",
        "/truth",
        "/camera/wheelchair/image",
        "/camera/drone/annotations",
        "/log",
    ] {
        assert!(
            channels.contains_key(topic),
            "{topic} not advertised: {channels:?}"
        );
    }
    assert_eq!(
        channels["/camera/wheelchair/image"]["schemaName"],
        "foxglove.CompressedImage"
    );
    assert_eq!(
        channels["/camera/drone/annotations"]["schemaName"],
        "foxglove.ImageAnnotations"
    );
    assert_eq!(channels["/log"]["schemaName"], "foxglove.Log");
    let dec = &channels["/decision"];
    assert_eq!(dec["encoding"], "json");
    assert_eq!(dec["schemaEncoding"], "jsonschema");
    let schema: Value = serde_json::from_str(dec["schema"].as_str().unwrap()).unwrap();
    assert_eq!(
        schema["properties"]["verdict"]["enum"],
        json!(["CROSS", "WAIT"])
    );

    let subs: Vec<(u32, &str)> = vec![
        (1, "/decision"),
        (2, "/truth"),
        (3, "/estimate/range"),
        (4, "/belief"),
    ];
    let subscribe = json!({"op": "subscribe", "subscriptions": subs.iter()
        .map(|(id, t)| json!({"id": id, "channelId": channels[*t]["id"]}))
        .collect::<Vec<_>>()});
    ws.send(Message::Text(subscribe.to_string().into()))
        .unwrap();

    let mut sb = Rig::publish_scene(&rig.ep, &rig.dir, "passing", 3, 2000).unwrap();
    let mut got: BTreeMap<u32, Vec<Value>> = BTreeMap::new();
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(60) {
        if let Some(Message::Binary(b)) = next(&mut ws) {
            if let Some((sub, _, payload)) = message_data(&b) {
                got.entry(sub)
                    .or_default()
                    .push(serde_json::from_slice(payload).expect("JSON message data"));
            }
        }
        if let Ok(Some(status)) = sb.try_wait() {
            assert!(status.success(), "simulate failed");
            break;
        }
    }
    assert!(
        t0.elapsed() < Duration::from_secs(60),
        "simulate did not end"
    );
    std::thread::sleep(Duration::from_millis(300));
    let drain = Instant::now();
    while drain.elapsed() < Duration::from_millis(500) {
        if let Some(Message::Binary(b)) = next(&mut ws) {
            if let Some((sub, _, payload)) = message_data(&b) {
                got.entry(sub)
                    .or_default()
                    .push(serde_json::from_slice(payload).unwrap());
            }
        }
    }
    drop(ws);
    view.stop(Duration::from_secs(10)).unwrap();
    let rec = rig.finish().unwrap();

    // Every decision the client got for a tick the recording holds at the
    // same revision says what the wheelchair recorded.
    let recorded: BTreeMap<(i64, u32), _> = rec
        .decisions
        .iter()
        .map(|d| ((d.tick.0, d.revision), d))
        .collect();
    let live = got.get(&1).cloned().unwrap_or_default();
    assert!(
        live.len() > 300,
        "only {} decisions through the view",
        live.len()
    );
    let mut matched = 0;
    for m in &live {
        let key = (
            m["tick"].as_i64().unwrap(),
            m["revision"].as_u64().unwrap() as u32,
        );
        if let Some(d) = recorded.get(&key) {
            matched += 1;
            assert_eq!(m["verdict"], d.verdict.to_string(), "tick {}", key.0);
            assert_eq!(m["cross"], u8::from(d.verdict == Verdict::Cross));
            assert_eq!(m["danger"].as_f64(), d.danger.level(), "tick {}", key.0);
            assert_eq!(m["valid_until_ns"], d.valid_until.0);
        }
    }
    assert!(
        matched * 10 >= live.len() * 9,
        "{matched} of {} decisions found in the recording",
        live.len()
    );
    assert!(live.iter().any(|m| m["verdict"] == "CROSS"));
    assert!(live.iter().any(|m| m["verdict"] == "WAIT"));
    assert!(
        got.get(&2).is_some_and(|t| !t.is_empty()),
        "no truth through the view"
    );
    assert!(
        got.get(&3).is_some_and(|t| !t.is_empty()),
        "no RSU estimate through the view"
    );
    let beliefs = got.get(&4).cloned().unwrap_or_default();
    assert_beliefs_agree_with_decisions(&beliefs, &live);
    println!(
        "view: {} decisions ({matched} matched the recording), {} beliefs, {} truth, {} RSU estimates",
        live.len(),
        beliefs.len(),
        got[&2].len(),
        got[&3].len()
    );

    // The same channels in the view's MCAP, each valid under its schema.
    let Some(back) = mcap_check(&mcap, &["/decision"]) else {
        return;
    };
    assert_eq!(back["errors"], json!([]), "{back}");
    let topics = &back["topics"];
    assert_eq!(topics["/decision"]["schema"], "crossing.Decision");
    let n = topics["/decision"]["count"].as_u64().unwrap() as usize;
    assert!(
        n >= live.len() * 9 / 10,
        "{n} decisions in the MCAP, {} live",
        live.len()
    );
    assert!(
        topics["/status/wheelchair"]["count"].as_u64().unwrap() > 0,
        "{topics}"
    );
}

/// The wheelchair publishes its belief while the view subscribes, ten a
/// second and at every change of verdict, and each agrees with the
/// decision of its tick and revision: a source that vetoes means WAIT, a CROSS rests
/// on a source that supports it, and the nearest distance is the sources'
/// minimum.
fn assert_beliefs_agree_with_decisions(beliefs: &[Value], decisions: &[Value]) {
    let key = |v: &Value| (v["tick"].as_i64().unwrap(), v["revision"].as_u64().unwrap());
    let by_key: BTreeMap<(i64, u64), &Value> = decisions.iter().map(|d| (key(d), d)).collect();
    let ticks = decisions.iter().filter(|d| d["revision"] == 0).count();
    let changes = decisions
        .windows(2)
        .filter(|w| w[0]["verdict"] != w[1]["verdict"])
        .count();
    assert!(
        beliefs.len() * 100 >= ticks * 8 && beliefs.len() <= ticks / 10 + changes + 5,
        "{} beliefs for {ticks} ticks and {changes} changes of verdict",
        beliefs.len()
    );
    let (mut vetoed, mut supported) = (0, 0);
    for b in beliefs {
        let Some(d) = by_key.get(&key(b)) else {
            continue;
        };
        let sources: Vec<&Value> = b["sources"].as_object().unwrap().values().collect();
        if sources.iter().any(|s| s["vetoes"] == true) {
            vetoed += 1;
            assert_eq!(d["verdict"], "WAIT", "a veto in {b} but {d}");
        }
        if d["verdict"] == "CROSS" {
            supported += 1;
            assert!(sources.iter().any(|s| s["supports"] == true), "{b} for {d}");
        }
        let min = sources
            .iter()
            .filter_map(|s| s["nearest_m"].as_f64())
            .min_by(f64::total_cmp);
        assert_eq!(b["nearest_m"].as_f64(), min, "{b}");
    }
    assert!(
        vetoed > 0 && supported > 0,
        "vetoed {vetoed}, supported {supported}"
    );
}

#[test]
fn a_recording_becomes_the_same_channels_and_every_message_decodes() {
    let _g = serial();
    let mut rig = Rig::start("view-rec", &[]).unwrap();
    let mut sb = Rig::publish_scene(&rig.ep, &rig.dir, "passing", 4, 1500).unwrap();
    assert!(sb.wait_exit(Duration::from_secs(60)).unwrap().success());
    std::thread::sleep(Duration::from_millis(300));
    let rec = rig.finish().unwrap();
    let out = rig.dir.join("rec.mcap");
    let r = run_bounded(
        Command::new(bin("sim-bridge"))
            .arg("to-mcap")
            .arg(&rec.dir)
            .arg("--out")
            .arg(&out),
        Duration::from_secs(60),
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let Some(back) = mcap_check(&out, &["/decision"]) else {
        return;
    };
    assert_eq!(back["errors"], json!([]), "{back}");
    let dec = back["messages"]["/decision"].as_array().unwrap();
    assert_eq!(dec.len(), rec.decisions.len());
    for (m, d) in dec.iter().zip(&rec.decisions) {
        assert_eq!(m["data"]["tick"], d.tick.0);
        assert_eq!(m["data"]["verdict"], d.verdict.to_string());
        assert_eq!(m["log_time"], d.time.0);
    }
    let measurements = rec
        .inputs
        .iter()
        .filter(|e| matches!(e, crossing_data::record::InputEvent::Measurement { .. }))
        .count() as u64;
    let topics = back["topics"].as_object().unwrap();
    let estimates: u64 = topics
        .iter()
        .filter(|(t, _)| t.starts_with("/estimate/"))
        .map(|(_, v)| v["count"].as_u64().unwrap())
        .sum();
    assert_eq!(estimates, measurements);
    assert!(topics["/truth"]["count"].as_u64().unwrap() > 0);
}

#[test]
fn sim_bridge_status_reads_for_a_person_and_for_scripts() {
    let _g = serial();
    let mut rig = Rig::start("status-view", &[]).unwrap();
    let base = [
        "status",
        "--connect",
        &rig.ep.wheelchair,
        "--prefix",
        &rig.ep.prefix,
        "--timeout-ms",
        "8000",
    ];
    let run = |extra: &[&str]| {
        let out = run_bounded(
            Command::new(bin("sim-bridge")).args(base).args(extra),
            Duration::from_secs(30),
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let human = run(&[]);
    assert!(human.starts_with("wheelchair: answering"), "{human}");
    assert!(human.contains("last decision: WAIT"), "{human}");
    assert!(human.contains("range "), "{human}");
    assert!(human.contains("drone link: "), "{human}");
    assert!(human.contains("since start:"), "{human}");
    let j: Value = serde_json::from_str(run(&["--json"]).trim()).unwrap();
    assert_eq!(j["id"], "wheelchair");
    let watched = run(&["--json", "--watch", "--interval-ms", "200", "--count", "3"]);
    let lines: Vec<Value> = watched
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3);
    let d = |v: &Value| v["decisions"].as_u64().unwrap();
    assert!(
        d(&lines[2]) > d(&lines[0]),
        "the counters move between reports"
    );
    rig.finish().unwrap();
}

/// Decisions received on `/decision` through the view on `port` within `window`.
fn decisions_within(port: u16, window: Duration) -> usize {
    let (mut ws, _) = connect(port);
    let t0 = Instant::now();
    let mut id = None;
    let mut n = 0;
    while t0.elapsed() < window {
        match next(&mut ws) {
            Some(Message::Text(t)) if id.is_none() => {
                let v: Value = serde_json::from_str(t.as_str()).unwrap();
                let found = v["channels"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .find(|c| c["topic"] == "/decision");
                if let Some(c) = found {
                    id = Some(c["id"].clone());
                    let s = json!({"op": "subscribe", "subscriptions": [{"id": 7, "channelId": c["id"]}]});
                    ws.send(Message::Text(s.to_string().into())).unwrap();
                }
            }
            Some(Message::Binary(b)) => {
                n += usize::from(message_data(&b).is_some_and(|m| m.0 == 7))
            }
            _ => {}
        }
    }
    n
}

#[test]
fn a_stranger_without_a_certificate_gets_nothing_through_the_view() {
    let _g = serial();
    let dir = crossing_tests::temp_dir("view-tls");
    let prefix = format!("view-tls-{}", std::process::id());
    let tls = TlsFiles::make(&dir, &prefix, &["wheelchair", "drone", "operator"], None);
    let file = |n: &str| tls.file(n);
    let net = crossing_tests::rig::RigNet {
        scheme: Some("tls".into()),
        prefix: Some(prefix.clone()),
        wheelchair: Some(file("wheelchair")),
        drone: Some(file("drone")),
        feed: None,
    };
    let mut rig = Rig::start_net("view-tls", &[], net).unwrap();
    let view_as = |name: &str, config: Option<&std::path::Path>| {
        let mut args = strings(&[
            "view",
            "--mode",
            "client",
            "--connect",
            &rig.ep.wheelchair,
            "--prefix",
            &prefix,
            "--ws-host",
            "127.0.0.1",
            "--ws-port",
            "0",
        ]);
        if let Some(c) = config {
            args.extend(strings(&["--zenoh-config", c.to_str().unwrap()]));
        }
        Proc::start(name, &bin("sim-bridge"), &args, &rig.dir).unwrap()
    };
    // The operator's certificate: the decisions come through (the control).
    let mut op = view_as("view-operator", Some(&file("operator")));
    let port = op
        .wait_json("view_listening", Duration::from_secs(20))
        .unwrap()["port"]
        .as_u64()
        .unwrap() as u16;
    let from_operator = decisions_within(port, Duration::from_secs(3));
    op.stop(Duration::from_secs(10)).unwrap();
    assert!(
        from_operator > 100,
        "the operator's view got {from_operator} decisions"
    );
    // No certificate: the view's WebSocket is up, its Zenoh side gets no session.
    let mut stranger = view_as("view-stranger", None);
    let port = stranger
        .wait_json("view_listening", Duration::from_secs(20))
        .unwrap()["port"]
        .as_u64()
        .unwrap() as u16;
    let from_stranger = decisions_within(port, Duration::from_secs(3));
    let _ = stranger.stop(Duration::from_secs(10));
    println!("through the view: operator {from_operator} decisions, stranger {from_stranger}");
    assert_eq!(from_stranger, 0, "a stranger's view got decisions");
    rig.finish().unwrap();
}

/// Reads the channels `ws` advertises (within 10 s) and subscribes to each
/// of `topics`, subscription id = its index; panics if one is missing.
fn subscribe_topics(ws: &mut Ws, topics: &[&str]) {
    let mut channels: BTreeMap<String, Value> = BTreeMap::new();
    let t0 = Instant::now();
    while !topics.iter().all(|t| channels.contains_key(*t))
        && t0.elapsed() < Duration::from_secs(10)
    {
        if let Some(Message::Text(t)) = next(ws) {
            let v: Value = serde_json::from_str(t.as_str()).unwrap();
            for c in v["channels"].as_array().into_iter().flatten() {
                channels.insert(c["topic"].as_str().unwrap().to_owned(), c.clone());
            }
        }
    }
    let subs: Vec<Value> = topics
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let c = channels
                .get(*t)
                .unwrap_or_else(|| panic!("{t} not advertised: {channels:?}"));
            json!({"id": i, "channelId": c["id"]})
        })
        .collect();
    let s = json!({"op": "subscribe", "subscriptions": subs});
    ws.send(Message::Text(s.to_string().into())).unwrap();
}

/// The operator station as deployed (docs/deployment.md): the robots and
/// their sensors over mutual TLS under the generated access control,
/// `sim-bridge router` with the router's identity connected to both
/// robots, the sensors connected to their robots and to the router, and
/// the view a client of the router with the operator's certificate. Every
/// channel comes through it, not only what the wheelchair writes: the
/// decisions, the wheelchair's belief, the three sources' estimates, the
/// truth, and both camera nodes' previews: images with the detection's box drawn where the node
/// found it.
#[test]
fn the_view_through_the_router_under_mutual_tls_gets_every_channel() {
    let _g = serial();
    let dir = crossing_tests::temp_dir("view-router");
    let prefix = format!("view-router-{}", std::process::id());
    let ids = [
        "wheelchair",
        "drone",
        "sim-bridge",
        "router",
        "operator",
        "wheelchair-camera",
        "drone-camera",
    ];
    let tls = TlsFiles::make(&dir, &prefix, &ids, None);
    let cfg = |n: &str| tls.file(n).display().to_string();
    let net = crossing_tests::rig::RigNet {
        scheme: Some("tls".into()),
        prefix: Some(prefix.clone()),
        wheelchair: Some(tls.file("wheelchair")),
        drone: Some(tls.file("drone")),
        feed: Some(tls.file("sim-bridge")),
    };
    let mut rig = Rig::start_net("view-router", &[], net).unwrap();
    let router_ep = format!("tls/127.0.0.1:{}", free_port());
    let mut router = Proc::start(
        "router",
        &bin("sim-bridge"),
        &strings(&[
            "router",
            "--zenoh-config",
            &cfg("router"),
            "--listen",
            &router_ep,
            "--connect",
            &rig.ep.wheelchair,
            "--connect",
            &rig.ep.drone,
        ]),
        &rig.dir,
    )
    .unwrap();
    router
        .wait_json("router_up", Duration::from_secs(15))
        .unwrap();
    let mut view = Proc::start(
        "view",
        &bin("sim-bridge"),
        &strings(&[
            "view",
            "--mode",
            "client",
            "--connect",
            &router_ep,
            "--zenoh-config",
            &cfg("operator"),
            "--prefix",
            &prefix,
            "--ws-host",
            "127.0.0.1",
            "--ws-port",
            "0",
            "--frame-rate",
            "5",
        ]),
        &rig.dir,
    )
    .unwrap();
    let port = view
        .wait_json("view_listening", Duration::from_secs(20))
        .unwrap()["port"]
        .as_u64()
        .unwrap() as u16;
    // Both camera nodes on the rendered frames (render connects to them),
    // each also linked to the router, which carries their previews.
    let cam_cfg = rig.dir.join("camera.toml");
    let focal = 320.0 / 2.0 / 60f64.to_radians().tan();
    std::fs::write(
        &cam_cfg,
        format!("[vision.distance]\nfocal_px = {focal}\nobject_width_m = 0.24\n[preview]\nrate_hz = 4.0\n"),
    )
    .unwrap();
    let mut cameras = vec![];
    let mut camera_eps = vec![];
    for robot in ["wheelchair", "drone"] {
        let ep = format!("tls/127.0.0.1:{}", free_port());
        let id = format!("{robot}-camera");
        let cam = Proc::start(
            &id,
            &bin("crossing-camera"),
            &strings(&[
                "run",
                "--robot",
                robot,
                "--camera",
                "zenoh",
                "--config",
                &cam_cfg.display().to_string(),
                "--zenoh-config",
                &cfg(&id),
                "--listen",
                &ep,
                "--connect",
                &router_ep,
                "--prefix",
                &prefix,
                "--record",
                &rig.dir.join(&id).display().to_string(),
            ]),
            &rig.dir,
        )
        .unwrap();
        let status = rig.dir.join(&id).join("status.json");
        std::fs::create_dir_all(rig.dir.join(&id)).unwrap();
        assert!(
            crossing_tests::wait_until(Duration::from_secs(20), || status.exists()),
            "the {robot} camera node wrote no status within 20 s"
        );
        cameras.push(cam);
        camera_eps.push(ep);
    }
    let (mut ws, _) = connect(port);
    let topics = [
        "/decision",
        "/belief",
        "/estimate/range",
        "/estimate/wheelchair_camera",
        "/estimate/drone_camera",
        "/truth",
        "/camera/wheelchair/image",
        "/camera/drone/image",
        "/camera/wheelchair/annotations",
        "/camera/drone/annotations",
    ];
    subscribe_topics(&mut ws, &topics);
    // The sensors: estimates and truth (simulate), frames (render), each
    // with the sim-bridge identity (Zenoh peers relay nothing for each
    // other, so the router hears only the sessions linked to it).
    let sensors = |cmd: &str, extra: &[&str]| {
        let mut a = strings(&[cmd, "--scenario", "passing", "--seed", "3", "--publish"]);
        a.extend(strings(extra));
        a.extend(strings(&[
            "--lead-ms",
            "3000",
            "--connect",
            &rig.ep.wheelchair,
            "--connect",
            &rig.ep.drone,
            "--connect",
            &router_ep,
            "--prefix",
            &prefix,
            "--zenoh-config",
            &cfg("sim-bridge"),
        ]));
        Proc::start(cmd, &bin("sim-bridge"), &a, &rig.dir).unwrap()
    };
    let mut feeds = vec![
        sensors("simulate", &[]),
        sensors(
            "render",
            &[
                "--width",
                "320",
                "--height",
                "240",
                "--fps",
                "10",
                "--connect",
                &camera_eps[0],
                "--connect",
                &camera_eps[1],
            ],
        ),
    ];
    let mut got = [0usize; 10];
    let count = |ws: &mut Ws, got: &mut [usize; 10]| {
        if let Some(Message::Binary(b)) = next(ws) {
            if let Some((sub, _, _)) = message_data(&b) {
                got[sub as usize] += 1;
            }
        }
    };
    let t0 = Instant::now();
    while !feeds.is_empty() && t0.elapsed() < Duration::from_secs(90) {
        count(&mut ws, &mut got);
        feeds.retain_mut(|f| match f.try_wait() {
            Ok(Some(st)) => {
                assert!(st.success(), "a sensor feed failed: {st}");
                false
            }
            _ => true,
        });
    }
    assert!(feeds.is_empty(), "the sensor feeds did not end within 90 s");
    let drain = Instant::now();
    while drain.elapsed() < Duration::from_millis(500) {
        count(&mut ws, &mut got);
    }
    drop(ws);
    view.stop(Duration::from_secs(10)).unwrap();
    let end = view.wait_json("view_end", Duration::from_secs(2)).unwrap();
    for cam in &mut cameras {
        cam.stop(Duration::from_secs(10)).unwrap();
    }
    router.kill();
    rig.finish().unwrap();
    let per_topic: BTreeMap<&str, usize> = topics.iter().copied().zip(got).collect();
    println!("through the TLS router: {per_topic:?}; the view: {end}");
    for (topic, n) in &per_topic {
        assert!(
            *n > 0,
            "nothing on {topic} through the router: {per_topic:?}"
        );
    }
    assert!(per_topic["/decision"] > 300, "{per_topic:?}");
    // Each node sends previews at its rate, 4 a second, not the frames'
    // 10 (its status, written on stopping); the view shows what they
    // sent, some with a car's box.
    let mut sent = 0;
    for id in ["wheelchair-camera", "drone-camera"] {
        let path = rig.dir.join(id).join("status.json");
        let st: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        let (frames, previews) = (
            st["camera"]["frames"].as_u64().unwrap(),
            st["previews_published"].as_u64().unwrap(),
        );
        assert!(frames >= 30, "{id}: {st}");
        assert!(
            previews * 10 >= frames * 3 && previews * 10 <= frames * 4 + 10,
            "{id}: {previews} previews of {frames} frames at 10 frames/s and 4 previews/s"
        );
        sent += previews;
    }
    let shown = end["forwarded"]["preview"].as_u64().unwrap_or(0);
    assert!(
        shown > 0 && shown <= sent,
        "{shown} shown of {sent} sent: {end}"
    );
    assert!(
        end["forwarded"]["preview_with_box"].as_u64().unwrap_or(0) > 0,
        "{end}"
    );
}

/// CPU time (s) a process has used so far, from /proc/<pid>/stat (utime + stime).
fn cpu_s(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    let after = stat.rsplit_once(')').map_or("", |x| x.1);
    let f: Vec<f64> = after
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    // Fields 14 and 15 of the line; 12 and 13 after the state letter.
    (f.get(10).copied().unwrap_or(0.0) + f.get(11).copied().unwrap_or(0.0)) / 100.0
}

fn p99(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len().saturating_sub(1) * 99 / 100)
        .copied()
        .unwrap_or(f64::NAN)
}

/// A reported measurement, not a timed test (run with `--ignored`): the
/// wheelchair's CPU share and decision lateness p99 (published_ns - tick
/// time, from a plain Zenoh subscriber) without and then with the view
/// attached, and the view's own CPU share, with both cameras' previews
/// at the frames' full rate (a 1280x720 JPEG header with 200 kB of data
/// and a box, 30 Hz each, the view forwarding 5 Hz), the three sources' estimates (30, 30, 10 Hz) and
/// 100 Hz decisions, the view recording MCAP and a
/// WebSocket client subscribed to every channel.
#[test]
#[ignore]
fn measure_the_view_at_full_rates() {
    use crossing_net::session::{NetArgs, ZenohMode};
    use crossing_wire::wire::{self, DecisionMsg, PreviewBox, PreviewMsg};
    let _g = serial();
    let mut rig = Rig::start("view-measure", &[]).unwrap();
    let jpeg = std::fs::read(workspace().join("fuzz/corpus/jpeg/baseline_1280x720.jpg")).unwrap();
    let net = NetArgs {
        mode: ZenohMode::Peer,
        listen: vec![],
        connect: vec![rig.ep.wheelchair.clone()],
        zenoh_config: None,
        multicast: false,
        prefix: rig.ep.prefix.clone(),
    };
    let keys = net.keys();
    let rt = crossing_net::process::runtime().unwrap();
    let session = rt.block_on(net.open()).unwrap();
    let late = std::sync::Arc::new(std::sync::Mutex::new(Vec::<f64>::new()));
    let l = late.clone();
    let _sub = rt
        .block_on(async {
            session
                .declare_subscriber(keys.decision())
                .callback(move |s| {
                    if let Ok(m) = wire::decode::<DecisionMsg>(&s.payload().to_bytes()) {
                        l.lock()
                            .unwrap()
                            .push((m.published_ns - m.time_ns) as f64 / 1e6);
                    }
                })
                .await
        })
        .unwrap();
    // A 1280x720 JPEG header with 200 kB of entropy data: the size of a real frame.
    let mut jpeg = jpeg[..jpeg.len() - 2].to_vec();
    jpeg.extend(std::iter::repeat_n(0u8, 200_000));
    jpeg.extend([0xFF, 0xD9]);
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let feed = {
        use crossing_core::Source;
        use crossing_wire::wire::DistanceEstimate;
        let (stop, session) = (stop.clone(), session.clone());
        let preview_keys = [
            keys.wheelchair_camera_preview(),
            keys.drone_camera_preview(),
        ];
        let est_keys = [
            keys.rsu_estimate(),
            keys.wheelchair_camera_estimate(),
            keys.drone_camera_input(),
        ];
        std::thread::spawn(move || {
            let mut seq = 0u64;
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                let now = crossing_net::session::wall_now().0;
                for (k, source) in preview_keys
                    .iter()
                    .zip([Source::WheelchairCamera, Source::DroneCamera])
                {
                    let f = PreviewMsg {
                        source,
                        seq,
                        time_ns: now,
                        observed: Default::default(),
                        distance: 2.0,
                        detection: Some(PreviewBox {
                            x: 500.0,
                            y: 300.0,
                            w: 120.0,
                            h: 90.0,
                            confidence: 0.9,
                        }),
                        jpeg: jpeg.clone(),
                    };
                    let _ = rt.block_on(async { session.put(k, wire::encode(&f)).await });
                }
                for (k, source) in est_keys.iter().zip(Source::ALL) {
                    if source == Source::Range && !seq.is_multiple_of(3) {
                        continue;
                    }
                    let e = DistanceEstimate {
                        source,
                        epoch: 1,
                        seq,
                        time_ns: now,
                        published_ns: now,
                        distance: 6.0 - (seq % 100) as f64 * 0.04,
                        rates: None,
                        detection: (source != Source::Range).then_some((120.0, 0.9)),
                        observed: Default::default(),
                    };
                    let _ = rt.block_on(async { session.put(k, wire::encode(&e)).await });
                }
                seq += 1;
                std::thread::sleep(Duration::from_millis(33));
            }
        })
    };
    let wpid = rig.wheelchair.pid().unwrap();
    let phase = |secs: u64, view: Option<u32>| {
        late.lock().unwrap().clear();
        let (w0, v0) = (cpu_s(wpid), view.map(cpu_s));
        let t0 = Instant::now();
        std::thread::sleep(Duration::from_secs(secs));
        let dt = t0.elapsed().as_secs_f64();
        let w = (cpu_s(wpid) - w0) / dt;
        let v = view.zip(v0).map(|(p, c)| (cpu_s(p) - c) / dt);
        let lateness = late.lock().unwrap().clone();
        let n = lateness.len();
        (w, v, p99(lateness), n)
    };
    std::thread::sleep(Duration::from_secs(2));
    let before = phase(8, None);
    let (mut view, port) = start_view(&rig, &rig.dir.join("measure.mcap"));
    let (mut ws, _) = connect(port);
    let t0 = Instant::now();
    let mut ids = Vec::new();
    while t0.elapsed() < Duration::from_secs(3) {
        if let Some(Message::Text(t)) = next(&mut ws) {
            let v: Value = serde_json::from_str(t.as_str()).unwrap();
            ids.extend(
                v["channels"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .map(|c| c["id"].clone()),
            );
        }
    }
    let subs: Vec<Value> = ids
        .iter()
        .enumerate()
        .map(|(i, c)| json!({"id": i, "channelId": c}))
        .collect();
    ws.send(Message::Text(
        json!({"op": "subscribe", "subscriptions": subs})
            .to_string()
            .into(),
    ))
    .unwrap();
    let reader = std::thread::spawn(move || {
        let (mut n, mut bytes) = (0u64, 0u64);
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(10) {
            if let Some(Message::Binary(b)) = next(&mut ws) {
                n += 1;
                bytes += b.len() as u64;
            }
        }
        (n, bytes)
    });
    std::thread::sleep(Duration::from_secs(1));
    let after = phase(8, view.pid());
    let (n, bytes) = reader.join().unwrap();
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    feed.join().unwrap();
    view.stop(Duration::from_secs(10)).unwrap();
    rig.finish().unwrap();
    println!(
        "MEASURED without the view: wheelchair CPU {:.1} % of one core, decision lateness p99 {:.2} ms ({} decisions)",
        before.0 * 100.0, before.2, before.3
    );
    println!(
        "MEASURED with the view: wheelchair CPU {:.1} %, lateness p99 {:.2} ms ({} decisions); view CPU {:.1} % of one core; client got {n} messages, {:.1} MB in 10 s",
        after.0 * 100.0, after.2, after.3, after.1.unwrap_or(f64::NAN) * 100.0, bytes as f64 / 1e6
    );
}
