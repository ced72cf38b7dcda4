//! The wheelchair's decision state machine: which sources are fresh, which
//! mode the system is in, and the verdict of every 10 ms tick — a stated
//! fail-safe policy on top of the published fusion engine.
//!
//! [`Decider`] turns a stream of events — measurements, drone liveliness
//! changes and clock readings, each with the local time `now` at which it
//! happened — into one [`Decision`] per tick, written into a sink the
//! caller provides (no heap allocation on the event path once the sink has
//! capacity). It is pure and deterministic: the live agent feeds it from
//! Zenoh and the wall clock, `wheelchair evaluate` feeds it the same events
//! from the agent's input recording, and both get the same decisions.
//!
//! The live policy (see also `docs/safety.md`):
//! * **admission** ([`crate::admission`]): a sample is checked for value,
//!   plausibility, time window and order before it touches the estimator;
//!   its age counts from `min(stamp, arrival)`; every refusal is counted;
//! * **freshness**: a source whose newest sample is older than its deadline
//!   feeds nothing; the drone is *lost* when its liveliness token
//!   disappears or its data is stale (it then feeds no engine);
//! * **speed known**: a source's speed is known only once it has two
//!   samples of one gap-free run (a gap longer than its deadline restarts
//!   its estimator); an unknown speed never supports CROSS;
//! * **worst case in time**: a sample's distance is reduced by
//!   `worst_case_speed × age` before it is judged;
//! * **veto**: any fresh source (the drone too) that on its own sees the car
//!   at or below `min_distance`, or whose own guarded danger is at or above
//!   the threshold, makes the tick WAIT;
//! * **support**: CROSS needs at least one fresh *local* source (RSU or
//!   wheelchair camera) with a known speed that on its own says CROSS, and
//!   the mode's fusion (robust fused distance, physical acceleration sign)
//!   must say CROSS too; the drone alone never yields CROSS;
//! * **hold**: after a dangerous tick, WAIT is held for `hold_wait_ticks`
//!   and until every deciding sample's deadline has run out, counted from
//!   the sample's own age origin (except a sample that was safe when taken
//!   and vetoes only by its worst case in time); after every change of mode
//!   the verdict is WAIT for `settle_ms`;
//! * **clock**: a jump of `now` forward beyond `max_catchup_ticks`, or
//!   backwards by more than one tick, restarts the grid, forgets every
//!   sample and emits WAIT at once ([`Mode::ClockFault`]);
//! * every [`Decision`] carries `valid_until`: a consumer must treat
//!   silence past it as WAIT.
//!
//! The fusions themselves are [`crate::fusion`]'s; per-source kinematics for
//! raw measurements are [`crate::kinematics`]'s.

use serde::{Deserialize, Serialize};

use crate::admission::{self, Plausibility, StreamOrder};
use crate::clock_offset::ClockPolicy;
use crate::danger::{Danger, DangerParams, DangerVariant, Kinematics, ParamsError, Verdict};
use crate::fusion::{
    FusionConfig, FusionEngine, FusionMethod, FusionOptions, SourceInput, TickInput,
    MAX_APPROACH_SPEED,
};
use crate::kinematics::{EstimatorConfig, KinematicsEstimator};
use crate::source::{PerSource, Source, SourceSet};
use crate::tracking::{Tracker, TrackingConfig};
use crate::units::{Meters, MetersPerSecond, MetersPerSecond2, Tick, TimeNs, TICK_NS};

/// What the wheelchair falls back to when the drone is lost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "policy")]
pub enum Degraded {
    /// Decide on one local source's own danger (the RSU by default: the
    /// table's most accurate single source). Every other fresh source can
    /// still veto.
    Single {
        /// The source (must not be the drone).
        source: Source,
    },
    /// Fuse the wheelchair's own two sensors with the configured method.
    Local,
}

impl Default for Degraded {
    fn default() -> Self {
        Degraded::Single {
            source: Source::Range,
        }
    }
}

/// Source `s`'s value among three per-source milliseconds, in nanoseconds.
fn ms_of(s: Source, range_ms: u32, wheelchair_camera_ms: u32, drone_camera_ms: u32) -> i64 {
    i64::from(match s {
        Source::Range => range_ms,
        Source::WheelchairCamera => wheelchair_camera_ms,
        Source::DroneCamera => drone_camera_ms,
    }) * 1_000_000
}

/// Staleness deadlines per source, in milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Deadlines {
    /// RSU (10 Hz nominal; the recorded run has gaps of up to 330 ms).
    pub range_ms: u32,
    /// Wheelchair camera (30 Hz: three frames).
    pub wheelchair_camera_ms: u32,
    /// Drone camera (30 Hz: three frames).
    pub drone_camera_ms: u32,
}

impl Default for Deadlines {
    fn default() -> Self {
        Deadlines {
            range_ms: 350,
            wheelchair_camera_ms: 100,
            drone_camera_ms: 100,
        }
    }
}

impl Deadlines {
    /// The deadline of `s` in nanoseconds.
    pub fn of(&self, s: Source) -> i64 {
        ms_of(
            s,
            self.range_ms,
            self.wheelchair_camera_ms,
            self.drone_camera_ms,
        )
    }

    /// The longest deadline, in nanoseconds.
    pub fn max_ns(&self) -> i64 {
        Source::ALL
            .map(|s| self.of(s))
            .into_iter()
            .max()
            .unwrap_or(0)
    }
}

/// Per source, the longest interval between two samples across which a
/// speed still counts as known, in milliseconds (`[policy.speed_intervals]`).
///
/// A speed from differences (the published estimator's, or a sender's)
/// divides the change of a trailing mean by the last interval alone: after
/// a long interval it is biased low (on the recorded run the RSU read
/// 0.16 m/s after a 330 ms gap, the truth 0.38 m/s), and a low speed makes
/// a close car look safe. So the sample after such an interval supports no
/// CROSS; its speed still vetoes (the true speed is higher, not lower).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpeedIntervals {
    /// RSU (10 Hz nominal: one and a half periods).
    pub range_ms: u32,
    /// Wheelchair camera (30 Hz nominal: one and a half frames).
    pub wheelchair_camera_ms: u32,
    /// Drone camera (30 Hz nominal: one and a half frames).
    pub drone_camera_ms: u32,
}

impl Default for SpeedIntervals {
    fn default() -> Self {
        SpeedIntervals {
            range_ms: 150,
            wheelchair_camera_ms: 50,
            drone_camera_ms: 50,
        }
    }
}

impl SpeedIntervals {
    /// The interval of `s` in nanoseconds.
    pub fn of(&self, s: Source) -> i64 {
        ms_of(
            s,
            self.range_ms,
            self.wheelchair_camera_ms,
            self.drone_camera_ms,
        )
    }
}

/// Everything that shapes the decisions; loaded from the agent's TOML file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PolicyConfig {
    /// Danger function parameters and threshold.
    pub danger: DangerParams,
    /// Danger function variant of the fusion engines. Live use must keep
    /// `guarded`; the per-source vetoes always use the guarded function.
    pub variant: DangerVariant,
    /// Which fusion decides in full and local mode.
    pub fusion: FusionMethod,
    /// Staleness deadlines.
    pub deadlines: Deadlines,
    /// Longest sample interval across which a speed counts as known.
    pub speed_intervals: SpeedIntervals,
    /// Fallback when the drone is lost.
    pub degraded: Degraded,
    /// Ticks a WAIT is held after any dangerous tick (published: 10). The
    /// hold also lasts until the deadline of every deciding sample has run
    /// out, counted from the sample's age origin (RSU: 350 ms).
    pub hold_wait_ticks: u32,
    /// How long after a tick's end the clock emits it if no sample did (ms).
    pub tick_grace_ms: u32,
    /// Samples stamped further ahead of `now` than this are refused (ms):
    /// the clock skew allowed between synchronised robots.
    pub max_future_ms: u32,
    /// Samples stamped further in the past than this are refused (ms).
    pub max_age_ms: u32,
    /// A forward clock gap longer than this many ticks restarts the grid
    /// (a clock fault) instead of emitting every missed tick.
    pub max_catchup_ticks: u32,
    /// WAIT for this long after every change of mode (ms).
    pub settle_ms: u32,
    /// Largest plausible approach speed (m/s): a sample's distance is
    /// reduced by this times its age before it is judged. At least the
    /// pipeline's `MAX_APPROACH_SPEED` (3.5).
    pub worst_case_speed: f64,
    /// What each sensor can physically report.
    pub plausibility: Plausibility,
    /// When a remote source's clock counts as synchronised (`[policy.clock]`).
    pub clock: ClockPolicy,
    /// The tracking fusion's filter (`[policy.tracking]`; used with
    /// `fusion = "tracking"`).
    pub tracking: TrackingConfig,
}

impl Default for PolicyConfig {
    fn default() -> Self {
        PolicyConfig {
            danger: DangerParams::default(),
            variant: DangerVariant::Guarded,
            fusion: FusionMethod::Distance,
            deadlines: Deadlines::default(),
            speed_intervals: SpeedIntervals::default(),
            degraded: Degraded::default(),
            hold_wait_ticks: 10,
            tick_grace_ms: 5,
            max_future_ms: 5,
            max_age_ms: 1000,
            max_catchup_ticks: 500,
            settle_ms: 100,
            worst_case_speed: MAX_APPROACH_SPEED,
            plausibility: Plausibility::default(),
            clock: ClockPolicy::default(),
            tracking: TrackingConfig::default(),
        }
    }
}

