//! The real DDS bridge between the robot and the project: DDS participants
//! of the `cyclonedds` Python package (PyPI 11.0.1, tests/dds-bridge/dds_robot.py)
//! publish robomaster_ros's ToF ranges, its on-demand camera stream and the
//! motion tracker's poses, and read the decision topics; the
//! upstream `zenoh-plugin-ros2dds` 1.10.2 (hosted by `crossing-dds-bridge`)
//! routes them to Zenoh, where `sim-bridge ros2` (`layout = "ros2dds"`)
//! feeds the wheelchair and publishes its decisions back.
//!
//! DDS stays on loopback (`CYCLONEDDS_URI`: 127.0.0.1 only, no multicast,
//! the peer 127.0.0.1) on a domain of its own; Zenoh on the test's own
//! endpoints. Python or `cyclonedds` missing: a loud skip outside CI, a
//! failure with CI set.

use std::process::Command;
use std::time::Duration;

use crossing_tests::{
    bin, free_port, python_ready, run_bounded, serial, temp_dir, workspace, Proc,
};
use serde_json::Value;

/// The ROS 2 namespace of the wheelchair robot (robomaster_ros `name:=rm_w`).
const NS: &str = "rm_w";
/// Measurement cycles (close 0.3 s, far 1.2 s) after the drive-by.
const CYCLES: u32 = 12;

/// Cyclone DDS on loopback only: one interface, no multicast, unicast
/// discovery to 127.0.0.1 (participant indices up to 32 on this host).
fn cyclonedds_uri() -> String {
    concat!(
        "<CycloneDDS><Domain Id=\"any\"><General>",
        "<Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>",
        "<AllowMulticast>false</AllowMulticast></General>",
        "<Discovery><ParticipantIndex>auto</ParticipantIndex>",
        "<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>",
        "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>",
        "</Domain></CycloneDDS>"
    )
    .to_string()
}

/// A DDS domain of this test run: 1..=49, whose RTPS ports
/// (7400 + 250 × domain + ...) lie below the loopback ports `free_port`
/// hands out (20000 and up).
fn domain_id() -> u32 {
    1 + std::process::id() % 49
}

/// One phase of the car, as the robot published it.
struct Phase {
    first_ns: i64,
    last_ns: i64,
}

fn phase(run: &Value, name: &str) -> Phase {
    let p = run["phases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == name)
        .unwrap_or_else(|| panic!("no phase {name} in {}", run["phases"]));
    Phase {
        first_ns: p["first_ns"].as_i64().unwrap(),
        last_ns: p["last_ns"].as_i64().unwrap(),
    }
}

/// The Bool decisions received over DDS in `[from, to)` (receive time, ns).
fn safe_between(run: &Value, from: i64, to: i64) -> Vec<bool> {
    run["safe"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| (from..to).contains(&s[0].as_i64().unwrap()))
        .map(|s| s[1].as_bool().unwrap())
        .collect()
}

/// Over the span in which both decision topics were heard, each Bool has
/// its status text and they agree on CROSS. The two DDS readers match and
/// stop at slightly different instants, so the span leaves out 200 ms at
/// each end, and a pair the span's edge splits (one at each edge) is allowed.
fn one_status_per_bool_agreeing(run: &Value) {
    let stamps = |k: &str| -> Vec<i64> {
        run[k]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s[0].as_i64().unwrap())
            .collect()
    };
    let (b, t) = (stamps("safe"), stamps("status"));
    let from = b[0].max(t[0]) + 200_000_000;
    let to = b[b.len() - 1].min(t[t.len() - 1]) - 200_000_000;
    let bools = safe_between(run, from, to);
    let texts: Vec<Value> = run["status"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| (from..to).contains(&s[0].as_i64().unwrap()))
        .map(|s| serde_json::from_str(s[1].as_str().unwrap()).expect("status is JSON"))
        .collect();
    assert!(bools.len() > 500, "only {} Bools in the span", bools.len());
    assert!(
        bools.len().abs_diff(texts.len()) <= 2,
        "one status per Bool: {} Bools, {} status texts",
        bools.len(),
        texts.len()
    );
    let crosses = texts.iter().filter(|t| t["verdict"] == "CROSS").count();
    let bool_crosses = bools.iter().filter(|b| **b).count();
    assert!(
        bool_crosses.abs_diff(crosses) <= 2,
        "Bool agrees with the status: {bool_crosses} true, {crosses} CROSS texts"
    );
}

