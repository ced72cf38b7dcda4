//! Messages on the wire: versioned, postcard-encoded, validated on decode.
//!
//! Every payload is `[version, kind, postcard body...]`. Decoding refuses,
//! with a [`DecodeError`] that the receiver counts, anything that is not a
//! well-formed message of the expected kind and version: empty, oversized,
//! truncated or padded payloads, unknown versions, and values that are NaN,
//! infinite or negative where a distance is meant. It never panics: the
//! radio link and the sensor drivers are not trusted.

use serde::{de::DeserializeOwned, Deserialize, Serialize};

use crossing_core::danger::{Danger, Kinematics, Verdict};
use crossing_core::policy::{
    Belief, BeliefTerm, Decision, Measurement, Mode, Observed, SourceBelief, SourceUse,
};
use crossing_core::source::{PerSource, Source};
use crossing_core::units::{Meters, MetersPerSecond, MetersPerSecond2, Tick, TimeNs};

/// Version of the message layout; bumped on any incompatible change.
pub const WIRE_VERSION: u8 = 3;

/// Largest payload accepted for the small messages (everything but frames).
pub const MAX_MESSAGE_BYTES: usize = 1024;

/// Largest encoded camera frame accepted: 1 MiB. A 1280x720 JPEG of a
/// street scene at OpenCV's default quality (95) is 150-400 KB; 1 MiB
/// leaves room for 1920x1080 while bounding what one frame can cost a
/// receiver (it was 8 MiB).
pub const MAX_FRAME_BYTES: usize = 1 << 20;

/// Kinds of message, the second byte of every payload.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// [`DistanceEstimate`].
    Estimate = 1,
    /// [`RsuReading`].
    Rsu = 2,
    /// [`DecisionMsg`].
    Decision = 3,
    /// [`TruthSample`].
    Truth = 4,
    /// [`FrameMsg`].
    Frame = 5,
    /// [`ClockQuery`] (wheelchair -> remote robot, a query's payload).
    ClockQuery = 6,
    /// [`ClockReply`] (remote robot -> wheelchair, the query's reply).
    ClockReply = 7,
    /// [`PreviewMsg`] (camera node -> observers).
    Preview = 8,
    /// [`BeliefMsg`] (wheelchair -> observers).
    Belief = 9,
}

/// A message type with its kind tag and validation.
pub trait Message: Serialize + DeserializeOwned {
    /// Its kind tag.
    const KIND: Kind;
    /// Largest accepted payload.
    const MAX_BYTES: usize = MAX_MESSAGE_BYTES;
    /// Checks values after decoding.
    fn validate(&self) -> Result<(), DecodeError>;
}

/// Why a payload was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, thiserror::Error, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DecodeError {
    /// No bytes at all.
    #[error("empty payload")]
    Empty,
    /// Larger than the kind allows.
    #[error("payload larger than allowed")]
    TooLarge,
    /// Unknown layout version.
    #[error("wrong wire version")]
    WrongVersion,
    /// Another kind of message than the key carries.
    #[error("wrong message kind for this key")]
    WrongKind,
    /// The body does not decode (truncated or garbage).
    #[error("malformed or truncated body")]
    Malformed,
    /// Bytes left after the body.
    #[error("trailing bytes after the body")]
    TrailingBytes,
    /// A value is out of its domain (NaN, infinite, negative distance...).
    #[error("value out of range")]
    BadValue,
}

impl DecodeError {
    /// All reasons, for counters.
    pub const ALL: [DecodeError; 7] = [
        DecodeError::Empty,
        DecodeError::TooLarge,
        DecodeError::WrongVersion,
        DecodeError::WrongKind,
        DecodeError::Malformed,
        DecodeError::TrailingBytes,
        DecodeError::BadValue,
    ];
    /// Stable name.
    pub fn name(self) -> &'static str {
        match self {
            DecodeError::Empty => "empty",
            DecodeError::TooLarge => "too_large",
            DecodeError::WrongVersion => "wrong_version",
            DecodeError::WrongKind => "wrong_kind",
            DecodeError::Malformed => "malformed",
            DecodeError::TrailingBytes => "trailing_bytes",
            DecodeError::BadValue => "bad_value",
        }
    }
    /// Position in [`DecodeError::ALL`].
    pub fn index(self) -> usize {
        DecodeError::ALL
            .iter()
            .position(|e| *e == self)
            .unwrap_or(0)
    }
}

/// Encodes a message with its header.
pub fn encode<M: Message>(m: &M) -> Vec<u8> {
    let mut out = vec![WIRE_VERSION, M::KIND as u8];
    // Serialising these plain structs into a Vec cannot fail.
    out.extend(postcard::to_allocvec(m).unwrap_or_default());
    out
}

/// Decodes and validates a message of kind `M`.
pub fn decode<M: Message>(bytes: &[u8]) -> Result<M, DecodeError> {
    let m: M = decode_body(bytes, M::KIND, M::MAX_BYTES)?;
    m.validate()?;
    Ok(m)
}

/// Decodes a [`FrameMsg`] in place, its JPEG borrowed from `bytes`: the
/// same checks and the same refusals as `decode::<FrameMsg>`, without the
/// copy of the frame (a camera node reads 30 of them a second).
pub fn decode_frame(bytes: &[u8]) -> Result<FrameRef<'_>, DecodeError> {
    let f: FrameRef = decode_body(bytes, Kind::Frame, FrameMsg::MAX_BYTES)?;
    jpeg_ok(f.jpeg)?;
    Ok(f)
}

/// The header checks, then the postcard body with nothing after it.
fn decode_body<'a, T: Deserialize<'a>>(
    bytes: &'a [u8],
    kind: Kind,
    max_bytes: usize,
) -> Result<T, DecodeError> {
    match bytes {
        [] => Err(DecodeError::Empty),
        b if b.len() > max_bytes => Err(DecodeError::TooLarge),
        [v, ..] if *v != WIRE_VERSION => Err(DecodeError::WrongVersion),
        [_] => Err(DecodeError::Malformed),
        [_, k, ..] if *k != kind as u8 => Err(DecodeError::WrongKind),
        [_, _, body @ ..] => {
            let (m, rest) =
                postcard::take_from_bytes::<T>(body).map_err(|_| DecodeError::Malformed)?;
            if !rest.is_empty() {
                return Err(DecodeError::TrailingBytes);
            }
            Ok(m)
        }
    }
}

