//! Fuzz targets: one function per decoder that reads bytes from outside
//! (the network, a dataset file, a recording), each taking arbitrary
//! bytes and checking what must hold for any input: no panic, and for the
//! wire messages a decoded message re-encodes to the same bytes.
//!
//! The same functions are driven by the property runs in `tests/` (seeded
//! from `corpus/<target>/`, then mutated and generated structure-aware;
//! `FUZZ_CASES` sets the count) and can be the entry points of a
//! coverage-guided fuzzer where one is available (see docs/security.md).

#![warn(missing_docs)]

use std::path::Path;

use crossing_core::policy::Decision;
use crossing_data::record::{parse_jsonl, InputEvent};
use crossing_wire::wire::{
    decode, decode_frame, encode, BeliefMsg, DecisionMsg, DistanceEstimate, FrameMsg, Message,
    PreviewMsg, RsuReading, TruthSample,
};

/// A fuzz target: bytes in, a panic on any violated property.
pub type Target = fn(&[u8]);

/// The targets, by the name of their corpus directory.
pub const TARGETS: [(&str, Target); 4] = [
    ("wire", wire),
    ("dataset_csv", dataset_csv),
    ("jsonl", jsonl),
    ("jpeg", jpeg),
];

fn roundtrip<M: Message + std::fmt::Debug + PartialEq>(bytes: &[u8]) {
    if let Ok(m) = decode::<M>(bytes) {
        // postcard also accepts over-long varints, so the accepted bytes
        // need not be the canonical ones; what must hold is that the value
        // survives its own encoding unchanged.
        let again = encode(&m);
        assert_eq!(
            decode::<M>(&again).as_ref(),
            Ok(&m),
            "{m:?} does not survive re-encoding"
        );
    }
}

/// `decode_frame` (the camera node's in-place read) accepts and refuses
/// exactly what `decode::<FrameMsg>` does, with the same fields.
fn frame_in_place(bytes: &[u8]) {
    let in_place = decode_frame(bytes).map(|f| FrameMsg {
        source: f.source,
        seq: f.seq,
        time_ns: f.time_ns,
        jpeg: f.jpeg.to_vec(),
    });
    assert_eq!(in_place, decode::<FrameMsg>(bytes), "decode_frame differs");
}

/// `crossing_wire::wire::decode` of every message kind.
pub fn wire(bytes: &[u8]) {
    frame_in_place(bytes);
    roundtrip::<DistanceEstimate>(bytes);
    roundtrip::<RsuReading>(bytes);
    roundtrip::<DecisionMsg>(bytes);
    roundtrip::<TruthSample>(bytes);
    roundtrip::<FrameMsg>(bytes);
    roundtrip::<PreviewMsg>(bytes);
    roundtrip::<BeliefMsg>(bytes);
}

/// `crossing_data::dataset::parse` (the published CSV table).
pub fn dataset_csv(bytes: &[u8]) {
    if let Ok(text) = std::str::from_utf8(bytes) {
        let _ = crossing_data::dataset::parse(Path::new("fuzz.csv"), text);
    }
}

/// `crossing_data::record::parse_jsonl` of the wheelchair's two recordings.
pub fn jsonl(bytes: &[u8]) {
    if let Ok(text) = std::str::from_utf8(bytes) {
        let _ = parse_jsonl::<InputEvent>("inputs.jsonl", text);
        let _ = parse_jsonl::<Decision>("decisions.jsonl", text);
    }
}

/// `crossing_wire::jpeg::check_jpeg`: what it accepts is within the limits.
pub fn jpeg(bytes: &[u8]) {
    use crossing_wire::jpeg::{check_jpeg, MAX_FRAME_HEIGHT, MAX_FRAME_WIDTH};
    if let Ok(s) = check_jpeg(bytes) {
        assert!(s.width > 0 && s.width <= MAX_FRAME_WIDTH);
        assert!(s.height > 0 && s.height <= MAX_FRAME_HEIGHT);
        assert_eq!(&bytes[..2], &[0xFF, 0xD8]);
    }
}

/// The corpus files of `target` (`fuzz/corpus/<target>/`), sorted by name.
pub fn corpus(target: &str) -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("corpus")
        .join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("corpus {}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    files.sort();
    files
        .iter()
        .map(|p| std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .collect()
}
