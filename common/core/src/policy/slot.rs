//! What the decider keeps of each source between ticks ([`Slot`]): the
//! newest admitted sample with what its speed may be used for, the stream
//! order that admission checks, the per-source estimator and its gap-free
//! run, and the raw samples of the current tick for the tracking fusion.

use crate::admission::StreamOrder;
use crate::danger::Kinematics;
use crate::kinematics::{EstimatorConfig, KinematicsEstimator};
use crate::source::Source;
use crate::units::{MetersPerSecond, MetersPerSecond2, Tick, TimeNs};

/// The newest admitted sample of a source.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Latest {
    /// Admitted time: `min(stamp, arrival)`.
    pub(super) time: TimeNs,
    pub(super) seq: u64,
    pub(super) k: Kinematics,
    /// The raw measured distance (the estimator's smoothed one may be larger).
    pub(super) raw: f64,
    pub(super) speed_known: bool,
    /// The speed may support CROSS: known, and the interval before this
    /// sample within the source's speed interval (after a longer one it is
    /// biased low: it may still veto, never support).
    pub(super) speed_supports: bool,
    /// A clear observation: no car nearer than `raw`; `k` holds that
    /// distance at the worst-case speed.
    pub(super) clear: bool,
}

/// What the decider keeps of one source: its newest sample, its stream
/// order, its estimator, its gap-free run and this tick's raw samples.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Slot {
    pub(super) latest: Option<Latest>,
    /// The speed and acceleration measured with the newest sample that saw
    /// a car, when its speed was known: what a car remembered past a clear
    /// view is judged with.
    pub(super) car_rates: Option<(MetersPerSecond, MetersPerSecond2)>,
    pub(super) order: StreamOrder,
    pub(super) delivered_at: Option<Tick>,
    pub(super) estimator: KinematicsEstimator,
    /// First and last admitted time of the current gap-free run, and how
    /// many samples it holds.
    pub(super) run: Option<(TimeNs, TimeNs, u32)>,
    /// The raw samples (admitted time, distance) delivered into one tick,
    /// for the tracking fusion, which takes every sample, not the latest.
    pub(super) tick_samples: TickSamples,
}

/// Most raw samples of one source the tracking fusion takes in one tick
/// (a camera delivers one per three ticks; more arrive together only after
/// a stall, and the newest are kept).
pub(super) const TICK_SAMPLES: usize = 4;

/// The raw samples one source delivered into one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct TickSamples {
    tick: Option<Tick>,
    len: usize,
    items: [(TimeNs, f64); TICK_SAMPLES],
}

impl TickSamples {
    /// Adds a sample delivered into `tick`, dropping the oldest when full.
    pub(super) fn push(&mut self, tick: Tick, t: TimeNs, d: f64) {
        if self.tick != Some(tick) {
            *self = TickSamples {
                tick: Some(tick),
                ..TickSamples::default()
            };
        }
        if self.len == TICK_SAMPLES {
            self.items.copy_within(1.., 0);
            self.len -= 1;
        }
        self.items[self.len] = (t, d);
        self.len += 1;
    }

    /// The samples delivered into `tick` (none if another tick's are held).
    pub(super) fn of(&self, tick: Tick) -> &[(TimeNs, f64)] {
        if self.tick == Some(tick) {
            &self.items[..self.len]
        } else {
            &[]
        }
    }
}

impl Slot {
    /// A source with no history.
    pub(super) fn new(s: Source) -> Self {
        Slot {
            latest: None,
            car_rates: None,
            order: StreamOrder::default(),
            delivered_at: None,
            estimator: KinematicsEstimator::new(EstimatorConfig::published(s)),
            run: None,
            tick_samples: TickSamples::default(),
        }
    }
}