fn finite(x: f64) -> bool {
    x.is_finite()
}
fn distance_ok(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}
fn check(ok: bool) -> Result<(), DecodeError> {
    if ok {
        Ok(())
    } else {
        Err(DecodeError::BadValue)
    }
}

/// A source's estimate of the car: from a camera pipeline or a range driver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DistanceEstimate {
    /// Who measured.
    pub source: Source,
    /// Sender's process epoch (sequence numbers restart with it).
    pub epoch: u64,
    /// Sequence number within the epoch.
    pub seq: u64,
    /// When the measurement was taken (shared clock, ns).
    pub time_ns: i64,
    /// When the sender published it (sender's clock, ns): for latency.
    pub published_ns: i64,
    /// Distance (m).
    pub distance: f64,
    /// Approach speed (m/s) and acceleration (m/s^2), where the sender computed them.
    pub rates: Option<(f64, f64)>,
    /// Camera only: bounding-box width (px) and detector confidence.
    pub detection: Option<(f32, f32)>,
    /// A car at `distance`, or the road clear up to it (no rates, no
    /// detection). Absent from a JSON recording made before it: a car.
    #[serde(default)]
    pub observed: Observed,
}

impl Message for DistanceEstimate {
    const KIND: Kind = Kind::Estimate;
    fn validate(&self) -> Result<(), DecodeError> {
        check(distance_ok(self.distance))?;
        check(self.rates.is_none_or(|(v, a)| finite(v) && finite(a)))?;
        check(
            self.observed == Observed::Car || (self.rates.is_none() && self.detection.is_none()),
        )?;
        check(
            self.detection
                .is_none_or(|(w, c)| w.is_finite() && w > 0.0 && (0.0..=1.0).contains(&c)),
        )
    }
}

impl DistanceEstimate {
    /// As a measurement for the decider.
    pub fn measurement(&self) -> Measurement {
        Measurement {
            source: self.source,
            epoch: self.epoch,
            seq: self.seq,
            time: TimeNs(self.time_ns),
            distance: Meters(self.distance),
            kinematics: self.rates.map(|(v, a)| Kinematics {
                distance: Meters(self.distance),
                speed: MetersPerSecond(v),
                acceleration: MetersPerSecond2(a),
            }),
            observed: self.observed,
        }
    }
}

/// The four raw infrared ranges of the wheelchair's range sensor unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RsuReading {
    /// Driver's process epoch.
    pub epoch: u64,
    /// Sequence number.
    pub seq: u64,
    /// When the ranges were read (ns).
    pub time_ns: i64,
    /// The four ranges (m); the RSU's distance is their minimum.
    pub ranges: [f64; 4],
}

impl Message for RsuReading {
    const KIND: Kind = Kind::Rsu;
    fn validate(&self) -> Result<(), DecodeError> {
        check(self.ranges.iter().all(|r| distance_ok(*r)))
    }
}

impl RsuReading {
    /// As a measurement: the minimum range, rates left to the wheelchair's estimator.
    pub fn measurement(&self) -> Measurement {
        Measurement {
            source: Source::Range,
            epoch: self.epoch,
            seq: self.seq,
            time: TimeNs(self.time_ns),
            distance: Meters(self.ranges.iter().copied().fold(f64::INFINITY, f64::min)),
            kinematics: None,
            observed: Observed::Car,
        }
    }
}

/// The crossing decision of one tick, as published.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DecisionMsg {
    /// The tick index (10 ms grid).
    pub tick: i64,
    /// The tick's instant (ns).
    pub time_ns: i64,
    /// The deciding danger, if known.
    pub danger: Option<f64>,
    /// CROSS or WAIT.
    pub verdict: Verdict,
    /// Operating mode.
    pub mode: Mode,
    /// Per source: the newest sample used and its age.
    pub used: [Option<SourceUse>; 3],
    /// Revision of this tick's decision (0 first).
    pub revision: u32,
    /// The decision stands until this instant (ns); silence past it means WAIT.
    pub valid_until_ns: i64,
    /// When the wheelchair published it (ns, its clock).
    pub published_ns: i64,
}

impl Message for DecisionMsg {
    const KIND: Kind = Kind::Decision;
    fn validate(&self) -> Result<(), DecodeError> {
        check(self.danger.is_none_or(|g| !g.is_nan()))?;
        // A CROSS must rest on some data and a local source.
        check(!(self.verdict == Verdict::Cross && self.used.iter().all(Option::is_none)))?;
        check(
            !(self.verdict == Verdict::Cross
                && self.used[Source::Range.index()].is_none()
                && self.used[Source::WheelchairCamera.index()].is_none()),
        )?;
        // No CROSS in a mode that always waits.
        check(
            !(self.verdict == Verdict::Cross
                && matches!(self.mode, Mode::NoFreshSource | Mode::ClockFault)),
        )?;
        // A decision is valid only after its own instant.
        check(self.valid_until_ns >= self.time_ns)
    }
}

impl DecisionMsg {
    /// From a decision, stamped with the publication time.
    pub fn new(d: &Decision, published_ns: i64) -> Self {
        DecisionMsg {
            tick: d.tick.0,
            time_ns: d.time.0,
            danger: d.danger.level(),
            verdict: d.verdict,
            mode: d.mode,
            used: d.used.0,
            revision: d.revision,
            valid_until_ns: d.valid_until.0,
            published_ns,
        }
    }

    /// Back to a decision.
    pub fn decision(&self) -> Decision {
        Decision {
            tick: Tick(self.tick),
            time: TimeNs(self.time_ns),
            danger: self.danger.map_or(Danger::Unknown, Danger::Level),
            verdict: self.verdict,
            mode: self.mode,
            used: PerSource(self.used),
            revision: self.revision,
            valid_until: TimeNs(self.valid_until_ns),
            cause: None,
        }
    }
}