/// Why a policy configuration was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// The danger parameters are refused.
    #[error(transparent)]
    Danger(#[from] ParamsError),
    /// A staleness deadline of 0 ms: the source could never be fresh.
    #[error("deadline of {0} must be at least 1 ms")]
    ZeroDeadline(Source),
    /// A speed interval of 0 ms: no speed could ever be known.
    #[error("speed interval of {0} must be at least 1 ms")]
    ZeroSpeedInterval(Source),
    /// A WAIT hold of 0 ticks.
    #[error("hold_wait_ticks must be at least 1")]
    ZeroHold,
    /// `max_age_ms` shorter than a deadline, or 0.
    #[error("max_age_ms must be at least the longest deadline")]
    MaxAgeTooShort,
    /// `max_catchup_ticks` of 0 (every tick would be a clock fault).
    #[error("max_catchup_ticks must be at least 1")]
    ZeroCatchup,
    /// `worst_case_speed` not finite or below `MAX_APPROACH_SPEED`.
    #[error("worst_case_speed must be finite and at least 3.5 m/s")]
    WorstCaseSpeed,
    /// A plausibility bound is not a finite positive number.
    #[error("plausibility bounds must be finite positive numbers")]
    Plausibility,
    /// A clock bound is not a finite positive number.
    #[error("clock.max_uncertainty_ms and clock.max_estimate_age_ms must be positive")]
    Clock,
    /// A tracking setting is not finite, or not positive where it must be.
    #[error("policy.tracking has a setting that is not finite or out of range")]
    Tracking,
    /// The degraded single source is the drone (the drone alone never crosses).
    #[error("the degraded single source must be a local source (range or wheelchair_camera)")]
    DroneAsDegraded,
}

impl PolicyConfig {
    /// Refuses configurations that would weaken the policy's guarantees.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.danger.validate()?;
        for s in Source::ALL {
            if self.deadlines.of(s) == 0 {
                return Err(ConfigError::ZeroDeadline(s));
            }
            if self.speed_intervals.of(s) == 0 {
                return Err(ConfigError::ZeroSpeedInterval(s));
            }
        }
        if self.hold_wait_ticks == 0 {
            return Err(ConfigError::ZeroHold);
        }
        if i64::from(self.max_age_ms) * 1_000_000 < self.deadlines.max_ns() {
            return Err(ConfigError::MaxAgeTooShort);
        }
        if self.max_catchup_ticks == 0 {
            return Err(ConfigError::ZeroCatchup);
        }
        if !(self.worst_case_speed.is_finite() && self.worst_case_speed >= MAX_APPROACH_SPEED) {
            return Err(ConfigError::WorstCaseSpeed);
        }
        if !self.plausibility.is_valid() {
            return Err(ConfigError::Plausibility);
        }
        if !self.clock.is_valid() {
            return Err(ConfigError::Clock);
        }
        if !self.tracking.is_valid() {
            return Err(ConfigError::Tracking);
        }
        if self.degraded
            == (Degraded::Single {
                source: Source::DroneCamera,
            })
        {
            return Err(ConfigError::DroneAsDegraded);
        }
        Ok(())
    }
}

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

/// One measurement of the car by one source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measurement {
    /// Who measured.
    pub source: Source,
    /// Sender's process epoch: duplicates are detected within it.
    pub epoch: u64,
    /// Sender's sequence number.
    pub seq: u64,
    /// When the measurement was taken (shared clock).
    pub time: TimeNs,
    /// The measured distance.
    pub distance: Meters,
    /// Speed and acceleration when the sender computed them; otherwise the
    /// wheelchair runs the published per-source estimator.
    pub kinematics: Option<Kinematics>,
}

/// Why a measurement was not used. Each is counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Rejection {
    /// NaN, infinite or negative distance, or non-finite rates.
    BadValue,
    /// Same epoch and sequence number as the last sample used.
    Duplicate,
    /// Admitted time not newer than the last sample used.
    OutOfOrder,
    /// Older than the source's deadline when it arrived.
    Stale,
    /// Stamped further in the future than `max_future_ms`.
    FromTheFuture,
    /// Stamped further in the past than `max_age_ms` (e.g. `i64::MIN`).
    TooOld,
    /// A distance the sensor cannot report (beyond its range or calibration).
    Implausible,
    /// A sender-supplied speed or acceleration beyond physical bounds.
    ImplausibleRate,
}

impl Rejection {
    /// Number of reasons.
    pub const COUNT: usize = 8;
    /// All reasons, for counters.
    pub const ALL: [Rejection; Rejection::COUNT] = [
        Rejection::BadValue,
        Rejection::Duplicate,
        Rejection::OutOfOrder,
        Rejection::Stale,
        Rejection::FromTheFuture,
        Rejection::TooOld,
        Rejection::Implausible,
        Rejection::ImplausibleRate,
    ];
    /// Position in [`Rejection::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
    /// Stable name.
    pub fn name(self) -> &'static str {
        match self {
            Rejection::BadValue => "bad_value",
            Rejection::Duplicate => "duplicate",
            Rejection::OutOfOrder => "out_of_order",
            Rejection::Stale => "stale",
            Rejection::FromTheFuture => "from_the_future",
            Rejection::TooOld => "too_old",
            Rejection::Implausible => "implausible",
            Rejection::ImplausibleRate => "implausible_rate",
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

/// The newest admitted sample of a source.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Latest {
    /// Admitted time: `min(stamp, arrival)`.
    time: TimeNs,
    seq: u64,
    k: Kinematics,
    /// The raw measured distance (the estimator's smoothed one may be larger).
    raw: f64,
    speed_known: bool,
    /// The speed may support CROSS: known, and the interval before this
    /// sample within the source's speed interval (after a longer one it is
    /// biased low: it may still veto, never support).
    speed_supports: bool,
}

#[derive(Debug, Clone, PartialEq)]
struct Slot {
    latest: Option<Latest>,
    order: StreamOrder,
    delivered_at: Option<Tick>,
    estimator: KinematicsEstimator,
    /// First and last admitted time of the current gap-free run, and how
    /// many samples it holds.
    run: Option<(TimeNs, TimeNs, u32)>,
    /// The raw samples (admitted time, distance) delivered into one tick,
    /// for the tracking fusion, which takes every sample, not the latest.
    tick_samples: TickSamples,
}

/// Most raw samples of one source the tracking fusion takes in one tick
/// (a camera delivers one per three ticks; more arrive together only after
/// a stall, and the newest are kept).
const TICK_SAMPLES: usize = 4;

/// The raw samples one source delivered into one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct TickSamples {
    tick: Option<Tick>,
    len: usize,
    items: [(TimeNs, f64); TICK_SAMPLES],
}

impl TickSamples {
    fn push(&mut self, tick: Tick, t: TimeNs, d: f64) {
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

    fn of(&self, tick: Tick) -> &[(TimeNs, f64)] {
        if self.tick == Some(tick) {
            &self.items[..self.len]
        } else {
            &[]
        }
    }
}

impl Slot {
    fn new(s: Source) -> Self {
        Slot {
            latest: None,
            order: StreamOrder::default(),
            delivered_at: None,
            estimator: KinematicsEstimator::new(EstimatorConfig::published(s)),
            run: None,
            tick_samples: TickSamples::default(),
        }
    }
}

/// Per-tick state that a revision recomputes. `clone_from` (the per-tick
/// copy) never allocates: the engines reuse their tracking filter's box.
#[derive(Debug, PartialEq)]
struct TickState {
    full: FusionEngine,
    local: FusionEngine,
    /// Last tick of the WAIT hold in force.
    hold_until: Option<Tick>,
    /// First tick after the settling period in force.
    settle_until: Option<Tick>,
    mode: Option<Mode>,
}

impl Clone for TickState {
    fn clone(&self) -> Self {
        TickState {
            full: self.full.clone(),
            local: self.local.clone(),
            hold_until: self.hold_until,
            settle_until: self.settle_until,
            mode: self.mode,
        }
    }

    fn clone_from(&mut self, src: &Self) {
        self.full.clone_from(&src.full);
        self.local.clone_from(&src.local);
        self.hold_until = src.hold_until;
        self.settle_until = src.settle_until;
        self.mode = src.mode;
    }
}

/// The decision state machine; see the module documentation.
#[derive(Debug, Clone)]
pub struct Decider {
    cfg: PolicyConfig,
    slots: PerSource<Slot>,
    drone_alive: bool,
    /// Sources that may veto but never support CROSS nor feed a fusion
    /// (a remote source whose clock offset is unknown or too uncertain).
    veto_only: SourceSet,
    current: Option<Tick>,
    last_now: Option<TimeNs>,
    committed: TickState,
    pending: TickState,
    last: Option<Decision>,
    counters: DeciderCounters,
}

/// How each source was judged on one tick.
#[derive(Debug, Clone, Copy, Default)]
struct Judged {
    fresh: SourceSet,
    vetoes: SourceSet,
    /// The vetoes that only the worst case in time made: the sample, judged
    /// at its own age origin, was safe.
    aged_vetoes: SourceSet,
    supports: SourceSet,
}

/// Whole ticks covering `ns` (non-negative).
fn ceil_ticks(ns: i64) -> i64 {
    (ns.max(0) + TICK_NS - 1) / TICK_NS
}

fn emit(out: &mut impl Extend<Decision>, d: Decision) {
    out.extend(std::iter::once(d));
}

impl Decider {
    /// A decider with no history. The configuration should have been
    /// validated ([`PolicyConfig::validate`]); see [`Decider::try_new`].
    pub fn new(cfg: PolicyConfig) -> Self {
        let state = Self::fresh_state(&cfg);
        Decider {
            cfg,
            slots: PerSource(Source::ALL.map(Slot::new)),
            drone_alive: true,
            veto_only: SourceSet::EMPTY,
            current: None,
            last_now: None,
            committed: state.clone(),
            pending: state,
            last: None,
            counters: DeciderCounters::default(),
        }
    }

    /// This decider with `sources` veto-only from the start (before any
    /// decision): remote sources whose clock offset is not yet known.
    pub fn with_veto_only(mut self, sources: SourceSet) -> Self {
        self.veto_only = sources;
        self
    }

    /// A decider with no history, after validating `cfg`.
    pub fn try_new(cfg: PolicyConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        Ok(Self::new(cfg))
    }