/// The status texts received over DDS, parsed.
fn statuses(run: &Value) -> Vec<Value> {
    run["status"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| serde_json::from_str(s[1].as_str().unwrap()).expect("status is JSON"))
        .collect()
}

/// Whether `endpoints` (the robot's DCPSPublication / DCPSSubscription
/// view) lists `topic` with `type_name`: its participant and its own GUID.
fn endpoint_of<'a>(
    endpoints: &'a Value,
    topic: &str,
    type_name: &str,
) -> Option<(&'a str, &'a str)> {
    endpoints
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["topic"] == topic && e["type"] == type_name)
        .map(|e| {
            (
                e["participant"].as_str().unwrap(),
                e["key"].as_str().unwrap(),
            )
        })
}

/// The ROS 2 node (from `ros_discovery_info`) that lists the writer `guid`.
fn node_with_writer<'a>(run: &'a Value, guid: &str) -> Option<&'a Value> {
    run["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|n| n["writers"].as_array().unwrap().iter().any(|w| w == guid))
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// Every phase the robot published (approach steps included): its first and
/// last publish time and the car's distance.
fn phases(run: &Value) -> Vec<(Phase, f64)> {
    run["phases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let ph = Phase {
                first_ns: p["first_ns"].as_i64().unwrap(),
                last_ns: p["last_ns"].as_i64().unwrap(),
            };
            (ph, p["distance_m"].as_f64().unwrap())
        })
        .collect()
}

/// The truth samples the wheelchair recorded (`inputs` under `--record`).
fn recorded_truth(record: &std::path::Path) -> Vec<Value> {
    crossing_data::segments::read_recording::<Value>(&record.join("inputs"))
        .unwrap_or_else(|e| panic!("{}: {e}", record.display()))
        .events
        .into_iter()
        .filter(|e| e["event"] == "truth")
        .map(|e| e["truth"].clone())
        .collect()
}

/// Runs the chain and returns the robot's JSON line, the sim-bridge status
/// and the directory of the logs (removed by the caller once it passed).
fn run_chain() -> (Value, Value, std::path::PathBuf) {
    let _g = serial();
    let dir = temp_dir("dds-bridge");
    let prefix = format!("test-dds-{}", std::process::id());
    let wheelchair_ep = format!("tcp/127.0.0.1:{}", free_port());
    let bridge_ep = format!("tcp/127.0.0.1:{}", free_port());
    let uri = cyclonedds_uri();
    let domain = domain_id().to_string();

    // The wheelchair alone (no drone: single-sensor mode on the RSU).
    let record = dir.join("wheelchair").display().to_string();
    let wargs = crossing_tests::strings(&[
        "run",
        "--listen",
        &wheelchair_ep,
        "--prefix",
        &prefix,
        "--record",
        &record,
    ]);
    let mut wheelchair = Proc::start("wheelchair", &bin("wheelchair"), &wargs, &dir).unwrap();

    let bargs = crossing_tests::strings(&["--listen", &bridge_ep, "--domain", &domain]);
    let mut bridge = Proc::spawn(
        crossing_proc::Spec::new("dds-bridge", &bin("crossing-dds-bridge"))
            .args(&bargs)
            .logs_in(&dir)
            .env("CYCLONEDDS_URI", &uri),
    )
    .unwrap();
    let ready = bridge
        .wait_json("dds_bridge_ready", Duration::from_secs(20))
        .unwrap();
    assert_eq!(ready["domain"].as_u64(), Some(u64::from(domain_id())));

    let cfg = dir.join("robots.toml");
    std::fs::write(&cfg, format!("[ros2]\nlayout = \"ros2dds\"\nwheelchair_namespace = \"{NS}\"\ndrone_namespace = \"\"\n")).unwrap();
    let status_file = dir.join("ros2-bridge.json");
    let sargs = crossing_tests::strings(&[
        "ros2",
        "--connect",
        &wheelchair_ep,
        "--prefix",
        &prefix,
        "--ros-connect",
        &bridge_ep,
        "--ros2-config",
        cfg.to_str().unwrap(),
        "--status-file",
        status_file.to_str().unwrap(),
    ]);
    let mut ros2 = Proc::start("ros2-bridge", &bin("sim-bridge"), &sargs, &dir).unwrap();
    ros2.wait_json("ros2_bridge_ready", Duration::from_secs(20))
        .unwrap();

    let out = run_bounded(
        Command::new("python3")
            .arg(workspace().join("tests/dds-bridge/dds_robot.py"))
            .args([
                "--domain",
                &domain,
                "--ns",
                NS,
                "--cycles",
                &CYCLES.to_string(),
            ])
            .env("CYCLONEDDS_URI", &uri),
        Duration::from_secs(180),
    );
    ros2.stop(Duration::from_secs(10)).unwrap();
    bridge.stop(Duration::from_secs(15)).unwrap();
    wheelchair.stop(Duration::from_secs(10)).unwrap();
    assert!(
        out.status.success(),
        "dds_robot.py failed ({}): {}\nstdout: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&out.stdout)
    );
    let run: Value = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .next_back()
        .expect("the robot's JSON line");
    let st: Value = serde_json::from_slice(&std::fs::read(&status_file).unwrap()).unwrap();
    (run, st, dir)
}