/// One source's part of a [`BeliefMsg`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SourceBeliefMsg {
    /// What it rests on.
    pub evidence: BeliefTerm,
    /// The nearest a car it vouches for can be at the tick (m).
    pub nearest: Option<f64>,
    /// It made the tick WAIT on its own.
    pub vetoes: bool,
    /// It supported CROSS on its own.
    pub supports: bool,
}

/// What the wheelchair's decider held about the road when it made one
/// decision ([`crossing_core::policy::Belief`]), for observers: published
/// ten times a second and at every change of verdict while someone
/// subscribes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BeliefMsg {
    /// The decision's tick index (10 ms grid), as in its `DecisionMsg`.
    pub tick: i64,
    /// The decision's revision, as in its `DecisionMsg`.
    pub revision: u32,
    /// The tick's instant (ns).
    pub time_ns: i64,
    /// Per source, in source order.
    pub sources: [SourceBeliefMsg; 3],
    /// The tracking filter's distance (m), speed (m/s) and acceleration
    /// (m/s²) at the tick, with the tracking fusion.
    pub track: Option<(f64, f64, f64)>,
    /// When the wheelchair published it (ns, its clock).
    pub published_ns: i64,
}

impl Message for BeliefMsg {
    const KIND: Kind = Kind::Belief;
    /// Distances finite and not negative, the track finite; a source with
    /// no evidence has no distance and neither vetoes nor supports.
    fn validate(&self) -> Result<(), DecodeError> {
        for s in &self.sources {
            check(s.nearest.is_none_or(distance_ok))?;
            check(
                s.evidence != BeliefTerm::None || (s.nearest.is_none() && !s.vetoes && !s.supports),
            )?;
        }
        check(
            self.track
                .is_none_or(|(d, v, a)| distance_ok(d) && finite(v) && finite(a)),
        )
    }
}

impl BeliefMsg {
    /// From a belief, stamped with the publication time.
    pub fn new(b: &Belief, published_ns: i64) -> Self {
        let source = |s: &SourceBelief| SourceBeliefMsg {
            evidence: s.evidence,
            nearest: s.nearest.map(|m| m.0),
            vetoes: s.vetoes,
            supports: s.supports,
        };
        BeliefMsg {
            tick: b.tick.0,
            revision: b.revision,
            time_ns: b.time.0,
            sources: b.sources.0.each_ref().map(source),
            track: b
                .track
                .map(|k| (k.distance.0.max(0.0), k.speed.0, k.acceleration.0)),
            published_ns,
        }
    }
}

/// Ground truth from the motion tracker (or a simulator), for scoring only.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TruthSample {
    /// Sequence number.
    pub seq: u64,
    /// When (ns).
    pub time_ns: i64,
    /// The true kinematics.
    pub distance: f64,
    /// Approach speed (m/s).
    pub speed: f64,
    /// Acceleration (m/s^2).
    pub acceleration: f64,
}

impl Message for TruthSample {
    const KIND: Kind = Kind::Truth;
    fn validate(&self) -> Result<(), DecodeError> {
        check(distance_ok(self.distance) && finite(self.speed) && finite(self.acceleration))
    }
}

impl TruthSample {
    /// The kinematics.
    pub fn kinematics(&self) -> Kinematics {
        Kinematics {
            distance: Meters(self.distance),
            speed: MetersPerSecond(self.speed),
            acceleration: MetersPerSecond2(self.acceleration),
        }
    }
}

/// An encoded camera frame with its capture time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameMsg {
    /// Which camera.
    pub source: Source,
    /// Sequence number.
    pub seq: u64,
    /// Capture time (ns).
    pub time_ns: i64,
    /// JPEG bytes.
    #[serde(with = "crate::byte_string")]
    pub jpeg: Vec<u8>,
}

impl Message for FrameMsg {
    const KIND: Kind = Kind::Frame;
    const MAX_BYTES: usize = MAX_FRAME_BYTES;
    /// JPEG only, with dimensions within the limits, read from its header
    /// before any decoder sees it ([`crate::jpeg::check_jpeg`]).
    fn validate(&self) -> Result<(), DecodeError> {
        jpeg_ok(&self.jpeg)
    }
}

/// A [`FrameMsg`] as [`decode_frame`] reads it: the same fields, the JPEG
/// borrowed from the payload.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct FrameRef<'a> {
    /// Which camera.
    pub source: Source,
    /// Sequence number.
    pub seq: u64,
    /// Capture time (ns).
    pub time_ns: i64,
    /// JPEG bytes.
    pub jpeg: &'a [u8],
}

fn jpeg_ok(jpeg: &[u8]) -> Result<(), DecodeError> {
    check(crate::jpeg::check_jpeg(jpeg).is_ok())
}

/// A detection's box in the captured frame's pixels (origin top left),
/// with the detector's confidence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PreviewBox {
    /// Left edge (px).
    pub x: f32,
    /// Top edge (px).
    pub y: f32,
    /// Width (px).
    pub w: f32,
    /// Height (px).
    pub h: f32,
    /// Detector confidence, 0 to 1.
    pub confidence: f32,
}

impl PreviewBox {
    fn valid(&self) -> bool {
        let all = [self.x, self.y, self.w, self.h, self.confidence];
        all.iter().all(|v| v.is_finite())
            && self.w > 0.0
            && self.h > 0.0
            && (0.0..=1.0).contains(&self.confidence)
    }
}

/// A camera node's preview of one processed frame, for observers: the
/// frame's JPEG as it arrived, what the node published for it (a car at
/// `distance`, or clear up to it) and the detection's box. Sent at the
/// node's preview rate (a few a second), so an observer across the radio
/// never pulls the full frame stream.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PreviewMsg {
    /// Which camera.
    pub source: Source,
    /// The frame's index in the camera node (the estimate's `seq`).
    pub seq: u64,
    /// Capture time (ns), as in the frame and the estimate.
    pub time_ns: i64,
    /// A car at `distance`, or the road clear up to it.
    pub observed: Observed,
    /// The estimate's distance (m).
    pub distance: f64,
    /// The detection's box; none for a clear frame.
    pub detection: Option<PreviewBox>,
    /// The frame's JPEG bytes.
    #[serde(with = "crate::byte_string")]
    pub jpeg: Vec<u8>,
}

