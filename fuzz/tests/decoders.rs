//! Structure-aware property runs over the fuzz targets: the kept corpus,
//! then inputs made from it (bit flips, byte edits, splices, truncations)
//! and inputs built to get past each decoder's first checks (a valid wire
//! header with a random body, a valid CSV header with random rows, JSON
//! lines of the right shape with random values, JPEG markers with random
//! segments). `FUZZ_CASES` cases per target (default 2000).
//!
//! Not coverage-guided (no nightly toolchain or AFL here; see
//! docs/security.md): the structure in the generators is what reaches the
//! message bodies.

use crossing_fuzz::{corpus, dataset_csv, jpeg, jsonl, wire, TARGETS};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

fn cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000)
}

fn runner() -> TestRunner {
    TestRunner::new(Config {
        cases: cases(),
        failure_persistence: None,
        max_shrink_iters: 2000,
        ..Config::default()
    })
}

/// One edit of a byte string.
#[derive(Debug, Clone)]
enum Edit {
    Flip(usize, u8),
    Set(usize, u8),
    Insert(usize, Vec<u8>),
    Remove(usize, usize),
    Truncate(usize),
    Splice(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 0u8..8).prop_map(|(i, b)| Edit::Flip(i, b)),
        (
            any::<usize>(),
            prop_oneof![Just(0u8), Just(0xFF), Just(0x7F), Just(0x80), any::<u8>()]
        )
            .prop_map(|(i, b)| Edit::Set(i, b)),
        (any::<usize>(), proptest::collection::vec(any::<u8>(), 1..9))
            .prop_map(|(i, v)| Edit::Insert(i, v)),
        (any::<usize>(), 1usize..9).prop_map(|(i, n)| Edit::Remove(i, n)),
        any::<usize>().prop_map(Edit::Truncate),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::Splice(a, b)),
    ]
}

fn apply(mut v: Vec<u8>, edits: &[Edit], other: &[u8]) -> Vec<u8> {
    for e in edits {
        let n = v.len().max(1);
        match e {
            Edit::Flip(i, b) if !v.is_empty() => v[i % n] ^= 1 << b,
            Edit::Set(i, b) if !v.is_empty() => v[i % n] = *b,
            Edit::Insert(i, s) => {
                let at = i % (v.len() + 1);
                v.splice(at..at, s.iter().copied());
            }
            Edit::Remove(i, k) if !v.is_empty() => {
                let at = i % n;
                let end = (at + k).min(v.len());
                v.drain(at..end);
            }
            Edit::Truncate(i) => v.truncate(i % (v.len() + 1)),
            Edit::Splice(a, b) if !other.is_empty() => {
                let at = a % (v.len() + 1);
                let from = b % other.len();
                v.truncate(at);
                v.extend_from_slice(&other[from..]);
            }
            _ => {}
        }
    }
    v
}

/// Corpus entries, mutated.
fn mutated(target: &str) -> impl Strategy<Value = Vec<u8>> {
    let seeds = corpus(target);
    assert!(!seeds.is_empty(), "corpus/{target} is empty");
    let n = seeds.len();
    (0..n, 0..n, proptest::collection::vec(edit(), 0..6))
        .prop_map(move |(a, b, edits)| apply(seeds[a].clone(), &edits, &seeds[b]))
}

fn run(target: &str, f: fn(&[u8]), made: BoxedStrategy<Vec<u8>>) {
    let strategy = prop_oneof![mutated(target), made];
    runner()
        .run(&strategy, |bytes| {
            f(&bytes);
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{target}: {e}"));
    println!("{target}: {} cases, no failure", cases());
}

#[test]
fn every_corpus_file_goes_through_its_target() {
    for (name, f) in TARGETS {
        let c = corpus(name);
        assert!(c.len() >= 3, "corpus/{name} has {} files", c.len());
        for bytes in c {
            f(&bytes);
        }
    }
}

#[test]
fn wire_valid_header_random_body() {
    let v = crossing_wire::wire::WIRE_VERSION;
    let made = (0u8..11, proptest::collection::vec(any::<u8>(), 0..80))
        .prop_map(move |(kind, body)| {
            let mut b = vec![v, kind];
            b.extend(body);
            b
        })
        .boxed();
    run("wire", wire, made);
}

fn csv_field() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        Just("True".to_string()),
        Just("False".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-1e308".to_string()),
        any::<f64>().prop_map(|x| x.to_string()),
        (-100.0f64..100.0).prop_map(|x| format!("{x:.2}")),
        "[ -~]{0,6}",
    ]
}

#[test]
fn dataset_csv_valid_header_random_rows() {
    let header = String::from_utf8(corpus("dataset_csv")[0].clone()).unwrap();
    let header = header.lines().next().unwrap().to_string();
    let row = proptest::collection::vec(csv_field(), 0..22).prop_map(|f| f.join(","));
    let made = proptest::collection::vec(row, 0..12)
        .prop_map(move |rows| format!("{header}\n{}\n", rows.join("\n")).into_bytes())
        .boxed();
    run("dataset_csv", dataset_csv, made);
}

fn json_number() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<i64>().prop_map(|x| x.to_string()),
        Just(i64::MAX.to_string()),
        Just(i64::MIN.to_string()),
        Just("1e400".to_string()),
        Just("-0".to_string()),
        Just("null".to_string()),
        (-1e3f64..1e3).prop_map(|x| x.to_string()),
    ]
}

#[test]
fn jsonl_lines_of_the_right_shape_with_random_values() {
    let src = prop_oneof![
        Just("\"drone_camera\""),
        Just("\"wheelchair_camera\""),
        Just("\"range\""),
        Just("\"nobody\""),
        Just("3")
    ];
    let line = prop_oneof![
        json_number().prop_map(|t| format!("{{\"event\":\"clock\",\"now_ns\":{t}}}")),
        (json_number(), src.clone(), any::<bool>()).prop_map(|(t, s, a)| format!(
            "{{\"event\":\"liveliness\",\"now_ns\":{t},\"source\":{s},\"alive\":{a}}}"
        )),
        (json_number(), "[ -~]{0,12}", json_number()).prop_map(|(t, k, b)| format!(
            "{{\"event\":\"refused\",\"now_ns\":{t},\"key\":{k:?},\"reason\":\"x\",\"bytes\":{b}}}"
        )),
        "[ -~]{0,40}",
    ];
    let made = proptest::collection::vec(line, 0..8)
        .prop_map(|l| l.join("\n").into_bytes())
        .boxed();
    run("jsonl", jsonl, made);
}

#[test]
fn jpeg_markers_with_random_segments() {
    let segment = (
        prop_oneof![0xC0u8..=0xCF, 0xD0u8..=0xDA, 0xE0u8..=0xEF, any::<u8>()],
        proptest::collection::vec(any::<u8>(), 0..12),
    )
        .prop_map(|(m, body)| {
            let mut s = vec![0xFF, m];
            s.extend(((body.len() + 2) as u16).to_be_bytes());
            s.extend(body);
            s
        });
    let made = proptest::collection::vec(segment, 0..6)
        .prop_map(|segs| {
            let mut v = vec![0xFF, 0xD8];
            for s in segs {
                v.extend(s);
            }
            v
        })
        .boxed();
    run("jpeg", jpeg, made);
}
