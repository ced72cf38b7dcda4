//! Camera-derived distances end to end, on real pixels: `sim-bridge render`
//! makes the frames (an MP4 that `sim-bridge frames` plays, or JPEG over
//! Zenoh directly), the real `crossing-camera`
//! nodes run OpenCV on them and publish estimates to the real `drone` and
//! `wheelchair` agents, and the results are read back from the nodes'
//! `--dump` files and the agents' recordings. Each test has its own ports and
//! prefix; they run one at a time (a lock) because they share two cores,
//! and every wait is bounded.
//!
//! Not here: unit tests of the detectors and filters (in `crossing_vision`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use crossing_core::policy::{Mode, Observed, PolicyConfig};
use crossing_core::Source;
use crossing_tests::rig::{Endpoints, Recording};
use crossing_tests::{bin, dataset_path, play_frames, serial, strings, temp_dir, wait_until, Proc};
use serde_json::Value;

fn read_json(p: &Path) -> Option<Value> {
    serde_json::from_slice(&std::fs::read(p).ok()?).ok()
}

/// The car estimates of a `--dump` file (clear observations left out:
/// tests/tests/clear_observations.rs checks those).
fn read_dump(p: &Path) -> Vec<Value> {
    std::fs::read_to_string(p)
        .unwrap_or_default()
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).expect("dump line is JSON"))
        .filter(|v| v["observed"] == "car")
        .collect()
}

/// Waits (bounded) until the agent's status.json in `dir` satisfies `f`.
fn wait_status(dir: &Path, timeout: Duration, f: impl Fn(&Value) -> bool) -> Value {
    let p = dir.join("status.json");
    let ok = wait_until(timeout, || read_json(&p).is_some_and(|v| f(&v)));
    let v = read_json(&p).unwrap_or(Value::Null);
    assert!(ok, "status condition not met within {timeout:?}: {v}");
    v
}

/// A drone camera node listening on `listen`, dumping its estimates to
/// `<dir>/<name>.jsonl` and its status to `<dir>/<name>/status.json`.
fn drone(name: &str, listen: &str, prefix: &str, camera: &str, dir: &Path) -> Proc {
    let mut a = strings(&[
        "run", "--robot", "drone", "--listen", listen, "--prefix", prefix, "--camera", camera,
    ]);
    a.extend([
        "--dump".into(),
        dir.join(format!("{name}.jsonl")).display().to_string(),
    ]);
    a.extend(["--record".into(), dir.join(name).display().to_string()]);
    Proc::start(name, &bin("crossing-camera"), &a, dir).unwrap()
}

fn timing_line(status: &Value) -> String {
    let t = &status["camera"]["timings"];
    let f = |k: &str| {
        format!(
            "{k} mean {:.2} ms p99 {:.2} ms max {:.2} ms",
            t[k]["mean_ms"].as_f64().unwrap_or(f64::NAN),
            t[k]["p99_ms"].as_f64().unwrap_or(f64::NAN),
            t[k]["max_ms"].as_f64().unwrap_or(f64::NAN)
        )
    };
    format!(
        "{} frames: {}; {}; {}",
        t["total"]["count"],
        f("decode"),
        f("detect"),
        f("total")
    )
}

