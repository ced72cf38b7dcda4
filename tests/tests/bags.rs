//! The streaming rosbag2 reader against bags written at test time by
//! independent libraries (tools/ros2/bag_writer.py: PyPI `rosbags` as
//! `ros2 bag record` writes bags, and the `mcap` package's own writer):
//! every message back in time order and byte for byte, MCAP chunk
//! compression (zstd, lz4), file-compressed `.mcap.zstd` / `.db3.zstd`,
//! message-compressed bags, a bag many times larger than the memory bound
//! read with its peak RSS measured, and topics decoded by the type the
//! bag recorded.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use crossing_ros2::bag::{self, BagMessage};
use crossing_ros2::msgs::{Image, Range, RosMessage};
use crossing_tests::{bin, python_ready, run_bounded, temp_dir, workspace};
use serde_json::Value;

/// The bag's clock (tools/ros2/bag_writer.py BASE_NS).
const BASE_NS: i64 = 1_700_000_000 * 1_000_000_000;
const CAMERA: &str = "/rm_w/camera/image_color";
/// The peak RSS the reader may reach on the large bag.
const RSS_BOUND_KB: u64 = 32 * 1024;
/// The large bag: 400 frames of 640x360 bgr8 (264 MiB of pixels) at 30 fps.
const LARGE_FRAMES: u32 = 400;

/// The Python modules this test's writers and peers need.
const PYTHON: &[&str] = &["rosbags", "mcap", "numpy", "zstandard", "lz4"];

/// Runs the writer; returns its JSON line (counts, span, bytes).
fn write(args: &[&str]) -> Value {
    let out = run_bounded(
        Command::new("python3")
            .arg(workspace().join("tools/ros2/bag_writer.py"))
            .args(args),
        Duration::from_secs(300),
    );
    assert!(
        out.status.success(),
        "bag_writer.py {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("writer JSON")
}

/// What a read gave.
#[derive(Debug, Default, PartialEq)]
struct Seen {
    messages: u64,
    frames: u64,
    ranges: u64,
    poses: u64,
    /// Messages whose content differs from the writer's formula.
    wrong: u64,
    /// Messages earlier than the one before.
    unordered: u64,
}

/// Checks one frame against the writer's formula (byte j of frame i = (31 i + j) % 251).
fn frame_ok(img: &Image, w: u32, h: u32) -> Option<u32> {
    let i: u32 = img.header.frame_id.strip_prefix("frame-")?.parse().ok()?;
    let t = BASE_NS + i as i64 * 1_000_000_000 / 30;
    let ok = img.width == w
        && img.height == h
        && img.encoding == "bgr8"
        && img.step == w * 3
        && img.header.stamp.as_ns() == t
        && img.data.len() == (w * h * 3) as usize
        && img
            .data
            .iter()
            .enumerate()
            .all(|(j, &b)| b as u64 == (31 * i as u64 + j as u64) % 251);
    ok.then_some(i)
}

/// Checks one range against the writer's formula (range k reads 0.5 + k/1000 m).
fn range_ok(m: &BagMessage) -> bool {
    let Ok(r) = Range::decode(&m.data) else {
        return false;
    };
    let k = (m.time_ns - BASE_NS - 1_000_000) / 50_000_000;
    m.topic == format!("/rm_w/range_{}", k % 4)
        && r.range == (0.5 + k as f64 / 1000.0) as f32
        && r.header.stamp.as_ns() == m.time_ns
}

/// Reads `path` message by message, checking every one.
fn read_and_check(path: &Path, w: u32, h: u32) -> Seen {
    let mut s = Seen::default();
    let mut last = i64::MIN;
    let mut next_frame = 0;
    for m in bag::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())) {
        let m = m.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        s.messages += 1;
        s.unordered += u64::from(m.time_ns < last);
        last = m.time_ns;
        let good = match m.ros_type.as_str() {
            "sensor_msgs/msg/Image" => {
                s.frames += 1;
                let i = Image::decode(&m.data)
                    .ok()
                    .and_then(|img| frame_ok(&img, w, h));
                let good = m.topic == CAMERA && i == Some(next_frame);
                next_frame += 1;
                good
            }
            "sensor_msgs/msg/Range" => {
                s.ranges += 1;
                range_ok(&m)
            }
            "geometry_msgs/msg/PoseStamped" => {
                s.poses += 1;
                true
            }
            _ => false,
        };
        s.wrong += u64::from(!good);
    }
    s
}