impl Message for PreviewMsg {
    const KIND: Kind = Kind::Preview;
    const MAX_BYTES: usize = MAX_FRAME_BYTES + 64;
    /// From a camera; a JPEG as for [`FrameMsg`]; a car has a valid box,
    /// a clear frame none.
    fn validate(&self) -> Result<(), DecodeError> {
        check(self.source != Source::Range)?;
        check(distance_ok(self.distance))?;
        check(match (self.observed, &self.detection) {
            (Observed::Car, Some(b)) => b.valid(),
            (Observed::Clear, None) => true,
            _ => false,
        })?;
        jpeg_ok(&self.jpeg)
    }
}

/// A clock-offset query (the payload of a Zenoh get on `<p>/drone/clock`):
/// when the wheelchair sent it, on its own clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ClockQuery {
    /// Wheelchair clock at sending (ns): `t1` of the exchange.
    pub t1_ns: i64,
}

impl Message for ClockQuery {
    const KIND: Kind = Kind::ClockQuery;
    /// Any stamp decodes: nonsense is refused, and counted, by the
    /// estimator (`crossing_core::clock_offset`), which sees all four.
    fn validate(&self) -> Result<(), DecodeError> {
        Ok(())
    }
}

/// The reply to a [`ClockQuery`]: the query's `t1` echoed, and the remote
/// robot's clock when it received the query and when it replied.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ClockReply {
    /// The query's `t1_ns`, echoed: pairs the reply with its query.
    pub t1_ns: i64,
    /// Remote clock on receiving the query (ns): `t2`.
    pub t2_ns: i64,
    /// Remote clock on sending the reply (ns): `t3`.
    pub t3_ns: i64,
}

impl Message for ClockReply {
    const KIND: Kind = Kind::ClockReply;
    /// As for [`ClockQuery`]: the estimator judges the stamps.
    fn validate(&self) -> Result<(), DecodeError> {
        Ok(())
    }
}

/// Counts of refused payloads by reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct DecodeCounters(pub [u64; 7]);