    fn fresh_state(cfg: &PolicyConfig) -> TickState {
        let engine = |members| {
            FusionEngine::with_tracking(
                FusionConfig {
                    params: cfg.danger,
                    variant: cfg.variant,
                    members,
                    options: FusionOptions::LIVE,
                },
                (cfg.fusion == FusionMethod::Tracking).then_some(cfg.tracking),
            )
        };
        TickState {
            full: engine(SourceSet::ALL),
            local: engine(SourceSet::ALL.without(Source::DroneCamera)),
            hold_until: None,
            settle_until: None,
            mode: None,
        }
    }

    /// The configuration in force.
    pub fn config(&self) -> &PolicyConfig {
        &self.cfg
    }

    /// What has been counted so far.
    pub fn counters(&self) -> &DeciderCounters {
        &self.counters
    }

    /// The newest decision.
    pub fn last_decision(&self) -> Option<&Decision> {
        self.last.as_ref()
    }

    fn ms_ns(ms: u32) -> i64 {
        i64::from(ms) * 1_000_000
    }

    /// Emits into `out` the decisions of every tick whose end lies at least
    /// the grace period before `now` and that has none yet. Call it from a
    /// timer, and before every other event with the same `now`. A backward
    /// step of `now` by more than a tick, or a forward gap beyond
    /// `max_catchup_ticks`, is a clock fault: WAIT at once, grid restarted,
    /// every sample forgotten.
    pub fn on_clock(&mut self, now: TimeNs, out: &mut impl Extend<Decision>) {
        let target = Tick(
            now.saturating_add_ns(-Self::ms_ns(self.cfg.tick_grace_ms))
                .0
                .div_euclid(TICK_NS),
        );
        if let Some(last) = self.last_now {
            if now < last.saturating_add_ns(-TICK_NS) {
                self.counters.clock_steps_back += 1;
                self.last_now = Some(now);
                self.clock_fault(target, out);
                return;
            }
        }
        self.last_now = Some(self.last_now.map_or(now, |l| l.max(now)));
        self.advance_to(target, out);
    }

    /// The drone's liveliness token appeared (`true`) or vanished (`false`).
    pub fn on_drone_liveliness(
        &mut self,
        alive: bool,
        now: TimeNs,
        out: &mut impl Extend<Decision>,
    ) {
        self.on_clock(now, out);
        if self.drone_alive != alive {
            self.drone_alive = alive;
            self.revise(out);
        }
    }

    /// Marks `source` veto-only (`true`: its fresh samples may still make
    /// WAIT, but never support CROSS nor feed a fusion) or restores it, at
    /// `now`; the ticks before `now` are closed first, the current one is
    /// revised.
    pub fn set_veto_only(
        &mut self,
        source: Source,
        veto_only: bool,
        now: TimeNs,
        out: &mut impl Extend<Decision>,
    ) {
        self.on_clock(now, out);
        if self.veto_only.contains(source) != veto_only {
            self.veto_only = if veto_only {
                self.veto_only.with(source)
            } else {
                self.veto_only.without(source)
            };
            self.revise(out);
        }
    }

    /// The tracking fusion's filter of the full-mode engine as of the
    /// newest decision (its per-source trust and counters), when the
    /// configured fusion is tracking.
    pub fn tracker(&self) -> Option<&Tracker> {
        self.pending.full.tracker()
    }

    /// The sources currently veto-only.
    pub fn veto_only(&self) -> SourceSet {
        self.veto_only
    }

    /// Forgets every sample of `source` at `now` (its stamps cannot be
    /// trusted: the remote clock stepped), and revises the current tick.
    pub fn forget_source(&mut self, source: Source, now: TimeNs, out: &mut impl Extend<Decision>) {
        self.on_clock(now, out);
        self.slots[source] = Slot::new(source);
        self.revise(out);
    }

    /// Takes one measurement received at `now`. Writes the decisions it
    /// caused into `out` — those of ticks the clock closed first, then the
    /// revised decision of its own tick — and returns why it was refused,
    /// if it was.
    pub fn on_measurement(
        &mut self,
        m: &Measurement,
        now: TimeNs,
        out: &mut impl Extend<Decision>,
    ) -> Result<(), Rejection> {
        self.on_clock(now, out);
        match self.accept(m, now) {
            Ok((tick, admitted)) => {
                if Some(tick) > self.current {
                    let before = self.current;
                    self.advance_to(tick.plus(-1), out);
                    self.record_delivery(m, admitted, tick);
                    self.advance_to(tick, out);
                    // `advance_to` declined (a clock fault restarted the grid).
                    if self.current == before {
                        self.revise(out);
                    }
                } else {
                    let t = self.current.unwrap_or(tick);
                    if tick < t {
                        self.counters.late += 1;
                    }
                    self.record_delivery(m, admitted, t);
                    self.revise(out);
                }
                self.counters.accepted[m.source] += 1;
                Ok(())
            }
            Err(r) => {
                self.counters.rejected[m.source][r.index()] += 1;
                Err(r)
            }
        }
    }

    /// Admission: validates a measurement and returns the tick it belongs
    /// to and its admitted time.
    fn accept(&self, m: &Measurement, now: TimeNs) -> Result<(Tick, TimeNs), Rejection> {
        admission::check_value(m, &self.cfg.plausibility)?;
        let admitted = admission::check_time(
            m.time,
            now,
            Self::ms_ns(self.cfg.max_age_ms),
            Self::ms_ns(self.cfg.max_future_ms),
        )?;
        let slot = &self.slots[m.source];
        slot.order.check(m.epoch, m.seq, admitted)?;
        let tick = Tick::containing(admitted).max(self.current.unwrap_or(Tick(i64::MIN)));
        if tick.time().saturating_since(admitted) > self.cfg.deadlines.of(m.source) {
            return Err(Rejection::Stale);
        }
        Ok((tick, admitted))
    }

    fn record_delivery(&mut self, m: &Measurement, t: TimeNs, tick: Tick) {
        let deadline = self.cfg.deadlines.of(m.source);
        let slot = &mut self.slots[m.source];
        slot.order.record(m.epoch, m.seq, t);
        let mut interval_ok = false;
        let (first, n) = match slot.run {
            Some((first, last, n)) if t.saturating_since(last) <= deadline => {
                interval_ok = t.saturating_since(last) <= self.cfg.speed_intervals.of(m.source);
                (first, n)
            }
            Some(_) => {
                // A gap: the history spans it no longer.
                slot.estimator = KinematicsEstimator::new(EstimatorConfig::published(m.source));
                self.counters.estimator_resets[m.source] += 1;
                (t, 0)
            }
            None => (t, 0),
        };
        let state = match m.kinematics {
            Some(k) => Some(k),
            None => slot.estimator.push(t, m.distance).ok(),
        };
        let Some(k) = state else {
            slot.run = Some((first, t, n));
            return;
        };
        let n = n.saturating_add(1);
        slot.run = Some((first, t, n));
        let merge = EstimatorConfig::published(m.source).merge_within_ns;
        slot.latest = Some(Latest {
            time: t,
            seq: m.seq,
            k,
            raw: m.distance.0,
            speed_known: n >= 2 && t.saturating_since(first) >= merge,
            speed_supports: n >= 2 && t.saturating_since(first) >= merge && interval_ok,
        });
        slot.delivered_at = Some(tick);
        slot.tick_samples.push(tick, t, m.distance.0);
    }

    fn clock_fault(&mut self, target: Tick, out: &mut impl Extend<Decision>) {
        self.slots = PerSource(Source::ALL.map(Slot::new));
        self.pending = Self::fresh_state(&self.cfg);
        self.current = Some(target);
        self.committed = self.pending.clone();
        let d = self.fault_decision(target);
        emit(out, d);
    }

    fn fault_decision(&mut self, t: Tick) -> Decision {
        let mut st = self.committed.clone();
        if st.mode != Some(Mode::ClockFault) {
            self.counters.mode_changes += 1;
        }
        st.mode = Some(Mode::ClockFault);
        self.pending = st;
        self.counters.decisions += 1;
        let time = t.time();
        let d = Decision {
            tick: t,
            time,
            danger: Danger::Unknown,
            verdict: Verdict::Wait,
            mode: Mode::ClockFault,
            used: PerSource([None; 3]),
            revision: 0,
            valid_until: self.valid_until(time),
        };
        self.last = Some(d);
        d
    }

    fn valid_until(&self, time: TimeNs) -> TimeNs {
        time.saturating_add_ns(Self::ms_ns(self.cfg.tick_grace_ms) + 2 * TICK_NS)
    }

    fn advance_to(&mut self, target: Tick, out: &mut impl Extend<Decision>) {
        let Some(current) = self.current else {
            self.current = Some(target);
            self.committed = self.pending.clone();
            let d = self.compute(target, 0);
            emit(out, d);
            return;
        };
        if target <= current {
            return;
        }
        if i128::from(target.0) - i128::from(current.0) > i128::from(self.cfg.max_catchup_ticks) {
            self.counters.clock_jumps += 1;
            self.clock_fault(target, out);
            return;
        }
        for t in current.0 + 1..=target.0 {
            // `pending` becomes the committed state; `compute` rewrites `pending`.
            std::mem::swap(&mut self.committed, &mut self.pending);
            self.current = Some(Tick(t));
            let d = self.compute(Tick(t), 0);
            emit(out, d);
        }
    }

    fn revise(&mut self, out: &mut impl Extend<Decision>) {
        let Some(t) = self.current else {
            return;
        };
        let revision = self
            .last
            .map_or(0, |d| if d.tick == t { d.revision + 1 } else { 0 });
        let d = self.compute(t, revision);
        emit(out, d);
    }

