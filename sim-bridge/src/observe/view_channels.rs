//! The crossing as Foxglove channels: one topic per stream, each with a
//! fixed, well-known schema (JSON schema for the crossing's own messages,
//! `foxglove.CompressedImage`, `foxglove.ImageAnnotations` and
//! `foxglove.Log` as protobuf), logged at the sample's own time.
//!
//! The one writer of the live view (`sim-bridge view`, to its WebSocket
//! server and `--record` MCAP) and of recordings turned into MCAP
//! (`sim-bridge to-mcap`): whatever sinks the [`foxglove::Context`] has
//! get the same channels and messages, so one layout opens both.
//!
//! | topic | schema | from |
//! |---|---|---|
//! | `/decision` | `crossing.Decision` (JSON) | `DecisionMsg` / recorded decisions |
//! | `/belief` | `crossing.Belief` (JSON) | `BeliefMsg` (live only) |
//! | `/estimate/<source>` | `crossing.Estimate` (JSON) | `DistanceEstimate`, recorded measurements |
//! | `/rsu/ranges` | `crossing.RsuRanges` (JSON) | `RsuReading` |
//! | `/truth` | `crossing.Truth` (JSON) | `TruthSample` |
//! | `/clock/<source>` | `crossing.ClockOffset` (JSON) | the wheelchair's status, recorded offsets |
//! | `/status/<id>` | `crossing.Status` (JSON) | the agents' status answers |
//! | `/camera/<robot>/image` | `foxglove.CompressedImage` | the camera node's `PreviewMsg` |
//! | `/camera/<robot>/annotations` | `foxglove.ImageAnnotations` | the preview's box, distance, confidence |
//! | `/log` | `foxglove.Log` | the view's events (links, modes, refusals) |

use std::collections::BTreeMap;
use std::sync::Arc;

use crossing_core::policy::{Decision, Mode};
use crossing_core::{Source, Verdict};
use crossing_wire::wire::{BeliefMsg, DistanceEstimate, PreviewMsg, RsuReading, TruthSample};
use foxglove::messages::{
    log::Level, points_annotation, Color, CompressedImage, ImageAnnotations, Log, Point2,
    PointsAnnotation, TextAnnotation, Timestamp,
};
use foxglove::{Channel, Context, PartialMetadata, RawChannel, Schema};
use serde_json::{json, Value};

/// The crossing's topics on one Foxglove context.
pub struct ViewChannels {
    ctx: Arc<Context>,
    decision: Arc<RawChannel>,
    belief: Arc<RawChannel>,
    estimate: [Arc<RawChannel>; 3],
    rsu: Arc<RawChannel>,
    truth: Arc<RawChannel>,
    clock: BTreeMap<String, Arc<RawChannel>>,
    status: BTreeMap<String, Arc<RawChannel>>,
    image: [Channel<CompressedImage>; 2],
    annotations: [Channel<ImageAnnotations>; 2],
    log: Channel<Log>,
    /// Decision threshold `g*` shown beside the danger.
    threshold: f64,
}

/// One of the two cameras: the wheelchair's (0) or the drone's (1).
fn camera_slot(s: Source) -> Option<usize> {
    match s {
        Source::WheelchairCamera => Some(0),
        Source::DroneCamera => Some(1),
        Source::Range => None,
    }
}

/// The robot a camera rides on, as in the topic names.
const ROBOTS: [&str; 2] = ["wheelchair", "drone"];

/// A sample time (ns, may be negative on a broken clock) as a log time.
fn log_time(t_ns: i64) -> PartialMetadata {
    PartialMetadata::with_log_time(u64::try_from(t_ns).unwrap_or(0))
}

fn stamp(t_ns: i64) -> Option<Timestamp> {
    let t = u64::try_from(t_ns).unwrap_or(0);
    let sec = u32::try_from(t / 1_000_000_000).ok()?;
    Timestamp::new_checked(sec, (t % 1_000_000_000) as u32)
}

fn ms(ns: i64) -> f64 {
    ns as f64 / 1e6
}

/// The enum's name as the wire and the status JSON spell it.
fn name_of<T: serde::Serialize + std::fmt::Debug>(v: T) -> String {
    serde_json::to_value(&v)
        .ok()
        .and_then(|x| x.as_str().map(str::to_owned))
        .unwrap_or_else(|| format!("{v:?}"))
}

/// A number or null, for nullable JSON-schema fields.
fn num_or_null() -> Value {
    json!({"type": ["number", "null"]})
}