fn expected(v: &Value) -> Seen {
    let n = |k: &str| v[k].as_u64().expect("count");
    Seen {
        messages: n("messages"),
        frames: n("frames"),
        ranges: n("ranges"),
        poses: n("poses"),
        wrong: 0,
        unordered: 0,
    }
}

fn only_file(dir: &Path) -> PathBuf {
    let files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().is_some_and(|n| n != "metadata.yaml"))
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    files[0].clone()
}

#[test]
fn compressed_bags_from_other_writers_read_back_exactly() {
    if !python_ready(PYTHON) {
        return;
    }
    let dir = temp_dir("bags-compressed");
    let frames = ["--frames", "40", "--poses"];
    // The mcap package's writer: chunk compression, small chunks (several per bag).
    for comp in ["zstd", "lz4", "none"] {
        let out = dir.join(format!("chunks-{comp}.mcap"));
        let o = out.to_str().unwrap();
        let v = write(
            &[
                &[
                    "mcap",
                    o,
                    "--chunk-compression",
                    comp,
                    "--chunk-size",
                    "20000",
                ],
                &frames[..],
            ]
            .concat(),
        );
        assert_eq!(
            read_and_check(&out, 64, 36),
            expected(&v),
            "MCAP chunks {comp}"
        );
    }
    // rosbags as ros2 bag record: plain, file- and message-compressed, both storages.
    for storage in ["mcap", "sqlite3"] {
        for comp in ["none", "file", "message"] {
            let out = dir.join(format!("{storage}-{comp}"));
            let o = out.to_str().unwrap();
            let v = write(
                &[
                    &["rosbag2", o, "--storage", storage, "--compression", comp],
                    &frames[..],
                ]
                .concat(),
            );
            let want = expected(&v);
            assert!(bag::is_bag(&out));
            assert_eq!(read_and_check(&out, 64, 36), want, "{storage} {comp}");
            let file = only_file(&out);
            let ext = if storage == "mcap" { ".mcap" } else { ".db3" };
            let name = file.file_name().unwrap().to_str().unwrap().to_owned();
            if comp == "file" {
                assert!(name.ends_with(&format!("{ext}.zstd")), "{name}");
            } else {
                assert!(name.ends_with(ext), "{name}");
            }
            // The storage file alone reads the same (message compression from
            // the metadata.yaml beside it).
            assert_eq!(read_and_check(&file, 64, 36), want, "{name} alone");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs the reader alone in a child process (`common/ros2/examples/bag_read.rs`)
/// on `bag`; returns its JSON line (counts, reading time, peak RSS).
fn child_read(bag: &Path) -> Value {
    // target/<profile>/deps/<test>-<hash>  ->  target/<profile>/examples/bag_read
    let exe = std::env::current_exe().unwrap();
    let reader = exe
        .parent()
        .and_then(Path::parent)
        .unwrap()
        .join("examples/bag_read");
    assert!(
        reader.exists(),
        "{}: build with --all-targets",
        reader.display()
    );
    let out = run_bounded(Command::new(reader).arg(bag), Duration::from_secs(600));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "bag_read: {text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(text.trim()).unwrap_or_else(|e| panic!("bag_read: {e}: {text}"))
}

#[test]
fn a_bag_many_times_the_memory_bound_streams() {
    if !python_ready(PYTHON) {
        return;
    }
    let dir = temp_dir("bags-large");
    let frames = LARGE_FRAMES.to_string();
    for storage in ["mcap", "sqlite3"] {
        let out = dir.join(format!("large-{storage}"));
        let v = write(&[
            "rosbag2",
            out.to_str().unwrap(),
            "--storage",
            storage,
            "--frames",
            &frames,
            "--width",
            "640",
            "--height",
            "360",
        ]);
        let bytes = v["bytes"].as_u64().unwrap();
        assert!(
            bytes > 4 * RSS_BOUND_KB * 1024,
            "{storage}: the bag ({bytes} B) is not 4x the bound"
        );
        // Content, byte for byte, in this process.
        let t0 = Instant::now();
        let seen = read_and_check(&out, 640, 360);
        let check_s = t0.elapsed().as_secs_f64();
        assert_eq!(seen, expected(&v), "{storage}");
        // Memory and speed, the reader alone in a child process.
        let r = child_read(&out);
        let span_s = v["span_ns"].as_f64().unwrap() * 1e-9;
        let read_s = r["read_s"].as_f64().unwrap();
        eprintln!(
            "{storage}: {} messages, {:.0} MiB on disk, {span_s:.2} s recorded; read in {read_s:.3} s \
             ({:.0}x real time, {:.0} MiB/s; read+decode+check {check_s:.3} s); peak RSS {:.1} MiB (bound {} MiB)",
            r["messages"],
            bytes as f64 / 1048576.0,
            span_s / read_s,
            r["data_bytes"].as_f64().unwrap() / 1048576.0 / read_s,
            r["vm_hwm_kb"].as_f64().unwrap() / 1024.0,
            RSS_BOUND_KB / 1024,
        );
        assert_eq!(r["messages"], v["messages"], "{storage}");
        assert_eq!(
            r["by_type"]["sensor_msgs/msg/Image"], v["frames"],
            "{storage}"
        );
        assert_eq!(
            r["by_type"]["sensor_msgs/msg/Range"], v["ranges"],
            "{storage}"
        );
        assert_eq!(r["unordered"], 0, "{storage}");
        assert!(
            r["vm_hwm_kb"].as_u64().unwrap() < RSS_BOUND_KB,
            "{storage}: peak RSS {} kB above {RSS_BOUND_KB} kB",
            r["vm_hwm_kb"]
        );
        let _ = std::fs::remove_dir_all(&out);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn each_topic_is_decoded_as_the_type_the_bag_recorded() {
    if !python_ready(PYTHON) {
        return;
    }
    let dir = temp_dir("bags-types");
    // range_0 recorded as a look-alike type (Range's exact fields, another
    // name: its CDR would decode as a Range), the raw camera topic recorded
    // as compressed images.
    let out = dir.join("bag");
    let v = write(&[
        "rosbag2",
        out.to_str().unwrap(),
        "--storage",
        "mcap",
        "--frames",
        "30",
        "--poses",
        "--lookalike-range0",
        "--compressed-camera",
    ]);
    let cfg = dir.join("robots.toml");
    std::fs::write(
        &cfg,
        "[ros2]\nwheelchair_camera = \"camera/image_color\"\nwheelchair_camera_compressed = \"camera/image_color/compressed\"\n",
    )
    .unwrap();
    let table = dir.join("t.csv");
    let out = run_bounded(
        Command::new(bin("sim-bridge")).args([
            "preprocess",
            out.to_str().unwrap(),
            "--out",
            table.to_str().unwrap(),
            "--ros2-config",
            cfg.to_str().unwrap(),
        ]),
        Duration::from_secs(120),
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "preprocess: {text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ev: Value = text
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .next_back()
        .expect("a JSON line");
    let range0 = v["ranges"].as_u64().unwrap().div_ceil(4);
    let w = &ev["wrong_types"]["/rm_w/range_0"];
    assert_eq!(w["recorded"], "rm_msgs/msg/Range", "{ev}");
    assert_eq!(w["expected"], "sensor_msgs/msg/Range", "{ev}");
    assert_eq!(w["refused"], range0, "{ev}");
    assert_eq!(ev["refusals"]["wrong_type_name"], range0, "{ev}");
    assert_eq!(ev["wrong_types"].as_object().unwrap().len(), 1, "{ev}");
    // The compressed images on the raw topic are frames, decoded as recorded.
    assert_eq!(ev["frames"]["wheelchair"], v["frames"], "{ev}");
    assert_eq!(ev["refusals"]["malformed_cdr"], 0, "{ev}");
    let _ = std::fs::remove_dir_all(&dir);
}
