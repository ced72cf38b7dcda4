//! Clear observations end to end, on real pixels: `sim-bridge render`
//! writes frames of an empty road (the car far outside the view) and of a
//! car close ahead, `sim-bridge frames` plays them to the real
//! `crossing-camera`, which runs OpenCV on them, and its
//! `--dump` file shows what it published: a clear observation at the
//! camera's clear range for each frame without a detection, a car for each
//! frame with one (docs/safety.md rule 6a).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

use crossing_tests::rig::Endpoints;
use crossing_tests::{bin, play_frames, serial, strings, temp_dir, wait_until, Proc};
use serde_json::Value;

/// The renderer's default camera (1280 px, 120°): `W · f / min_box_px`
/// with the wheelchair's default `min_box_px` of 16 px.
fn renderer_clear_range() -> f64 {
    0.24 * (640.0 / 60f64.to_radians().tan()) / 16.0
}

fn read_json(p: &Path) -> Option<Value> {
    serde_json::from_slice(&std::fs::read(p).ok()?).ok()
}

fn read_lines(p: &Path) -> Vec<Value> {
    std::fs::read_to_string(p)
        .unwrap_or_default()
        .lines()
        .map(|l| serde_json::from_str(l).expect("dump line is JSON"))
        .collect()
}

/// Renders the `passing` scenario for `camera` into an MP4 (extra
/// arguments `extra`); returns the video, its truth CSV and its frame count.
fn render(dir: &Path, name: &str, camera: &str, extra: &[&str]) -> (String, PathBuf, u64) {
    let mut a = strings(&["render", "--scenario", "passing", "--seed", "3"]);
    a.extend(strings(&["--camera", camera]));
    a.extend(strings(extra));
    a.extend(["--mp4".into(), dir.join(name).display().to_string()]);
    let mut r = Proc::start(name, &bin("sim-bridge"), &a, dir).unwrap();
    let written = r
        .wait_json("render_written", Duration::from_secs(60))
        .unwrap();
    assert!(r.wait_exit(Duration::from_secs(30)).unwrap().success());
    let file = &written["files"][0];
    (
        file["path"].as_str().unwrap().to_owned(),
        PathBuf::from(file["truth"].as_str().unwrap()),
        file["frames"].as_u64().unwrap(),
    )
}

/// Runs `crossing-camera --robot ROBOT` on `video` (played by `sim-bridge
/// frames`) to its end; returns its final status and the dump's lines.
fn run_camera(dir: &Path, name: &str, robot: &str, video: &str) -> (Value, Vec<Value>) {
    let ep = Endpoints::new(name);
    let dump = dir.join(format!("{name}.jsonl"));
    let record = dir.join(name);
    let mut a = strings(&["run", "--robot", robot, "--listen", &ep.drone]);
    a.extend(strings(&["--prefix", &ep.prefix, "--camera", "zenoh"]));
    a.extend(["--dump".into(), dump.display().to_string()]);
    a.extend(["--record".into(), record.display().to_string()]);
    let mut p = Proc::start(name, &bin("crossing-camera"), &a, dir).unwrap();
    let camera = format!("video:{video}");
    let (played, ok) = play_frames(
        dir,
        &format!("{name}-frames"),
        robot,
        &camera,
        &ep.drone,
        &ep.prefix,
        Duration::from_secs(60),
    );
    assert!(ok && played["errors"] == 0, "{played}");
    let sent = played["sent"].as_u64().unwrap();
    let status = record.join("status.json");
    let seen = wait_until(Duration::from_secs(20), || {
        read_json(&status).is_some_and(|v| {
            v["camera"]["frames"].as_u64().unwrap_or(0)
                + v["camera"]["dropped"].as_u64().unwrap_or(0)
                >= sent
        })
    });
    assert!(
        seen,
        "{name} did not see all {sent} frames: {:?}",
        read_json(&status)
    );
    p.stop(Duration::from_secs(10)).unwrap();
    let st = read_json(&status).unwrap();
    assert_eq!(st["camera"]["dropped"], 0, "{st}");
    (st, read_lines(&dump))
}