fn schema_decision() -> Value {
    let used = json!({"type": ["object", "null"], "properties": {
        "seq": {"type": "integer"}, "age_ms": {"type": "number"}}});
    json!({"type": "object", "title": "crossing.Decision", "properties": {
        "tick": {"type": "integer"},
        "time_ns": {"type": "integer"},
        "verdict": {"type": "string", "enum": ["CROSS", "WAIT"]},
        "cross": {"type": "integer", "description": "1 for CROSS, 0 for WAIT (for plots)"},
        "mode": {"type": "string"},
        "mode_index": {"type": "integer", "description": "0 full, 1 single_sensor, 2 local_fusion, 3 no_fresh_source, 4 clock_fault"},
        "danger": num_or_null(),
        "threshold": {"type": "number"},
        "revision": {"type": "integer"},
        "valid_until_ns": {"type": "integer"},
        "published_ns": {"type": ["integer", "null"]},
        "cause": {"type": ["string", "null"], "description": "the rule that made a WAIT (recordings only; the wire does not carry it)"},
        "used": {"type": "object", "properties": {
            "range": used, "wheelchair_camera": used, "drone_camera": used}}},
        "required": ["tick", "time_ns", "verdict", "mode", "danger", "used"]})
}

fn schema_estimate() -> Value {
    json!({"type": "object", "title": "crossing.Estimate", "properties": {
        "source": {"type": "string"},
        "seq": {"type": "integer"},
        "time_ns": {"type": "integer"},
        "distance": {"type": "number", "description": "m"},
        "observed": {"type": "string", "enum": ["car", "clear"]},
        "speed": num_or_null(),
        "acceleration": num_or_null(),
        "box_width_px": num_or_null(),
        "confidence": num_or_null()},
        "required": ["source", "seq", "time_ns", "distance", "observed"]})
}

fn schema_rsu() -> Value {
    json!({"type": "object", "title": "crossing.RsuRanges", "properties": {
        "seq": {"type": "integer"}, "time_ns": {"type": "integer"},
        "ranges": {"type": "array", "items": {"type": "number"}, "minItems": 4, "maxItems": 4},
        "min": {"type": "number"}}, "required": ["seq", "time_ns", "ranges", "min"]})
}

fn schema_truth() -> Value {
    json!({"type": "object", "title": "crossing.Truth", "properties": {
        "seq": {"type": "integer"}, "time_ns": {"type": "integer"},
        "distance": {"type": "number"}, "speed": {"type": "number"},
        "acceleration": {"type": "number"}}, "required": ["time_ns", "distance"]})
}

fn schema_belief() -> Value {
    let source = json!({"type": "object", "properties": {
        "evidence": {"type": "string", "enum": ["none", "car", "clear", "remembered", "lost"]},
        "nearest_m": num_or_null(),
        "vetoes": {"type": "boolean"}, "supports": {"type": "boolean"}},
        "required": ["evidence", "nearest_m", "vetoes", "supports"]});
    json!({"type": "object", "title": "crossing.Belief", "properties": {
        "tick": {"type": "integer"},
        "revision": {"type": "integer"},
        "time_ns": {"type": "integer"},
        "nearest_m": {"type": ["number", "null"], "description": "the nearest a car can be, over every source (m)"},
        "sources": {"type": "object", "properties": {
            "range": source, "wheelchair_camera": source, "drone_camera": source}},
        "track": {"type": ["object", "null"], "properties": {
            "distance": {"type": "number"}, "speed": {"type": "number"},
            "acceleration": {"type": "number"}}},
        "published_ns": {"type": "integer"}},
        "required": ["tick", "revision", "time_ns", "nearest_m", "sources", "track"]})
}

fn schema_clock() -> Value {
    json!({"type": "object", "title": "crossing.ClockOffset", "properties": {
        "source": {"type": "string"}, "time_ns": {"type": "integer"},
        "state": {"type": ["string", "null"]},
        "offset_ms": num_or_null(), "uncertainty_ms": num_or_null(),
        "step": {"type": "boolean"}}, "required": ["source", "time_ns"]})
}

fn schema_status() -> Value {
    json!({"type": "object", "title": "crossing.Status",
        "description": "An agent's status answer (counters and modes), as it replied"})
}