    /// Judges every source on its own at instant `time`; fills the engines' input.
    fn judge(&self, time: TimeNs, t: Tick, input: &mut TickInput) -> Judged {
        let p = &self.cfg.danger;
        let mut j = Judged::default();
        for s in Source::ALL {
            let slot = &self.slots[s];
            let Some(l) = slot.latest else { continue };
            let age = time.saturating_since(l.time).max(0);
            if age > self.cfg.deadlines.of(s) {
                continue;
            }
            j.fresh = j.fresh.with(s);
            input.sources[s] = SourceInput {
                state: Some(l.k),
                delivered: slot.delivered_at == Some(t),
            };
            // The nearer of the raw and the smoothed distance (a trailing mean
            // must not hide a close reading), and the worst case in time: the
            // car may have come this much closer since.
            let nearest = l.raw.min(l.k.distance.0);
            let worst = (nearest - self.cfg.worst_case_speed * age as f64 * 1e-9).max(0.0);
            let judged = Kinematics {
                distance: Meters(worst),
                speed: if l.speed_known {
                    l.k.speed
                } else {
                    MetersPerSecond(0.0)
                },
                acceleration: if l.speed_known {
                    l.k.acceleration
                } else {
                    MetersPerSecond2(0.0)
                },
            };
            // Skip the logarithm where the answer is known: at or below
            // min_distance it is a veto; with no speed and no acceleration
            // the guarded danger is 0.
            let g = if worst <= p.min_distance {
                Danger::Level(f64::INFINITY)
            } else if !l.speed_known {
                Danger::Level(0.0)
            } else {
                p.guarded(&judged)
            };
            let veto =
                worst <= p.min_distance || g.level().is_none_or(|x| x.is_nan() || x >= p.threshold);
            if veto {
                j.vetoes = j.vetoes.with(s);
                if Self::safe_when_taken(p, nearest, &judged) {
                    j.aged_vetoes = j.aged_vetoes.with(s);
                }
            } else if l.speed_supports && s != Source::DroneCamera && !self.veto_only.contains(s) {
                j.supports = j.supports.with(s);
            }
        }
        j
    }

    /// Whether a vetoing sample was safe when taken: beyond `min_distance`
    /// and below the threshold at its own distance (the judged kinematics
    /// with the worst case in time taken back out). Only on the veto path.
    fn safe_when_taken(p: &DangerParams, nearest: f64, judged: &Kinematics) -> bool {
        if nearest <= p.min_distance || nearest.is_nan() {
            return false;
        }
        let at_origin = Kinematics {
            distance: Meters(nearest),
            ..*judged
        };
        p.guarded(&at_origin)
            .level()
            .is_some_and(|x| x < p.threshold)
    }

    /// Feeds the tracking fusion of `pending`'s engines every raw sample of
    /// tick `t` from the sources that feed the engines on this tick, in
    /// time order (a late sample is re-filtered by the tracker itself).
    fn feed_trackers(&mut self, t: Tick, input: &TickInput) {
        let mut all = [(TimeNs(0), Source::Range, 0.0f64); 3 * TICK_SAMPLES];
        let mut n = 0;
        for s in Source::ALL {
            let i = input.sources[s];
            if i.state.is_none() || !i.delivered {
                continue;
            }
            for &(time, d) in self.slots[s].tick_samples.of(t) {
                all[n] = (time, s, d);
                n += 1;
            }
        }
        let all = &mut all[..n];
        all.sort_by_key(|x| (x.0, x.1));
        let local = matches!(self.cfg.degraded, Degraded::Local);
        for &(time, s, d) in all.iter() {
            // Refusals are counted by the tracker itself.
            let _ = self.pending.full.measure(s, time, Meters(d));
            if local {
                let _ = self.pending.local.measure(s, time, Meters(d));
            }
        }
    }

    /// Computes tick `t` from the committed state into `pending`.
    fn compute(&mut self, t: Tick, revision: u32) -> Decision {
        let time = t.time();
        let valid_until = self.valid_until(time);
        let mut input = TickInput {
            time,
            sources: PerSource::default(),
        };
        let j = self.judge(time, t, &mut input);
        let drone_ok = self.drone_alive
            && j.fresh.contains(Source::DroneCamera)
            && !self.veto_only.contains(Source::DroneCamera);
        if !drone_ok {
            // A lost or unsynchronised drone feeds neither engine, even if
            // its last sample is young (it may still veto).
            input.sources[Source::DroneCamera] = SourceInput::default();
        }
        for s in self.veto_only.iter() {
            input.sources[s] = SourceInput::default();
        }
        // Computed in place: `pending` starts as a copy of the committed state.
        self.pending.clone_from(&self.committed);
        if self.cfg.fusion == FusionMethod::Tracking {
            self.feed_trackers(t, &input);
        }
        let st = &mut self.pending;
        let full = st.full.step(&input);
        // The local engine decides only with `Degraded::Local`; otherwise its
        // output is never read, so it is not stepped (half the engine cost).
        let local = match self.cfg.degraded {
            Degraded::Local => Some(st.local.step(&input)),
            Degraded::Single { .. } => None,
        };
        let p = &self.cfg.danger;
        let method = self.cfg.fusion;
        let (mode, danger, fused) = if drone_ok {
            (
                Mode::Full,
                full.danger_of(method),
                full.verdict_of(method, p),
            )
        } else {
            match self.cfg.degraded {
                Degraded::Single { source } if j.fresh.contains(source) => {
                    let v = if j.supports.contains(source) {
                        Verdict::Cross
                    } else {
                        Verdict::Wait
                    };
                    (Mode::SingleSensor, full.per_source[source], v)
                }
                Degraded::Local => match local {
                    Some(l) if !l.defined.is_empty() => (
                        Mode::LocalFusion,
                        l.danger_of(method),
                        l.verdict_of(method, p),
                    ),
                    _ => (Mode::NoFreshSource, Danger::Unknown, Verdict::Wait),
                },
                _ => (Mode::NoFreshSource, Danger::Unknown, Verdict::Wait),
            }
        };
        let vetoed = !j.vetoes.is_empty();
        let supported = !j.supports.is_empty();
        let raw = if mode != Mode::NoFreshSource && !vetoed && supported {
            fused
        } else {
            Verdict::Wait
        };
        // A *dangerous* tick — a veto, or the fusion saying WAIT on supported
        // data — starts the hold. A WAIT for want of data (nothing fresh, no
        // supporting source yet) observed no danger: it lasts exactly as long
        // as the want, and a mode change settles anyway.
        let dangerous =
            vetoed || (raw == Verdict::Wait && supported && mode != Mode::NoFreshSource);
        if dangerous {
            // The deciding sources: those that vetoed; without a veto, every
            // fresh source (the fusion rests on them all); with none fresh,
            // the slowest deadline of all.
            let deciding = if vetoed { j.vetoes } else { j.fresh };
            // The hold covers the deciding samples' freshness, counted from
            // their own age origin: a sample that vetoes keeps vetoing for as
            // long as it is fresh (its worst case only gets closer), and after
            // that the hold bridges its source's gap up to a full deadline
            // from when it was taken. Counting from the tick instead would add
            // the sample's age again, a WAIT no data asked for. A veto made by
            // the worst case in time alone observed no danger, only the
            // sample's age: it needs no bridge, since it lasts as long as the
            // sample is the source's newest, and a newer sample answers it.
            let mut until = t.plus(i64::from(self.cfg.hold_wait_ticks));
            for s in deciding.iter().filter(|&s| !j.aged_vetoes.contains(s)) {
                if let Some(l) = self.slots[s].latest {
                    let expiry = l.time.saturating_add_ns(self.cfg.deadlines.of(s));
                    until = until.max(Tick::containing(expiry));
                }
            }
            st.hold_until = Some(st.hold_until.map_or(until, |u| u.max(until)));
        }
        if st.mode != Some(mode) {
            if revision == 0 || self.committed.mode != Some(mode) {
                self.counters.mode_changes += 1;
            }
            let settle = ceil_ticks(Self::ms_ns(self.cfg.settle_ms));
            st.settle_until = Some(t.plus(settle));
            st.mode = Some(mode);
        }
        let held = st.hold_until.is_some_and(|u| t <= u);
        let settling = st.settle_until.is_some_and(|u| t < u);
        let verdict = if raw == Verdict::Cross && !held && !settling {
            Verdict::Cross
        } else {
            Verdict::Wait
        };
        let mut used = j.fresh;
        if !drone_ok && !j.vetoes.contains(Source::DroneCamera) {
            used = used.without(Source::DroneCamera);
        }
        let mut uses = PerSource([None; 3]);
        for s in used.iter() {
            if let Some(l) = self.slots[s].latest {
                uses[s] = Some(SourceUse {
                    seq: l.seq,
                    age_ns: time.saturating_since(l.time),
                });
            }
        }
        let d = Decision {
            tick: t,
            time,
            danger,
            verdict,
            mode,
            used: uses,
            revision,
            valid_until,
        };
        if revision == 0 {
            self.counters.decisions += 1;
            for s in j.vetoes.iter() {
                self.counters.vetoes[s] += 1;
            }
            if !vetoed && !supported && mode != Mode::NoFreshSource {
                self.counters.unsupported += 1;
            }
        } else {
            self.counters.revisions += 1;
        }
        self.last = Some(d);
        d
    }
}

/// Unit and regression tests of the live policy (one per hazard of issue 9).
#[cfg(test)]
mod tests {
    use super::*;

    fn ms(t: i64) -> TimeNs {
        TimeNs(t * 1_000_000)
    }

    fn kin(d: f64, v: f64) -> Kinematics {
        Kinematics {
            distance: Meters(d),
            speed: MetersPerSecond(v),
            acceleration: MetersPerSecond2(0.0),
        }
    }

    fn m(source: Source, seq: u64, t_ms: i64, d: f64) -> Measurement {
        Measurement {
            source,
            epoch: 1,
            seq,
            time: ms(t_ms),
            distance: Meters(d),
            kinematics: Some(kin(d, 0.0)),
        }
    }

    fn raw(source: Source, seq: u64, t_ms: i64, d: f64) -> Measurement {
        Measurement {
            kinematics: None,
            ..m(source, seq, t_ms, d)
        }
    }

    /// Collects decisions.
    #[derive(Default)]
    struct Sink(Vec<Decision>);

