//! Generation: the honest messages of the simulator's scenes, the slices
//! cut from them and [`generate`], which draws one faulty [`Case`] per
//! script index.

use std::collections::HashMap;
use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crossing_core::danger::{DangerParams, Kinematics};
#[cfg(doc)]
use crossing_core::safety::assess;
use crossing_core::units::{Meters, MetersPerSecond, MetersPerSecond2};

use super::faults::{
    apply, pick_fault, FaultClass, FaultSpec, Honest, CLEAR_KEYS, FAULTY_KEYS, RATE_KEYS,
};
use crate::hazard_scripts::{Script, ScriptEvent, ScriptKey};
use crate::scenario::{simulate, ScenarioConfig, ScenarioKind, SimSource, SimView};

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
    pub(super) fn shifted(&self, ms: i64) -> Case {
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
        seq: Some(seq),
        epoch: Some(1),
        ..ScriptEvent::new(at_ms, key, distance)
    }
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