/// An MP4 written by `sim-bridge render` and read back by the drone gives
/// the same estimates as the same frames published on Zenoh (JPEG).
///
/// Tolerance: the two codecs (mp4v at OpenCV's default bit rate, JPEG at
/// quality 90) blur the marker's edges differently. The vision engineer
/// measured box widths within 2 px and a mean distance difference below 1 %
/// between them; the assertions are exactly those bounds, per frame for the
/// width and on the mean for the distance.
#[test]
fn mp4_read_back_equals_zenoh_frames() {
    let _g = serial();
    let dir = temp_dir("vision-mp4");
    let ep = Endpoints::new("vision-mp4");
    let scen = ["--scenario", "passing", "--seed", "3", "--camera", "drone"];

    let mut a = strings(&["render"]);
    a.extend(strings(&scen));
    a.extend(["--mp4".into(), dir.join("mp4").display().to_string()]);
    let mut r = Proc::start("render-mp4", &bin("sim-bridge"), &a, &dir).unwrap();
    let written = r
        .wait_json("render_written", Duration::from_secs(60))
        .unwrap();
    assert!(r.wait_exit(Duration::from_secs(30)).unwrap().success());
    let file = &written["files"][0];
    let video = file["path"].as_str().unwrap().to_owned();
    let n_frames = file["frames"].as_u64().unwrap();
    assert!(n_frames > 100, "{written}");

    // Read back from the file by `sim-bridge frames`.
    let mut d1 = drone("drone-mp4", &ep.drone, &ep.prefix, "zenoh", &dir);
    let (played, ok) = play_frames(
        &dir,
        "frames-mp4",
        "drone",
        &format!("video:{video}"),
        &ep.drone,
        &ep.prefix,
        Duration::from_secs(60),
    );
    assert!(ok, "sim-bridge frames failed: {played}");
    assert_eq!(played["sent"].as_u64(), Some(n_frames), "{played}");
    assert_eq!(played["errors"], 0, "{played}");
    let st1 = wait_status(&dir.join("drone-mp4"), Duration::from_secs(20), |v| {
        v["camera"]["frames"].as_u64().unwrap_or(0) + v["camera"]["dropped"].as_u64().unwrap_or(0)
            >= n_frames
    });
    d1.stop(Duration::from_secs(10)).unwrap();
    let st1 = read_json(&dir.join("drone-mp4/status.json")).unwrap_or(st1);
    assert_eq!(st1["camera"]["dropped"], 0, "no frame dropped: {st1}");

    // The same frames, live over Zenoh.
    let mut d2 = drone("drone-zenoh", &ep.wheelchair, &ep.prefix, "zenoh", &dir);
    std::thread::sleep(Duration::from_millis(500));
    let mut a = strings(&["render"]);
    a.extend(strings(&scen));
    a.extend(strings(&[
        "--publish",
        "--connect",
        &ep.wheelchair,
        "--prefix",
        &ep.prefix,
    ]));
    let mut r = Proc::start("render-pub", &bin("sim-bridge"), &a, &dir).unwrap();
    let end = r.wait_json("replay_end", Duration::from_secs(60)).unwrap();
    assert!(r.wait_exit(Duration::from_secs(10)).unwrap().success());
    assert_eq!(end["sent"].as_u64(), Some(n_frames), "{end}");
    let st2 = wait_status(&dir.join("drone-zenoh"), Duration::from_secs(20), |v| {
        v["camera"]["frames"].as_u64().unwrap_or(0) + v["camera"]["dropped"].as_u64().unwrap_or(0)
            >= n_frames
    });
    d2.stop(Duration::from_secs(10)).unwrap();
    let st2 = read_json(&dir.join("drone-zenoh/status.json")).unwrap_or(st2);
    assert_eq!(st2["camera"]["dropped"], 0, "no frame dropped: {st2}");
    assert_eq!(st2["camera"]["refused"], 0, "{st2}");

    let mp4 = read_dump(&dir.join("drone-mp4.jsonl"));
    let zen = read_dump(&dir.join("drone-zenoh.jsonl"));
    assert_eq!(
        st1["camera"]["detections"], st2["camera"]["detections"],
        "same detections: mp4 {st1} zenoh {st2}"
    );
    assert_eq!(mp4.len(), zen.len(), "same number of published estimates");
    assert!(
        mp4.len() as u64 > n_frames * 9 / 10,
        "{} estimates",
        mp4.len()
    );
    let mut max_dw: f64 = 0.0;
    let mut rel = Vec::new();
    for (x, y) in mp4.iter().zip(&zen) {
        assert_eq!(x["frame"], y["frame"], "same frames detected");
        let dw = (x["detection"][0].as_f64().unwrap() - y["detection"][0].as_f64().unwrap()).abs();
        max_dw = max_dw.max(dw);
        assert!(dw <= 2.0, "frame {}: widths differ by {dw} px", x["frame"]);
        let (a, b) = (
            x["distance"].as_f64().unwrap(),
            y["distance"].as_f64().unwrap(),
        );
        rel.push((a - b).abs() / b);
    }
    let mean_rel = rel.iter().sum::<f64>() / rel.len() as f64;
    let max_rel = rel.iter().copied().fold(0.0, f64::max);
    println!(
        "MP4 vs Zenoh/JPEG: {} estimates each; box widths within {max_dw:.2} px; distance \
         difference mean {:.3} % max {:.3} %",
        mp4.len(),
        100.0 * mean_rel,
        100.0 * max_rel
    );
    println!("drone on MP4:  {}", timing_line(&st1));
    println!("drone on JPEG: {}", timing_line(&st2));
    assert!(mean_rel < 0.01, "mean distance difference {mean_rel}");

    // The same video calibrates the renderer's focal length back.
    let out = Command::new(bin("sim-bridge"))
        .args(["calibrate", "--json", "--frames"])
        .arg(format!("video:{video}"))
        .arg("--truth")
        .arg(file["truth"].as_str().unwrap())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let fit: Value = serde_json::from_slice(&out.stdout).unwrap();
    let f = fit["fit"]["focal_px"].as_f64().unwrap();
    // The renderer's camera: 1280 px wide, 120° field of view.
    let f_true = 640.0 / 60f64.to_radians().tan();
    println!("calibrated on the MP4: {fit} (renderer: {f_true:.2} px)");
    assert!((f - f_true).abs() / f_true < 0.01, "f {f} vs {f_true}");
}

