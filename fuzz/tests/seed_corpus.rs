//! Writes the seed corpus under `fuzz/corpus/` (run once, then kept in the
//! repository): `cargo test -p crossing-fuzz --test seed_corpus -- --ignored`.
//! Valid inputs of every shape each decoder reads, so that the mutations
//! start past the first checks.

use std::path::{Path, PathBuf};

use crossing_core::policy::Mode;
use crossing_core::units::TimeNs;
use crossing_core::{Source, Verdict};
use crossing_data::record::InputEvent;
use crossing_wire::wire::{
    encode, DecisionMsg, DistanceEstimate, FrameMsg, RsuReading, TruthSample,
};

fn dir(t: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("corpus").join(t);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn jpeg_header(sof: u8, w: u16, h: u16) -> Vec<u8> {
    let mut v = vec![0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x10];
    v.extend_from_slice(b"JFIF\0\x01\x01\0\0\x01\0\x01\0\0");
    v.extend_from_slice(&[0xFF, 0xDB, 0x00, 0x04, 0x00, 0x01]);
    v.extend_from_slice(&[0xFF, sof, 0x00, 0x11, 8]);
    v.extend_from_slice(&h.to_be_bytes());
    v.extend_from_slice(&w.to_be_bytes());
    v.extend_from_slice(&[3, 1, 0x22, 0, 2, 0x11, 1, 3, 0x11, 1]);
    v.extend_from_slice(&[0xFF, 0xC4, 0x00, 0x03, 0x00]);
    v.extend_from_slice(&[0xFF, 0xDA, 0x00, 0x08, 1, 1, 0, 0, 0x3F, 0]);
    v.extend_from_slice(&[0x12, 0x34, 0xFF, 0x00, 0xFF, 0xD9]);
    v
}

#[test]
#[ignore = "writes the kept corpus"]
fn write_seed_corpus() {
    let est = DistanceEstimate {
        source: Source::DroneCamera,
        epoch: 1_765_000_000_000_000_000,
        seq: 42,
        time_ns: 1_765_000_000_123_456_789,
        published_ns: 1_765_000_000_124_000_000,
        distance: 7.5,
        rates: Some((-1.25, 0.5)),
        detection: Some((120.0, 0.9)),
        observed: crossing_core::policy::Observed::Car,
    };
    let w = dir("wire");
    let put = |name: &str, b: Vec<u8>| std::fs::write(w.join(name), b).unwrap();
    put("estimate_drone.bin", encode(&est));
    put(
        "estimate_plain.bin",
        encode(&DistanceEstimate {
            source: Source::Range,
            rates: None,
            detection: None,
            ..est
        }),
    );
    put(
        "rsu.bin",
        encode(&RsuReading {
            epoch: 3,
            seq: 9,
            time_ns: 1_765_000_000_000_000_000,
            ranges: [1.5, 2.0, 0.3, 9.0],
        }),
    );
    put(
        "decision.bin",
        encode(&DecisionMsg {
            tick: 176_500_000_012,
            time_ns: 1_765_000_000_120_000_000,
            danger: Some(0.25),
            verdict: Verdict::Wait,
            mode: Mode::SingleSensor,
            used: [None; 3],
            revision: 1,
            valid_until_ns: 1_765_000_000_145_000_000,
            published_ns: 1_765_000_000_121_000_000,
        }),
    );
    put(
        "truth.bin",
        encode(&TruthSample {
            seq: 5,
            time_ns: 1_765_000_000_000_000_000,
            distance: 3.0,
            speed: -2.0,
            acceleration: 0.1,
        }),
    );
    put(
        "frame.bin",
        encode(&FrameMsg {
            source: Source::WheelchairCamera,
            seq: 7,
            time_ns: 1_765_000_000_000_000_000,
            jpeg: jpeg_header(0xC0, 1280, 720),
        }),
    );

    let j = dir("jpeg");
    std::fs::write(
        j.join("baseline_1280x720.jpg"),
        jpeg_header(0xC0, 1280, 720),
    )
    .unwrap();
    std::fs::write(
        j.join("progressive_640x480.jpg"),
        jpeg_header(0xC2, 640, 480),
    )
    .unwrap();
    std::fs::write(
        j.join("bomb_65535x65535.jpg"),
        jpeg_header(0xC0, 65535, 65535),
    )
    .unwrap();
    std::fs::write(j.join("arithmetic.jpg"), jpeg_header(0xC9, 64, 64)).unwrap();

    let c = dir("dataset_csv");
    let header = ",distance_wheelchair,speed_wheelchair,acceleration_wheelchair,distance_tracker,\
speed_tracker,acceleration_tracker,danger_tracker,distance_drone,speed_drone,acceleration_drone,\
distance_range,speed_range,acceleration_range,wheelchair_data,drone_data,tracker_data,range_data";
    let rows = [
        "3.71,,0.0,0.0,,,,,,0.0,0.0,,,,False,False,False,False",
        "7.10,5.2,-1.0,0.1,5.0,-1.1,0.0,0.4,5.1,-1.2,0.05,4.9,-1.0,0.0,True,True,True,True",
        "7.11,5.1,-1.0,0.1,4.9,-1.1,0.0,0.45,,,,4.8,-1.0,0.0,True,False,True,True",
    ];
    std::fs::write(c.join("header_only.csv"), format!("{header}\n")).unwrap();
    std::fs::write(
        c.join("three_rows.csv"),
        format!("{header}\n{}\n", rows.join("\n")),
    )
    .unwrap();
    std::fs::write(c.join("one_row.csv"), format!("{header}\n{}\n", rows[1])).unwrap();

    let l = dir("jsonl");
    let m = est.measurement();
    let events = [
        InputEvent::Clock {
            now_ns: 1_765_000_000_000_000_000,
        },
        InputEvent::Measurement {
            now_ns: 1_765_000_000_125_000_000,
            m,
        },
        InputEvent::Liveliness {
            now_ns: 1_765_000_000_130_000_000,
            source: Source::DroneCamera,
            alive: true,
        },
        InputEvent::Refused {
            now_ns: 1_765_000_000_140_000_000,
            key: "crossing/drone/estimate".into(),
            reason: "malformed".into(),
            bytes: 7,
        },
    ];
    let text: Vec<String> = events
        .iter()
        .map(|e| serde_json::to_string(e).unwrap())
        .collect();
    std::fs::write(l.join("inputs.jsonl"), text.join("\n") + "\n").unwrap();
    std::fs::write(
        l.join("torn_last_line.jsonl"),
        format!("{}\n{}", text[0], &text[1][..20]),
    )
    .unwrap();
    let d = DecisionMsg {
        tick: 176_500_000_012,
        time_ns: 1_765_000_000_120_000_000,
        danger: Some(0.25),
        verdict: Verdict::Wait,
        mode: Mode::Full,
        used: [None; 3],
        revision: 0,
        valid_until_ns: 1_765_000_000_145_000_000,
        published_ns: 0,
    }
    .decision();
    std::fs::write(
        l.join("decisions.jsonl"),
        serde_json::to_string(&d).unwrap() + "\n",
    )
    .unwrap();
    let _ = TimeNs(0);
}