/// The `frame,distance_m` truth CSV as frame -> true distance.
fn truth(p: &Path) -> HashMap<u64, f64> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .skip(1)
        .filter_map(|l| {
            let (f, d) = l.split_once(',')?;
            Some((f.trim().parse().ok()?, d.trim().parse().ok()?))
        })
        .collect()
}

/// Every frame of an empty road is a clear observation at the clear range,
/// with no rates and no detection; none is a car.
#[test]
fn an_empty_road_publishes_clear_observations_at_the_clear_range() {
    let _g = serial();
    let dir = temp_dir("clear-empty");
    let lateral = ["--drone-lateral-m", "1000"];
    let (video, _, n) = render(&dir, "render-empty", "drone", &lateral);
    assert!(n > 100, "{n} frames");
    let (st, lines) = run_camera(&dir, "drone-camera", "drone", &video);
    let r = renderer_clear_range();
    println!("empty road: {n} frames, clear range {r:.3} m, status {st}");
    assert_eq!(st["camera"]["frames"], n, "{st}");
    assert_eq!(st["camera"]["detections"], 0, "{st}");
    assert_eq!(st["clear_published"], n, "{st}");
    assert_eq!(st["published"], n, "{st}");
    assert!(
        (st["clear_range_m"].as_f64().unwrap() - r).abs() < 1e-9,
        "{st}"
    );
    assert_eq!(lines.len() as u64, n);
    for l in &lines {
        assert_eq!(l["observed"], "clear", "{l}");
        assert_eq!(l["source"], "drone_camera", "{l}");
        assert!((l["distance"].as_f64().unwrap() - r).abs() < 1e-9, "{l}");
        assert!(l["rates"].is_null() && l["detection"].is_null(), "{l}");
    }
}

/// A car close ahead is published as a car at its distance; the frames
/// without a detection in the same run are clear observations.
#[test]
fn a_close_car_publishes_car_observations() {
    let _g = serial();
    let dir = temp_dir("clear-car");
    let (video, truth_csv, n) = render(&dir, "render-car", "wheelchair", &[]);
    let truth = truth(&truth_csv);
    let (st, lines) = run_camera(&dir, "wheelchair-camera", "wheelchair", &video);
    let r = renderer_clear_range();
    assert_eq!(
        lines.len() as u64,
        st["published"].as_u64().unwrap(),
        "{st}"
    );
    let (cars, clear): (Vec<&Value>, Vec<&Value>) =
        lines.iter().partition(|l| l["observed"] == "car");
    println!(
        "car run: {n} frames, {} cars, {} clear, status {st}",
        cars.len(),
        clear.len()
    );
    assert_eq!(
        cars.len() as u64,
        st["camera"]["detections"].as_u64().unwrap()
    );
    assert_eq!(clear.len() as u64, st["clear_published"].as_u64().unwrap());
    let close: Vec<&&Value> = cars
        .iter()
        .filter(|l| truth[&l["frame"].as_u64().unwrap()] < r)
        .collect();
    assert!(close.len() > 10, "{} close car frames", close.len());
    for l in &cars {
        let d = l["distance"].as_f64().unwrap();
        let t = truth[&l["frame"].as_u64().unwrap()];
        assert!(l["rates"].is_null(), "{l}");
        assert!(l["detection"][0].as_f64().unwrap() > 0.0, "{l}");
        assert!(
            (d - t).abs() / t < 0.1,
            "frame {}: {d} m, truth {t} m",
            l["frame"]
        );
    }
    // Every frame whose car is within the clear range was seen as a car.
    let near = truth.values().filter(|t| **t < r * 0.9).count();
    let near_clear = clear
        .iter()
        .filter(|l| truth[&l["frame"].as_u64().unwrap()] < r * 0.9)
        .count();
    assert_eq!(
        near_clear, 0,
        "{near_clear} of {near} near frames called clear"
    );
    for l in &clear {
        assert!((l["distance"].as_f64().unwrap() - r).abs() < 1e-9, "{l}");
        assert!(l["rates"].is_null() && l["detection"].is_null(), "{l}");
    }
}