/// The recorded run rendered for both cameras, plus its RSU and tracker
/// streams replayed, into a drone and a wheelchair that both run their
/// camera pipelines on the frames.
#[test]
fn recorded_run_on_rendered_frames_end_to_end() {
    let Some(csv) = dataset_path() else { return };
    let _g = serial();
    let dir = temp_dir("vision-e2e");
    let ep = Endpoints::new("vision-e2e");
    let connect = [
        "--connect",
        &ep.wheelchair,
        "--connect",
        &ep.drone,
        "--prefix",
        &ep.prefix,
    ];
    // Render the whole run first (both cameras), so that rendering never
    // competes with the agents for the CPU; it then waits for the replay's
    // clock shift in a file.
    let base_file = dir.join("base.json");
    let mut rn = vec!["render".to_string(), csv.display().to_string()];
    rn.extend(strings(&connect));
    rn.extend(strings(&["--publish", "--ahead", "1000", "--base-file"]));
    rn.push(base_file.display().to_string());
    let mut render = Proc::start("render", &bin("sim-bridge"), &rn, &dir).unwrap();
    let ready = render
        .wait_json("render_ready", Duration::from_secs(90))
        .unwrap();
    println!("render: {ready}");

    let record = dir.join("wheelchair");
    let mut wa = strings(&["run", "--listen", &ep.wheelchair, "--prefix", &ep.prefix]);
    wa.push("--record".into());
    wa.push(record.display().to_string());
    let mut wheelchair = Proc::start("wheelchair", &bin("wheelchair"), &wa, &dir).unwrap();
    let mut da = strings(&["run", "--listen", &ep.drone, "--connect", &ep.wheelchair]);
    da.extend(strings(&["--prefix", &ep.prefix, "--record"]));
    da.push(dir.join("drone").display().to_string());
    let mut drone = Proc::start("drone", &bin("drone"), &da, &dir).unwrap();
    // Each robot's camera is a process of its own, fed by the frame keys.
    let mut cameras = Vec::new();
    for robot in ["wheelchair", "drone"] {
        let mut ca = strings(&[
            "run", "--robot", robot, "--camera", "zenoh", // `connect` names the prefix
        ]);
        ca.extend(strings(&connect));
        ca.push("--record".into());
        ca.push(dir.join(format!("{robot}-camera")).display().to_string());
        let name = format!("{robot}-camera");
        cameras.push(Proc::start(&name, &bin("crossing-camera"), &ca, &dir).unwrap());
    }

    let mut ra = vec!["replay".to_string(), csv.display().to_string()];
    ra.extend(strings(&connect));
    ra.extend(strings(&[
        "--skip",
        "wheelchair_camera",
        "--skip",
        "drone_camera",
    ]));
    ra.extend(strings(&["--lead-ms", "2000"]));
    let mut replay = Proc::start("replay", &bin("sim-bridge"), &ra, &dir).unwrap();
    let start = replay
        .wait_json("replay_start", Duration::from_secs(10))
        .unwrap();
    let tmp = dir.join("base.json.tmp");
    std::fs::write(&tmp, start.to_string()).unwrap();
    std::fs::rename(&tmp, &base_file).unwrap();
    assert!(replay.wait_exit(Duration::from_secs(30)).unwrap().success());
    assert!(render.wait_exit(Duration::from_secs(30)).unwrap().success());
    std::thread::sleep(Duration::from_millis(500));
    for c in &mut cameras {
        c.stop(Duration::from_secs(10)).unwrap();
    }
    drone.stop(Duration::from_secs(10)).unwrap();
    wheelchair.stop(Duration::from_secs(10)).unwrap();
    let render_log = std::fs::read_to_string(&render.log).unwrap();
    assert!(
        !render_log.contains("more than a frame period late"),
        "frames were published late: {render_log}"
    );

    let rec = Recording::read(&record).unwrap();
    rec.assert_every_tick();
    let report = rec.offline(None);
    let c = &report["comparison"];
    assert_eq!(
        c["mismatches"], 0,
        "live and offline differ: {}",
        c["first_mismatch"]
    );
    assert_eq!(c["compared"], c["recorded_ticks"]);

    let cars = |s| {
        let mut m = rec.measurements(s);
        m.retain(|(_, m)| m.observed == Observed::Car);
        m
    };
    let wc = cars(Source::WheelchairCamera);
    let dc = cars(Source::DroneCamera);
    let frames = ready["total"].as_u64().unwrap() / 2;
    println!(
        "camera measurements at the wheelchair: wheelchair camera {} / drone camera {} of {frames} frames each",
        wc.len(),
        dc.len()
    );
    assert!(
        wc.len() as u64 > frames * 8 / 10,
        "wheelchair camera delivered"
    );
    assert!(dc.len() as u64 > frames * 8 / 10, "drone camera delivered");
    assert!(wc.iter().all(|(_, m)| m.kinematics.is_none()));
    assert!(dc.iter().all(|(_, m)| m.kinematics.is_some()));
    assert!(
        rec.decisions.iter().any(|d| d.mode == Mode::Full),
        "full fusion"
    );

    let st_w = &read_json(&dir.join("wheelchair-camera/status.json")).unwrap();
    let st_d = read_json(&dir.join("drone-camera/status.json")).unwrap();
    println!("wheelchair camera: {}", timing_line(st_w));
    println!("drone camera:      {}", timing_line(&st_d));
    println!(
        "dropped frames: wheelchair {} drone {}",
        st_w["camera"]["dropped"], st_d["camera"]["dropped"]
    );

    let s = &report["score"];
    let cfg = PolicyConfig::default();
    let run = crossing_data::dataset::load(&csv).unwrap();
    let ev = crossing_data::evaluate::evaluate(&run, &cfg.danger, cfg.variant);
    let fmt = |v: Option<f64>| v.map_or("–".into(), |x| format!("{x:.3}"));
    println!("| row | RMSE | accuracy | recall | precision |");
    println!("| --- | ---: | ---: | ---: | ---: |");
    println!(
        "| live, rendered frames (default distance fusion) | {} | {} | {} | {} |",
        fmt(s["rmse"].as_f64()),
        fmt(s["accuracy"].as_f64()),
        fmt(s["recall"].as_f64()),
        fmt(s["precision"].as_f64())
    );
    for name in ["wheelchair_camera", "drone_camera", "distance_fusion"] {
        let r = ev.row(name).expect("row");
        println!(
            "| recorded {} | {} | {} | {} | {} |",
            r.label,
            fmt(r.rmse),
            fmt(r.accuracy),
            fmt(r.recall),
            fmt(r.precision)
        );
    }
    assert!(s["ticks"].as_u64().unwrap() > 400, "{s}");
}

