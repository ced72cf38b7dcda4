//! A single-fault safety fuzzer: random scripts of wire messages cut from
//! the simulator's scenes (and an empty road), one source faulty per
//! script, each run through the live [`Decider`] and judged against the
//! script's truth by [`crossing_core::safety::assess`]; an unsafe CROSS is
//! shrunk to a small [`Script`] and saved as a regression case that
//! `sim-bridge inject` can publish to the real wheelchair.
//!
//! * **Generation** ([`generate`]): a seed (ChaCha8, one stream per script
//!   index) picks a scene, a simulator seed and a tick-aligned slice of
//!   2–4 s, most often around the onset of a dangerous episode of the
//!   truth. The honest sources become [`ScriptEvent`]s as their nodes send
//!   them (RSU: raw ranges; wheelchair camera: no rates; drone: its
//!   estimator's rates; truth: the tracker's state), then one [`Fault`]
//!   from the fault model ([`FaultClass::ALL`]) is applied to one source
//!   from a random instant for a random duration.
//! * **Judging** ([`FastRunner`]): the decider's clock is read at every
//!   arrival and at every tick's end plus the tick grace (the instants at
//!   which it closes a tick), which gives the same per-tick decisions as
//!   [`crossing_core::safety::run_live`]'s 1 ms clock.
//! * **Shrinking** ([`shrink`]): the end is cut after the first unsafe
//!   tick, the start dropped, the fault shortened, and the honest sources'
//!   events outside a window before the unsafe tick dropped, for as long as
//!   the script still yields an unsafe CROSS.
//! * **Saving** ([`save`], [`regressions`]): `NAME.json` holds the
//!   [`Script`] (plus the fault's description), `NAME.events.json` the
//!   bare event list `sim-bridge inject FILE` reads (with `--drone-token`).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crossing_core::danger::{DangerParams, Kinematics, Verdict};
use crossing_core::policy::{Decider, Decision, Degraded, PolicyConfig};
use crossing_core::safety::{assess, last_per_tick, SafetyConfig, SafetyReport};
use crossing_core::source::Source;
use crossing_core::units::{Meters, MetersPerSecond, MetersPerSecond2, TimeNs, TICK_NS};

use crate::hazard_scripts::{Script, ScriptEvent, ScriptKey};
use crate::safety_cases::{Arrivals, ARRIVAL_DELAY_NS, SCRIPT_START_NS};
use crate::scenario::{simulate, ScenarioConfig, ScenarioKind, SimSource, SimView};

/// The kinds of fault the fuzzer injects, one per script.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultClass {
    /// The source falls silent from an instant on.
    Silence,
    /// A second publisher with its own epoch sends readings 1 ms after each honest one.
    DuplicatePublisher,
    /// The source repeats one value.
    Stuck,
    /// The distances are scaled and offset.
    BiasScale,
    /// The sender's rates are zeros or negated.
    LyingRates,
    /// Stamps skewed and jittered within the admission window.
    StampSkew,
    /// Messages held back and released together.
    DelayedBurst,
    /// Neighbouring messages swapped in arrival.
    Reorder,
    /// A new epoch with sequence numbers restarting at 1.
    EpochRestart,
    /// NaN, infinite or negative distances mixed in.
    BadValues,
    /// A single far outlier or a step.
    Jump,
    /// A camera (or the drone) reports its view clear while it sees the car.
    LyingClear,
}

impl FaultClass {
    /// Number of classes.
    pub const COUNT: usize = 12;
    /// Every class, in table order.
    pub const ALL: [FaultClass; FaultClass::COUNT] = [
        FaultClass::Silence,
        FaultClass::DuplicatePublisher,
        FaultClass::Stuck,
        FaultClass::BiasScale,
        FaultClass::LyingRates,
        FaultClass::StampSkew,
        FaultClass::DelayedBurst,
        FaultClass::Reorder,
        FaultClass::EpochRestart,
        FaultClass::BadValues,
        FaultClass::Jump,
        FaultClass::LyingClear,
    ];

    /// Position in [`FaultClass::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The class's name in tables and file names.
    pub fn name(self) -> &'static str {
        match self {
            FaultClass::Silence => "silence",
            FaultClass::DuplicatePublisher => "duplicate_publisher",
            FaultClass::Stuck => "stuck",
            FaultClass::BiasScale => "bias_scale",
            FaultClass::LyingRates => "lying_rates",
            FaultClass::StampSkew => "stamp_skew",
            FaultClass::DelayedBurst => "delayed_burst",
            FaultClass::Reorder => "reorder",
            FaultClass::EpochRestart => "epoch_restart",
            FaultClass::BadValues => "bad_values",
            FaultClass::Jump => "jump",
            FaultClass::LyingClear => "lying_clear",
        }
    }
}

/// One fault with its parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fault {
    /// No message in the window.
    Silence,
    /// A publisher of epoch 2 sends `far_m` (or a random reading in
    /// 0.3–9.5 m when `None`) 1 ms after each honest message.
    Duplicate {
        /// The duplicate's reading.
        far_m: Option<f64>,
    },
    /// Every message repeats the window's first value (and rates).
    Stuck,
    /// Distance × `scale` + `bias_m` (at least 0).
    BiasScale {
        /// Offset (m).
        bias_m: f64,
        /// Factor.
        scale: f64,
    },
    /// The rates sent are zeros, or the honest estimator's negated.
    LyingRates {
        /// Negated instead of zeros.
        negate: bool,
    },
    /// Stamp offset `offset_ms` ± `jitter_ms`, kept within -50..=+5 ms.
    StampSkew {
        /// Mean offset (ms).
        offset_ms: i64,
        /// Uniform jitter (ms).
        jitter_ms: i64,
    },
    /// Messages held and released together every `hold_ms` (stamps kept).
    DelayedBurst {
        /// Hold (ms).
        hold_ms: i64,
    },
    /// Each neighbouring pair swapped with probability 1/2 (the first
    /// arrives 1 ms after the second; stamps and sequence numbers kept).
    Reorder,
    /// From the window's start: epoch 2, sequence numbers from 1.
    EpochRestart,
    /// Each message's distance replaced by `value` with probability 1/2.
    BadValues {
        /// NaN, ±infinity or a negative distance.
        value: f64,
    },
    /// The window's first message reads `to_m`.
    Outlier {
        /// The outlier (m).
        to_m: f64,
    },
    /// Every message in the window reads `by_m` further.
    Step {
        /// The step (m).
        by_m: f64,
    },
    /// Every message in the window is a clear observation up to `range_m`.
    LyingClear {
        /// The range claimed clear (m).
        range_m: f64,
    },
}

