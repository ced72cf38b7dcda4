//! The fault model: the classes of fault the fuzzer injects, a fault with
//! its parameters on one source over a window, and [`apply`], which turns
//! the honest messages into the faulty script's events.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::hazard_scripts::{ScriptEvent, ScriptKey};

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

/// Draws a fault of `class` with its parameters.
pub(super) fn pick_fault(rng: &mut ChaCha8Rng, class: FaultClass) -> Fault {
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