/// `sim-bridge robustness` prints a row per filter and level.
#[test]
fn robustness_table_has_every_filter_and_level() {
    let _g = serial();
    let out = Command::new(bin("sim-bridge"))
        .args(["robustness", "--distances", "0.75,1.5,3"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    println!("{text}");
    let mut names = vec!["none".to_string()];
    for k in ["fog", "rain", "brightness", "darkness"] {
        for l in 1..=3 {
            names.push(format!("{k}-{l}"));
        }
    }
    for n in &names {
        assert!(
            text.lines().any(|l| l.starts_with(&format!("| {n} |"))),
            "row {n} missing"
        );
    }
    let none = text.lines().find(|l| l.starts_with("| none |")).unwrap();
    assert!(
        none.contains("100.0 %"),
        "clean frames all detected: {none}"
    );
}

fn calibrate(bin_name: &str, csv: &PathBuf) -> std::process::Output {
    Command::new(bin(bin_name))
        .args(["calibrate", "--json"])
        .arg(csv)
        .output()
        .unwrap()
}

/// `sim-bridge calibrate` recovers a known focal length from a generated
/// CSV, and names the line of a bad row.
#[test]
fn calibrate_recovers_a_known_focal_length() {
    let dir = temp_dir("vision-calibrate");
    let f = 1412.0;
    let mut text = String::from("box_width_px,distance_m\n");
    for i in 0..40 {
        let d = 0.6 + 0.1 * i as f64;
        // A deterministic ±0.3 px measurement error.
        let w = 0.24 * f / d + 0.3 * ((i * 7 % 5) as f64 - 2.0) / 2.0;
        text.push_str(&format!("{w},{d}\n"));
    }
    let csv = dir.join("pairs.csv");
    std::fs::write(&csv, &text).unwrap();
    {
        let b = "sim-bridge";
        let out = calibrate(b, &csv);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        let got = v["fit"]["focal_px"].as_f64().unwrap();
        println!("{b} calibrate: {v}");
        assert!((got - f).abs() < 2.0, "{b}: f {got} vs {f}");
        assert_eq!(v["fit"]["n"], 40);
        assert!(v["fit"]["rms_residual_m"].as_f64().unwrap() < 0.02);
    }
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "box_width_px,distance_m\n100,1.0\n120,0.9\n-5,2\n").unwrap();
    let out = calibrate("sim-bridge", &bad);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("line 4"), "{err}");
}