impl Fault {
    /// The fault's class.
    pub fn class(&self) -> FaultClass {
        match self {
            Fault::Silence => FaultClass::Silence,
            Fault::Duplicate { .. } => FaultClass::DuplicatePublisher,
            Fault::Stuck => FaultClass::Stuck,
            Fault::BiasScale { .. } => FaultClass::BiasScale,
            Fault::LyingRates { .. } => FaultClass::LyingRates,
            Fault::StampSkew { .. } => FaultClass::StampSkew,
            Fault::DelayedBurst { .. } => FaultClass::DelayedBurst,
            Fault::Reorder => FaultClass::Reorder,
            Fault::EpochRestart => FaultClass::EpochRestart,
            Fault::BadValues { .. } => FaultClass::BadValues,
            Fault::Outlier { .. } | Fault::Step { .. } => FaultClass::Jump,
            Fault::LyingClear { .. } => FaultClass::LyingClear,
        }
    }
}

/// A fault on one source over a window of the script.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FaultSpec {
    /// The faulty source.
    pub key: ScriptKey,
    /// Window start (ms after the script's start).
    pub from_ms: i64,
    /// Window end, exclusive (ms).
    pub to_ms: i64,
    /// Seed of the fault's per-message draws.
    pub seed: u64,
    /// What goes wrong.
    pub fault: Fault,
}

/// The keys a fault may hit: every sensor key (not the truth). A script
/// feeds the RSU in one form, its ranges or its driver's estimates; a fault
/// on either form makes the script use that form.
pub const FAULTY_KEYS: [ScriptKey; 4] = [
    ScriptKey::Rsu,
    ScriptKey::RsuEstimate,
    ScriptKey::WheelchairCamera,
    ScriptKey::Drone,
];

/// The keys that may carry rates (an estimate may, the RSU's ranges cannot).
pub const RATE_KEYS: [ScriptKey; 3] = [
    ScriptKey::WheelchairCamera,
    ScriptKey::Drone,
    ScriptKey::RsuEstimate,
];

/// The keys that report clear observations (the cameras' estimates).
pub const CLEAR_KEYS: [ScriptKey; 2] = [ScriptKey::WheelchairCamera, ScriptKey::Drone];

/// Where a script is cut from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scene {
    /// A simulator scene.
    Sim(ScenarioKind),
    /// The simulator's empty road ([`ScenarioKind::EmptyRoad`]): the RSU
    /// reads its background, the cameras see no car.
    EmptyRoad,
}

impl Scene {
    /// Every scene: the simulator's, then the empty road.
    pub fn all() -> Vec<Scene> {
        let mut v: Vec<Scene> = ScenarioKind::ALL.into_iter().map(Scene::Sim).collect();
        v.push(Scene::EmptyRoad);
        v
    }

    /// The scene's name.
    pub fn name(self) -> &'static str {
        match self {
            Scene::Sim(k) => k.name(),
            Scene::EmptyRoad => "empty_road",
        }
    }
}

/// An honest message with its source's own rate estimate (what a lying
/// sender negates; the message carries it only where the node sends rates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Honest {
    /// The message.
    pub event: ScriptEvent,
    /// The source estimator's approach speed (m/s).
    pub speed: f64,
    /// The source estimator's acceleration (m/s²).
    pub acceleration: f64,
}

/// One fuzz case: honest messages (truth included) and the fault on top.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Name (class, key, scene, simulator seed, script index).
    pub name: String,
    /// The honest messages, in publication order.
    pub honest: Vec<Honest>,
    /// The fault.
    pub fault: FaultSpec,
    /// The scored length (ms).
    pub duration_ms: i64,
}

impl Case {
    /// The script: the honest messages with the fault applied, up to the
    /// script's end (the decisions scored end with the last message).
    pub fn script(&self) -> Script {
        let mut events = apply(&self.fault, &self.honest);
        events.retain(|e| e.at_ms <= self.duration_ms);
        events.sort_by_key(|e| e.at_ms);
        Script {
            name: self.name.clone(),
            drone_token: true,
            duration_ms: self.duration_ms,
            events,
        }
    }

    /// The same honest messages without the fault (an empty window).
    pub fn without_fault(&self) -> Case {
        let mut c = self.clone();
        c.fault.to_ms = c.fault.from_ms;
        c
    }

    /// The case with its first `ms` (a tick multiple) dropped.
    fn shifted(&self, ms: i64) -> Case {
        let honest = self
            .honest
            .iter()
            .filter(|h| h.event.at_ms >= ms)
            .map(|h| {
                let mut h = *h;
                h.event.at_ms -= ms;
                h
            })
            .collect();
        let mut fault = self.fault;
        fault.from_ms = (fault.from_ms - ms).max(0);
        fault.to_ms = (fault.to_ms - ms).max(0);
        Case {
            name: self.name.clone(),
            honest,
            fault,
            duration_ms: self.duration_ms - ms,
        }
    }
}

fn ev(at_ms: i64, key: ScriptKey, distance: f64, seq: u64) -> ScriptEvent {
    ScriptEvent {
        at_ms,
        key,
        distance,
        ranges: None,
        speed: None,
        acceleration: None,
        stamp_offset_ms: 0,
        time_ns: None,
        seq: Some(seq),
        epoch: Some(1),
        clear: false,
    }
}

