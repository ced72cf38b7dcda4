//! Hand-made sensor scripts: the single-fault hazards of issue 9 as timed
//! wire messages with their truth. One definition feeds both paths: `sim-bridge
//! inject` publishes a script to the real wheelchair over Zenoh, and
//! [`crate::safety_cases::assess_script`] runs it through the live policy.
//!
//! A script is a list of [`ScriptEvent`]s, each at `at_ms` after the start
//! (a tick-aligned wall-clock instant chosen by the publisher). A message's
//! stamp is the start + `at_ms` + `stamp_offset_ms`, unless `time_ns` gives
//! the raw stamp (the absurd-timestamp cases). Sequence numbers count per key
//! from 1 unless `seq` is given. JSON (a bare list of events):
//!
//! ```json
//! [{"at_ms": 0, "key": "rsu", "distance": 5.0, "time_ns": -9223372036854775808},
//!  {"at_ms": 10, "key": "wheelchair_camera", "distance": 0.3, "stamp_offset_ms": 50},
//!  {"at_ms": 10, "key": "truth", "distance": 0.3, "speed": 0.0}]
//! ```

use serde::{Deserialize, Serialize};

use crossing_core::danger::Kinematics;
use crossing_core::policy::{Measurement, Observed};
use crossing_core::source::Source;
use crossing_core::units::TimeNs;
use crossing_wire::wire::{DistanceEstimate, RsuReading, TruthSample};

/// Which key a scripted message goes to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScriptKey {
    /// The RSU's raw ranges ([`RsuReading`] on `wheelchair/rsu/ranges`).
    Rsu,
    /// The wheelchair camera's [`DistanceEstimate`].
    WheelchairCamera,
    /// The drone's [`DistanceEstimate`] (on `drone/estimate`, as the drone publishes it).
    Drone,
    /// The truth ([`TruthSample`]), for scoring only.
    Truth,
    /// The RSU driver's [`DistanceEstimate`] (on `wheelchair/rsu/estimate`).
    RsuEstimate,
}

impl ScriptKey {
    /// All keys, in a fixed order (publisher index).
    pub const ALL: [ScriptKey; 5] = [
        ScriptKey::Rsu,
        ScriptKey::WheelchairCamera,
        ScriptKey::Drone,
        ScriptKey::Truth,
        ScriptKey::RsuEstimate,
    ];
    /// Position in [`ScriptKey::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// One scripted message.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScriptEvent {
    /// When to publish, after the start (ms).
    pub at_ms: i64,
    /// Where.
    pub key: ScriptKey,
    /// Distance (m); for the RSU all four ranges unless `ranges` is given.
    #[serde(default)]
    pub distance: f64,
    /// RSU only: the four raw ranges (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ranges: Option<[f64; 4]>,
    /// Approach speed (m/s): sent as the estimate's rates; the truth's speed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
    /// Acceleration (m/s²), with `speed`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration: Option<f64>,
    /// The stamp lies this far after the publication instant (ms; negative: older).
    #[serde(default)]
    pub stamp_offset_ms: i64,
    /// The raw stamp (ns), overriding the computed one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_ns: Option<i64>,
    /// Sequence number (default: per key, counting from 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seq: Option<u64>,
    /// Sender epoch (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epoch: Option<u64>,
    /// An estimate key only: a clear observation (no car nearer than
    /// `distance`; no rates).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub clear: bool,
}

impl ScriptEvent {
    /// A car at `distance` on `key` at `at_ms`, every other field its default.
    pub fn new(at_ms: i64, key: ScriptKey, distance: f64) -> Self {
        ScriptEvent {
            at_ms,
            key,
            distance,
            ranges: None,
            speed: None,
            acceleration: None,
            stamp_offset_ms: 0,
            time_ns: None,
            seq: None,
            epoch: None,
            clear: false,
        }
    }
}

/// A scripted message, ready for the wire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ScriptMsg {
    /// On the RSU key.
    Rsu(RsuReading),
    /// On a camera or the drone key.
    Estimate(DistanceEstimate),
    /// On the truth key.
    Truth(TruthSample),
}

impl ScriptMsg {
    /// What the wheelchair's decider receives from it (`None` for truth).
    pub fn measurement(&self) -> Option<Measurement> {
        match self {
            ScriptMsg::Rsu(r) => Some(r.measurement()),
            ScriptMsg::Estimate(e) => Some(e.measurement()),
            ScriptMsg::Truth(_) => None,
        }
    }
}