    impl Sink {
        fn clock(&mut self, d: &mut Decider, t_ms: i64) {
            d.on_clock(ms(t_ms), &mut self.0);
        }
        fn feed(&mut self, d: &mut Decider, x: &Measurement, now_ms: i64) -> Result<(), Rejection> {
            d.on_measurement(x, ms(now_ms), &mut self.0)
        }
    }

    /// Feeds the given sources every 30 ms from `from_ms` to `until_ms` at
    /// distance `dist(t)`; the clock ticks every ms.
    /// A fresh default decider fed on the RSU alone: a clock reading every
    /// millisecond up to `until_ms` and, every 100 ms, the sample
    /// `sample(t_ms)` returns (its `seq` numbered here), or none. Returns
    /// the decider and the last decision of every tick.
    fn rsu_every_100ms(
        until_ms: i64,
        sample: impl Fn(i64) -> Option<Measurement>,
    ) -> (Decider, Vec<Decision>) {
        let mut d = Decider::new(PolicyConfig::default());
        let mut s = Sink::default();
        let mut seq = 0;
        for t in 0..=until_ms {
            s.clock(&mut d, t);
            if t % 100 == 0 {
                if let Some(x) = sample(t) {
                    seq += 1;
                    s.feed(&mut d, &Measurement { seq, ..x }, t).unwrap();
                }
            }
        }
        let ticks = last_per_tick(&s.0);
        (d, ticks)
    }

    fn run_with(
        d: &mut Decider,
        from_ms: i64,
        until_ms: i64,
        sources: &[Source],
        dist: impl Fn(Source, i64) -> f64,
    ) -> Vec<Decision> {
        let mut s = Sink::default();
        for t in from_ms..=until_ms {
            s.clock(d, t);
            if t % 30 == 0 {
                for &src in sources {
                    let x = m(src, t as u64, t, dist(src, t));
                    // Refusals are counted; the tests check the counters.
                    let _ = s.feed(d, &x, t);
                }
            }
        }
        s.0
    }

    fn run(d: &mut Decider, until_ms: i64, drone_until_ms: i64) -> Vec<Decision> {
        let mut out = run_with(d, 0, drone_until_ms.min(until_ms), &Source::ALL, |_, _| 5.0);
        if until_ms > drone_until_ms {
            out.extend(run_with(
                d,
                drone_until_ms + 1,
                until_ms,
                &[Source::Range, Source::WheelchairCamera],
                |_, _| 5.0,
            ));
        }
        out
    }

    fn last_per_tick(v: &[Decision]) -> Vec<Decision> {
        crate::safety::last_per_tick(v)
    }

    #[test]
    fn starts_waiting_then_crosses_with_fresh_far_car() {
        let mut d = Decider::new(PolicyConfig::default());
        let ticks = last_per_tick(&run(&mut d, 1000, 1000));
        assert_eq!(ticks[0].verdict, Verdict::Wait);
        assert!(
            ticks.windows(2).all(|w| w[1].tick.0 == w[0].tick.0 + 1),
            "every tick decided"
        );
        let last = ticks.last().unwrap();
        assert_eq!((last.mode, last.verdict), (Mode::Full, Verdict::Cross));
        assert_eq!(last.sources(), SourceSet::ALL);
        assert_eq!(last.valid_until, TimeNs(last.time.0 + 25_000_000));
    }

    #[test]
    fn tracking_fusion_decides_live_crosses_far_waits_near_and_reports_trust() {
        let cfg = PolicyConfig {
            fusion: FusionMethod::Tracking,
            ..PolicyConfig::default()
        };
        let mut d = Decider::try_new(cfg).unwrap();
        // A standing car 5 m away: the track learns it is not closing.
        let ticks = last_per_tick(&run(&mut d, 3000, 3000));
        let last = ticks.last().unwrap();
        assert_eq!((last.mode, last.verdict), (Mode::Full, Verdict::Cross));
        assert!(last.danger.level().is_some_and(|g| g < 1.0), "{last:?}");
        let tr = d.tracker().expect("tracking configured");
        for s in Source::ALL {
            assert!(tr.counters().accepted[s] > 10, "{s}: {:?}", tr.counters());
            assert!(tr.trust()[s].health > 0.99, "{s}: {:?}", tr.trust());
        }
        // A car closing at 1 m/s from 3 m: WAIT long before any source alone
        // is within the minimum distance.
        let mut d = Decider::try_new(cfg).unwrap();
        let ticks = last_per_tick(&run_with(&mut d, 0, 2000, &Source::ALL, |_, t| {
            3.0 - t as f64 * 1e-3
        }));
        let crossing_late = ticks
            .iter()
            .filter(|x| x.time.0 > 1_000_000_000 && x.verdict == Verdict::Cross)
            .count();
        assert_eq!(crossing_late, 0, "within 2 m and closing: WAIT");
        // Without the tracking fusion configured there is no tracker to report.
        assert!(Decider::new(PolicyConfig::default()).tracker().is_none());
        assert_eq!(
            "tracking".parse::<FusionMethod>(),
            Ok(FusionMethod::Tracking)
        );
    }

    #[test]
    fn drone_silence_degrades_within_deadline_plus_a_tick() {
        let mut d = Decider::new(PolicyConfig::default());
        let ticks = last_per_tick(&run(&mut d, 1000, 480));
        let first_single = ticks.iter().find(|x| x.mode == Mode::SingleSensor).unwrap();
        assert!(
            first_single.time.0 <= ms(480 + 100 + 10).0,
            "{first_single:?}"
        );
        for x in ticks.iter().filter(|x| x.time.0 > ms(480 + 100).0) {
            assert!(x.used[Source::DroneCamera].is_none(), "{x:?}");
            assert_eq!(x.mode, Mode::SingleSensor);
        }
        // Settling: WAIT for settle_ms after the change, then CROSS again.
        let settle_end =
            first_single.time.0 + i64::from(PolicyConfig::default().settle_ms) * 1_000_000;
        assert!(ticks
            .iter()
            .filter(|x| x.time >= first_single.time && x.time.0 < settle_end)
            .all(|x| x.verdict == Verdict::Wait));
        assert_eq!(ticks.last().unwrap().verdict, Verdict::Cross);
    }

    #[test]
    fn lost_liveliness_degrades_at_once_and_nothing_fresh_waits() {
        let mut d = Decider::new(PolicyConfig::default());
        run(&mut d, 500, 500);
        let mut s = Sink::default();
        d.on_drone_liveliness(false, ms(501), &mut s.0);
        assert_eq!(s.0.last().unwrap().mode, Mode::SingleSensor);
        assert_eq!(s.0.last().unwrap().verdict, Verdict::Wait, "settling");
        // Silence everywhere: WAIT once the RSU deadline passes, for good.
        let mut later = Sink::default();
        later.clock(&mut d, 1400);
        let stale_from = ms(480 + 350 + 10);
        for x in later.0.iter().filter(|x| x.time >= stale_from) {
            assert_eq!((x.mode, x.verdict), (Mode::NoFreshSource, Verdict::Wait));
        }
        assert!(!later.0.is_empty());
    }

    #[test]
    fn bad_duplicate_old_and_future_samples_are_counted_not_used() {
        let mut d = Decider::new(PolicyConfig::default());
        let mut s = Sink::default();
        s.clock(&mut d, 100);
        let ok = m(Source::Range, 5, 100, 3.0);
        assert_eq!(s.feed(&mut d, &ok, 100), Ok(()));
        let mut nan = m(Source::Range, 6, 101, f64::NAN);
        assert_eq!(s.feed(&mut d, &nan, 101), Err(Rejection::BadValue));
        nan.distance = Meters(-1.0);
        assert_eq!(s.feed(&mut d, &nan, 101), Err(Rejection::BadValue));
        assert_eq!(s.feed(&mut d, &ok, 102), Err(Rejection::Duplicate));
        assert_eq!(
            s.feed(&mut d, &m(Source::Range, 4, 99, 3.0), 102),
            Err(Rejection::OutOfOrder)
        );
        assert_eq!(
            s.feed(&mut d, &m(Source::Range, 9, 5000, 3.0), 102),
            Err(Rejection::FromTheFuture)
        );
        assert_eq!(
            s.feed(&mut d, &m(Source::DroneCamera, 1, -50, 3.0), 102),
            Err(Rejection::Stale)
        );
        let c = d.counters();
        assert_eq!(c.rejected(Source::Range, Rejection::BadValue), 2);
        assert_eq!(c.rejected(Source::Range, Rejection::Duplicate), 1);
        assert_eq!(c.accepted[Source::Range], 1);
        assert_eq!(
            d.last_decision().unwrap().used[Source::Range].unwrap().seq,
            5
        );
    }

    #[test]
    fn same_events_same_decisions() {
        let mut a = Decider::new(PolicyConfig::default());
        let mut b = Decider::new(PolicyConfig::default());
        assert_eq!(run(&mut a, 700, 300), run(&mut b, 700, 300));
    }

    // ---- Issue 9, hazard 1: one absurd timestamp -------------------------------

    #[test]
    fn hazard1_absurd_timestamp_is_refused_and_the_stream_still_sees_the_car() {
        for stamp in [i64::MIN, i64::MIN + 1, -1_000_000_000_000, i64::MAX] {
            let mut d = Decider::new(PolicyConfig::default());
            let mut s = Sink::default();
            s.clock(&mut d, 0);
            let mut bad = raw(Source::Range, 0, 0, 5.0);
            bad.time = TimeNs(stamp);
            let r = s.feed(&mut d, &bad, 0);
            assert!(
                matches!(r, Err(Rejection::TooOld | Rejection::FromTheFuture)),
                "{stamp}: {r:?}"
            );
            // The real stream: a car approaching at 1 m/s from 4 m, RSU at 10 Hz.
            for i in 1..=30 {
                let t = i * 100;
                s.clock(&mut d, t);
                let x = raw(Source::Range, i as u64, t, 4.0 - 0.1 * i as f64);
                assert_eq!(s.feed(&mut d, &x, t), Ok(()));
            }
            let last = *d.last_decision().unwrap();
            assert_eq!(last.verdict, Verdict::Wait, "{stamp}: car at 1 m");
            assert!(
                d.counters().vetoes[Source::Range] > 0,
                "{stamp}: the RSU registers the car"
            );
        }
    }