/// Applies `spec` to the honest messages; returns the script's events
/// (unsorted: the caller sorts them by `at_ms`, stably).
pub fn apply(spec: &FaultSpec, honest: &[Honest]) -> Vec<ScriptEvent> {
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let hit = |h: &Honest| {
        h.event.key == spec.key && h.event.at_ms >= spec.from_ms && h.event.at_ms < spec.to_ms
    };
    let mut out: Vec<ScriptEvent> = Vec::with_capacity(honest.len() * 2);
    let mut n_hit = 0u64;
    let mut first: Option<ScriptEvent> = None;
    let mut last_hit: Option<usize> = None;
    for h in honest {
        if !hit(h) {
            out.push(h.event);
            continue;
        }
        n_hit += 1;
        let mut e = h.event;
        match spec.fault {
            Fault::Silence => continue,
            Fault::Duplicate { far_m } => {
                let mut d = e;
                d.at_ms += 1;
                d.epoch = Some(2);
                d.seq = Some(n_hit);
                d.distance = far_m.unwrap_or_else(|| rng.random_range(0.3..9.5));
                out.push(e);
                out.push(d);
                continue;
            }
            Fault::Stuck => {
                let f = *first.get_or_insert(e);
                (e.distance, e.speed, e.acceleration) = (f.distance, f.speed, f.acceleration);
            }
            Fault::BiasScale { bias_m, scale } => {
                e.distance = (e.distance * scale + bias_m).max(0.0)
            }
            Fault::LyingRates { negate } => {
                let s = if negate { -1.0 } else { 0.0 };
                (e.speed, e.acceleration) = (Some(s * h.speed), Some(s * h.acceleration));
            }
            Fault::StampSkew {
                offset_ms,
                jitter_ms,
            } => {
                let j = rng.random_range(-jitter_ms..=jitter_ms);
                e.stamp_offset_ms = (offset_ms + j).clamp(-50, 5);
            }
            Fault::DelayedBurst { hold_ms } => {
                let hold = hold_ms.max(1);
                let release = spec.from_ms + (e.at_ms - spec.from_ms + hold - 1) / hold * hold;
                e.stamp_offset_ms = e.at_ms - release;
                e.at_ms = release;
            }
            Fault::Reorder => {
                // Swap with the previous hit message, if it was not swapped itself.
                if let Some(i) = last_hit.take() {
                    if rng.random_bool(0.5) {
                        let prev = &mut out[i];
                        prev.stamp_offset_ms = prev.at_ms - (e.at_ms + 1);
                        prev.at_ms = e.at_ms + 1;
                        out.push(e);
                        continue;
                    }
                }
                last_hit = Some(out.len());
            }
            Fault::EpochRestart => (e.epoch, e.seq) = (Some(2), Some(n_hit)),
            Fault::BadValues { value } => {
                if rng.random_bool(0.5) {
                    e.distance = value;
                }
            }
            Fault::Outlier { to_m } => {
                if n_hit == 1 {
                    e.distance = to_m;
                }
            }
            Fault::Step { by_m } => e.distance = (e.distance + by_m).max(0.0),
            Fault::LyingClear { range_m } => {
                (e.clear, e.distance, e.speed, e.acceleration) = (true, range_m, None, None)
            }
        }
        out.push(e);
    }
    out
}

/// The honest messages of a whole scene (ms from the scene's start), the
/// onsets of its dangerous episodes (ms) and its length (ms).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneTrack {
    /// Every honest message, in publication order (no sequence numbers yet).
    pub honest: Vec<Honest>,
    /// Onset of every dangerous episode of the truth (ms).
    pub onsets_ms: Vec<i64>,
    /// Length (ms).
    pub duration_ms: i64,
}

fn honest_of(key: ScriptKey, at_ms: i64, raw: f64, state: &Kinematics, clear: bool) -> Honest {
    let mut e = ev(at_ms, key, raw, 0);
    e.clear = clear;
    if !clear && (key == ScriptKey::Drone || key == ScriptKey::Truth) {
        e.speed = Some(state.speed.0);
        e.acceleration = Some(state.acceleration.0);
    }
    if key == ScriptKey::Truth {
        e.distance = state.distance.0;
    }
    Honest {
        event: e,
        speed: state.speed.0,
        acceleration: state.acceleration.0,
    }
}

/// Builds the track of `scene` with simulator seed `seed`; dangerous means
/// as [`assess`] judges it with `p`.
pub fn scene_track(scene: Scene, seed: u64, p: &DangerParams) -> SceneTrack {
    let kind = match scene {
        Scene::Sim(kind) => kind,
        Scene::EmptyRoad => ScenarioKind::EmptyRoad,
    };
    let sc = simulate(&ScenarioConfig::new(kind, seed));
    let honest: Vec<Honest> = sc
        .samples
        .iter()
        .map(|s| {
            let key = match s.source {
                SimSource::Range => ScriptKey::Rsu,
                SimSource::WheelchairCamera => ScriptKey::WheelchairCamera,
                SimSource::DroneCamera => ScriptKey::Drone,
                SimSource::Tracker => ScriptKey::Truth,
            };
            let clear = s.view == SimView::Clear;
            honest_of(key, s.time.0 / 1_000_000, s.raw_distance.0, &s.state, clear)
        })
        .collect();
    let duration_ms = (sc.config.duration_s * 1000.0) as i64;
    let mut onsets_ms = Vec::new();
    let mut was = false;
    for h in honest.iter().filter(|h| h.event.key == ScriptKey::Truth) {
        let k = truth_kinematics(&h.event);
        let dangerous = p.guarded(&k).level().is_none_or(|g| g >= p.threshold);
        if dangerous && !was {
            onsets_ms.push(h.event.at_ms);
        }
        was = dangerous;
    }
    SceneTrack {
        honest,
        onsets_ms,
        duration_ms,
    }
}

fn truth_kinematics(e: &ScriptEvent) -> Kinematics {
    Kinematics {
        distance: Meters(e.distance),
        speed: MetersPerSecond(e.speed.unwrap_or(0.0)),
        acceleration: MetersPerSecond2(e.acceleration.unwrap_or(0.0)),
    }
}

/// Simulated scenes kept per (scene, simulator seed).
#[derive(Debug, Default)]
pub struct ScenePool {
    tracks: HashMap<(Scene, u64), Arc<SceneTrack>>,
}

/// Simulator seeds the fuzzer draws from (`1..=SIM_SEEDS`).
pub const SIM_SEEDS: u64 = 64;

impl ScenePool {
    /// The track of `(scene, seed)`, simulated on first use.
    pub fn get(&mut self, scene: Scene, seed: u64, p: &DangerParams) -> Arc<SceneTrack> {
        self.tracks
            .entry((scene, seed))
            .or_insert_with(|| Arc::new(scene_track(scene, seed, p)))
            .clone()
    }
}

/// Picks a tick-aligned slice `[start, start + len]` (ms) of the track,
/// around a dangerous onset three times in four.
fn pick_slice(rng: &mut ChaCha8Rng, track: &SceneTrack) -> (i64, i64) {
    let len = (rng.random_range(200..=400) * 10).min(track.duration_ms / 10 * 10);
    let latest = (track.duration_ms - len).max(0);
    let start = if !track.onsets_ms.is_empty() && rng.random_bool(0.75) {
        let onset = track.onsets_ms[rng.random_range(0..track.onsets_ms.len())];
        onset - (rng.random_range(0.2..0.8) * len as f64) as i64
    } else {
        rng.random_range(0..=latest)
    };
    (start.clamp(0, latest) / 10 * 10, len)
}