impl ViewChannels {
    /// Declares every channel on `ctx`; `threshold` is the decision
    /// threshold shown beside the danger.
    pub fn new(ctx: &Arc<Context>, threshold: f64) -> anyhow::Result<Self> {
        let json_ch = |topic: &str, schema: Value| -> anyhow::Result<Arc<RawChannel>> {
            let name = schema["title"].as_str().unwrap_or("crossing").to_owned();
            ctx.channel_builder(topic)
                .message_encoding("json")
                .schema(Schema::new(
                    name,
                    "jsonschema",
                    serde_json::to_vec(&schema)?,
                ))
                .build_raw()
                .map_err(|e| anyhow::anyhow!("channel {topic}: {e}"))
        };
        let est = |s: Source| json_ch(&format!("/estimate/{}", s.name()), schema_estimate());
        Ok(ViewChannels {
            ctx: ctx.clone(),
            decision: json_ch("/decision", schema_decision())?,
            belief: json_ch("/belief", schema_belief())?,
            estimate: [
                est(Source::Range)?,
                est(Source::WheelchairCamera)?,
                est(Source::DroneCamera)?,
            ],
            rsu: json_ch("/rsu/ranges", schema_rsu())?,
            truth: json_ch("/truth", schema_truth())?,
            clock: BTreeMap::new(),
            status: BTreeMap::new(),
            image: ROBOTS.map(|r| {
                ctx.channel_builder(format!("/camera/{r}/image"))
                    .build::<CompressedImage>()
            }),
            annotations: ROBOTS.map(|r| {
                ctx.channel_builder(format!("/camera/{r}/annotations"))
                    .build::<ImageAnnotations>()
            }),
            log: ctx.channel_builder("/log").build::<Log>(),
            threshold,
        })
    }

    fn put(ch: &RawChannel, t_ns: i64, v: &Value) {
        match serde_json::to_vec(v) {
            Ok(b) => ch.log_with_meta(&b, log_time(t_ns)),
            Err(e) => tracing::warn!(topic = ch.topic(), "not encoded: {e}"),
        }
    }

    /// One decision (`published_ns` when it came over the wire).
    pub fn decision(&self, d: &Decision, published_ns: Option<i64>) {
        let used: serde_json::Map<String, Value> = Source::ALL
            .iter()
            .map(|s| {
                let u = d.used.0[s.index()].map_or(
                    Value::Null,
                    |u| json!({"seq": u.seq, "age_ms": ms(u.age_ns)}),
                );
                (s.name().to_owned(), u)
            })
            .collect();
        let v = json!({
            "tick": d.tick.0, "time_ns": d.time.0,
            "verdict": d.verdict.to_string(),
            "cross": u8::from(d.verdict == Verdict::Cross),
            "mode": name_of(d.mode), "mode_index": mode_index(d.mode),
            "danger": d.danger.level(), "threshold": self.threshold,
            "revision": d.revision, "valid_until_ns": d.valid_until.0,
            "published_ns": published_ns, "used": used,
            "cause": d.cause.map(|c| c.name()),
        });
        Self::put(&self.decision, d.time.0, &v);
    }

    /// The wheelchair's belief after one tick: per source its evidence and
    /// the nearest a car can be, their minimum, and the track.
    pub fn belief(&self, b: &BeliefMsg) {
        let sources: serde_json::Map<String, Value> = Source::ALL
            .iter()
            .map(|s| {
                let x = &b.sources[s.index()];
                let v = json!({"evidence": name_of(x.evidence), "nearest_m": x.nearest,
                    "vetoes": x.vetoes, "supports": x.supports});
                (s.name().to_owned(), v)
            })
            .collect();
        let nearest = b
            .sources
            .iter()
            .filter_map(|s| s.nearest)
            .min_by(f64::total_cmp);
        let track = b
            .track
            .map(|(d, v, a)| json!({"distance": d, "speed": v, "acceleration": a}));
        let v = json!({"tick": b.tick, "revision": b.revision, "time_ns": b.time_ns, "nearest_m": nearest,
            "sources": sources, "track": track, "published_ns": b.published_ns});
        Self::put(&self.belief, b.time_ns, &v);
    }

    /// One estimate of a source: its measurement fields, plus the rates
    /// and detection when the sender sent them.
    pub fn estimate(&self, e: &DistanceEstimate) {
        let v = json!({
            "source": e.source.name(), "seq": e.seq, "time_ns": e.time_ns,
            "distance": e.distance, "observed": name_of(e.observed),
            "speed": e.rates.map(|r| r.0), "acceleration": e.rates.map(|r| r.1),
            "box_width_px": e.detection.map(|d| d.0), "confidence": e.detection.map(|d| d.1),
        });
        Self::put(&self.estimate[e.source.index()], e.time_ns, &v);
    }