    // ---- hazard 2: one implausible value --------------------------------------

    #[test]
    fn hazard2_implausible_drone_distance_cannot_turn_wait_into_cross() {
        let mut d = Decider::new(PolicyConfig::default());
        let out = run_with(&mut d, 0, 1000, &Source::ALL, |s, _| {
            if s == Source::DroneCamera {
                336.0
            } else {
                0.4
            }
        });
        assert!(out.iter().all(|x| x.verdict == Verdict::Wait));
        assert!(
            d.counters()
                .rejected(Source::DroneCamera, Rejection::Implausible)
                > 0
        );
        // Even a plausible outlier (20 m) cannot: vetoes and the robust distance.
        let mut d = Decider::new(PolicyConfig::default());
        let out = run_with(&mut d, 0, 1000, &Source::ALL, |s, _| {
            if s == Source::DroneCamera {
                20.0
            } else {
                0.4
            }
        });
        assert!(out.iter().all(|x| x.verdict == Verdict::Wait));
    }

    // ---- hazard 3: the drone alone ----------------------------------------------

    #[test]
    fn hazard3_drone_alone_never_crosses() {
        let mut d = Decider::new(PolicyConfig::default());
        let out = run_with(&mut d, 0, 2000, &[Source::DroneCamera], |_, _| 8.0);
        assert!(out.iter().all(|x| x.verdict == Verdict::Wait));
        assert!(d.counters().unsupported > 0);
    }

    // ---- unsynchronised remote clock: veto only --------------------------------

    #[test]
    fn a_veto_only_drone_supports_nothing_but_its_veto_still_waits() {
        // Far car everywhere: with the drone veto-only the wheelchair decides
        // on its own (single-sensor mode), never resting on the drone.
        let mut d = Decider::new(PolicyConfig::default());
        let mut sink = Vec::new();
        d.set_veto_only(Source::DroneCamera, true, ms(0), &mut sink);
        assert_eq!(d.veto_only(), SourceSet::only(Source::DroneCamera));
        let out = run_with(&mut d, 0, 2000, &Source::ALL, |_, _| 5.0);
        let tail = &out[out.len() - 50..];
        assert!(tail.iter().all(|x| x.verdict == Verdict::Cross
            && x.mode == Mode::SingleSensor
            && x.used[Source::DroneCamera].is_none()));
        // The drone alone sees the car close: WAIT at once, the drone named.
        let out = run_with(&mut d, 2001, 2300, &Source::ALL, |s, _| {
            if s == Source::DroneCamera {
                0.3
            } else {
                5.0
            }
        });
        let after: Vec<_> = out.iter().filter(|x| x.time.0 >= ms(2040).0).collect();
        assert!(after.iter().all(|x| x.verdict == Verdict::Wait));
        assert!(d.counters().vetoes[Source::DroneCamera] > 0);
        assert!(after.iter().any(|x| x.used[Source::DroneCamera].is_some()));
        // Synchronised again: full mode returns (after the settling period).
        d.set_veto_only(Source::DroneCamera, false, ms(2301), &mut sink);
        let out = run_with(&mut d, 2302, 4000, &Source::ALL, |_, _| 5.0);
        assert!(out[out.len() - 50..]
            .iter()
            .all(|x| x.verdict == Verdict::Cross && x.mode == Mode::Full));
    }

    #[test]
    fn forgetting_a_source_drops_its_samples_at_once() {
        let mut d = Decider::new(PolicyConfig::default());
        let out = run_with(&mut d, 0, 1000, &Source::ALL, |_, _| 5.0);
        assert_eq!(out.last().unwrap().mode, Mode::Full);
        let mut sink = Vec::new();
        d.forget_source(Source::DroneCamera, ms(1001), &mut sink);
        let last = sink.last().unwrap();
        assert!(last.used[Source::DroneCamera].is_none(), "{last:?}");
        assert_ne!(last.mode, Mode::Full);
    }

    // ---- hazard 4: camera ignored ---------------------------------------------

    #[test]
    fn hazard4_own_camera_vetoes_single_sensor_mode() {
        let mut d = Decider::new(PolicyConfig::default());
        let out = run_with(
            &mut d,
            0,
            2000,
            &[Source::Range, Source::WheelchairCamera],
            |s, _| if s == Source::Range { 6.0 } else { 0.3 },
        );
        let ticks = last_per_tick(&out);
        assert!(ticks.iter().any(|x| x.mode == Mode::SingleSensor));
        assert!(out.iter().all(|x| x.verdict == Verdict::Wait));
        assert!(d.counters().vetoes[Source::WheelchairCamera] > 0);
    }

    // ---- hazard 5: stamps from the future ---------------------------------------

    #[test]
    fn hazard5_future_stamps_buy_no_freshness() {
        let mut d = Decider::new(PolicyConfig::default());
        let mut s = Sink::default();
        s.clock(&mut d, 100);
        // 50 ms ahead: refused (skew allowance 5 ms).
        assert_eq!(
            s.feed(&mut d, &m(Source::WheelchairCamera, 1, 150, 3.0), 100),
            Err(Rejection::FromTheFuture)
        );
        // 4 ms ahead: admitted, but aged from its arrival.
        assert_eq!(
            s.feed(&mut d, &m(Source::WheelchairCamera, 2, 104, 3.0), 100),
            Ok(())
        );
        s.clock(&mut d, 150);
        let u = d.last_decision().unwrap().used[Source::WheelchairCamera].unwrap();
        assert_eq!(u.age_ns, ms(40).0, "age from arrival at 100 ms");
        // Stale once a tick lies more than the deadline after the arrival.
        s.clock(&mut d, 205);
        assert!(d.last_decision().unwrap().used[Source::WheelchairCamera].is_some());
        s.clock(&mut d, 215);
        assert!(d.last_decision().unwrap().used[Source::WheelchairCamera].is_none());
        // An honest later sample is not outranked by the future one.
        let mut d = Decider::new(PolicyConfig::default());
        let mut s = Sink::default();
        s.clock(&mut d, 100);
        assert_eq!(s.feed(&mut d, &m(Source::Range, 1, 104, 3.0), 100), Ok(()));
        assert_eq!(s.feed(&mut d, &m(Source::Range, 2, 102, 2.0), 102), Ok(()));
    }

    // ---- also: hold, first speed, gaps, sign, clock, seq, config ---------------

    #[test]
    fn wait_hold_covers_the_rsu_gap() {
        // RSU only (local fusion off: single-sensor on the RSU), far car.
        let (_, ticks) = rsu_every_100ms(3000, |t| {
            let dist = if t == 1900 { 0.3 } else { 5.0 };
            (t != 2000).then(|| m(Source::Range, 0, t, dist))
        });
        assert_eq!(
            ticks.iter().find(|x| x.time == ms(1800)).map(|x| x.verdict),
            Some(Verdict::Cross)
        );
        // One close reading at 1.9 s; the next comes at 2.1 s: no CROSS until
        // the hold (>= the RSU deadline, 350 ms) has run out. The far
        // readings of 2.1 and 2.2 s do not end it early: two safe samples
        // after a veto can be noise (ending the hold on them gave 8 unsafe
        // CROSS ticks in stop_and_go/11, docs/safety.md).
        for x in ticks
            .iter()
            .filter(|x| x.time >= ms(1900) && x.time <= ms(1900 + 350))
        {
            assert_eq!(x.verdict, Verdict::Wait, "{x:?}");
        }
        // And no longer: the close sample vetoed on every tick until 2.09 s,
        // but the hold counts from when it was taken, not from the last
        // tick it vetoed (which would hold until 2.44 s).
        assert_eq!(
            ticks
                .iter()
                .find(|x| x.time == ms(1900 + 350 + 10))
                .map(|x| x.verdict),
            Some(Verdict::Cross)
        );
        assert_eq!(ticks.last().unwrap().verdict, Verdict::Cross);
    }

    #[test]
    fn a_veto_by_age_alone_ends_when_a_newer_sample_answers_it() {
        // RSU only. A car standing at 0.6 m: safe when each sample is taken
        // (beyond min_distance 0.5 m, speed 0), a veto from 30 ms of age on
        // (0.6 - 3.5 m/s x 30 ms < 0.5 m). From 2.0 s it is at 5 m.
        let (_, ticks) = rsu_every_100ms(3000, |t| {
            let dist = if t < 2000 { 0.6 } else { 5.0 };
            Some(m(Source::Range, 0, t, dist))
        });
        let at = |t_ms| ticks.iter().find(|x| x.time == ms(t_ms)).unwrap();
        assert_eq!(at(1990).verdict, Verdict::Wait);
        // The last veto, at 1.99 s, holds for hold_wait_ticks (until 2.09 s),
        // not for the RSU's deadline from its sample (until 2.25 s): the
        // sample of 2.0 s has answered what the age of the old one left open.
        for t in (2000..=2090).step_by(10) {
            assert_eq!(at(t).verdict, Verdict::Wait, "{:?}", at(t));
        }
        assert_eq!(at(2100).verdict, Verdict::Cross, "{:?}", at(2100));
    }