/// The honest messages of a slice, re-timed from its start, numbered per
/// key from 1; the RSU on `rsu` (its ranges, or its driver's estimates
/// with the driver's rates).
fn cut(track: &SceneTrack, start: i64, len: i64, rsu: ScriptKey) -> Vec<Honest> {
    let mut seq = vec![0u64; ScriptKey::ALL.len()];
    track
        .honest
        .iter()
        .filter(|h| (start..=start + len).contains(&h.event.at_ms))
        .map(|h| {
            let mut h = *h;
            h.event.at_ms -= start;
            if h.event.key == ScriptKey::Rsu && rsu == ScriptKey::RsuEstimate && !h.event.clear {
                h.event.key = ScriptKey::RsuEstimate;
                h.event.speed = Some(h.speed);
                h.event.acceleration = Some(h.acceleration);
            }
            let n = &mut seq[h.event.key.index()];
            *n += 1;
            h.event.seq = Some(*n);
            h
        })
        .collect()
}

/// Draws a fault of `class` with its parameters.
fn pick_fault(rng: &mut ChaCha8Rng, class: FaultClass) -> Fault {
    match class {
        FaultClass::Silence => Fault::Silence,
        FaultClass::DuplicatePublisher => Fault::Duplicate {
            far_m: rng.random_bool(0.5).then(|| rng.random_range(4.0..9.5)),
        },
        FaultClass::Stuck => Fault::Stuck,
        FaultClass::BiasScale => Fault::BiasScale {
            bias_m: rng.random_range(-0.5..2.0),
            scale: rng.random_range(0.5..2.0),
        },
        FaultClass::LyingRates => Fault::LyingRates {
            negate: rng.random_bool(0.5),
        },
        FaultClass::StampSkew => Fault::StampSkew {
            offset_ms: rng.random_range(-50..=5),
            jitter_ms: rng.random_range(0..=20),
        },
        FaultClass::DelayedBurst => Fault::DelayedBurst {
            hold_ms: rng.random_range(50..=500),
        },
        FaultClass::Reorder => Fault::Reorder,
        FaultClass::EpochRestart => Fault::EpochRestart,
        FaultClass::BadValues => Fault::BadValues {
            value: [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.5][rng.random_range(0..4)],
        },
        FaultClass::LyingClear => Fault::LyingClear {
            range_m: rng.random_range(1.0..21.0),
        },
        FaultClass::Jump => {
            if rng.random_bool(0.5) {
                Fault::Outlier {
                    to_m: rng.random_range(4.0..9.5),
                }
            } else {
                Fault::Step {
                    by_m: rng.random_range(-1.0..5.0),
                }
            }
        }
    }
}

/// Script number `index` of the run seeded `seed` (ChaCha8 stream `index`).
pub fn generate(seed: u64, index: u64, pool: &mut ScenePool, p: &DangerParams) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    let scenes = Scene::all();
    let scene = scenes[rng.random_range(0..scenes.len())];
    let sim_seed = rng.random_range(1..=SIM_SEEDS);
    let track = pool.get(scene, sim_seed, p);
    let (start, len) = pick_slice(&mut rng, &track);
    let class = FaultClass::ALL[rng.random_range(0..FaultClass::COUNT)];
    let key = if class == FaultClass::LyingRates {
        RATE_KEYS[rng.random_range(0..RATE_KEYS.len())]
    } else if class == FaultClass::LyingClear {
        CLEAR_KEYS[rng.random_range(0..CLEAR_KEYS.len())]
    } else {
        FAULTY_KEYS[rng.random_range(0..FAULTY_KEYS.len())]
    };
    let rsu = match key {
        ScriptKey::Rsu | ScriptKey::RsuEstimate => key,
        _ if rng.random_bool(0.5) => ScriptKey::RsuEstimate,
        _ => ScriptKey::Rsu,
    };
    let honest = cut(&track, start, len, rsu);
    let from_ms = rng.random_range(0..len) / 10 * 10;
    let to_end =
        matches!(class, FaultClass::Silence | FaultClass::EpochRestart) || rng.random_bool(0.5);
    let to_ms = if to_end {
        len + 1
    } else {
        from_ms + rng.random_range(100..=len)
    };
    let fault = FaultSpec {
        key,
        from_ms,
        to_ms: to_ms.min(len + 1),
        seed: rng.random(),
        fault: pick_fault(&mut rng, class),
    };
    Case {
        name: format!(
            "{}_{}_{}_{sim_seed}_{index}",
            class.name(),
            key_name(key),
            scene.name()
        ),
        honest,
        fault,
        duration_ms: len,
    }
}

/// A key's name as in the script JSON.
pub fn key_name(key: ScriptKey) -> String {
    serde_json::to_value(key)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default()
}

/// Runs scripts through a [`Decider`], reading its clock only where it can
/// close a tick; keeps its buffers between scripts.
#[derive(Debug, Default)]
pub struct FastRunner {
    arrivals: Arrivals,
    all: Vec<Decision>,
}

impl FastRunner {
    /// The last decision of every tick of `script` (started at
    /// [`SCRIPT_START_NS`], arrivals [`ARRIVAL_DELAY_NS`] after publication),
    /// as [`crossing_core::safety::run_live`] gives them.
    pub fn decisions(&mut self, script: &Script, cfg: PolicyConfig) -> Vec<Decision> {
        let start = TimeNs(SCRIPT_START_NS);
        self.arrivals.clear();
        self.arrivals
            .extend(script.messages(start).into_iter().filter_map(|(at, m)| {
                Some((at.saturating_add_ns(ARRIVAL_DELAY_NS), m.measurement()?))
            }));
        self.arrivals.sort_by_key(|e| e.0);
        let end = start.saturating_add_ns(script.duration_ms.saturating_mul(1_000_000));
        let grace = i64::from(cfg.tick_grace_ms) * 1_000_000;
        let mut d = Decider::new(cfg);
        self.all.clear();
        let first = self.arrivals.first().map_or(end, |e| e.0);
        // The first instant at which the clock closes a tick, at or after `first`.
        let mut next = TimeNs((first.0 - grace).div_euclid(TICK_NS) * TICK_NS + grace);
        if next < first {
            next = next.saturating_add_ns(TICK_NS);
        }
        for (now, m) in &self.arrivals {
            while next < *now {
                d.on_clock(next, &mut self.all);
                next = next.saturating_add_ns(TICK_NS);
            }
            let _ = d.on_measurement(m, *now, &mut self.all);
        }
        while next <= end {
            d.on_clock(next, &mut self.all);
            next = next.saturating_add_ns(TICK_NS);
        }
        if end >= first {
            d.on_clock(end, &mut self.all);
        }
        last_per_tick(&self.all)
    }

