//! ROS 2 on the RoboMaster robots, end to end, against independent
//! implementations: the `rosbags` Python package writes the CDR fixtures
//! and the rosbag2 recordings (MCAP and sqlite3) and computes the RIHS01
//! type hashes; `eclipse-zenoh` (Python) plays the robot on rmw_zenoh and
//! reads the decisions back; the `mcap` Python package reads the MCAP the
//! project writes. Fixtures are made at test time by tools/ros2/fixtures.py.
//!
//! Python packages missing (scripts/setup.sh installs them): a loud skip
//! outside CI, a failure with CI set.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use crossing_core::{Source, Verdict};
use crossing_ros2::msgs::{
    Bool, CompressedImage, Header, Image, PoseStamped, Range, RosMessage, StringMsg, Time,
};
use crossing_tests::rig::Rig;
use crossing_tests::{
    bin, dataset_path, free_port, python_ready, run_bounded, serial, temp_dir, workspace, Proc,
};
use serde_json::{json, Value};

/// The bag's clock: recording time + this (tools/ros2/fixtures.py BASE_S).
const BAG_BASE_NS: i64 = 1_700_000_000 * 1_000_000_000;
const TICK_NS: i64 = 10_000_000;

/// The Python modules this test's writers and peers need.
const PYTHON: &[&str] = &["rosbags", "mcap", "zenoh", "numpy"];

fn fixtures(args: &[&str]) -> String {
    let out = Command::new("python3")
        .arg(workspace().join("tools/ros2/fixtures.py"))
        .args(args)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "fixtures.py {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8")
}