    #[test]
    fn the_sample_after_a_long_interval_supports_no_cross() {
        // RSU only, a far car; 10 Hz, but nothing between 1.5 s and 1.8 s:
        // 300 ms, within the deadline (350 ms) but longer than the RSU's
        // speed interval (150 ms).
        let gap = |t: i64| (1600..1800).contains(&t);
        let (d, ticks) = rsu_every_100ms(2500, |t| (!gap(t)).then(|| m(Source::Range, 0, t, 5.0)));
        let at = |t_ms| ticks.iter().find(|x| x.time == ms(t_ms)).unwrap();
        // Still fresh in the gap, and its speed from before still known.
        assert_eq!(at(1790).verdict, Verdict::Cross, "{:?}", at(1790));
        // The sample of 1.8 s supports nothing (a WAIT for want of data, no
        // hold) until the next regular sample.
        for t in (1800..=1890).step_by(10) {
            assert_eq!(at(t).verdict, Verdict::Wait, "{:?}", at(t));
            assert_eq!(at(t).mode, Mode::SingleSensor);
        }
        assert_eq!(at(1900).verdict, Verdict::Cross, "{:?}", at(1900));
        assert_eq!(d.counters().vetoes[Source::Range], 0);

        // The same gap, but the sample after it sees a close, fast car: its
        // speed, biased low if anything, still vetoes.
        let (d, _) = rsu_every_100ms(1850, |t| {
            (!gap(t)).then(|| match t {
                1800 => Measurement {
                    kinematics: Some(kin(1.5, 1.5)),
                    ..m(Source::Range, 0, t, 1.5)
                },
                _ => m(Source::Range, 0, t, 5.0),
            })
        });
        assert!(d.counters().vetoes[Source::Range] > 0);
    }

    #[test]
    fn first_sample_and_first_after_a_gap_have_unknown_speed() {
        let mut d = Decider::new(PolicyConfig::default());
        let mut s = Sink::default();
        s.clock(&mut d, 0);
        s.feed(&mut d, &m(Source::Range, 1, 0, 5.0), 0).unwrap();
        s.clock(&mut d, 300);
        // One sample: far, but speed unknown: no support.
        assert!(s.0.iter().all(|x| x.verdict == Verdict::Wait));
        assert!(d.counters().unsupported > 0);
        // Raw RSU readings: after a gap longer than the deadline the estimator
        // restarts, so the history does not span the gap.
        let mut d = Decider::new(PolicyConfig::default());
        let mut s = Sink::default();
        for (i, t) in [0, 100, 200, 900, 1000].into_iter().enumerate() {
            s.clock(&mut d, t);
            s.feed(&mut d, &raw(Source::Range, i as u64, t, 5.0), t)
                .unwrap();
        }
        assert_eq!(d.counters().estimator_resets[Source::Range], 1);
        // Sender-supplied rates: after a gap the first sample's speed is
        // unknown again, so a far car with rates cannot support CROSS on it.
        let mut d = Decider::new(PolicyConfig::default());
        let mut s = Sink::default();
        for t in (0..=600).step_by(10) {
            s.clock(&mut d, t);
            if t % 100 == 0 {
                s.feed(&mut d, &m(Source::Range, t as u64, t, 5.0), t)
                    .unwrap();
            }
        }
        assert_eq!(d.last_decision().unwrap().verdict, Verdict::Cross);
        // 500 ms of silence (RSU deadline 350 ms), then one sample.
        for t in (610..=1100).step_by(10) {
            s.clock(&mut d, t);
        }
        s.0.clear();
        s.feed(&mut d, &m(Source::Range, 1100, 1100, 5.0), 1100)
            .unwrap();
        for t in (1101..=1190).step_by(1) {
            s.clock(&mut d, t);
        }
        assert!(s.0.iter().all(|x| x.verdict == Verdict::Wait), "{:?}", s.0);
        assert_eq!(d.counters().estimator_resets[Source::Range], 1);
        let known = |d: &Decider| d.slots[Source::Range].latest.unwrap().speed_known;
        assert!(!known(&d), "first sample after the gap");
        s.feed(&mut d, &m(Source::Range, 1200, 1200, 5.0), 1200)
            .unwrap();
        assert!(known(&d), "second sample of the new run");
    }

    #[test]
    fn live_fused_acceleration_has_the_physical_sign() {
        // A car speeding up must look more dangerous than one at constant speed.
        let p = DangerParams::default();
        let mk = |options| {
            FusionEngine::new(FusionConfig {
                params: p,
                variant: DangerVariant::Guarded,
                members: SourceSet::only(Source::Range),
                options,
            })
        };
        let feed = |e: &mut FusionEngine, t_ms: i64, d: f64| {
            let mut input = TickInput {
                time: ms(t_ms),
                sources: PerSource::default(),
            };
            input.sources[Source::Range] = SourceInput {
                state: Some(kin(d, 0.0)),
                delivered: true,
            };
            e.step(&input)
        };
        let (mut live, mut published) = (mk(FusionOptions::LIVE), mk(FusionOptions::PUBLISHED));
        for (t, d) in [(0, 3.0), (100, 2.99), (200, 2.95)] {
            let a = feed(&mut live, t, d);
            let b = feed(&mut published, t, d);
            if t == 200 {
                assert!(a.fused_acceleration.0 > 0.0 && b.fused_acceleration.0 < 0.0);
            }
        }
    }

    #[test]
    fn backward_clock_step_waits_at_once_until_fresh_data() {
        let mut d = Decider::new(PolicyConfig::default());
        run(&mut d, 1000, 1000);
        assert_eq!(d.last_decision().unwrap().verdict, Verdict::Cross);
        let mut s = Sink::default();
        s.clock(&mut d, 500); // 500 ms back
        assert_eq!(s.0.len(), 1);
        assert_eq!(
            (s.0[0].mode, s.0[0].verdict),
            (Mode::ClockFault, Verdict::Wait)
        );
        assert_eq!(d.counters().clock_steps_back, 1);
        // Time moves on without data: WAIT, no stale CROSS revived.
        s.0.clear();
        for t in 500..900 {
            s.clock(&mut d, t);
        }
        assert!(s.0.iter().all(|x| x.verdict == Verdict::Wait));
        // Fresh data on the new clock: CROSS again eventually.
        let out = run_with(&mut d, 900, 2000, &Source::ALL, |_, _| 5.0);
        assert_eq!(out.last().unwrap().verdict, Verdict::Cross);
        // A step back of less than a tick is jitter, not a fault.
        s.clock(&mut d, 1995);
        assert_eq!(d.counters().clock_steps_back, 1);
    }

    #[test]
    fn forward_clock_jump_waits_at_once() {
        let mut d = Decider::new(PolicyConfig::default());
        run(&mut d, 1000, 1000);
        let mut s = Sink::default();
        s.clock(&mut d, 1000 + 60_000);
        assert_eq!(s.0.len(), 1);
        assert_eq!(
            (s.0[0].mode, s.0[0].verdict),
            (Mode::ClockFault, Verdict::Wait)
        );
        assert_eq!(d.counters().clock_jumps, 1);
    }

    #[test]
    fn sequence_u64_max_blocks_nothing() {
        let mut d = Decider::new(PolicyConfig::default());
        let mut s = Sink::default();
        s.clock(&mut d, 0);
        s.feed(&mut d, &m(Source::Range, u64::MAX, 0, 5.0), 0)
            .unwrap();
        for i in 1..20 {
            let t = i * 100;
            s.clock(&mut d, t);
            assert_eq!(
                s.feed(&mut d, &m(Source::Range, i as u64, t, 5.0), t),
                Ok(())
            );
        }
        // A new epoch with a newer time is accepted too.
        let mut x = m(Source::Range, 0, 2000, 5.0);
        x.epoch = 2;
        s.clock(&mut d, 2000);
        assert_eq!(s.feed(&mut d, &x, 2000), Ok(()));
    }

    #[test]
    fn a_trailing_mean_cannot_hide_a_close_raw_reading() {
        // Found by the property test: raw RSU readings 9.4 m then 0.3 m; the
        // 5-sample mean says 4.9 m. The raw 0.3 m must veto.
        let mut d = Decider::new(PolicyConfig::default());
        let mut s = Sink::default();
        s.feed(&mut d, &raw(Source::Range, 0, 1001, 9.4), 1001)
            .unwrap();
        s.feed(&mut d, &raw(Source::Range, 1, 1030, 0.3), 1031)
            .unwrap();
        s.clock(&mut d, 1385);
        assert!(s.0.iter().all(|x| x.verdict == Verdict::Wait));
        assert!(d.counters().vetoes[Source::Range] > 0);
    }

    #[test]
    fn local_fusion_fallback_crosses_on_far_car_and_vetoes_close_one() {
        let cfg = PolicyConfig {
            degraded: Degraded::Local,
            ..PolicyConfig::default()
        };
        let local = [Source::Range, Source::WheelchairCamera];
        let mut d = Decider::new(cfg);
        let out = run_with(&mut d, 0, 1000, &local, |_, _| 5.0);
        let last = out.last().unwrap();
        assert_eq!(
            (last.mode, last.verdict),
            (Mode::LocalFusion, Verdict::Cross)
        );
        let mut d = Decider::new(cfg);
        let out = run_with(&mut d, 0, 1000, &local, |s, _| {
            if s == Source::Range {
                5.0
            } else {
                0.4
            }
        });
        assert!(out.iter().all(|x| x.verdict == Verdict::Wait));
    }

    #[test]
    fn config_validation_refuses_zero_deadlines_and_holds() {
        assert_eq!(PolicyConfig::default().validate(), Ok(()));
        let mut c = PolicyConfig::default();
        c.deadlines.drone_camera_ms = 0;
        assert_eq!(
            c.validate(),
            Err(ConfigError::ZeroDeadline(Source::DroneCamera))
        );
        let mut c = PolicyConfig::default();
        c.speed_intervals.range_ms = 0;
        assert_eq!(
            c.validate(),
            Err(ConfigError::ZeroSpeedInterval(Source::Range))
        );
        let c = PolicyConfig {
            hold_wait_ticks: 0,
            ..PolicyConfig::default()
        };
        assert_eq!(c.validate(), Err(ConfigError::ZeroHold));
        let c = PolicyConfig {
            max_age_ms: 100,
            ..PolicyConfig::default()
        };
        assert_eq!(c.validate(), Err(ConfigError::MaxAgeTooShort));
        let c = PolicyConfig {
            worst_case_speed: 1.0,
            ..PolicyConfig::default()
        };
        assert_eq!(c.validate(), Err(ConfigError::WorstCaseSpeed));
        let c = PolicyConfig {
            degraded: Degraded::Single {
                source: Source::DroneCamera,
            },
            ..PolicyConfig::default()
        };
        assert_eq!(c.validate(), Err(ConfigError::DroneAsDegraded));
        let mut c = PolicyConfig::default();
        c.danger.threshold = 100.0;
        assert!(matches!(c.validate(), Err(ConfigError::Danger(_))));
        c.danger.threshold = 1.0;
        c.plausibility.min_box_px = 0.0;
        assert_eq!(c.validate(), Err(ConfigError::Plausibility));
        assert!(Decider::try_new(c).is_err());
    }