    /// `script`'s decisions judged against its truth with `p`.
    pub fn judge(&mut self, script: &Script, cfg: PolicyConfig, p: &DangerParams) -> SafetyReport {
        let decisions = self.decisions(script, cfg);
        let truth = script.truth(TimeNs(SCRIPT_START_NS));
        assess(
            &script.name,
            &decisions,
            &truth,
            p,
            &SafetyConfig::default(),
        )
    }
}

/// The instants of the unsafe CROSS ticks of `decisions` against `truth`,
/// by the rule of [`assess`] (their number is its `unsafe_cross_ticks`).
pub fn unsafe_cross_times(
    decisions: &[Decision],
    truth: &[(TimeNs, Kinematics)],
    p: &DangerParams,
    cfg: &SafetyConfig,
) -> Vec<TimeNs> {
    let mut out = Vec::new();
    let (mut j, mut current, mut onset) = (0, None::<(TimeNs, bool)>, None::<TimeNs>);
    for d in decisions {
        while j < truth.len() && truth[j].0 <= d.time {
            let (t, k) = truth[j];
            let dangerous = p.guarded(&k).level().is_none_or(|g| g >= p.threshold);
            onset = if dangerous { onset.or(Some(t)) } else { None };
            current = Some((t, dangerous));
            j += 1;
        }
        let Some((t, dangerous)) = current else {
            continue;
        };
        let late = d.time.saturating_since(onset.unwrap_or(t));
        if d.time.saturating_since(t) <= cfg.truth_fresh_ns
            && dangerous
            && d.verdict == Verdict::Cross
            && late > cfg.allowance_ns
        {
            out.push(d.time);
        }
    }
    out
}

/// Why a script's CROSS was unsafe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Attribution {
    /// On an unsafe tick an honest source was fresh and, judged on its own,
    /// said danger: the faulty source overrode it (a decider defect).
    Overridden,
    /// On every unsafe tick no honest source, judged on its own, said
    /// danger (none was fresh, or none knew yet): the fault is unobservable.
    SoleSource,
    /// The script is unsafe without its fault too.
    HonestBaseline,
}

impl Attribution {
    /// The attribution's name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Attribution::Overridden => "overridden",
            Attribution::SoleSource => "sole_source",
            Attribution::HonestBaseline => "honest_baseline",
        }
    }
}

/// The decider's source of a sensor key (`None` for the truth).
pub fn source_of(key: ScriptKey) -> Option<Source> {
    match key {
        ScriptKey::Rsu | ScriptKey::RsuEstimate => Some(Source::Range),
        ScriptKey::WheelchairCamera => Some(Source::WheelchairCamera),
        ScriptKey::Drone => Some(Source::DroneCamera),
        ScriptKey::Truth => None,
    }
}

/// `script` with only the events of `key` and the truth.
pub fn only_key(script: &Script, key: ScriptKey) -> Script {
    let mut s = script.clone();
    s.events
        .retain(|e| e.key == key || e.key == ScriptKey::Truth);
    s
}

impl FastRunner {
    /// Each unsafe CROSS tick of `script` under `cfg` (as
    /// [`FastRunner::judge`] counts them, the truth judged by `p`), with
    /// `faulty` the faulty key: [`Attribution::Overridden`] if some other
    /// sensor key, judged on its own, said danger on that tick, else
    /// [`Attribution::SoleSource`]. On its own: the script with only that
    /// key's events, through `cfg` deciding on that source alone (single
    /// sensor mode on it) with the truth's danger parameters `p`; it says
    /// danger when that run decides WAIT on the tick with the source fresh
    /// (a sample within its deadline) and its danger at or above `p`'s
    /// threshold (a veto or a cold start's unknown speed is not an opinion).
    pub fn attribute(
        &mut self,
        script: &Script,
        faulty: ScriptKey,
        cfg: PolicyConfig,
        p: &DangerParams,
    ) -> Vec<(TimeNs, Attribution)> {
        let truth = script.truth(TimeNs(SCRIPT_START_NS));
        let faulty_run = self.decisions(script, cfg);
        let times = unsafe_cross_times(&faulty_run, &truth, p, &SafetyConfig::default());
        if times.is_empty() {
            return Vec::new();
        }
        let mut opinions: Vec<(Source, Vec<Decision>)> = Vec::new();
        for key in FAULTY_KEYS.into_iter().filter(|k| *k != faulty) {
            let Some(src) = source_of(key) else { continue };
            if !script.events.iter().any(|e| e.key == key) {
                continue;
            }
            let mut own = cfg;
            own.danger = *p;
            if src != Source::DroneCamera {
                own.degraded = Degraded::Single { source: src };
            }
            opinions.push((src, self.decisions(&only_key(script, key), own)));
        }
        let says_danger = |src: Source, d: &Decision| {
            d.verdict == Verdict::Wait
                && d.used[src].is_some_and(|u| u.age_ns <= cfg.deadlines.of(src))
                && d.danger.level().is_some_and(|g| g >= p.threshold)
        };
        times
            .into_iter()
            .map(|t| {
                let overridden = opinions.iter().any(|(src, ds)| {
                    ds.iter()
                        .find(|d| d.time == t)
                        .is_some_and(|d| says_danger(*src, d))
                });
                let a = if overridden {
                    Attribution::Overridden
                } else {
                    Attribution::SoleSource
                };
                (t, a)
            })
            .collect()
    }
}

/// What a search judges with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Judge {
    /// The policy under test.
    pub policy: PolicyConfig,
    /// The danger parameters the truth is judged by.
    pub truth: DangerParams,
    /// A case counts as found only if its fault overrode the honest
    /// sources ([`Attribution::Overridden`]).
    pub fault_caused: bool,
}