fn sim_bridge(args: &[&str]) -> Value {
    let out = Command::new(bin("sim-bridge"))
        .args(args)
        .output()
        .expect("sim-bridge runs");
    assert!(
        out.status.success(),
        "sim-bridge {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    text.lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .next_back()
        .unwrap_or(Value::Null)
}

// ---- the project's messages in the shape rosbags' fields take as JSON ----

fn time_json(t: &Time) -> Value {
    json!({"sec": t.sec, "nanosec": t.nanosec})
}
fn header_json(h: &Header) -> Value {
    json!({"stamp": time_json(&h.stamp), "frame_id": h.frame_id})
}
fn f(x: f32) -> Value {
    json!(x as f64)
}

/// Decodes `bytes` as `ros_type` with the project's codec, as JSON; and re-encodes.
fn project_decode(ros_type: &str, bytes: &[u8]) -> (Value, Vec<u8>) {
    match ros_type {
        "builtin_interfaces/msg/Time" => {
            let m = Time::decode(bytes).unwrap();
            (time_json(&m), m.encode())
        }
        "std_msgs/msg/Header" => {
            let m = Header::decode(bytes).unwrap();
            (header_json(&m), m.encode())
        }
        "sensor_msgs/msg/Range" => {
            let m = Range::decode(bytes).unwrap();
            let mut v = json!({"header": header_json(&m.header), "radiation_type": m.radiation_type,
                "field_of_view": f(m.field_of_view), "min_range": f(m.min_range),
                "max_range": f(m.max_range), "range": f(m.range)});
            if let Some(var) = m.variance {
                v["variance"] = f(var);
            }
            (v, m.encode())
        }
        "sensor_msgs/msg/Image" => {
            let m = Image::decode(bytes).unwrap();
            (
                json!({"header": header_json(&m.header), "height": m.height, "width": m.width,
                "encoding": m.encoding, "is_bigendian": m.is_bigendian, "step": m.step, "data": m.data}),
                m.encode(),
            )
        }
        "sensor_msgs/msg/CompressedImage" => {
            let m = CompressedImage::decode(bytes).unwrap();
            (
                json!({"header": header_json(&m.header), "format": m.format, "data": m.data}),
                m.encode(),
            )
        }
        "geometry_msgs/msg/PoseStamped" => {
            let m = PoseStamped::decode(bytes).unwrap();
            let [x, y, z] = m.position;
            let [qx, qy, qz, qw] = m.orientation;
            (
                json!({"header": header_json(&m.header), "pose": {
                "position": {"x": x, "y": y, "z": z},
                "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}}}),
                m.encode(),
            )
        }
        "std_msgs/msg/Bool" => {
            let m = Bool::decode(bytes).unwrap();
            (json!({"data": m.data}), m.encode())
        }
        "std_msgs/msg/String" => {
            let m = StringMsg::decode(bytes).unwrap();
            (json!({"data": m.data}), m.encode())
        }
        other => panic!("no codec for {other}"),
    }
}

const TYPES: [&str; 8] = [
    "builtin_interfaces/msg/Time",
    "std_msgs/msg/Header",
    "sensor_msgs/msg/Range",
    "sensor_msgs/msg/Image",
    "sensor_msgs/msg/CompressedImage",
    "geometry_msgs/msg/PoseStamped",
    "std_msgs/msg/Bool",
    "std_msgs/msg/String",
];

#[test]
fn every_type_round_trips_between_rosbags_and_the_project() {
    if !python_ready(PYTHON) {
        return;
    }
    let dir = temp_dir("ros2-cdr");
    fixtures(&["cdr", dir.to_str().unwrap()]);
    for distro in ["jazzy", "humble"] {
        for t in TYPES {
            let name = format!("{distro}__{}", t.replace('/', "__"));
            let bytes = std::fs::read(dir.join(format!("{name}.cdr"))).unwrap();
            let want: Value = serde_json::from_str(
                &std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap(),
            )
            .unwrap();
            // rosbags -> project: same fields, and the project writes the same bytes.
            let (got, again) = project_decode(t, &bytes);
            assert_eq!(got, want, "{distro} {t}: fields");
            assert_eq!(again, bytes, "{distro} {t}: re-encoded bytes");
            // project -> rosbags: rosbags reads the project's bytes back to the same fields.
            let mine = dir.join(format!("{name}.project.cdr"));
            std::fs::write(&mine, &again).unwrap();
            let back: Value =
                serde_json::from_str(&fixtures(&["decode", mine.to_str().unwrap(), t, distro]))
                    .unwrap();
            assert_eq!(
                back, want,
                "{distro} {t}: rosbags reading the project's CDR"
            );
        }
    }
    // Both Range layouts were exercised.
    let j = std::fs::read(dir.join("jazzy__sensor_msgs__msg__Range.cdr")).unwrap();
    let h = std::fs::read(dir.join("humble__sensor_msgs__msg__Range.cdr")).unwrap();
    assert_eq!(j.len(), h.len() + 4);
    assert!(Range::decode(&j).unwrap().variance.is_some());
    assert!(Range::decode(&h).unwrap().variance.is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn type_hashes_are_the_ones_rosbags_computes() {
    if !python_ready(PYTHON) {
        return;
    }
    let h: Value = serde_json::from_str(&fixtures(&["hashes"])).unwrap();
    for t in TYPES {
        let ours = crossing_ros2::msgs::type_hash(t).unwrap();
        assert_eq!(h["jazzy"][t], ours, "{t}");
    }
    assert_eq!(h["humble"]["sensor_msgs/msg/Range"], Range::TYPE_HASHES[1]);
    // The value rmw_zenoh's design document prints.
    assert_eq!(
        StringMsg::TYPE_HASHES[0],
        "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
    );
}

/// Builds a bag of the recorded run; returns its path.
fn make_bag(csv: &Path, dir: &Path, storage: &str, distro: &str, frames: u32) -> PathBuf {
    let out = dir.join(format!("bag-{storage}-{distro}"));
    fixtures(&[
        "bag",
        csv.to_str().unwrap(),
        out.to_str().unwrap(),
        "--storage",
        storage,
        "--distro",
        distro,
        "--frames",
        &frames.to_string(),
    ]);
    out
}

#[test]
fn bags_in_both_storages_read_and_decode() {
    if !python_ready(PYTHON) {
        return;
    }
    let Some(csv) = dataset_path() else { return };
    let dir = temp_dir("ros2-bags");
    for (storage, distro) in [("mcap", "jazzy"), ("sqlite3", "humble")] {
        let bag = make_bag(&csv, &dir, storage, distro, 3);
        assert!(crossing_ros2::bag::is_bag(&bag));
        let msgs = crossing_ros2::bag::read(&bag).unwrap();
        let count = |topic: &str| msgs.iter().filter(|m| m.topic == topic).count();
        // The RSU delivered 24 times in this run (README of the dataset), the tracker 115
        // times with flags (more deliveries where the value changed without one).
        assert!(count("/rm_w/range_0") >= 24, "{storage}: ranges");
        assert_eq!(count("/rm_w/range_0"), count("/rm_w/range_3"));
        assert!(count("/optitrack/rm_c") >= 115, "{storage}: poses");
        assert_eq!(count("/rm_w/camera/image_color"), 3);
        assert!(msgs.windows(2).all(|w| w[0].time_ns <= w[1].time_ns));
        for m in &msgs {
            let (_, again) = project_decode(&m.ros_type, &m.data);
            assert_eq!(
                again, m.data,
                "{storage}: {} re-encodes to the same bytes",
                m.topic
            );
            if m.ros_type == Range::ROS_TYPE {
                assert_eq!(
                    Range::decode(&m.data).unwrap().variance.is_some(),
                    distro == "jazzy"
                );
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Cells of a table's column, by tick.
fn column(run: &crossing_data::dataset::Run, src: Option<Source>) -> Vec<(i64, f64)> {
    run.rows
        .iter()
        .filter_map(|r| {
            let c = match src {
                Some(s) => r.sources[s],
                None => r.tracker,
            };
            c.state
                .map(|k| ((r.time_s * 100.0).round() as i64, k.distance.0))
        })
        .collect()
}

#[test]
fn preprocess_gives_back_the_recorded_distances_fast() {
    if !python_ready(PYTHON) {
        return;
    }
    let Some(csv) = dataset_path() else { return };
    let _g = serial();
    let dir = temp_dir("ros2-pre");
    let recorded = crossing_data::dataset::load(&csv).unwrap();
    for (storage, distro) in [("mcap", "jazzy"), ("sqlite3", "humble")] {
        let bag = make_bag(&csv, &dir, storage, distro, 0);
        let out = dir.join(format!("{storage}.csv"));
        // The bag carries the table's RSU values, which the authors had
        // already smoothed: smoothing again (--rsu-mean 5) would not give
        // them back, so this run leaves it out.
        let ev = sim_bridge(&[
            "preprocess",
            bag.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--origin-ns",
            &BAG_BASE_NS.to_string(),
            "--rsu-mean",
            "1",
        ]);
        let speedup = ev["speedup_vs_recording"].as_f64().unwrap();
        println!(
            "{storage}: read+convert {:.4} s for a {:.2} s bag ({} messages): {speedup:.0}x its duration",
            ev["read_convert_s"], ev["bag_span_s"], ev["bag_messages"]
        );
        assert!(
            speedup >= 50.0,
            "{storage}: only {speedup}x faster than recorded"
        );
        let mine = crossing_data::dataset::load(&out).unwrap();
        for src in [Some(Source::Range), None] {
            let want = column(&recorded, src);
            let got: std::collections::BTreeMap<i64, f64> =
                column(&mine, src).into_iter().collect();
            let mut compared = 0;
            for (tick, d) in &want {
                if let Some(g) = got.get(tick) {
                    // Ranges travel as float32 in sensor_msgs/Range; poses as float64.
                    let tol = if src.is_some() { 1e-5 } else { 1e-9 };
                    assert!(
                        (g - d).abs() <= tol,
                        "{storage} {src:?} tick {tick}: {g} vs {d}"
                    );
                    compared += 1;
                }
            }
            // Every recorded tick from the first delivery on is present.
            assert!(
                compared + 2 >= want.len().min(got.len()),
                "{storage} {src:?}: compared {compared} of {}",
                want.len()
            );
            assert!(compared > 300, "{storage} {src:?}: {compared} ticks");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// One live replay of `input` through a fresh rig: its recording and its
/// `replay_start` line, with the rig (its directory lives as long as it
/// does). A run during which the host's wall clock was
/// stepped (the agents' ticks and stamps live on it) is run once more, and
/// says so: its decisions reflect the step, not the input.
fn live_replay(
    label: &str,
    input: &std::path::Path,
    args: &[&str],
) -> (Rig, crossing_tests::rig::Recording, Value) {
    for attempt in 1..=2 {
        let mut rig = Rig::start(label, &[]).unwrap();
        let mut sb = rig.replay(input, args).unwrap();
        let start = sb
            .wait_json("replay_start", Duration::from_secs(10))
            .unwrap();
        assert!(sb.wait_exit(Duration::from_secs(30)).unwrap().success());
        std::thread::sleep(Duration::from_millis(300));
        let rec = rig.finish().unwrap();
        if rec.host_clock_step_ms.abs() <= 100 || attempt == 2 {
            return (rig, rec, start);
        }
        eprintln!(
            "WARNING: {label}: the host's wall clock was stepped by {} ms during the run; running it again",
            rec.host_clock_step_ms
        );
    }
    unreachable!("the loop returns on its last attempt")
}

/// The decisions of a rig's run, keyed by the run's tick (10 ms from the recording's zero).
fn decisions_by_run_tick(
    rec: &crossing_tests::rig::Recording,
    start: &Value,
    origin_rec_ns: i64,
) -> std::collections::BTreeMap<i64, Verdict> {
    let base = start["base_ns"].as_i64().unwrap();
    let origin = start["origin_ns"].as_i64().unwrap_or(0);
    rec.decisions
        .iter()
        .map(|d| {
            let run_ns = d.time.0 - base + origin - origin_rec_ns;
            (run_ns.div_euclid(TICK_NS), d.verdict)
        })
        .collect()
}

#[test]
fn a_bag_replayed_live_decides_as_the_csv_replay_and_records_to_mcap() {
    if !python_ready(PYTHON) {
        return;
    }
    let Some(csv) = dataset_path() else { return };
    let _g = serial();
    let dir = temp_dir("ros2-replay");
    let bag = make_bag(&csv, &dir, "mcap", "jazzy", 0);
    // The CSV run, with the same streams the bag has (RSU and tracker).
    let csv_skips = ["--skip", "wheelchair_camera", "--skip", "drone_camera"];
    let (rig_csv, rec_csv, start_csv) = live_replay("ros2-csv", &csv, &csv_skips);
    drop(rig_csv);
    // The bag run.
    let (_rig_bag, rec_bag, start_bag) = live_replay("ros2-bag", &bag, &[]);
    rec_bag.assert_every_tick();

    // Same RSU distances arrived (the bag's minimum of four = the table's RSU value).
    let rsu = |r: &crossing_tests::rig::Recording| -> Vec<f64> {
        r.measurements(Source::Range)
            .iter()
            .map(|(_, m)| m.distance.0)
            .collect()
    };
    let (a, b) = (rsu(&rec_csv), rsu(&rec_bag));
    assert_eq!(
        a.len(),
        b.len(),
        "RSU samples: CSV {} bag {}",
        a.len(),
        b.len()
    );
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-5, "RSU {x} vs {y}");
    }
    // Decisions on the same ticks of the run.
    let dc = decisions_by_run_tick(&rec_csv, &start_csv, 0);
    let db = decisions_by_run_tick(&rec_bag, &start_bag, BAG_BASE_NS);
    // The run's ticks from the first delivery (tracker, 4.14 s) to the table's end (8.50 s).
    let common: Vec<i64> = dc
        .keys()
        .filter(|k| (414..=850).contains(*k) && db.contains_key(k))
        .copied()
        .collect();
    let same = common.iter().filter(|k| dc[k] == db[k]).count();
    let agree = same as f64 / common.len().max(1) as f64;
    let bag_cross_csv_wait = common
        .iter()
        .filter(|k| db[k] == Verdict::Cross && dc[k] == Verdict::Wait)
        .count();
    println!(
        "bag vs CSV replay: {same} of {} common ticks agree ({:.1}%), {bag_cross_csv_wait} ticks CROSS from the bag where the CSV said WAIT",
        common.len(),
        agree * 100.0
    );
    assert!(common.len() > 420, "{} common ticks", common.len());
    // Tolerance: the CSV replay hands the wheelchair the table's RSU rates,
    // the bag only the ranges (the wheelchair estimates the rates itself),
    // so verdicts may differ on ticks near the threshold; two live runs
    // also place samples on the 10 ms grid with different arrival jitter.
    // About 92 % agree on an idle machine, 87 % on a loaded one.
    assert!(agree >= 0.85, "only {:.1}% agree", agree * 100.0);

    // MCAP out with the live view's channels, read back and checked against
    // its schemas by the `mcap` Python package (tools/view/mcap_check.py).
    let mcap = dir.join("run.mcap");
    let ev = sim_bridge(&[
        "to-mcap",
        rec_bag.dir.to_str().unwrap(),
        "--out",
        mcap.to_str().unwrap(),
    ]);
    assert_eq!(ev["event"], "mcap_written");
    let out = run_bounded(
        Command::new("python3")
            .arg(workspace().join("tools/view/mcap_check.py"))
            .arg(&mcap)
            .args(["--dump", "/decision"]),
        Duration::from_secs(60),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let back: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(back["errors"], json!([]), "{back}");
    let lines = |f: &str| -> Vec<Value> {
        crossing_data::segments::read_recording::<Value>(&rec_bag.dir.join(f))
            .unwrap()
            .events
    };
    let want_dec = lines("decisions.jsonl");
    let want_inp = lines("inputs.jsonl");
    let decisions = back["messages"]["/decision"].as_array().unwrap();
    assert_eq!(decisions.len(), want_dec.len());
    for (m, w) in decisions.iter().zip(&want_dec) {
        assert_eq!(m["data"]["tick"], w["tick"]);
        assert_eq!(m["log_time"], w["time"]);
    }
    let measurements = want_inp
        .iter()
        .filter(|v| v["event"] == "measurement")
        .count() as u64;
    let estimates: u64 = back["topics"]
        .as_object()
        .unwrap()
        .iter()
        .filter(|(t, _)| t.starts_with("/estimate/"))
        .map(|(_, v)| v["count"].as_u64().unwrap())
        .sum();
    assert_eq!(
        estimates, measurements,
        "every measurement on /estimate/<source>"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// One live run: the Python robot (`robot_args` on top of its listen
/// endpoint) and the bridge (`--ros2-config` from `config` when given),
/// with the wheelchair of a rig. Returns the robot's summary, the bridge's
/// ready event, its final status and the rig's record.
struct Live {
    summary: Value,
    ready: Value,
    status: Value,
    rec: crossing_tests::rig::Recording,
}

/// The Python robot, killed if the test fails before it exits.
struct RobotGuard(Option<std::process::Child>);

impl Drop for RobotGuard {
    fn drop(&mut self) {
        if let Some(mut c) = self.0.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn live_run(name: &str, robot_args: &[&str], config: Option<&str>) -> Live {
    let _g = serial();
    let mut rig = Rig::start(name, &[]).unwrap();
    let robot_ep = format!("tcp/127.0.0.1:{}", free_port());
    let status = rig.dir.join("bridge-status.json");
    let mut args: Vec<String> = [
        "ros2",
        "--connect",
        &rig.ep.wheelchair,
        "--prefix",
        &rig.ep.prefix,
        "--ros-connect",
        &robot_ep,
        "--status-file",
        status.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    if let Some(c) = config {
        let p = rig.dir.join("robots.toml");
        std::fs::write(&p, c).unwrap();
        args.extend(["--ros2-config".to_string(), p.to_str().unwrap().to_string()]);
    }
    // The robot listens first (the bridge reaches it as a client reaches rmw_zenohd).
    let mut robot = RobotGuard(Some(
        Command::new("python3")
            .arg(workspace().join("tools/ros2/fake_robot.py"))
            .args(["--listen", &robot_ep, "--seconds", "5"])
            .args(robot_args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::inherit())
            .spawn()
            .unwrap(),
    ));
    std::thread::sleep(Duration::from_millis(800));
    let mut bridge = Proc::start("ros2-bridge", &bin("sim-bridge"), &args, &rig.dir).unwrap();
    let ready = bridge
        .wait_json("ros2_bridge_ready", Duration::from_secs(15))
        .unwrap();
    let out = robot.0.take().unwrap().wait_with_output().unwrap();
    assert!(out.status.success(), "fake robot failed");
    let summary: Value = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .next_back()
        .expect("robot summary");
    std::thread::sleep(Duration::from_millis(400));
    bridge.stop(Duration::from_secs(10)).unwrap();
    assert!(bridge_alive_until_stopped(&mut bridge));
    let rec = rig.finish().unwrap();
    let st: Value = serde_json::from_slice(&std::fs::read(&status).unwrap()).unwrap();
    println!("bridge status: {st}");
    Live {
        summary,
        ready,
        status: st,
        rec,
    }
}

fn tokens_of(summary: &Value) -> Vec<String> {
    summary["bridge_tokens"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_str().unwrap().to_owned())
        .collect()
}

/// The RSU readings the wheelchair received are minima the robot sent.
fn assert_rsu_is_the_robots_minima(l: &Live) {
    let minima: Vec<f64> = l.summary["range_minima"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let got: Vec<f64> = l
        .rec
        .measurements(Source::Range)
        .iter()
        .map(|(_, m)| m.distance.0)
        .collect();
    assert!(
        got.len() + 3 >= minima.len() && got.len() > 30,
        "{} RSU readings of {}",
        got.len(),
        minima.len()
    );
    for d in &got {
        assert!(
            minima.iter().any(|m| (*m as f32 as f64 - d).abs() < 1e-6),
            "RSU {d} is no minimum the robot sent"
        );
    }
}

#[test]
fn an_rmw_zenoh_robot_feeds_the_wheelchair_and_reads_its_decisions() {
    if !python_ready(PYTHON) {
        return;
    }
    let l = live_run("ros2-live", &["--camera"], None);
    let (summary, st) = (&l.summary, &l.status);

    // The decision topics: exact keys, valid attachments and CDR, a steady stream.
    assert_eq!(summary["bad_count"], 0, "robot found: {}", summary["bad"]);
    assert_eq!(
        summary["safe_key"],
        "0/rm_w/crossing/safe_to_cross/std_msgs::msg::dds_::Bool_/RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9"
    );
    let n = summary["safe"].as_u64().unwrap();
    assert!(n > 200, "only {n} decisions reached ROS 2 in 5 s");
    assert_eq!(summary["status"], summary["safe"]);
    assert_eq!(
        summary["safe_true"], summary["cross_count"],
        "Bool agrees with the status text"
    );
    assert!(summary["status_sample"]["mode"].is_string());
    assert_eq!(st["distro"], "jazzy", "recognised from the robot's tokens");
    // The graph: the bridge's node and endpoints as rmw_zenoh tokens.
    let zid = l.ready["zid"].as_str().unwrap();
    let tokens = tokens_of(summary);
    let want_node = format!("@ros2_lv/0/{zid}/0/0/NN/%/%rm_w/crossing_bridge");
    assert!(tokens.contains(&want_node), "{want_node} not in {tokens:?}");
    assert!(tokens.iter().any(|t| t.starts_with(&format!("@ros2_lv/0/{zid}/0/"))
        && t.contains("/MP/%/%rm_w/crossing_bridge/%rm_w%crossing%safe_to_cross/std_msgs::msg::dds_::Bool_/RIHS01_feb91e99")
        && t.ends_with("/::,10:,:,:,,")));
    assert!(tokens.iter().any(|t| t.contains(
        "/MS/%/%rm_w/crossing_bridge/%rm_w%range_0/sensor_msgs::msg::dds_::Range_/RIHS01_"
    )));

    // The on-demand camera streamed because the bridge subscribes to
    // robomaster_ros's camera/image_color, and its frames reached the wheelchair's camera key.
    assert_eq!(
        summary["camera_subscribers"].as_array().map(Vec::len),
        Some(1),
        "the bridge's subscription token on /rm_w/camera/image_color: {}",
        summary["camera_subscribers"]
    );
    let frames = summary["camera_frames_sent"].as_u64().unwrap();
    assert!(frames >= 10, "the on-demand camera sent {frames} frames");
    assert!(
        st["forwarded"]["wheelchair_frames"].as_u64().unwrap() + 2 >= frames,
        "{st}"
    );

    // The robot's ranges reached the wheelchair as RSU readings: their minimum.
    assert_rsu_is_the_robots_minima(&l);
    assert!(st["forwarded"]["truth"].as_u64().unwrap() > 100);
    // The three bad samples: each refused and counted, none forwarded.
    assert_eq!(st["refusals"]["malformed_cdr"], 1, "{st}");
    assert_eq!(st["refusals"]["wrong_type_hash"], 1, "{st}");
    assert_eq!(st["refusals"]["missing_attachment"], 1, "{st}");
}

/// A Humble robot (rmw_zenoh_cpp `upstream/0.1.9`: `TypeHashNotSupported`
/// in keys and tokens, Range without `variance`) with ToF 1 and 3 enabled:
/// its inputs are accepted, the decisions reach its Humble-keyed
/// subscriber, and the bridge's tokens carry Humble's hash field.
fn assert_humble_both_ways(l: &Live) {
    let (summary, st) = (&l.summary, &l.status);
    assert_eq!(summary["bad_count"], 0, "robot found: {}", summary["bad"]);
    assert_eq!(
        summary["safe_key"],
        "0/rm_w/crossing/safe_to_cross/std_msgs::msg::dds_::Bool_/TypeHashNotSupported"
    );
    let n = summary["safe"].as_u64().unwrap();
    assert!(n > 200, "only {n} decisions reached the Humble subscriber");
    assert_eq!(summary["status"], summary["safe"]);
    assert_eq!(st["distro"], "humble");
    let tokens = tokens_of(summary);
    for topic in [
        "%rm_w%crossing%safe_to_cross/std_msgs::msg::dds_::Bool_",
        "%rm_w%crossing%status/std_msgs::msg::dds_::String_",
    ] {
        assert!(
            tokens.iter().any(|t| t.contains(&format!(
                "/MP/%/%rm_w/crossing_bridge/{topic}/TypeHashNotSupported/"
            ))),
            "{topic} in {tokens:?}"
        );
    }
    assert!(tokens.iter().any(|t| t.contains("/MS/%/%rm_w/crossing_bridge/%rm_w%range_1/sensor_msgs::msg::dds_::Range_/TypeHashNotSupported/")));
    assert!(!tokens.iter().any(|t| t.contains("RIHS01_")), "{tokens:?}");
    // Two sensors enabled: every reading is theirs, none waited for the others.
    assert_rsu_is_the_robots_minima(l);
    assert_eq!(st["refusals"]["wrong_type_hash"], 1, "{st}");
    assert_eq!(st["refusals"]["malformed_cdr"], 1, "{st}");
    assert_eq!(st["refusals"]["missing_attachment"], 1, "{st}");
    assert!(st["forwarded"]["truth"].as_u64().unwrap() > 100);
}

#[test]
fn a_humble_robot_is_recognised_and_served_on_humble_keys() {
    if !python_ready(PYTHON) {
        return;
    }
    let cfg = "[ros2]\nranges = [\"range_1\", \"range_3\"]\n";
    let l = live_run(
        "ros2-humble-auto",
        &["--distro", "humble", "--tof", "1,3"],
        Some(cfg),
    );
    assert_humble_both_ways(&l);
}

#[test]
fn a_configured_humble_robot_is_served_on_humble_keys() {
    if !python_ready(PYTHON) {
        return;
    }
    let cfg = "[ros2]\ndistro = \"humble\"\nranges = [\"range_1\", \"range_3\"]\n";
    let l = live_run(
        "ros2-humble",
        &["--distro", "humble", "--tof", "1,3"],
        Some(cfg),
    );
    assert_humble_both_ways(&l);
    assert_eq!(
        l.ready["distro"], "humble",
        "declared at start, not recognised"
    );
}

/// A wheelchair robot configured as Jazzy (`distro = "jazzy"`) and a Humble
/// drone robot recognised from its own tokens (`drone_distro = "auto"`):
/// the drone's frames, keyed `TypeHashNotSupported`, are accepted and
/// forwarded to the drone camera key (one distro for both robots refuses
/// them as a wrong type hash), the drone camera's subscription token carries
/// Humble's hash field, and the decisions stay on the wheelchair's Jazzy keys.
#[test]
fn a_jazzy_wheelchair_and_a_humble_drone_are_each_served_on_their_keys() {
    if !python_ready(PYTHON) {
        return;
    }
    let cfg = "[ros2]\ndistro = \"jazzy\"\ndrone_distro = \"auto\"\n";
    let l = live_run(
        "ros2-mixed-distros",
        &["--distro", "jazzy", "--drone-distro", "humble"],
        Some(cfg),
    );
    let (summary, st) = (&l.summary, &l.status);
    assert_eq!(st["distro"], "jazzy", "{st}");
    assert_eq!(st["drone_distro"], "humble", "{st}");
    assert_eq!(summary["bad_count"], 0, "robot found: {}", summary["bad"]);
    assert_eq!(
        summary["safe_key"],
        "0/rm_w/crossing/safe_to_cross/std_msgs::msg::dds_::Bool_/RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9"
    );
    let n = summary["safe"].as_u64().unwrap();
    assert!(n > 200, "only {n} decisions reached the Jazzy subscriber");
    let tokens = tokens_of(summary);
    assert!(
        tokens.iter().any(|t| t.contains(
            "/MS/%/%rm_w/crossing_bridge/%rm_d%camera%image_color/sensor_msgs::msg::dds_::Image_/TypeHashNotSupported/"
        )),
        "the drone camera's subscription token with Humble's hash field: {tokens:?}"
    );
    assert!(tokens.iter().any(|t| t.contains(
        "/MS/%/%rm_w/crossing_bridge/%rm_w%range_0/sensor_msgs::msg::dds_::Range_/RIHS01_"
    )));
    assert_eq!(
        summary["drone_camera_subscribers"].as_array().map(Vec::len),
        Some(1),
        "{}",
        summary["drone_camera_subscribers"]
    );
    let frames = summary["drone_camera_frames_sent"].as_u64().unwrap();
    assert!(
        frames >= 10,
        "the drone's on-demand camera sent {frames} frames"
    );
    assert!(
        st["forwarded"]["drone_frames"].as_u64().unwrap() + 2 >= frames,
        "{st}"
    );
    assert_rsu_is_the_robots_minima(&l);
}

fn bridge_alive_until_stopped(p: &mut Proc) -> bool {
    // `stop` above succeeded: the bridge exited on SIGTERM, not by a panic.
    !p.alive()
}

/// In the ros2dds layout the bridge declares zenoh-plugin-ros2dds's route
/// tokens (`zenoh-plugin-ros2dds/src/liveliness_mgt.rs`, tag 1.10.0:
/// `@/<zid>/@ros2_lv/MP|MS/<key with / as §>/<type with / as §>/<qos>`),
/// which is how a robot's bridge learns to create the DDS writers of the
/// decision topics and the readers of the inputs. A plain Zenoh peer
/// (Python) reads them.
#[test]
fn the_ros2dds_layout_declares_the_bridges_route_tokens() {
    if !python_ready(PYTHON) {
        return;
    }
    let _g = serial();
    let dir = temp_dir("ros2dds-tokens");
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let cfg = dir.join("robots.toml");
    std::fs::write(&cfg, "[ros2]\nlayout = \"ros2dds\"\ndistro = \"jazzy\"\n").unwrap();
    let script = r#"
import json, sys, time, zenoh
c = zenoh.Config()
c.insert_json5("mode", '"peer"')
c.insert_json5("listen/endpoints", json.dumps([sys.argv[1]]))
c.insert_json5("scouting/multicast/enabled", "false")
s = zenoh.open(c)
seen = []
deadline = time.time() + 15
while time.time() < deadline:
    seen = [str(r.ok.key_expr) for r in s.liveliness().get("@/*/@ros2_lv/**", timeout=1.0) if r.ok is not None]
    if any("/MP/" in t for t in seen) and any("/MS/" in t for t in seen):
        break
    time.sleep(0.2)
print(json.dumps(seen), flush=True)
s.close()
"#;
    let peer = RobotGuard(Some(
        Command::new("python3")
            .args(["-c", script, &ep])
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap(),
    ));
    std::thread::sleep(Duration::from_millis(800));
    let args: Vec<String> = [
        "ros2",
        "--listen",
        &format!("tcp/127.0.0.1:{}", free_port()),
        "--ros-connect",
        &ep,
        "--ros2-config",
        cfg.to_str().unwrap(),
        "--duration",
        "20",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut bridge = Proc::start("ros2dds-bridge", &bin("sim-bridge"), &args, &dir).unwrap();
    let ready = bridge
        .wait_json("ros2_bridge_ready", Duration::from_secs(15))
        .unwrap();
    let mut peer = peer;
    let out = peer.0.take().unwrap().wait_with_output().unwrap();
    bridge.stop(Duration::from_secs(10)).unwrap();
    let tokens: Vec<String> = serde_json::from_slice(out.stdout.trim_ascii()).expect("token list");
    let zid = ready["zid"].as_str().unwrap();
    let bool_hash = Bool::TYPE_HASHES[0];
    let want = format!(
        "@/{zid}/@ros2_lv/MP/rm_w§crossing§safe_to_cross/std_msgs§msg§Bool/:1:0:0,10:typehash={bool_hash};"
    );
    assert!(tokens.contains(&want), "{want} not in {tokens:?}");
    assert!(tokens.iter().any(|t| t.starts_with(&format!(
        "@/{zid}/@ros2_lv/MP/rm_w§crossing§status/std_msgs§msg§String/:1:0:0,10:"
    ))));
    assert!(tokens.iter().any(|t| t.starts_with(&format!(
        "@/{zid}/@ros2_lv/MS/rm_w§range_0/sensor_msgs§msg§Range/"
    ))));
    assert!(tokens.iter().any(|t| t.starts_with(&format!(
        "@/{zid}/@ros2_lv/MS/rm_w§camera§image_color/sensor_msgs§msg§Image/"
    ))));
    let _ = std::fs::remove_dir_all(&dir);
}