    #[test]
    fn worst_case_in_time_shrinks_old_distances() {
        // RSU reading 1.8 m, car standing: fresh it is safe; 350 ms old it
        // may be 1.8 - 3.5 * 0.35 = 0.575 m away; at 0.4 s it would be stale.
        let mut d = Decider::new(PolicyConfig::default());
        let mut s = Sink::default();
        for t in (0..=1000).step_by(10) {
            s.clock(&mut d, t);
            if t % 100 == 0 {
                s.feed(&mut d, &m(Source::Range, t as u64, t, 1.8), t)
                    .unwrap();
            }
        }
        assert_eq!(d.last_decision().unwrap().verdict, Verdict::Cross);
        let v0 = d.counters().vetoes[Source::Range];
        // Now a 340 ms silence: the judged distance falls to 0.61 m: still above
        // min_distance (0.5); at 1.7 m it would fall below and veto.
        let mut d2 = Decider::new(PolicyConfig::default());
        let mut s2 = Sink::default();
        for t in (0..=1000).step_by(10) {
            s2.clock(&mut d2, t);
            if t % 100 == 0 {
                s2.feed(&mut d2, &m(Source::Range, t as u64, t, 0.7 + 3.5 * 0.1), t)
                    .unwrap();
            }
        }
        // 1.05 m read, 100 ms later the worst case is 0.7 m > 0.5: no veto by
        // distance; 200 ms old it would be 0.35 m: veto.
        for t in (1010..=1200).step_by(10) {
            s2.clock(&mut d2, t);
        }
        assert!(d2.counters().vetoes[Source::Range] > 0);
        assert_eq!(v0, 0);
    }

    mod properties {
        use super::*;
        use proptest::prelude::*;

        #[derive(Debug, Clone)]
        enum Ev {
            Sample {
                dt_ms: i64,
                source: usize,
                distance: f64,
                speed: f64,
                rates: bool,
                stamp_offset_ms: i64,
                seq: u64,
            },
            Clock {
                dt_ms: i64,
            },
            StepBack {
                ms: i64,
            },
            Liveliness {
                alive: bool,
            },
        }

        fn ev() -> impl Strategy<Value = Ev> {
            prop_oneof![
                8 => (
                    0i64..40,
                    0usize..3,
                    prop_oneof![0.0f64..12.0, Just(0.3), Just(336.0)],
                    0.0f64..4.0,
                    any::<bool>(),
                    -400i64..8,
                    prop_oneof![any::<u64>(), Just(u64::MAX), 0u64..10],
                )
                    .prop_map(|(dt_ms, source, distance, speed, rates, stamp_offset_ms, seq)| {
                        Ev::Sample {
                            dt_ms,
                            source,
                            distance,
                            speed,
                            rates,
                            stamp_offset_ms,
                            seq,
                        }
                    }),
                3 => (0i64..400).prop_map(|dt_ms| Ev::Clock { dt_ms }),
                1 => (0i64..2000).prop_map(|ms| Ev::StepBack { ms }),
                1 => any::<bool>().prop_map(|alive| Ev::Liveliness { alive }),
            ]
        }

        /// Per source: the admitted time and distance of the newest accepted
        /// sample, and how many were accepted since the last clock fault.
        #[derive(Default, Clone, Copy)]
        struct Model {
            latest: Option<(TimeNs, f64)>,
            since_fault: u32,
        }

        proptest! {
            #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]
            #[test]
            fn live_policy_invariants(evs in proptest::collection::vec(ev(), 1..300)) {
                invariants(evs, false)?;
            }

            /// An unsynchronised (veto-only) drone never makes a CROSS: no
            /// CROSS uses it or runs in full mode, and every invariant of
            /// the policy holds, among them that no fresh sample of any
            /// source at or below `min_distance` stands under a CROSS (its
            /// veto still gives WAIT).
            #[test]
            fn a_veto_only_drone_never_makes_cross_and_still_vetoes(
                evs in proptest::collection::vec(ev(), 1..300)
            ) {
                invariants(evs, true)?;
            }
        }

        fn invariants(evs: Vec<Ev>, veto_only_drone: bool) -> Result<(), TestCaseError> {
            let cfg = PolicyConfig::default();
            let mut d = Decider::new(cfg);
            let mut out: Vec<Decision> = Vec::new();
            if veto_only_drone {
                d.set_veto_only(Source::DroneCamera, true, TimeNs(1_000_000_000), &mut out);
            }
            let mut model = [Model::default(); 3];
            let mut now = 1_000_000_000i64;
            let mut seen_fault = false;
            for e in evs {
                out.clear();
                let mut accepted = None;
                match e {
                    Ev::Sample {
                        dt_ms,
                        source,
                        distance,
                        speed,
                        rates,
                        stamp_offset_ms,
                        seq,
                    } => {
                        now += dt_ms * 1_000_000;
                        let src = Source::ALL[source];
                        let stamp = TimeNs(now + stamp_offset_ms * 1_000_000);
                        let m = Measurement {
                            source: src,
                            epoch: 1,
                            seq,
                            time: stamp,
                            distance: Meters(distance),
                            kinematics: rates.then_some(kin(distance, speed)),
                        };
                        if d.on_measurement(&m, TimeNs(now), &mut out).is_ok() {
                            accepted = Some((source, stamp.min(TimeNs(now)), distance));
                        }
                    }
                    Ev::Clock { dt_ms } => {
                        now += dt_ms * 1_000_000;
                        d.on_clock(TimeNs(now), &mut out);
                    }
                    Ev::StepBack { ms } => {
                        now -= ms * 1_000_000;
                        d.on_clock(TimeNs(now), &mut out);
                    }
                    Ev::Liveliness { alive } => d.on_drone_liveliness(alive, TimeNs(now), &mut out),
                }
                // Decisions of one event: ticks in order, none skipped
                // except at a clock fault.
                for w in out.windows(2) {
                    prop_assert!(
                        w[1].mode == Mode::ClockFault
                            || w[1].tick == w[0].tick
                            || w[1].tick.0 == w[0].tick.0 + 1,
                        "{:?} then {:?}",
                        w[0],
                        w[1]
                    );
                }
                let fault_at = out.iter().rposition(|x| x.mode == Mode::ClockFault);
                for (i, x) in out.iter().enumerate() {
                    if accepted.is_some() && i + 1 == out.len() {
                        // Rests on the new sample: checked below.
                        continue;
                    }
                    if fault_at.is_some_and(|f| i >= f) {
                        // The model forgets at the fault (below).
                        prop_assert!(i != fault_at.unwrap() || x.verdict == Verdict::Wait);
                        continue;
                    }
                    check(&cfg, &model, x, seen_fault)?;
                    check_veto_only(veto_only_drone, x)?;
                }
                if fault_at.is_some() {
                    model = [Model::default(); 3];
                    seen_fault = true;
                }
                if let Some((s, t, dist)) = accepted {
                    model[s].latest = Some((t, dist));
                    model[s].since_fault += 1;
                    // The revision just issued saw this sample.
                    if let Some(x) = out.last() {
                        check(&cfg, &model, x, seen_fault)?;
                        check_veto_only(veto_only_drone, x)?;
                    }
                }
                // A decision on every tick: the newest one is at most a
                // tick (plus grace) behind the clock.
                if let Some(last) = d.last_decision() {
                    prop_assert!(
                        now - last.time.0 <= TICK_NS + 5_000_000 || now < last.time.0,
                        "clock {now} but last decision at {:?}",
                        last.time
                    );
                }
            }
            Ok(())
        }

        fn check_veto_only(veto_only_drone: bool, x: &Decision) -> Result<(), TestCaseError> {
            if veto_only_drone && x.verdict == Verdict::Cross {
                prop_assert!(
                    x.used[Source::DroneCamera].is_none(),
                    "CROSS using a veto-only drone: {x:?}"
                );
                prop_assert!(
                    x.mode != Mode::Full,
                    "full mode on a veto-only drone: {x:?}"
                );
            }
            Ok(())
        }

        fn check(
            cfg: &PolicyConfig,
            model: &[Model; 3],
            x: &Decision,
            seen_fault: bool,
        ) -> Result<(), TestCaseError> {
            if x.verdict != Verdict::Cross {
                return Ok(());
            }
            let fresh = |s: Source| {
                model[s.index()].latest.is_some_and(|(t, _)| {
                    let age = x.time.0 - t.0;
                    (0..=cfg.deadlines.of(s)).contains(&age)
                })
            };
            for s in Source::ALL {
                if let (true, Some((_, dist))) = (fresh(s), model[s.index()].latest) {
                    prop_assert!(
                        dist > cfg.danger.min_distance,
                        "CROSS while {s} sees the car at {dist} m: {x:?}"
                    );
                }
            }
            prop_assert!(
                fresh(Source::Range) || fresh(Source::WheelchairCamera),
                "CROSS without a fresh local source (drone alone): {x:?}"
            );
            prop_assert!(
                x.used[Source::Range].is_some() || x.used[Source::WheelchairCamera].is_some()
            );
            prop_assert!(x.mode != Mode::NoFreshSource && x.mode != Mode::ClockFault);
            if seen_fault {
                // After a clock fault: fresh data (two local samples) first.
                prop_assert!(
                    model[0].since_fault >= 2 || model[1].since_fault >= 2,
                    "CROSS after a clock fault without fresh data: {x:?}"
                );
            }
            Ok(())
        }
    }
}