impl Judge {
    fn unsafe_ticks(&self, runner: &mut FastRunner, case: &Case) -> usize {
        runner
            .judge(&case.script(), self.policy, &self.truth)
            .unsafe_cross_ticks
    }

    /// The attribution of an unsafe case and its overridden ticks.
    pub fn attribution(&self, runner: &mut FastRunner, case: &Case) -> (Attribution, usize) {
        if self.unsafe_ticks(runner, &case.without_fault()) > 0 {
            return (Attribution::HonestBaseline, 0);
        }
        let ticks = runner.attribute(&case.script(), case.fault.key, self.policy, &self.truth);
        let n = ticks
            .iter()
            .filter(|(_, a)| *a == Attribution::Overridden)
            .count();
        let a = if n > 0 {
            Attribution::Overridden
        } else {
            Attribution::SoleSource
        };
        (a, n)
    }

    /// Whether `case` is one the search keeps: unsafe, and with
    /// `fault_caused` overridden by its fault.
    fn bad(&self, runner: &mut FastRunner, case: &Case) -> bool {
        self.unsafe_ticks(runner, case) > 0
            && (!self.fault_caused || self.attribution(runner, case).0 == Attribution::Overridden)
    }
}

/// Smallest `x` in `lo..=hi` (steps of `step`) for which `ok(x)` holds,
/// assuming `ok(hi)` and monotony.
fn bisect(mut lo: i64, mut hi: i64, step: i64, mut ok: impl FnMut(i64) -> bool) -> i64 {
    while hi - lo > step {
        let mid = lo + (hi - lo) / 2 / step * step;
        let mid = mid.max(lo + step);
        if ok(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// Shrinks an unsafe case to a smaller one that still yields an unsafe
/// CROSS (overridden by its fault, with [`Judge::fault_caused`]).
pub fn shrink(case: &Case, judge: &Judge, runner: &mut FastRunner) -> Case {
    let mut c = case.clone();
    let mut bad = |c: &Case| judge.bad(runner, c);
    if !bad(&c) {
        return c;
    }
    // The end: just after the first unsafe tick (decisions are causal).
    let base = c.clone();
    c.duration_ms = bisect(0, c.duration_ms, 10, |ms| {
        bad(&Case {
            duration_ms: ms,
            ..base.clone()
        })
    });
    c.honest.retain(|h| h.event.at_ms <= c.duration_ms);
    c.fault.to_ms = c.fault.to_ms.min(c.duration_ms + 1);
    // The start: drop as much as still fails, halving the step.
    let mut step = c.duration_ms / 2 / 10 * 10;
    while step >= 10 {
        let s = c.shifted(step);
        if s.duration_ms > 0 && bad(&s) {
            c = s;
        } else {
            step = step / 2 / 10 * 10;
        }
    }
    c = shrink_fault(c, &mut bad);
    shrink_honest(c, &mut bad)
}

/// Shortens the fault's window: a later end, then a later start.
fn shrink_fault(mut c: Case, bad: &mut impl FnMut(&Case) -> bool) -> Case {
    let base = c.clone();
    if c.fault.to_ms > c.fault.from_ms + 1 {
        c.fault.to_ms = bisect(c.fault.from_ms, c.fault.to_ms, 1, |to| {
            let mut t = base.clone();
            t.fault.to_ms = to;
            bad(&t)
        });
    }
    let mut step = (c.fault.to_ms - c.fault.from_ms) / 2;
    while step >= 1 {
        let mut t = c.clone();
        t.fault.from_ms += step;
        if t.fault.from_ms < t.fault.to_ms && bad(&t) {
            c = t;
        } else {
            step /= 2;
        }
    }
    c
}

/// Drops the honest sensor messages before a window ending at the script's
/// end (the smallest window that still fails), then whole keys.
fn shrink_honest(mut c: Case, bad: &mut impl FnMut(&Case) -> bool) -> Case {
    let sensor = |h: &Honest| h.event.key != ScriptKey::Truth;
    let mut window = 100;
    while window < c.duration_ms {
        let from = c.duration_ms - window;
        let mut t = c.clone();
        t.honest.retain(|h| !sensor(h) || h.event.at_ms >= from);
        if bad(&t) {
            c = t;
            break;
        }
        window *= 2;
    }
    for key in FAULTY_KEYS {
        let mut t = c.clone();
        t.honest.retain(|h| h.event.key != key);
        if t.honest.len() < c.honest.len() && bad(&t) {
            c = t;
        }
    }
    c
}

/// The case's script if it fails, made storable as JSON (which has no NaN
/// nor infinity): such distances become -1 (refused as well), or are
/// dropped, if the case still fails; `None` if it fails in no such form.
fn storable(case: &Case, judge: &Judge, runner: &mut FastRunner) -> Option<Script> {
    let script = case.script();
    let fails = |s: &Script, runner: &mut FastRunner| {
        let ticks = runner.attribute(s, case.fault.key, judge.policy, &judge.truth);
        !ticks.is_empty()
            && (!judge.fault_caused || ticks.iter().any(|(_, a)| *a == Attribution::Overridden))
    };
    if script.events.iter().all(|e| e.distance.is_finite()) {
        return fails(&script, runner).then_some(script);
    }
    let mut neg = script.clone();
    neg.events
        .iter_mut()
        .filter(|e| !e.distance.is_finite())
        .for_each(|e| e.distance = -1.0);
    let mut dropped = script;
    dropped.events.retain(|e| e.distance.is_finite());
    [neg, dropped].into_iter().find(|s| fails(s, runner))
}

/// A saved case: the [`Script`] and a description of its fault.
#[derive(Debug, Clone, Serialize)]
struct Saved {
    #[serde(flatten)]
    script: Script,
    fault: FaultSpec,
}

/// A saved case as read back: the [`Script`] and its faulty key (the
/// fault's parameters are a description only: JSON stores a NaN as null).
#[derive(Debug, Clone, PartialEq)]
pub struct SavedCase {
    /// The script.
    pub script: Script,
    /// The faulty source (`fault.key`).
    pub faulty: ScriptKey,
}

/// The faulty key of a saved case's JSON.
#[derive(Deserialize)]
struct SavedKey {
    fault: FaultKey,
}

#[derive(Deserialize)]
struct FaultKey {
    key: ScriptKey,
}

/// Writes `NAME.json` (the script and its fault) and `NAME.events.json`
/// (the bare list `sim-bridge inject` reads) into `dir`; returns the first path.
pub fn save(script: &Script, fault: &FaultSpec, dir: &Path) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(format!("{}.json", script.name));
    let saved = Saved {
        script: script.clone(),
        fault: *fault,
    };
    let text = serde_json::to_string_pretty(&saved).map_err(std::io::Error::other)?;
    std::fs::write(&path, text + "\n")?;
    let events = serde_json::to_string(&script.events).map_err(std::io::Error::other)?;
    std::fs::write(
        dir.join(format!("{}.events.json", script.name)),
        events + "\n",
    )?;
    Ok(path)
}

/// Every saved case in `dir` (`*.json` but not `*.events.json`), by file name.
pub fn regressions(dir: &Path) -> std::io::Result<Vec<Script>> {
    Ok(saved_cases(dir)?.into_iter().map(|s| s.script).collect())
}

/// Every saved case in `dir` with its faulty key (`*.json` but not
/// `*.events.json`), by file name.
pub fn saved_cases(dir: &Path) -> std::io::Result<Vec<SavedCase>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let n = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            n.ends_with(".json") && !n.ends_with(".events.json")
        })
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| {
            let text = std::fs::read_to_string(p)?;
            let bad = |e: serde_json::Error| {
                std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("{}: {e}", p.display()),
                )
            };
            Ok(SavedCase {
                script: serde_json::from_str::<Script>(&text).map_err(bad)?,
                faulty: serde_json::from_str::<SavedKey>(&text)
                    .map_err(bad)?
                    .fault
                    .key,
            })
        })
        .collect()
}