/// The camera's frames (sent only while the robot's camera writer counted
/// the bridge's reader) and the tracker's poses went through the bridge
/// into the project, none refused; every truth sample the wheelchair
/// recorded is the car's distance the ranges carried at its stamp.
fn frames_and_poses_reach_the_project(run: &Value, st: &Value, record: &std::path::Path) {
    let frames = run["frames"].as_array().unwrap();
    assert!(frames.len() >= 100, "{} frames sent", frames.len());
    let matched = run["camera_matched_ns"]
        .as_i64()
        .expect("the camera counted a reader");
    assert!(
        frames
            .iter()
            .all(|f| f[1].as_u64().unwrap() >= 1 && f[0].as_i64().unwrap() >= matched),
        "a frame sent without a reader: {frames:?}"
    );
    let sent = frames.len() as u64;
    let fwd = st["forwarded"]["wheelchair_frames"].as_u64().unwrap();
    assert!(
        fwd <= sent && fwd * 10 >= sent * 9,
        "{fwd} of {sent} frames forwarded: {st}"
    );
    let poses = run["poses_sent"].as_u64().unwrap();
    let truth = st["forwarded"]["truth"].as_u64().unwrap();
    assert!(
        truth <= poses && truth * 10 >= poses * 9,
        "{truth} truth samples of {poses} pose pairs: {st}"
    );
    assert_eq!(st["refused_total"], 0, "refused: {st}");
    assert_eq!(st["unknown_topics"], 0, "{st}");

    let recorded = recorded_truth(record);
    assert!(
        recorded.len() as u64 * 10 >= truth * 9,
        "the wheelchair recorded {} of {truth} truth samples",
        recorded.len()
    );
    let phases = phases(run);
    for t in &recorded {
        let at = t["time_ns"].as_i64().unwrap();
        let (_, want) = phases
            .iter()
            .find(|(p, _)| (p.first_ns..=p.last_ns).contains(&at))
            .unwrap_or_else(|| panic!("truth at {at} ns outside every phase: {t}"));
        let d = t["distance"].as_f64().unwrap();
        assert!((d - want).abs() < 1e-9, "truth {d} m, ranges {want} m: {t}");
    }
    println!(
        "camera: {sent} frames sent (320x180 bgr8), {fwd} forwarded; poses: {poses} pairs sent, {truth} truth samples forwarded, {} recorded by the wheelchair",
        recorded.len()
    );
}