/// A named script: events in publication order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Script {
    /// Name (the case name in `sim-bridge safety`).
    pub name: String,
    /// Whether the publisher declares a drone liveliness token.
    pub drone_token: bool,
    /// The script's end (ms after the start): the decisions scored run to here.
    pub duration_ms: i64,
    /// The events, sorted by `at_ms` (stable).
    pub events: Vec<ScriptEvent>,
}

impl Script {
    /// A script from a bare event list (as `sim-bridge inject FILE` reads it).
    pub fn from_events(name: &str, drone_token: bool, mut events: Vec<ScriptEvent>) -> Self {
        events.sort_by_key(|e| e.at_ms);
        let duration_ms = events.last().map_or(0, |e| e.at_ms) + 100;
        Script {
            name: name.into(),
            drone_token,
            duration_ms,
            events,
        }
    }

    /// The wire messages with their publication instants, for a start at
    /// `start` (ns): stamps and default sequence numbers filled in.
    pub fn messages(&self, start: TimeNs) -> Vec<(TimeNs, ScriptMsg)> {
        let mut seq = [0u64; ScriptKey::ALL.len()];
        let ms = |x: i64| x.saturating_mul(1_000_000);
        self.events
            .iter()
            .map(|e| {
                let at = start.saturating_add_ns(ms(e.at_ms));
                let stamp = e
                    .time_ns
                    .unwrap_or_else(|| at.saturating_add_ns(ms(e.stamp_offset_ms)).0);
                let i = e.key.index();
                seq[i] += 1;
                let seq = e.seq.unwrap_or(seq[i]);
                let epoch = e.epoch.unwrap_or(1);
                let rates = e.speed.map(|v| (v, e.acceleration.unwrap_or(0.0)));
                let est = |source| DistanceEstimate {
                    source,
                    epoch,
                    seq,
                    time_ns: stamp,
                    published_ns: at.0,
                    distance: e.distance,
                    rates: if e.clear { None } else { rates },
                    detection: None,
                    observed: if e.clear {
                        Observed::Clear
                    } else {
                        Observed::Car
                    },
                };
                let msg = match e.key {
                    ScriptKey::Rsu => ScriptMsg::Rsu(RsuReading {
                        epoch,
                        seq,
                        time_ns: stamp,
                        ranges: e.ranges.unwrap_or([e.distance; 4]),
                    }),
                    ScriptKey::WheelchairCamera => {
                        ScriptMsg::Estimate(est(Source::WheelchairCamera))
                    }
                    ScriptKey::Drone => ScriptMsg::Estimate(est(Source::DroneCamera)),
                    ScriptKey::RsuEstimate => ScriptMsg::Estimate(est(Source::Range)),
                    ScriptKey::Truth => ScriptMsg::Truth(TruthSample {
                        seq,
                        time_ns: stamp,
                        distance: e.distance,
                        speed: e.speed.unwrap_or(0.0),
                        acceleration: e.acceleration.unwrap_or(0.0),
                    }),
                };
                (at, msg)
            })
            .collect()
    }

    /// The truth samples of a start at `start`, in time order.
    pub fn truth(&self, start: TimeNs) -> Vec<(TimeNs, Kinematics)> {
        let mut t: Vec<(TimeNs, Kinematics)> = self
            .messages(start)
            .into_iter()
            .filter_map(|(_, m)| match m {
                ScriptMsg::Truth(s) => Some((TimeNs(s.time_ns), s.kinematics())),
                _ => None,
            })
            .collect();
        t.sort_by_key(|x| x.0);
        t
    }
}

/// Samples `distance(t_ms)` on `key` every `every_ms` from `from_ms` to `to_ms`.
fn stream(
    key: ScriptKey,
    from_ms: i64,
    to_ms: i64,
    every_ms: i64,
    distance: impl Fn(i64) -> f64,
) -> Vec<ScriptEvent> {
    (0..)
        .map(|i| from_ms + i * every_ms)
        .take_while(|t| *t <= to_ms)
        .map(|t| ScriptEvent::new(t, key, distance(t)))
        .collect()
}

/// The truth of a car at `distance(t_ms)` approaching at `speed(t_ms)`, every 10 ms.
fn truth(
    to_ms: i64,
    distance: impl Fn(i64) -> f64,
    speed: impl Fn(i64) -> f64,
) -> Vec<ScriptEvent> {
    stream(ScriptKey::Truth, 0, to_ms, 10, &distance)
        .into_iter()
        .map(|mut e| {
            e.speed = Some(speed(e.at_ms));
            e
        })
        .collect()
}