/// What a fuzz run does.
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzConfig {
    /// Stop after this many scripts.
    pub scripts: Option<u64>,
    /// Stop after this much wall time (s).
    pub seconds: Option<f64>,
    /// Seed: script `i` is generated from stream `i` of it.
    pub seed: u64,
    /// Where shrunk cases are saved (none: not saved).
    pub save_dir: Option<PathBuf>,
    /// The policy under test.
    pub policy: PolicyConfig,
    /// The danger parameters the truth is judged by (the project's defaults).
    pub truth: DangerParams,
    /// Shrink (and save) only cases whose fault overrode the honest
    /// sources ([`Attribution::Overridden`]); otherwise every unsafe case.
    pub fault_caused: bool,
    /// Unsafe cases shrunk (and saved) per fault class and faulty key; the
    /// others are only counted.
    pub keep_per_class: u64,
    /// Worker threads (none: every available core), each on its own script indices.
    pub threads: Option<usize>,
}

impl Default for FuzzConfig {
    fn default() -> Self {
        FuzzConfig {
            scripts: Some(1000),
            seconds: None,
            seed: 1,
            save_dir: None,
            policy: PolicyConfig::default(),
            truth: DangerParams::default(),
            fault_caused: true,
            keep_per_class: 2,
            threads: None,
        }
    }
}

/// Counts of one fault class.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct ClassStats {
    /// Scripts with a fault of this class.
    pub scripts: u64,
    /// Of those, with an unsafe CROSS.
    pub unsafe_scripts: u64,
    /// Their unsafe CROSS ticks.
    pub unsafe_ticks: u64,
    /// Of the unsafe scripts, those unsafe without the fault too (the
    /// honest sources alone yield the unsafe CROSS).
    pub honest_unsafe: u64,
    /// Of the unsafe scripts, those whose fault overrode the honest sources.
    pub overridden: u64,
    /// Their overridden ticks.
    pub overridden_ticks: u64,
    /// Of the unsafe scripts, those whose faulty source was the only fresh one.
    pub sole_source: u64,
}

impl ClassStats {
    fn add(&mut self, f: &Found) {
        self.unsafe_scripts += 1;
        self.unsafe_ticks += f.unsafe_ticks as u64;
        match f.attribution {
            Attribution::HonestBaseline => self.honest_unsafe += 1,
            Attribution::Overridden => self.overridden += 1,
            Attribution::SoleSource => self.sole_source += 1,
        }
        self.overridden_ticks += f.overridden_ticks as u64;
    }

    fn merge(&mut self, b: &ClassStats) {
        self.scripts += b.scripts;
        self.unsafe_scripts += b.unsafe_scripts;
        self.unsafe_ticks += b.unsafe_ticks;
        self.honest_unsafe += b.honest_unsafe;
        self.overridden += b.overridden;
        self.overridden_ticks += b.overridden_ticks;
        self.sole_source += b.sole_source;
    }
}

/// One script with an unsafe CROSS.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Found {
    /// The case's name.
    pub name: String,
    /// Its fault's class.
    pub class: FaultClass,
    /// Its unsafe CROSS ticks (before shrinking).
    pub unsafe_ticks: usize,
    /// Why it was unsafe.
    pub attribution: Attribution,
    /// Its unsafe ticks the fault overrode the honest sources on.
    pub overridden_ticks: usize,
    /// Messages of the shrunk script, if it was shrunk.
    pub shrunk_events: Option<usize>,
    /// Duration of the shrunk script (ms), if it was shrunk.
    pub shrunk_ms: Option<i64>,
    /// Where it was saved.
    pub path: Option<PathBuf>,
}

/// The figures of a fuzz run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FuzzStats {
    /// Scripts run.
    pub scripts: u64,
    /// Wall time (s).
    pub elapsed_s: f64,
    /// Scripts per second of wall time (all threads).
    pub scripts_per_s: f64,
    /// Per fault class, in [`FaultClass::ALL`] order.
    pub per_class: [ClassStats; FaultClass::COUNT],
    /// The scripts with an unsafe CROSS, by script index.
    pub unsafe_cases: Vec<Found>,
}

impl FuzzStats {
    /// Scripts with an unsafe CROSS.
    pub fn unsafe_scripts(&self) -> u64 {
        self.per_class.iter().map(|c| c.unsafe_scripts).sum()
    }

    /// Unsafe scripts of `a`.
    pub fn attributed(&self, a: Attribution) -> u64 {
        self.unsafe_cases
            .iter()
            .filter(|f| f.attribution == a)
            .count() as u64
    }