impl DecodeCounters {
    /// Counts one refusal.
    pub fn count(&mut self, e: DecodeError) {
        self.0[e.index()] += 1;
    }
    /// Refusals for `e`.
    pub fn get(&self, e: DecodeError) -> u64 {
        self.0[e.index()]
    }
    /// All refusals.
    pub fn total(&self) -> u64 {
        self.0.iter().sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn est() -> DistanceEstimate {
        DistanceEstimate {
            source: Source::DroneCamera,
            epoch: 7,
            seq: 42,
            time_ns: 1_000_000_000,
            published_ns: 1_000_100_000,
            distance: 1.5,
            rates: Some((0.4, -0.1)),
            detection: Some((220.0, 0.9)),
            observed: Observed::Car,
        }
    }

    #[test]
    fn clock_messages_round_trip_and_have_the_documented_layout() {
        let q = ClockQuery { t1_ns: -3 };
        // [version, kind 6, zigzag varint of -3 = 5]
        assert_eq!(encode(&q), vec![WIRE_VERSION, 6, 5]);
        assert_eq!(decode::<ClockQuery>(&encode(&q)), Ok(q));
        let r = ClockReply {
            t1_ns: 1,
            t2_ns: 64,
            t3_ns: i64::MIN,
        };
        let b = encode(&r);
        assert_eq!(&b[..5], &[WIRE_VERSION, 7, 2, 0x80, 0x01]);
        assert_eq!(decode::<ClockReply>(&b), Ok(r));
        assert_eq!(decode::<ClockQuery>(&b), Err(DecodeError::WrongKind));
        assert_eq!(
            decode::<ClockReply>(&b[..b.len() - 1]),
            Err(DecodeError::Malformed)
        );
    }

    /// docs/wire.md's worked examples, byte for byte (computed by hand from
    /// postcard's rules, not from this encoder).
    #[test]
    fn an_estimate_has_the_documented_bytes() {
        let e = DistanceEstimate {
            source: Source::DroneCamera,
            epoch: 1,
            seq: 5,
            time_ns: 1000,
            published_ns: 1001,
            distance: 2.0,
            rates: Some((0.5, 0.0)),
            detection: None,
            observed: Observed::Car,
        };
        let want: Vec<u8> = [
            &[0x03, 0x01][..],                     // version 3, kind 1
            &[0x02, 0x01, 0x05],                   // DroneCamera, epoch 1, seq 5
            &[0xD0, 0x0F, 0xD2, 0x0F],             // 1000, 1001 zigzag
            &[0, 0, 0, 0, 0, 0, 0, 0x40],          // 2.0
            &[0x01, 0, 0, 0, 0, 0, 0, 0xE0, 0x3F], // Some(0.5,
            &[0, 0, 0, 0, 0, 0, 0, 0],             //   0.0)
            &[0x00],                               // no detection
            &[0x00],                               // a car
        ]
        .concat();
        assert_eq!(encode(&e), want);
        assert_eq!(decode::<DistanceEstimate>(&want), Ok(e));
        let clear = DistanceEstimate {
            source: Source::WheelchairCamera,
            seq: 6,
            distance: 5.5,
            rates: None,
            observed: Observed::Clear,
            ..e
        };
        let want: Vec<u8> = [
            &[0x03, 0x01][..],               // version 3, kind 1
            &[0x01, 0x01, 0x06],             // WheelchairCamera, epoch 1, seq 6
            &[0xD0, 0x0F, 0xD2, 0x0F],       // 1000, 1001 zigzag
            &[0, 0, 0, 0, 0, 0, 0x16, 0x40], // 5.5
            &[0x00, 0x00],                   // no rates, no detection
            &[0x01],                         // clear up to 5.5 m
        ]
        .concat();
        assert_eq!(encode(&clear), want);
        assert_eq!(decode::<DistanceEstimate>(&want), Ok(clear));
        // A clear observation with rates or a detection is malformed.
        let lying = DistanceEstimate {
            rates: Some((0.0, 0.0)),
            ..clear
        };
        assert!(decode::<DistanceEstimate>(&encode(&lying)).is_err());
        let boxed = DistanceEstimate {
            detection: Some((10.0, 0.5)),
            ..clear
        };
        assert!(decode::<DistanceEstimate>(&encode(&boxed)).is_err());
        // A version-2 payload is refused as such.
        let mut v2 = encode(&e);
        v2[0] = 2;
        assert_eq!(
            decode::<DistanceEstimate>(&v2),
            Err(DecodeError::WrongVersion)
        );
    }

    #[test]
    fn round_trip() {
        let e = est();
        assert_eq!(decode::<DistanceEstimate>(&encode(&e)), Ok(e));
        let r = RsuReading {
            epoch: 1,
            seq: 2,
            time_ns: 3,
            ranges: [1.0, 2.0, 0.5, 9.0],
        };
        assert_eq!(decode::<RsuReading>(&encode(&r)), Ok(r));
        assert_eq!(r.measurement().distance, Meters(0.5));
    }

    #[test]
    fn refusals_have_reasons() {
        let good = encode(&est());
        assert_eq!(decode::<DistanceEstimate>(&[]), Err(DecodeError::Empty));
        let mut v = good.clone();
        v[0] = 9;
        assert_eq!(
            decode::<DistanceEstimate>(&v),
            Err(DecodeError::WrongVersion)
        );
        assert_eq!(decode::<RsuReading>(&good), Err(DecodeError::WrongKind));
        assert_eq!(
            decode::<DistanceEstimate>(&good[..good.len() - 3]),
            Err(DecodeError::Malformed)
        );
        let mut long = good.clone();
        long.push(0);
        assert_eq!(
            decode::<DistanceEstimate>(&long),
            Err(DecodeError::TrailingBytes)
        );
        assert_eq!(
            decode::<DistanceEstimate>(&vec![1u8; MAX_MESSAGE_BYTES + 1]),
            Err(DecodeError::TooLarge)
        );
        for d in [f64::NAN, -0.1, f64::INFINITY] {
            let bad = DistanceEstimate {
                distance: d,
                ..est()
            };
            assert_eq!(
                decode::<DistanceEstimate>(&encode(&bad)),
                Err(DecodeError::BadValue)
            );
        }
    }

    fn preview_msg() -> PreviewMsg {
        PreviewMsg {
            source: Source::WheelchairCamera,
            seq: 4,
            time_ns: 1_000,
            observed: Observed::Car,
            distance: 2.5,
            detection: Some(PreviewBox {
                x: 100.0,
                y: 80.0,
                w: 40.0,
                h: 30.0,
                confidence: 0.9,
            }),
            jpeg: crate::jpeg::tests::header(0xC0, 640, 360),
        }
    }

    #[test]
    fn a_preview_carries_a_box_for_a_car_and_none_for_a_clear_frame() {
        let car = preview_msg();
        let bytes = encode(&car);
        assert_eq!(&bytes[..2], &[WIRE_VERSION, 8]);
        assert_eq!(decode::<PreviewMsg>(&bytes), Ok(car.clone()));
        let clear = PreviewMsg {
            observed: Observed::Clear,
            detection: None,
            ..car.clone()
        };
        assert_eq!(decode::<PreviewMsg>(&encode(&clear)), Ok(clear.clone()));
        let refused = |m: PreviewMsg| decode::<PreviewMsg>(&encode(&m));
        let boxed_clear = PreviewMsg {
            detection: car.detection,
            ..clear.clone()
        };
        assert_eq!(refused(boxed_clear), Err(DecodeError::BadValue));
        let boxless_car = PreviewMsg {
            detection: None,
            ..car.clone()
        };
        assert_eq!(refused(boxless_car), Err(DecodeError::BadValue));
        let bad_box = |b: PreviewBox| PreviewMsg {
            detection: Some(b),
            ..car.clone()
        };
        let b = car.detection.unwrap();
        for broken in [
            PreviewBox { w: 0.0, ..b },
            PreviewBox { h: -1.0, ..b },
            PreviewBox { x: f32::NAN, ..b },
            PreviewBox {
                confidence: 1.5,
                ..b
            },
        ] {
            assert_eq!(refused(bad_box(broken)), Err(DecodeError::BadValue));
        }
        let from_the_rsu = PreviewMsg {
            source: Source::Range,
            ..car.clone()
        };
        assert_eq!(refused(from_the_rsu), Err(DecodeError::BadValue));
        let not_jpeg = PreviewMsg {
            jpeg: vec![1, 2, 3],
            ..car
        };
        assert_eq!(refused(not_jpeg), Err(DecodeError::BadValue));
    }

    #[test]
    fn a_belief_has_the_documented_layout_and_refuses_a_source_without_evidence_that_vetoes() {
        let none = SourceBeliefMsg {
            evidence: BeliefTerm::None,
            nearest: None,
            vetoes: false,
            supports: false,
        };
        let m = BeliefMsg {
            tick: 2,
            revision: 1,
            time_ns: 20_000_000,
            sources: [
                SourceBeliefMsg {
                    evidence: BeliefTerm::Car,
                    nearest: Some(1.0),
                    vetoes: false,
                    supports: true,
                },
                none,
                SourceBeliefMsg {
                    evidence: BeliefTerm::Lost,
                    nearest: Some(0.0),
                    vetoes: true,
                    supports: false,
                },
            ],
            track: None,
            published_ns: 1,
        };
        // docs/wire.md's worked example, by hand.
        let expect: Vec<u8> = [
            &[0x03, 0x09][..],                           // version 3, kind 9
            &[0x04, 0x01, 0x80, 0xB4, 0x89, 0x13],       // tick 2, revision 1, time_ns
            &[0x01, 0x01, 0, 0, 0, 0, 0, 0, 0xF0, 0x3F], // car, Some(1.0)
            &[0x00, 0x01],                               // no veto, supports
            &[0x00, 0x00, 0x00, 0x00],                   // none
            &[0x04, 0x01, 0, 0, 0, 0, 0, 0, 0, 0],       // lost, Some(0.0)
            &[0x01, 0x00],                               // vetoes
            &[0x00, 0x02],                               // no track, published_ns 1
        ]
        .concat();
        assert_eq!(encode(&m), expect);
        assert_eq!(decode::<BeliefMsg>(&expect), Ok(m));
        let refused = |m: BeliefMsg| decode::<BeliefMsg>(&encode(&m));
        let mut vetoing_none = m;
        vetoing_none.sources[1].vetoes = true;
        assert_eq!(refused(vetoing_none), Err(DecodeError::BadValue));
        let mut negative = m;
        negative.sources[0].nearest = Some(-0.1);
        assert_eq!(refused(negative), Err(DecodeError::BadValue));
        let nan_track = BeliefMsg {
            track: Some((1.0, f64::NAN, 0.0)),
            ..m
        };
        assert_eq!(refused(nan_track), Err(DecodeError::BadValue));
    }

    fn decision_msg() -> DecisionMsg {
        DecisionMsg {
            tick: 100,
            time_ns: 1_000_000_000,
            danger: Some(0.2),
            verdict: Verdict::Cross,
            mode: Mode::Full,
            used: [
                Some(SourceUse { seq: 3, age_ns: 5 }),
                None,
                Some(SourceUse { seq: 9, age_ns: 7 }),
            ],
            revision: 1,
            valid_until_ns: 1_025_000_000,
            published_ns: 1_000_200_000,
        }
    }

    #[test]
    fn decision_round_trip_carries_valid_until_and_the_wire_version() {
        let m = decision_msg();
        let bytes = encode(&m);
        assert_eq!(bytes[0], WIRE_VERSION);
        assert_eq!(decode::<DecisionMsg>(&bytes), Ok(m));
        let d = m.decision();
        assert_eq!(d.valid_until, TimeNs(1_025_000_000));
        assert_eq!(DecisionMsg::new(&d, m.published_ns), m);
        let mut v1 = bytes.clone();
        v1[0] = 1;
        assert_eq!(decode::<DecisionMsg>(&v1), Err(DecodeError::WrongVersion));
        assert_eq!(
            Mode::from_code(Mode::ClockFault.code()),
            Some(Mode::ClockFault)
        );
    }

    #[test]
    fn decision_validation_refuses_unsafe_cross() {
        let bad = |m: DecisionMsg| decode::<DecisionMsg>(&encode(&m));
        let drone_only = DecisionMsg {
            used: [None, None, Some(SourceUse { seq: 9, age_ns: 7 })],
            ..decision_msg()
        };
        assert_eq!(bad(drone_only), Err(DecodeError::BadValue));
        let fault = DecisionMsg {
            mode: Mode::ClockFault,
            ..decision_msg()
        };
        assert_eq!(bad(fault), Err(DecodeError::BadValue));
        let expired = DecisionMsg {
            valid_until_ns: 0,
            ..decision_msg()
        };
        assert_eq!(bad(expired), Err(DecodeError::BadValue));
        let wait = DecisionMsg {
            verdict: Verdict::Wait,
            mode: Mode::ClockFault,
            used: [None; 3],
            ..decision_msg()
        };
        assert!(bad(wait).is_ok());
    }

    // Structure-aware property tests. Random bytes alone almost never get
    // past the version byte, so the inputs below are built from valid
    // headers and valid messages, then mutated; every outcome is asserted.

    fn source() -> impl Strategy<Value = Source> {
        prop::sample::select(Source::ALL.to_vec())
    }

    fn mode() -> impl Strategy<Value = Mode> {
        prop::sample::select(Mode::ALL.to_vec())
    }

    fn estimate() -> impl Strategy<Value = DistanceEstimate> {
        (
            source(),
            any::<u64>(),
            any::<u64>(),
            any::<i64>(),
            any::<i64>(),
            prop_oneof![Just(0.0), 0.0..1e6f64],
            proptest::option::of((-1e9..1e9f64, -1e9..1e9f64)),
            proptest::option::of((1e-3f32..1e4f32, 0.0f32..=1.0f32)),
        )
            .prop_map(
                |(source, epoch, seq, time_ns, published_ns, distance, rates, detection)| {
                    DistanceEstimate {
                        source,
                        epoch,
                        seq,
                        time_ns,
                        published_ns,
                        distance,
                        rates,
                        detection,
                        observed: if rates.is_none() && detection.is_none() && seq % 2 == 1 {
                            Observed::Clear
                        } else {
                            Observed::Car
                        },
                    }
                },
            )
    }

    fn rsu() -> impl Strategy<Value = RsuReading> {
        (
            any::<u64>(),
            any::<u64>(),
            any::<i64>(),
            prop::array::uniform4(0.0..100f64),
        )
            .prop_map(|(epoch, seq, time_ns, ranges)| RsuReading {
                epoch,
                seq,
                time_ns,
                ranges,
            })
    }

    fn source_use() -> impl Strategy<Value = Option<SourceUse>> {
        proptest::option::of(
            (any::<u64>(), any::<i64>()).prop_map(|(seq, age_ns)| SourceUse { seq, age_ns }),
        )
    }

    fn decision() -> impl Strategy<Value = DecisionMsg> {
        (
            (any::<i64>(), -1e18..1e18f64),
            proptest::option::of(-1e6..1e6f64),
            prop::bool::ANY,
            mode(),
            prop::array::uniform3(source_use()),
            any::<u32>(),
            0..1_000_000_000i64,
            any::<i64>(),
        )
            .prop_map(
                |((tick, t), danger, cross, mode, used, revision, valid_for, published_ns)| {
                    let time_ns = t as i64;
                    DecisionMsg {
                        tick,
                        time_ns,
                        danger,
                        verdict: if cross { Verdict::Cross } else { Verdict::Wait },
                        mode,
                        used,
                        revision,
                        valid_until_ns: time_ns.saturating_add(valid_for),
                        published_ns,
                    }
                },
            )
            .prop_filter("a valid decision", |m| m.validate().is_ok())
    }

    fn truth() -> impl Strategy<Value = TruthSample> {
        (
            any::<u64>(),
            any::<i64>(),
            0.0..1e6f64,
            -1e3..1e3f64,
            -1e4..1e4f64,
        )
            .prop_map(
                |(seq, time_ns, distance, speed, acceleration)| TruthSample {
                    seq,
                    time_ns,
                    distance,
                    speed,
                    acceleration,
                },
            )
    }

    fn frame() -> impl Strategy<Value = FrameMsg> {
        (
            source(),
            any::<u64>(),
            any::<i64>(),
            1..=crate::jpeg::MAX_FRAME_WIDTH as u16,
            1..=crate::jpeg::MAX_FRAME_HEIGHT as u16,
            proptest::collection::vec(any::<u8>(), 0..200),
        )
            .prop_map(|(source, seq, time_ns, w, h, scan)| {
                // A frame must pass the JPEG header check to be valid; the
                // scan data after the header is not looked at.
                let mut jpeg = crate::jpeg::tests::header(0xC0, w, h);
                jpeg.extend(scan);
                FrameMsg {
                    source,
                    seq,
                    time_ns,
                    jpeg,
                }
            })
    }

    fn preview() -> impl Strategy<Value = PreviewMsg> {
        let bbox = (
            0f32..2000.0,
            0f32..2000.0,
            0.5f32..600.0,
            0.5f32..600.0,
            0f32..=1.0,
        )
            .prop_map(|(x, y, w, h, confidence)| PreviewBox {
                x,
                y,
                w,
                h,
                confidence,
            });
        (frame(), proptest::option::of(bbox), 0.0..50.0f64).prop_map(|(f, detection, distance)| {
            PreviewMsg {
                source: if f.source == Source::Range {
                    Source::DroneCamera
                } else {
                    f.source
                },
                seq: f.seq,
                time_ns: f.time_ns,
                observed: if detection.is_some() {
                    Observed::Car
                } else {
                    Observed::Clear
                },
                distance,
                detection,
                jpeg: f.jpeg,
            }
        })
    }

    /// A byte-level change of an encoded message.
    #[derive(Debug, Clone)]
    enum Mutation {
        /// Replace the byte at (index modulo length) by a different value.
        Set(usize, u8),
        /// Keep only the first (n modulo length) bytes.
        Truncate(usize),
        /// Append bytes.
        Append(Vec<u8>),
        /// Insert a byte inside the body.
        Insert(usize, u8),
        /// Remove a byte of the body.
        Remove(usize),
    }

    fn mutation() -> impl Strategy<Value = Mutation> {
        prop_oneof![
            (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Set(i, b)),
            any::<usize>().prop_map(Mutation::Truncate),
            proptest::collection::vec(any::<u8>(), 1..8).prop_map(Mutation::Append),
            (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Insert(i, b)),
            any::<usize>().prop_map(Mutation::Remove),
        ]
    }

    /// Decodes a mutated encoding of `m` and checks the outcome the mutation
    /// forces: a changed version byte is `WrongVersion`, a changed kind byte
    /// `WrongKind`, a truncation `Empty`/`Malformed`, an appended tail
    /// `TrailingBytes`; any change of the body decodes to a message that
    /// validates and round-trips, or to a body error (never a header error).
    fn check_mutation<M: Message + PartialEq + std::fmt::Debug>(
        m: &M,
        mutation: &Mutation,
    ) -> Result<(), TestCaseError> {
        let good = encode(m);
        let original = decode::<M>(&good);
        prop_assert_eq!(original.as_ref(), Ok(m), "the original decodes");
        let mut b = good.clone();
        let n = good.len();
        let body = |i: usize| 2 + i % (n - 1).max(1);
        match mutation {
            Mutation::Set(i, v) => {
                let i = i % n;
                if b[i] == *v {
                    return Ok(());
                }
                b[i] = *v;
                let r = decode::<M>(&b);
                match i {
                    0 => prop_assert_eq!(r, Err(DecodeError::WrongVersion)),
                    1 => prop_assert_eq!(r, Err(DecodeError::WrongKind)),
                    _ => check_body_outcome(&b, r)?,
                }
            }
            Mutation::Truncate(k) => {
                let k = k % n;
                let want = if k == 0 {
                    DecodeError::Empty
                } else {
                    DecodeError::Malformed
                };
                prop_assert_eq!(decode::<M>(&b[..k]), Err(want));
            }
            Mutation::Append(tail) => {
                b.extend(tail);
                let want = if b.len() > M::MAX_BYTES {
                    DecodeError::TooLarge
                } else {
                    DecodeError::TrailingBytes
                };
                prop_assert_eq!(decode::<M>(&b), Err(want));
            }
            Mutation::Insert(i, v) => {
                b.insert(body(*i).min(n), *v);
                let r = decode::<M>(&b);
                check_body_outcome(&b, r)?;
            }
            Mutation::Remove(i) => {
                if n <= 2 {
                    return Ok(());
                }
                b.remove(2 + i % (n - 2));
                let r = decode::<M>(&b);
                check_body_outcome(&b, r)?;
            }
        }
        Ok(())
    }

    /// With a valid header, the outcome is a valid message that round-trips
    /// or a body error; never a header error.
    fn check_body_outcome<M: Message + PartialEq + std::fmt::Debug>(
        bytes: &[u8],
        r: Result<M, DecodeError>,
    ) -> Result<(), TestCaseError> {
        match r {
            Ok(m) => {
                prop_assert!(m.validate().is_ok());
                prop_assert_eq!(decode::<M>(&encode(&m)), Ok(m));
            }
            Err(e) => prop_assert!(
                matches!(
                    e,
                    DecodeError::Malformed | DecodeError::TrailingBytes | DecodeError::BadValue
                ) || (e == DecodeError::TooLarge && bytes.len() > M::MAX_BYTES),
                "{e:?} for a payload with a valid header"
            ),
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

        #[test]
        fn garbage_never_panics_and_is_refused_by_its_first_bad_byte(
            bytes in proptest::collection::vec(any::<u8>(), 0..300)
        ) {
            let r = decode::<DistanceEstimate>(&bytes);
            match bytes.as_slice() {
                [] => prop_assert_eq!(r, Err(DecodeError::Empty)),
                [v, ..] if *v != WIRE_VERSION => prop_assert_eq!(r, Err(DecodeError::WrongVersion)),
                [_] => prop_assert_eq!(r, Err(DecodeError::Malformed)),
                [_, k, ..] if *k != Kind::Estimate as u8 => {
                    prop_assert_eq!(r, Err(DecodeError::WrongKind))
                }
                _ => check_body_outcome(&bytes, r)?,
            }
            let _ = decode::<RsuReading>(&bytes);
            let _ = decode::<DecisionMsg>(&bytes);
            let _ = decode::<TruthSample>(&bytes);
            let _ = decode::<FrameMsg>(&bytes);
            let _ = decode::<PreviewMsg>(&bytes);
            let _ = decode::<BeliefMsg>(&bytes);
        }

        #[test]
        fn valid_header_random_body_is_a_valid_message_or_a_body_error(
            body in proptest::collection::vec(any::<u8>(), 0..120)
        ) {
            let with = |k: Kind| {
                let mut b = vec![WIRE_VERSION, k as u8];
                b.extend(&body);
                b
            };
            let b = with(Kind::Estimate);
            check_body_outcome(&b, decode::<DistanceEstimate>(&b))?;
            let b = with(Kind::Rsu);
            check_body_outcome(&b, decode::<RsuReading>(&b))?;
            let b = with(Kind::Decision);
            check_body_outcome(&b, decode::<DecisionMsg>(&b))?;
            let b = with(Kind::Truth);
            check_body_outcome(&b, decode::<TruthSample>(&b))?;
            let b = with(Kind::Frame);
            check_body_outcome(&b, decode::<FrameMsg>(&b))?;
            let b = with(Kind::ClockQuery);
            check_body_outcome(&b, decode::<ClockQuery>(&b))?;
            let b = with(Kind::ClockReply);
            check_body_outcome(&b, decode::<ClockReply>(&b))?;
            let b = with(Kind::Preview);
            check_body_outcome(&b, decode::<PreviewMsg>(&b))?;
            let b = with(Kind::Belief);
            check_body_outcome(&b, decode::<BeliefMsg>(&b))?;
        }

        #[test]
        fn a_frame_read_in_place_is_the_frame_decode_reads(
            f in frame(),
            cut in any::<proptest::sample::Index>(),
            flip in any::<proptest::sample::Index>(),
            garbage in proptest::collection::vec(any::<u8>(), 0..300),
        ) {
            let bytes = encode(&f);
            let mut flipped = bytes.clone();
            flipped[flip.index(bytes.len())] ^= 0x5a;
            let mut padded = bytes.clone();
            padded.push(0);
            let mut framed = vec![WIRE_VERSION, Kind::Frame as u8];
            framed.extend(&garbage);
            for b in [&bytes, &bytes[..cut.index(bytes.len())], &flipped, &padded, &garbage, &framed] {
                let owned = decode::<FrameMsg>(b);
                let in_place = decode_frame(b).map(|r| FrameMsg {
                    source: r.source,
                    seq: r.seq,
                    time_ns: r.time_ns,
                    jpeg: r.jpeg.to_vec(),
                });
                prop_assert_eq!(in_place, owned);
            }
            prop_assert_eq!(decode_frame(&bytes).map(|r| r.jpeg), Ok(f.jpeg.as_slice()));
        }

        #[test]
        fn random_valid_messages_round_trip(
            e in estimate(), r in rsu(), d in decision(), t in truth(), f in frame(),
            p in preview()
        ) {
            prop_assert_eq!(decode::<PreviewMsg>(&encode(&p)), Ok(p.clone()));
            prop_assert_eq!(decode::<FrameMsg>(&encode(&p)), Err(DecodeError::WrongKind));
            prop_assert_eq!(decode::<DistanceEstimate>(&encode(&e)), Ok(e));
            prop_assert_eq!(decode::<RsuReading>(&encode(&r)), Ok(r));
            prop_assert_eq!(decode::<DecisionMsg>(&encode(&d)), Ok(d));
            prop_assert_eq!(decode::<TruthSample>(&encode(&t)), Ok(t));
            prop_assert_eq!(decode::<FrameMsg>(&encode(&f)), Ok(f.clone()));
            // Each is refused on another message's key.
            prop_assert_eq!(decode::<RsuReading>(&encode(&e)), Err(DecodeError::WrongKind));
            prop_assert_eq!(decode::<DistanceEstimate>(&encode(&d)), Err(DecodeError::WrongKind));
            // The decision survives the trip through `Decision`.
            prop_assert_eq!(DecisionMsg::new(&d.decision(), d.published_ns), d);
        }

        #[test]
        fn every_mutation_is_a_valid_message_or_its_named_error(
            e in estimate(), r in rsu(), d in decision(), t in truth(), f in frame(),
            p in preview(), mu in mutation()
        ) {
            check_mutation(&p, &mu)?;
            check_mutation(&e, &mu)?;
            check_mutation(&r, &mu)?;
            check_mutation(&d, &mu)?;
            check_mutation(&t, &mu)?;
            check_mutation(&f, &mu)?;
        }
    }

    /// The random-body inputs do reach validation: over a fixed sample of
    /// bodies (a seeded generator) some decode and some are refused for
    /// their values, so the properties above are not vacuous.
    #[test]
    fn random_bodies_reach_both_outcomes() {
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let (mut ok, mut bad_value, mut body_err) = (0, 0, 0);
        for _ in 0..5000 {
            let n = 34 + (next() % 4) as usize;
            let mut b = vec![WIRE_VERSION, Kind::Rsu as u8];
            b.extend((0..n).map(|_| next() as u8));
            match decode::<RsuReading>(&b) {
                Ok(_) => ok += 1,
                Err(DecodeError::BadValue) => bad_value += 1,
                Err(DecodeError::Malformed | DecodeError::TrailingBytes) => body_err += 1,
                Err(e) => panic!("header error {e:?} for a valid header"),
            }
        }
        assert!(
            ok > 0 && bad_value > 0 && body_err > 0,
            "{ok} {bad_value} {body_err}"
        );
    }
}