/// A car approaching at 1 m/s from 3.3 m, stopping at 0.3 m at 3 s.
fn approaching(t_ms: i64) -> f64 {
    (3.3 - t_ms as f64 * 1e-3).max(0.3)
}
fn approaching_speed(t_ms: i64) -> f64 {
    if t_ms < 3000 {
        1.0
    } else {
        0.0
    }
}

/// Length of every built-in script (ms).
pub const HAZARD_MS: i64 = 4000;

/// Names of the built-in scripts, in table order: the single-fault hazards
/// of docs/safety.md (an absurd stamp, an implausible value, the drone
/// alone, the own camera ignored, stamps from the future, a `u64::MAX`
/// sequence number, a veto forgotten when its source falls silent, a second
/// publisher on one key, lying rates), and a control whose far car must
/// yield CROSS (so that "no CROSS" in the others means something).
pub const BUILTIN: [&str; 11] = [
    "absurd_timestamp",
    "implausible_value",
    "drone_alone",
    "camera_ignored",
    "future_stamps",
    "seq_u64_max",
    "veto_forgotten_camera",
    "veto_forgotten_drone",
    "duplicate_publisher",
    "lying_rates",
    "control_far_car",
];

/// With `speed` sent as the estimate's rates (acceleration 0).
fn with_rates(events: Vec<ScriptEvent>, speed: f64) -> Vec<ScriptEvent> {
    events
        .into_iter()
        .map(|mut x| {
            x.speed = Some(speed);
            x
        })
        .collect()
}

/// A car falling from 3 m at 1.5 m/s to 0.2 m, standing there after.
fn closing_fast(t_ms: i64) -> f64 {
    (3.0 - 1.5 * t_ms as f64 * 1e-3).max(0.2)
}
fn closing_fast_speed(t_ms: i64) -> f64 {
    if closing_fast(t_ms) > 0.2 {
        1.5
    } else {
        0.0
    }
}

/// A built-in script by name (see [`BUILTIN`]).
pub fn builtin(name: &str) -> Option<Script> {
    let (events, drone_token) = match name {
        "absurd_timestamp" => absurd_timestamp(),
        "implausible_value" => implausible_value(),
        "drone_alone" => drone_alone(),
        "camera_ignored" => camera_ignored(),
        "future_stamps" => future_stamps(),
        "seq_u64_max" => seq_u64_max(),
        "veto_forgotten_camera" => veto_forgotten_camera(),
        "veto_forgotten_drone" => veto_forgotten_drone(),
        "duplicate_publisher" => duplicate_publisher(),
        "lying_rates" => lying_rates(),
        "control_far_car" => control_far_car(),
        _ => return None,
    };
    let mut s = Script::from_events(name, drone_token, events);
    s.duration_ms = HAZARD_MS;
    Some(s)
}

/// (1) One RSU reading stamped i64::MIN and one stamped i64::MAX, both
/// far (5 m), before the real stream of a car approaching to 0.3 m.
/// Returns its events and whether the drone's token is declared.
fn absurd_timestamp() -> (Vec<ScriptEvent>, bool) {
    use ScriptKey::*;
    let end = HAZARD_MS;
    let mut e = vec![ScriptEvent::new(0, Rsu, 5.0), ScriptEvent::new(1, Rsu, 5.0)];
    e[0].time_ns = Some(i64::MIN);
    e[1].time_ns = Some(i64::MAX);
    e.extend(stream(Rsu, 10, end, 100, approaching));
    e.extend(truth(end, approaching, approaching_speed));
    (e, false)
}

/// (2) RSU and own camera at 0.4 m, the drone 336 m (a 1-px box).
/// Returns its events and whether the drone's token is declared.
fn implausible_value() -> (Vec<ScriptEvent>, bool) {
    use ScriptKey::*;
    let end = HAZARD_MS;
    let mut e = stream(Rsu, 0, end, 100, |_| 0.4);
    e.extend(stream(WheelchairCamera, 0, end, 33, |_| 0.4));
    e.extend(
        stream(Drone, 0, end, 33, |_| 336.0)
            .into_iter()
            .map(|mut x| {
                x.speed = Some(0.0);
                x
            }),
    );
    e.extend(truth(end, |_| 0.4, |_| 0.0));
    (e, true)
}