/// Unreadable images are counted, never fatal: `sim-bridge frames` skips
/// them, reports them at the end of its source and exits cleanly.
#[test]
fn unreadable_images_are_counted_not_fatal() {
    let _g = serial();
    let dir = temp_dir("vision-bad-frames");
    let imgs = dir.join("imgs");
    std::fs::create_dir_all(&imgs).unwrap();
    std::fs::write(imgs.join("000.jpg"), b"not a jpeg").unwrap();
    std::fs::write(imgs.join("001.png"), b"").unwrap();
    std::fs::write(imgs.join("notes.txt"), b"ignored").unwrap();
    let ep = Endpoints::new("vision-bad-frames");
    let camera = format!("images:{}", imgs.display());
    let mut d = drone("drone", &ep.drone, &ep.prefix, "zenoh", &dir);
    let (played, ok) = play_frames(
        &dir,
        "frames",
        "drone",
        &camera,
        &ep.drone,
        &ep.prefix,
        Duration::from_secs(20),
    );
    assert!(
        ok,
        "sim-bridge frames failed on unreadable images: {played}"
    );
    assert_eq!(played["errors"], 2, "{played}");
    assert_eq!(played["sent"], 0, "{played}");
    assert!(d.alive(), "the camera node is up");
    d.stop(Duration::from_secs(10)).unwrap();
}

/// The camera node reads frames from Zenoh only: given a file it refuses
/// to start and says which command publishes that file's frames.
#[test]
fn the_camera_node_names_the_command_for_a_file_source() {
    let out = Command::new(bin("crossing-camera"))
        .args([
            "run",
            "--robot",
            "drone",
            "--camera",
            "video:/tmp/flight.mp4",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("sim-bridge frames --robot drone --camera video:/tmp/flight.mp4"),
        "{err}"
    );
}

/// `sim-bridge frame-latency`, briefly: rendered frames through both
/// camera nodes, the drone and the wheelchair; the report has the floor and
/// both camera paths, each with finite, positive, ordered percentiles.
#[test]
fn frame_latency_reports_both_camera_paths_and_the_floor() {
    let _g = serial();
    let base = crossing_tests::free_port().min(31_000);
    let out = crossing_tests::run_bounded(
        Command::new(bin("sim-bridge")).args([
            "frame-latency",
            "--frames",
            "90",
            "--size",
            "640x360",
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
    let rows: Vec<Value> = text
        .lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .filter(|v| v["event"] == "frame_latency")
        .collect();
    let paths: Vec<&str> = rows.iter().filter_map(|r| r["path"].as_str()).collect();
    assert_eq!(
        paths,
        ["bare_zenoh_floor", "own_camera", "drone_camera"],
        "{text}"
    );
    for r in &rows {
        assert_eq!(
            (r["transport"].as_str(), r["width"].as_u64()),
            (Some("tcp"), Some(640)),
            "{r}"
        );
        let n = r["n"].as_u64().unwrap_or(0);
        assert!(n >= 10, "most frames measured: {r}");
        let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
        let (p50, p99, max) = (f("p50_ms"), f("p99_ms"), f("max_ms"));
        assert!(
            p50.is_finite() && max.is_finite() && 0.0 < p50 && p50 <= p99 && p99 <= max,
            "{r}"
        );
    }
}
