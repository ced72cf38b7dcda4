//! The decision types of the live policy: the operating [`Mode`], the
//! [`Decision`] of one tick with the sources it rests on ([`SourceUse`])
//! and, for a WAIT, the rule that made it ([`WaitCause`]), and the
//! [`DeciderCounters`] of what the decider did.

use serde::{Deserialize, Serialize};

use crate::danger::{Danger, Verdict};
use crate::measurement::Rejection;
use crate::source::{PerSource, Source, SourceSet};
use crate::units::{Tick, TimeNs};

/// The system's operating mode on a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Drone link up: fusion of every fresh source.
    Full,
    /// Drone lost: one local source decides.
    SingleSensor,
    /// Drone lost: the wheelchair's own sensors are fused.
    LocalFusion,
    /// Nothing fresh to decide on: WAIT.
    NoFreshSource,
    /// The wheelchair's own clock jumped: grid restarted, every sample
    /// forgotten: WAIT.
    ClockFault,
}

impl Mode {
    /// Every mode, in wire-code order.
    pub const ALL: [Mode; 5] = [
        Mode::Full,
        Mode::SingleSensor,
        Mode::LocalFusion,
        Mode::NoFreshSource,
        Mode::ClockFault,
    ];
    /// Wire code.
    pub fn code(self) -> u8 {
        match self {
            Mode::Full => 0,
            Mode::SingleSensor => 1,
            Mode::LocalFusion => 2,
            Mode::NoFreshSource => 3,
            Mode::ClockFault => 4,
        }
    }
    /// From a wire code.
    pub fn from_code(c: u8) -> Option<Mode> {
        Mode::ALL.get(c as usize).copied()
    }
}

/// The rule of docs/safety.md that made a tick WAIT: the first that
/// applies, in this order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WaitCause {
    /// The wheelchair's own clock jumped (rule 9).
    ClockFault,
    /// No source is fresh (rule 3).
    NoFreshSource,
    /// A fresh source's own sample is dangerous (rule 6).
    Veto,
    /// A fresh source's sample, safe when taken, is dangerous at the worst
    /// case in time (rule 5).
    AgedVeto,
    /// A car a source lost from its field, moved towards the wheelchair at
    /// the worst-case speed, is dangerous (rule 6a).
    LostCar,
    /// A silent source's last car, answered by no covering source, is
    /// dangerous (rule 6a).
    UnansweredCar,
    /// Nothing vetoes, but no fresh local source supports CROSS: its speed
    /// unknown or too high to support, its sample overdue, its key shared
    /// by two epochs, or its clear view too short (rule 7).
    Unsupported,
    /// The mode's fusion says WAIT on supported data (rule 7).
    Fusion,
    /// The hold after a dangerous tick (rule 8).
    Hold,
    /// The settling after a change of mode (rule 8).
    Settling,
}

impl WaitCause {
    /// Number of causes.
    pub const COUNT: usize = 10;
    /// Every cause, in rule order.
    pub const ALL: [WaitCause; WaitCause::COUNT] = [
        WaitCause::ClockFault,
        WaitCause::NoFreshSource,
        WaitCause::Veto,
        WaitCause::AgedVeto,
        WaitCause::LostCar,
        WaitCause::UnansweredCar,
        WaitCause::Unsupported,
        WaitCause::Fusion,
        WaitCause::Hold,
        WaitCause::Settling,
    ];

    /// Position in [`WaitCause::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Stable name (reports, JSON).
    pub const fn name(self) -> &'static str {
        match self {
            WaitCause::ClockFault => "clock_fault",
            WaitCause::NoFreshSource => "no_fresh_source",
            WaitCause::Veto => "veto",
            WaitCause::AgedVeto => "aged_veto",
            WaitCause::LostCar => "lost_car",
            WaitCause::UnansweredCar => "unanswered_car",
            WaitCause::Unsupported => "unsupported",
            WaitCause::Fusion => "fusion",
            WaitCause::Hold => "hold",
            WaitCause::Settling => "settling",
        }
    }
}

/// How one source took part in a decision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SourceUse {
    /// Sequence number of the newest sample used.
    pub seq: u64,
    /// Age of that sample at the tick's instant (ns), from its admitted time.
    pub age_ns: i64,
}

/// The decision for one tick.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    /// The tick.
    pub tick: Tick,
    /// The tick's instant.
    pub time: TimeNs,
    /// The deciding danger (unknown in voting, or without data).
    pub danger: Danger,
    /// CROSS or WAIT.
    pub verdict: Verdict,
    /// The operating mode.
    pub mode: Mode,
    /// The sources whose data this decision rests on, with their ages.
    pub used: PerSource<Option<SourceUse>>,
    /// 0 for the first decision of the tick, then 1, 2, ... as later
    /// samples of the same tick revise it.
    pub revision: u32,
    /// The decision stands until this instant: the tick's instant plus the
    /// tick grace plus two ticks. A consumer that has heard nothing newer by
    /// then must act as if WAIT had been decided.
    pub valid_until: TimeNs,
    /// For a WAIT the rule that made it; `None` for a CROSS and for a
    /// decision read off the wire (which does not carry it).
    #[serde(default)]
    pub cause: Option<WaitCause>,
}

impl Decision {
    /// The set of sources used.
    pub fn sources(&self) -> SourceSet {
        Source::ALL
            .into_iter()
            .filter(|s| self.used[*s].is_some())
            .fold(SourceSet::EMPTY, SourceSet::with)
    }
}

/// Counters of what the decider did, for status and tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct DeciderCounters {
    /// Measurements used, per source.
    pub accepted: PerSource<u64>,
    /// Measurements refused, per source and [`Rejection`] (in `Rejection::ALL` order).
    pub rejected: PerSource<[u64; Rejection::COUNT]>,
    /// Accepted measurements whose own tick had already been decided.
    pub late: u64,
    /// Decisions issued (first versions).
    pub decisions: u64,
    /// Revised decisions issued.
    pub revisions: u64,
    /// Forward clock gaps beyond `max_catchup_ticks` (each a clock fault).
    pub clock_jumps: u64,
    /// Backward steps of the clock by more than a tick (each a clock fault).
    pub clock_steps_back: u64,
    /// Mode changes.
    pub mode_changes: u64,
    /// Per source: estimator restarts after a gap longer than its deadline.
    pub estimator_resets: PerSource<u64>,
    /// Per source: ticks (first versions) on which it vetoed CROSS.
    pub vetoes: PerSource<u64>,
    /// Per source: samples that went back to the epoch before the current
    /// one (two publishers interleaving on one key).
    pub interleaved: PerSource<u64>,
    /// Per source: ticks (first versions) on which the car it last saw,
    /// with the source silent and no covering source reporting, vetoed.
    pub unanswered: PerSource<u64>,
    /// Ticks (first versions) where nothing vetoed but no fresh local
    /// source with a known speed supported CROSS.
    pub unsupported: u64,
}

impl DeciderCounters {
    /// Refusals of `s` for `r`.
    pub fn rejected(&self, s: Source, r: Rejection) -> u64 {
        self.rejected[s][r.index()]
    }
}

/// Keeps the last decision of each tick, in tick order.
pub fn last_per_tick(decisions: &[Decision]) -> Vec<Decision> {
    let mut out: Vec<Decision> = Vec::with_capacity(decisions.len());
    for d in decisions {
        match out.last_mut() {
            Some(l) if l.tick == d.tick => *l = *d,
            _ => out.push(*d),
        }
    }
    out
}