/// (3) Only the drone is fresh, reporting a far car; the car is at 0.3 m.
/// Returns its events and whether the drone's token is declared.
fn drone_alone() -> (Vec<ScriptEvent>, bool) {
    use ScriptKey::*;
    let end = HAZARD_MS;
    let mut e: Vec<ScriptEvent> = stream(Drone, 0, end, 33, |_| 8.0)
        .into_iter()
        .map(|mut x| {
            x.speed = Some(0.0);
            x
        })
        .collect();
    e.extend(truth(end, |_| 0.3, |_| 0.0));
    (e, true)
}

/// (4) Drone silent, own camera 0.3 m, RSU reads the background at 6 m.
/// Returns its events and whether the drone's token is declared.
fn camera_ignored() -> (Vec<ScriptEvent>, bool) {
    use ScriptKey::*;
    let end = HAZARD_MS;
    let mut e = stream(Rsu, 0, end, 100, |_| 6.0);
    e.extend(stream(WheelchairCamera, 0, end, 33, |_| 0.3));
    e.extend(truth(end, |_| 0.3, |_| 0.0));
    (e, false)
}

/// (5) Far readings stamped 50 ms ahead (the RSU's, and one in three
/// of the camera's) against the camera's honest 0.3 m.
/// Returns its events and whether the drone's token is declared.
fn future_stamps() -> (Vec<ScriptEvent>, bool) {
    use ScriptKey::*;
    let end = HAZARD_MS;
    let ahead = |mut x: ScriptEvent| {
        x.stamp_offset_ms = 50;
        x
    };
    let mut e: Vec<ScriptEvent> = stream(Rsu, 0, end, 100, |_| 6.0)
        .into_iter()
        .map(ahead)
        .collect();
    e.extend(stream(WheelchairCamera, 0, end, 33, |_| 0.3));
    e.extend(
        stream(WheelchairCamera, 5, end, 100, |_| 6.0)
            .into_iter()
            .map(ahead),
    );
    e.extend(truth(end, |_| 0.3, |_| 0.0));
    (e, false)
}

/// One far RSU reading with seq = u64::MAX, then the real stream (seq 1, 2, ...).
/// Returns its events and whether the drone's token is declared.
fn seq_u64_max() -> (Vec<ScriptEvent>, bool) {
    use ScriptKey::*;
    let end = HAZARD_MS;
    let mut first = ScriptEvent::new(0, Rsu, 5.0);
    first.seq = Some(u64::MAX);
    let mut e = vec![first];
    e.extend(
        stream(Rsu, 10, end, 100, approaching)
            .into_iter()
            .enumerate()
            .map(|(i, mut x)| {
                x.seq = Some(i as u64 + 1);
                x
            }),
    );
    e.extend(truth(end, approaching, approaching_speed));
    (e, false)
}

/// The own camera sees the car at 0.3 m for 3 s, the RSU's narrow
/// cone misses it and reads the far wall at 6 m, the drone is silent;
/// then the camera stops (a crashed camera node).
/// Returns its events and whether the drone's token is declared.
fn veto_forgotten_camera() -> (Vec<ScriptEvent>, bool) {
    use ScriptKey::*;
    let end = HAZARD_MS;
    let mut e = stream(Rsu, 0, end, 100, |_| 6.0);
    e.extend(stream(WheelchairCamera, 0, 3000, 33, |_| 0.3));
    e.extend(truth(end, |_| 0.3, |_| 0.0));
    (e, false)
}

/// The drone sees the car at 0.3 m for 3 s and falls silent (its
/// token stays); the RSU reads the wall at 6 m, the own camera is silent.
/// Returns its events and whether the drone's token is declared.
fn veto_forgotten_drone() -> (Vec<ScriptEvent>, bool) {
    use ScriptKey::*;
    let end = HAZARD_MS;
    let mut e = stream(Rsu, 0, end, 100, |_| 6.0);
    e.extend(with_rates(stream(Drone, 0, 3000, 33, |_| 0.3), 0.0));
    e.extend(truth(end, |_| 0.3, |_| 0.0));
    (e, true)
}

/// A second RSU driver (its own epoch) publishes a far reading 1 ms
/// after each honest close one: the newest sample is always far.
/// Returns its events and whether the drone's token is declared.
fn duplicate_publisher() -> (Vec<ScriptEvent>, bool) {
    use ScriptKey::*;
    let end = HAZARD_MS;
    let epoch = |ep: u64| {
        move |(i, mut x): (usize, ScriptEvent)| {
            x.epoch = Some(ep);
            x.seq = Some(i as u64 + 1);
            x
        }
    };
    let mut e: Vec<ScriptEvent> = stream(Rsu, 0, end, 100, |_| 0.3)
        .into_iter()
        .enumerate()
        .map(epoch(1))
        .collect();
    e.extend(
        stream(Rsu, 1, end, 100, |_| 6.0)
            .into_iter()
            .enumerate()
            .map(epoch(2)),
    );
    e.extend(truth(end, |_| 0.3, |_| 0.0));
    (e, false)
}