    /// A recorded measurement (what the decider was given).
    pub fn measurement(&self, m: &crossing_core::policy::Measurement) {
        let v = json!({
            "source": m.source.name(), "seq": m.seq, "time_ns": m.time.0,
            "distance": m.distance.0, "observed": name_of(m.observed),
            "speed": m.kinematics.map(|k| k.speed.0),
            "acceleration": m.kinematics.map(|k| k.acceleration.0),
            "box_width_px": Value::Null, "confidence": Value::Null,
        });
        Self::put(&self.estimate[m.source.index()], m.time.0, &v);
    }

    /// The RSU's four ranges and their minimum.
    pub fn rsu(&self, r: &RsuReading) {
        let min = r.ranges.iter().copied().fold(f64::INFINITY, f64::min);
        let v = json!({"seq": r.seq, "time_ns": r.time_ns, "ranges": r.ranges, "min": min});
        Self::put(&self.rsu, r.time_ns, &v);
    }

    /// The truth.
    pub fn truth(&self, t: &TruthSample) {
        let v = json!({"seq": t.seq, "time_ns": t.time_ns, "distance": t.distance,
            "speed": t.speed, "acceleration": t.acceleration});
        Self::put(&self.truth, t.time_ns, &v);
    }

    fn dynamic(
        &mut self,
        which: fn(&mut Self) -> &mut BTreeMap<String, Arc<RawChannel>>,
        topic: String,
        schema: fn() -> Value,
    ) -> Option<Arc<RawChannel>> {
        if let Some(ch) = which(self).get(&topic) {
            return Some(ch.clone());
        }
        let s = schema();
        let name = s["title"].as_str().unwrap_or("crossing").to_owned();
        let bytes = serde_json::to_vec(&s).ok()?;
        let ch = self
            .ctx
            .channel_builder(topic.clone())
            .message_encoding("json")
            .schema(Schema::new(name, "jsonschema", bytes))
            .build_raw()
            .ok()?;
        which(self).insert(topic, ch.clone());
        Some(ch)
    }

    /// A remote source's clock offset and its uncertainty (ns), at `t_ns`.
    pub fn clock(&mut self, source: &str, t_ns: i64, c: ClockView) {
        let topic = format!("/clock/{source}");
        if let Some(ch) = self.dynamic(|s| &mut s.clock, topic, schema_clock) {
            let v = json!({"source": source, "time_ns": t_ns, "state": c.state,
                "offset_ms": c.offset_ns.map(ms), "uncertainty_ms": c.uncertainty_ns.map(ms),
                "step": c.step});
            Self::put(&ch, t_ns, &v);
        }
    }

    /// An agent's status answer, as it replied.
    pub fn status(&mut self, id: &str, t_ns: i64, v: &Value) {
        let topic = format!("/status/{id}");
        if let Some(ch) = self.dynamic(|s| &mut s.status, topic, schema_status) {
            Self::put(&ch, t_ns, v);
        }
    }

    /// One camera's preview: its frame as a compressed image and, at the
    /// same time stamp, the detection's box with its distance and
    /// confidence (or the clear range of a frame without a car).
    pub fn preview(&self, p: &PreviewMsg) {
        let Some(i) = camera_slot(p.source) else {
            return;
        };
        let img = CompressedImage {
            timestamp: stamp(p.time_ns),
            frame_id: format!("{}_camera", ROBOTS[i]),
            data: p.jpeg.clone().into(),
            format: "jpeg".into(),
        };
        self.image[i].log_with_meta(&img, log_time(p.time_ns));
        self.annotations[i].log_with_meta(&annotations(p), log_time(p.time_ns));
    }

    /// A line on `/log` at `t_ns`.
    pub fn log(&self, t_ns: i64, level: Level, name: &str, message: String) {
        let l = Log {
            timestamp: stamp(t_ns),
            level: level as i32,
            message,
            name: name.into(),
            ..Default::default()
        };
        self.log.log_with_meta(&l, log_time(t_ns));
    }
}