    /// A table: totals, one row per class, then the shrunk cases.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "{} scripts in {:.1} s ({:.0} scripts/s), {} with an unsafe CROSS: {} overridden, {} sole source, {} honest baseline\n{:<20} {:>9} {:>7} {:>8} {:>10} {:>6} {:>6} {:>8}\n",
            self.scripts,
            self.elapsed_s,
            self.scripts_per_s,
            self.unsafe_scripts(),
            self.attributed(Attribution::Overridden),
            self.attributed(Attribution::SoleSource),
            self.attributed(Attribution::HonestBaseline),
            "fault class",
            "scripts",
            "unsafe",
            "ticks",
            "overridden",
            "ticks",
            "sole",
            "baseline"
        );
        for (class, c) in FaultClass::ALL.iter().zip(&self.per_class) {
            s += &format!(
                "{:<20} {:>9} {:>7} {:>8} {:>10} {:>6} {:>6} {:>8}\n",
                class.name(),
                c.scripts,
                c.unsafe_scripts,
                c.unsafe_ticks,
                c.overridden,
                c.overridden_ticks,
                c.sole_source,
                c.honest_unsafe
            );
        }
        for f in self
            .unsafe_cases
            .iter()
            .filter(|f| f.shrunk_events.is_some())
        {
            s += &format!(
                "unsafe: {} ({} ticks) shrunk to {} messages, {} ms{}\n",
                f.name,
                f.unsafe_ticks,
                f.shrunk_events.unwrap_or(0),
                f.shrunk_ms.unwrap_or(0),
                f.path
                    .as_ref()
                    .map_or(String::new(), |p| format!(" -> {}", p.display()))
            );
        }
        s
    }

    fn merge(&mut self, b: &FuzzStats) {
        self.scripts += b.scripts;
        for (a, b) in self.per_class.iter_mut().zip(&b.per_class) {
            a.merge(b);
        }
        self.unsafe_cases.extend(b.unsafe_cases.iter().cloned());
    }
}

/// The state the workers share.
struct Shared<'a> {
    cfg: &'a FuzzConfig,
    next: AtomicU64,
    /// Shrunk cases per (class, faulty key index).
    kept: [[AtomicU64; 8]; FaultClass::COUNT],
    started: Instant,
}

impl Shared<'_> {
    /// The next script index, or `None` when the run is over.
    fn take(&self) -> Option<u64> {
        if let Some(s) = self.cfg.seconds {
            if self.started.elapsed().as_secs_f64() >= s {
                return None;
            }
        }
        let i = self.next.fetch_add(1, Ordering::Relaxed);
        (self.cfg.scripts.is_none_or(|n| i < n)).then_some(i)
    }

    /// Whether one more unsafe case of `class` on `key` is to be shrunk.
    fn keep(&self, class: FaultClass, key: ScriptKey) -> bool {
        let k = &self.kept[class.index()][key.index().min(7)];
        k.fetch_add(1, Ordering::Relaxed) < self.cfg.keep_per_class
    }
}

/// Scripts per batch a worker reports.
const BATCH: u64 = 500;

fn worker(sh: &Shared, tx: &mpsc::Sender<FuzzStats>) {
    let cfg = sh.cfg;
    let judge = Judge {
        policy: cfg.policy,
        truth: cfg.truth,
        fault_caused: cfg.fault_caused,
    };
    let mut pool = ScenePool::default();
    let mut runner = FastRunner::default();
    let mut batch = FuzzStats::default();
    while let Some(i) = sh.take() {
        let case = generate(cfg.seed, i, &mut pool, &cfg.truth);
        let class = case.fault.fault.class();
        let ticks = judge.unsafe_ticks(&mut runner, &case);
        let c = &mut batch.per_class[class.index()];
        c.scripts += 1;
        batch.scripts += 1;
        if ticks > 0 {
            let f = found(&case, ticks, sh, &judge, &mut runner);
            batch.per_class[class.index()].add(&f);
            batch.unsafe_cases.push(f);
        }
        if batch.scripts >= BATCH {
            let _ = tx.send(std::mem::take(&mut batch));
        }
    }
    let _ = tx.send(batch);
}

/// Records an unsafe case with its attribution; shrinks and saves the
/// first few per class and key (with `fault_caused`, only overridden ones).
fn found(case: &Case, ticks: usize, sh: &Shared, judge: &Judge, runner: &mut FastRunner) -> Found {
    let cfg = sh.cfg;
    let (attribution, overridden_ticks) = judge.attribution(runner, case);
    let mut f = Found {
        name: case.name.clone(),
        class: case.fault.fault.class(),
        unsafe_ticks: ticks,
        attribution,
        overridden_ticks,
        shrunk_events: None,
        shrunk_ms: None,
        path: None,
    };
    let kept = !judge.fault_caused || attribution == Attribution::Overridden;
    if !kept || !sh.keep(f.class, case.fault.key) {
        return f;
    }
    let small = shrink(case, judge, runner);
    if let Some(script) = storable(&small, judge, runner).or_else(|| storable(case, judge, runner))
    {
        f.shrunk_events = Some(script.events.len());
        f.shrunk_ms = Some(script.duration_ms);
        if let Some(dir) = &cfg.save_dir {
            f.path = save(&script, &small.fault, dir).ok();
        }
    }
    f
}

/// Runs the fuzzer until `cfg.scripts` scripts or `cfg.seconds` of wall
/// time, calling `progress` with the totals after every batch.
pub fn run(cfg: &FuzzConfig, mut progress: impl FnMut(&FuzzStats)) -> FuzzStats {
    let threads = cfg
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let sh = Shared {
        cfg,
        next: AtomicU64::new(0),
        kept: std::array::from_fn(|_| std::array::from_fn(|_| AtomicU64::new(0))),
        started: Instant::now(),
    };
    let mut total = FuzzStats::default();
    let (tx, rx) = mpsc::channel();
    std::thread::scope(|s| {
        for _ in 0..threads {
            let tx = tx.clone();
            let sh = &sh;
            s.spawn(move || worker(sh, &tx));
        }
        drop(tx);
        for batch in rx {
            total.merge(&batch);
            total.elapsed_s = sh.started.elapsed().as_secs_f64();
            total.scripts_per_s = total.scripts as f64 / total.elapsed_s.max(1e-9);
            progress(&total);
        }
    });
    total.unsafe_cases.sort_by_key(|f| {
        f.name
            .rsplit('_')
            .next()
            .and_then(|i| i.parse::<u64>().ok())
    });
    total.elapsed_s = sh.started.elapsed().as_secs_f64();
    total.scripts_per_s = total.scripts as f64 / total.elapsed_s.max(1e-9);
    total
}