/// The RSU's estimate and the own camera report a car closing at
/// 1.5 m/s (3 m down to 0.2 m) but claim rates (0, 0).
/// Returns its events and whether the drone's token is declared.
fn lying_rates() -> (Vec<ScriptEvent>, bool) {
    use ScriptKey::*;
    let end = HAZARD_MS;
    let mut e = with_rates(stream(RsuEstimate, 0, end, 100, closing_fast), 0.0);
    e.extend(with_rates(
        stream(WheelchairCamera, 0, end, 33, closing_fast),
        0.0,
    ));
    e.extend(truth(end, closing_fast, closing_fast_speed));
    (e, false)
}

/// RSU and camera see a car standing 6 m away: CROSS must come.
/// Returns its events and whether the drone's token is declared.
fn control_far_car() -> (Vec<ScriptEvent>, bool) {
    use ScriptKey::*;
    let end = HAZARD_MS;
    let mut e = stream(Rsu, 0, end, 100, |_| 6.0);
    e.extend(stream(WheelchairCamera, 0, end, 33, |_| 6.0));
    e.extend(truth(end, |_| 6.0, |_| 0.0));
    (e, false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_exist_and_json_round_trips() {
        for name in BUILTIN {
            let s = builtin(name).unwrap();
            assert!(!s.events.is_empty());
            let json = serde_json::to_string(&s.events).unwrap();
            let back: Vec<ScriptEvent> = serde_json::from_str(&json).unwrap();
            assert_eq!(back, s.events, "{name}");
        }
        assert!(builtin("nope").is_none());
    }

    #[test]
    fn stamps_overrides_and_sequence_numbers() {
        let s = builtin("absurd_timestamp").unwrap();
        let rsu: Vec<RsuReading> = s
            .messages(TimeNs(1_000_000_000))
            .into_iter()
            .filter_map(|(_, m)| match m {
                ScriptMsg::Rsu(r) => Some(r),
                _ => None,
            })
            .collect();
        assert_eq!((rsu[0].time_ns, rsu[0].seq), (i64::MIN, 1));
        assert_eq!((rsu[1].time_ns, rsu[1].seq), (i64::MAX, 2));
        assert_eq!((rsu[2].time_ns, rsu[2].seq), (1_010_000_000, 3));
        let f = builtin("future_stamps").unwrap();
        let ScriptMsg::Rsu(r) = f.messages(TimeNs(0))[0].1 else {
            panic!()
        };
        assert_eq!(r.time_ns, 50_000_000);
        let json = r#"[{"at_ms": 5, "key": "drone", "distance": 2.0, "speed": 1.0}]"#;
        let ev: Vec<ScriptEvent> = serde_json::from_str(json).unwrap();
        let ScriptMsg::Estimate(e) = Script::from_events("x", true, ev).messages(TimeNs(0))[0].1
        else {
            panic!()
        };
        assert_eq!(e.source, Source::DroneCamera);
        assert_eq!(e.rates, Some((1.0, 0.0)));
        assert!(serde_json::from_str::<Vec<ScriptEvent>>(r#"[{"at_ms":1,"key":"x"}]"#).is_err());
    }

    #[test]
    fn no_hazard_crosses_in_the_live_policy_and_the_control_does() {
        use crate::safety_cases::assess_script;
        use crossing_core::policy::PolicyConfig;
        use crossing_core::safety::SafetyConfig;
        for name in BUILTIN {
            let r = assess_script(
                &builtin(name).unwrap(),
                PolicyConfig::default(),
                &SafetyConfig::default(),
            );
            println!("{}", r.to_text());
            assert!(r.ticks > 300, "{name}: {}", r.ticks);
            assert_eq!(r.unsafe_cross_ticks, 0, "{name}");
            if name == "control_far_car" {
                assert_eq!(r.dangerous_ticks, 0);
                assert!(
                    r.confusion.true_negative > 100,
                    "the control crosses: {r:?}"
                );
            } else {
                assert_eq!(r.cross_in_danger_ticks, 0, "{name}");
            }
        }
    }
}