/// A car drives towards the wheelchair, stands close, leaves, then comes
/// and goes `CYCLES` times, all over real DDS through the upstream bridge;
/// the decisions come back over DDS: CROSS while it is far, WAIT while it
/// is close, the bridge's DDS endpoints of the decision topics in the
/// robot's discovery. The robot's on-demand camera streams because the
/// bridge's DDS reader of it is there, and its frames and the tracker's
/// poses reach the project: counted by `sim-bridge ros2`, none refused, the
/// truth recorded by the wheelchair at the ranges' distance. Prints the DDS
/// round trip (a close sample published to the first WAIT received).
#[test]
fn decisions_reach_dds_participants_through_the_upstream_bridge() {
    if !python_ready(&["cyclonedds"]) {
        return;
    }
    let (run, st, dir) = run_chain();
    println!("logs in {}", dir.display());
    println!("sim-bridge ros2 status: {st}");
    assert_eq!(
        run["matched"], true,
        "the bridge's DDS endpoints matched the robot's"
    );

    // Discovery: the bridge's DDS writers of the decision topics and its
    // readers of the ranges, one participant, in the robot's builtin topics.
    let safe = endpoint_of(
        &run["publications"],
        &format!("rt/{NS}/crossing/safe_to_cross"),
        "std_msgs::msg::dds_::Bool_",
    );
    let status = endpoint_of(
        &run["publications"],
        &format!("rt/{NS}/crossing/status"),
        "std_msgs::msg::dds_::String_",
    );
    let (Some(safe), Some(status)) = (safe, status) else {
        panic!("no DDS writer of the decisions: {}", run["publications"]);
    };
    assert_eq!(safe.0, status.0, "one participant writes both");
    let inputs = (0..4)
        .map(|i| {
            (
                format!("rt/{NS}/range_{i}"),
                "sensor_msgs::msg::dds_::Range_",
            )
        })
        .chain([
            (
                format!("rt/{NS}/camera/image_color"),
                "sensor_msgs::msg::dds_::Image_",
            ),
            (
                format!("rt/optitrack/{NS}"),
                "geometry_msgs::msg::dds_::PoseStamped_",
            ),
            (
                "rt/optitrack/rm_c".to_string(),
                "geometry_msgs::msg::dds_::PoseStamped_",
            ),
        ]);
    for (topic, type_name) in inputs {
        let r = endpoint_of(&run["subscriptions"], &topic, type_name);
        assert_eq!(
            r.map(|r| r.0),
            Some(safe.0),
            "{topic} reader: {}",
            run["subscriptions"]
        );
    }
    // ... and the bridge's ROS 2 node lists those writers (ros_discovery_info,
    // what `ros2 node info` reads).
    let node = node_with_writer(&run, safe.1).unwrap_or_else(|| panic!("{}", run["nodes"]));
    assert!(
        node_with_writer(&run, status.1) == Some(node),
        "{}",
        run["nodes"]
    );

    // Every decision on both topics, the Bool agreeing with the status text.
    let all: Vec<bool> = safe_between(&run, i64::MIN, i64::MAX);
    let texts = statuses(&run);
    assert!(
        all.len() > 500,
        "only {} decisions came back over DDS",
        all.len()
    );
    one_status_per_bool_agreeing(&run);
    assert!(st["forwarded"]["rsu"].as_u64().unwrap_or(0) > 50, "{st}");
    frames_and_poses_reach_the_project(&run, &st, &dir.join("wheelchair"));

    // CROSS while the car waits far, before it approaches.
    let far = phase(&run, "far");
    let approach = phase(&run, "approach");
    let before = safe_between(&run, far.first_ns, approach.first_ns);
    assert!(
        before.iter().any(|b| *b),
        "no CROSS while the car was far: {before:?}"
    );

    // WAIT while it is close: every decision taken from 300 ms after the
    // first close sample was published until the car leaves (status
    // times), and every Bool received from 1 s after it.
    let close = phase(&run, "close");
    let far_again = phase(&run, "far_again");
    let close_texts: Vec<&Value> = texts
        .iter()
        .filter(|t| {
            let t = t["time_ns"].as_i64().unwrap();
            t >= close.first_ns + 300_000_000 && t <= close.last_ns
        })
        .collect();
    assert!(
        close_texts.len() >= 20,
        "{} decisions while close",
        close_texts.len()
    );
    assert!(
        close_texts.iter().all(|t| t["verdict"] == "WAIT"),
        "CROSS with the car at 0.4 m: {close_texts:?}"
    );
    let close_bools = safe_between(&run, close.first_ns + 1_000_000_000, far_again.first_ns);
    assert!(
        close_bools.len() >= 20 && close_bools.iter().all(|b| !b),
        "{close_bools:?}"
    );

    // CROSS again once it is gone.
    let after = safe_between(&run, far_again.first_ns, far_again.last_ns + 100_000_000);
    assert!(
        after.iter().any(|b| *b),
        "no CROSS after the car left: {after:?}"
    );

    // The round trip: each cycle's close sample turned CROSS into WAIT.
    let mut rtt: Vec<f64> = run["rtt_ms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    rtt.sort_by(f64::total_cmp);
    assert!(
        rtt.len() as u32 * 2 >= CYCLES,
        "only {} of {CYCLES} cycles went CROSS -> WAIT",
        rtt.len()
    );
    println!(
        "DDS round trip (range published -> WAIT received over DDS), {} cycles: p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms; {} decisions received over DDS",
        rtt.len(),
        percentile(&rtt, 0.5),
        percentile(&rtt, 0.99),
        rtt[rtt.len() - 1],
        all.len()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