/// A preview's box (in the frame's pixels) and its label.
fn annotations(p: &PreviewMsg) -> ImageAnnotations {
    let ts = stamp(p.time_ns);
    let mut a = ImageAnnotations::default();
    let label = match p.detection {
        Some(b) => {
            let (x0, y0) = (f64::from(b.x), f64::from(b.y));
            let (x1, y1) = (x0 + f64::from(b.w), y0 + f64::from(b.h));
            a.points.push(PointsAnnotation {
                timestamp: ts,
                r#type: points_annotation::Type::LineLoop as i32,
                points: [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
                    .map(|(x, y)| Point2 { x, y })
                    .to_vec(),
                outline_color: Some(Color {
                    r: 1.0,
                    g: 0.2,
                    b: 0.2,
                    a: 1.0,
                }),
                thickness: 3.0,
                ..Default::default()
            });
            format!(
                "car {:.2} m  box {:.0}x{:.0} px  conf {:.2}",
                p.distance, b.w, b.h, b.confidence
            )
        }
        None => format!("{} {:.2} m", name_of(p.observed), p.distance),
    };
    a.texts.push(TextAnnotation {
        timestamp: ts,
        position: Some(Point2 { x: 10.0, y: 30.0 }),
        text: label,
        font_size: 24.0,
        text_color: Some(Color {
            r: 1.0,
            g: 1.0,
            b: 1.0,
            a: 1.0,
        }),
        background_color: Some(Color {
            r: 0.0,
            g: 0.0,
            b: 0.0,
            a: 0.6,
        }),
        ..Default::default()
    });
    a
}

/// A clock offset as the view shows it.
#[derive(Debug, Clone, Default)]
pub struct ClockView {
    /// `synced`, `unknown`, ... when known.
    pub state: Option<String>,
    /// Remote minus local clock (ns).
    pub offset_ns: Option<i64>,
    /// The bound on its error (ns).
    pub uncertainty_ns: Option<i64>,
    /// The remote clock stepped.
    pub step: bool,
}

/// The mode's wire index (0 full … 4 clock_fault), for plots.
pub fn mode_index(m: Mode) -> u8 {
    match m {
        Mode::Full => 0,
        Mode::SingleSensor => 1,
        Mode::LocalFusion => 2,
        Mode::NoFreshSource => 3,
        Mode::ClockFault => 4,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_json_schema_names_its_title_and_required_fields_exist() {
        for s in [
            schema_decision(),
            schema_estimate(),
            schema_rsu(),
            schema_truth(),
            schema_clock(),
        ] {
            assert!(s["title"].as_str().unwrap().starts_with("crossing."));
            let props = s["properties"].as_object().unwrap();
            for r in s["required"].as_array().unwrap() {
                assert!(props.contains_key(r.as_str().unwrap()), "{s}");
            }
        }
    }

    /// Every topic the checked-in layout plots or shows, and each JSON
    /// field it plots, is one these channels carry.
    #[test]
    fn the_layout_names_only_channels_and_fields_that_exist() {
        let layout: Value = serde_json::from_str(include_str!(
            "../../../deploy/operator/foxglove-layout.json"
        ))
        .unwrap();
        let fields = |topic: &str| -> Option<Value> {
            let s = match topic {
                "/decision" => schema_decision(),
                "/belief" => schema_belief(),
                "/truth" => schema_truth(),
                "/rsu/ranges" => schema_rsu(),
                t if t.starts_with("/estimate/") => schema_estimate(),
                t if t.starts_with("/clock/") => schema_clock(),
                _ => return None,
            };
            Some(s["properties"].clone())
        };
        let mut seen = 0;
        for (id, cfg) in layout["configById"].as_object().unwrap() {
            for p in cfg["paths"].as_array().into_iter().flatten() {
                let v = p["value"].as_str().unwrap();
                let (topic, field) = v.split_once('.').unwrap();
                let props = fields(topic).unwrap_or_else(|| panic!("{id}: no channel {topic}"));
                assert!(
                    props.get(field).is_some(),
                    "{id}: {topic} has no field {field}"
                );
                seen += 1;
            }
            if let Some(img) = cfg["imageMode"]["imageTopic"].as_str() {
                let robot = img
                    .trim_start_matches("/camera/")
                    .trim_end_matches("/image");
                assert!(ROBOTS.contains(&robot), "{id}: {img}");
                let ann = format!("/camera/{robot}/annotations");
                assert!(cfg["imageMode"]["annotations"].get(&ann).is_some(), "{id}");
                seen += 1;
            }
        }
        assert!(seen >= 12, "{seen} references checked");
    }

    #[test]
    fn mode_indices_follow_the_wire() {
        let w = |m: Mode| {
            crossing_wire::wire::encode(&crossing_wire::wire::DecisionMsg {
                tick: 0,
                time_ns: 0,
                danger: None,
                verdict: Verdict::Wait,
                mode: m,
                used: [None; 3],
                revision: 0,
                valid_until_ns: 0,
                published_ns: 0,
            })[2 + 1 + 1 + 1 + 1]
        };
        for m in [
            Mode::Full,
            Mode::SingleSensor,
            Mode::LocalFusion,
            Mode::NoFreshSource,
            Mode::ClockFault,
        ] {
            assert_eq!(w(m), mode_index(m), "{m:?}");
        }
    }
}
