//! The wheelchair's decision state machine: which sources are fresh, which
//! mode the system is in, and the verdict of every 10 ms tick.
//!
//! [`Decider`] turns a stream of events — measurements, drone liveliness
//! changes and clock readings, each with the local time `now` at which it
//! happened — into one [`Decision`] per tick. It is pure and deterministic:
//! the live agent feeds it from Zenoh and the wall clock, `wheelchair
//! evaluate` feeds it the same events from the agent's input recording, and
//! both get the same decisions.
//!
//! Safety rules it enforces:
//! * a source whose newest sample is older than its deadline is *stale* and
//!   feeds nothing; a sample already stale on arrival is dropped and counted;
//! * the drone is *lost* when its liveliness token disappears or its data is
//!   stale; the decision then comes from the degraded policy (the RSU alone
//!   by default, or local fusion of the wheelchair's two sensors), computed
//!   by an engine whose history never held drone data;
//! * with no fresh source the verdict is WAIT, and WAIT is held for
//!   `hold_wait_ticks` after any dangerous tick (the published hysteresis).
//!
//! The fusions themselves are [`crate::fusion`]'s; per-source kinematics for
//! raw measurements are [`crate::kinematics`]'s.

use serde::{Deserialize, Serialize};

use crate::danger::{Danger, DangerParams, DangerVariant, Kinematics, Verdict};
use crate::fusion::{FusedTick, FusionConfig, FusionEngine, FusionMethod, SourceInput, TickInput};
use crate::kinematics::{EstimatorConfig, KinematicsEstimator};
use crate::source::{PerSource, Source, SourceSet};
use crate::units::{Meters, Tick, TimeNs, TICK_NS};

/// What the wheelchair falls back to when the drone is lost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "policy")]
pub enum Degraded {
    /// Decide on one source's own danger (the RSU by default: the table's
    /// most accurate single source).
    Single {
        /// The source.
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
        i64::from(match s {
            Source::Range => self.range_ms,
            Source::WheelchairCamera => self.wheelchair_camera_ms,
            Source::DroneCamera => self.drone_camera_ms,
        }) * 1_000_000
    }
}

/// Everything that shapes the decisions; loaded from the agent's TOML file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PolicyConfig {
    /// Danger function parameters and threshold.
    pub danger: DangerParams,
    /// Danger function variant. Live use must keep `guarded`.
    pub variant: DangerVariant,
    /// Which fusion decides in full and local mode.
    pub fusion: FusionMethod,
    /// Staleness deadlines.
    pub deadlines: Deadlines,
    /// Fallback when the drone is lost.
    pub degraded: Degraded,
    /// Ticks a WAIT is held after any dangerous tick (published: 10).
    pub hold_wait_ticks: u32,
    /// How long after a tick's end the clock emits it if no sample did (ms).
    pub tick_grace_ms: u32,
    /// Samples stamped further ahead of `now` than this are refused (ms). A
    /// peer whose clock runs ahead would otherwise keep its data "fresh"
    /// past the deadline; synchronised robots are well inside 50 ms.
    pub max_future_ms: u32,
    /// A clock gap longer than this many ticks restarts the fusion history
    /// instead of emitting every missed tick.
    pub max_catchup_ticks: u32,
}

impl Default for PolicyConfig {
    fn default() -> Self {
        PolicyConfig {
            danger: DangerParams::default(),
            variant: DangerVariant::Guarded,
            fusion: FusionMethod::Distance,
            deadlines: Deadlines::default(),
            degraded: Degraded::default(),
            hold_wait_ticks: 10,
            tick_grace_ms: 5,
            max_future_ms: 50,
            max_catchup_ticks: 500,
        }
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
}

impl Mode {
    /// Wire code.
    pub fn code(self) -> u8 {
        match self {
            Mode::Full => 0,
            Mode::SingleSensor => 1,
            Mode::LocalFusion => 2,
            Mode::NoFreshSource => 3,
        }
    }
    /// From a wire code.
    pub fn from_code(c: u8) -> Option<Mode> {
        [
            Mode::Full,
            Mode::SingleSensor,
            Mode::LocalFusion,
            Mode::NoFreshSource,
        ]
        .get(c as usize)
        .copied()
    }
}

/// One measurement of the car by one source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measurement {
    /// Who measured.
    pub source: Source,
    /// Sender's process epoch: sequence numbers are ordered within it.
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
    /// Same sequence number as one already used.
    Duplicate,
    /// Older sequence number or timestamp than one already used.
    OutOfOrder,
    /// Older than the source's deadline when it arrived.
    Stale,
    /// Stamped further in the future than `max_future_ms`.
    FromTheFuture,
}

impl Rejection {
    /// All reasons, for counters.
    pub const ALL: [Rejection; 5] = [
        Rejection::BadValue,
        Rejection::Duplicate,
        Rejection::OutOfOrder,
        Rejection::Stale,
        Rejection::FromTheFuture,
    ];
    fn index(self) -> usize {
        Rejection::ALL.iter().position(|r| *r == self).unwrap_or(0)
    }
    /// Stable name.
    pub fn name(self) -> &'static str {
        match self {
            Rejection::BadValue => "bad_value",
            Rejection::Duplicate => "duplicate",
            Rejection::OutOfOrder => "out_of_order",
            Rejection::Stale => "stale",
            Rejection::FromTheFuture => "from_the_future",
        }
    }
}

/// How one source took part in a decision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SourceUse {
    /// Sequence number of the newest sample used.
    pub seq: u64,
    /// Age of that sample at the tick's instant (ns).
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
    pub rejected: PerSource<[u64; 5]>,
    /// Accepted measurements whose own tick had already been decided.
    pub late: u64,
    /// Decisions issued (first versions).
    pub decisions: u64,
    /// Revised decisions issued.
    pub revisions: u64,
    /// Clock gaps that restarted the fusion history.
    pub clock_jumps: u64,
    /// Mode changes.
    pub mode_changes: u64,
}

impl DeciderCounters {
    /// Refusals of `s` for `r`.
    pub fn rejected(&self, s: Source, r: Rejection) -> u64 {
        self.rejected[s][r.index()]
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Slot {
    latest: Option<(TimeNs, u64, Kinematics)>,
    last_seq: Option<(u64, u64)>,
    delivered_at: Option<Tick>,
    estimator: KinematicsEstimator,
}

/// Per-tick state that a revision recomputes.
#[derive(Debug, Clone, PartialEq)]
struct TickState {
    full: FusionEngine,
    local: FusionEngine,
    last_raw_wait: Option<Tick>,
    mode: Option<Mode>,
}

/// The decision state machine; see the module documentation.
#[derive(Debug, Clone)]
pub struct Decider {
    cfg: PolicyConfig,
    slots: PerSource<Slot>,
    drone_alive: bool,
    current: Option<Tick>,
    committed: TickState,
    pending: TickState,
    last: Option<Decision>,
    counters: DeciderCounters,
}

/// Decisions to publish, in tick order.
pub type Decisions = Vec<Decision>;

/// What one measurement produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Decisions to publish, in tick order (possibly none).
    pub decisions: Decisions,
    /// Why the measurement was refused, if it was.
    pub rejected: Option<Rejection>,
}

impl Outcome {
    /// The refusal as a `Result`, for tests.
    pub fn result(&self) -> Result<(), Rejection> {
        self.rejected.map_or(Ok(()), Err)
    }
}

impl Decider {
    /// A decider with no history. The configuration must have been validated
    /// ([`DangerParams::validate`]) by the caller.
    pub fn new(cfg: PolicyConfig) -> Self {
        let state = Self::fresh_state(&cfg);
        let slot = |s| Slot {
            latest: None,
            last_seq: None,
            delivered_at: None,
            estimator: KinematicsEstimator::new(EstimatorConfig::published(s)),
        };
        Decider {
            cfg,
            slots: PerSource(Source::ALL.map(slot)),
            drone_alive: true,
            current: None,
            committed: state.clone(),
            pending: state,
            last: None,
            counters: DeciderCounters::default(),
        }
    }

    fn fresh_state(cfg: &PolicyConfig) -> TickState {
        let engine = |members| {
            FusionEngine::new(FusionConfig {
                params: cfg.danger,
                variant: cfg.variant,
                members,
            })
        };
        TickState {
            full: engine(SourceSet::ALL),
            local: engine(SourceSet::ALL.without(Source::DroneCamera)),
            last_raw_wait: None,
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

    /// Emits the decisions of every tick whose end lies at least the grace
    /// period before `now` and that has none yet. Call it from a timer, and
    /// before every other event with the same `now`.
    pub fn on_clock(&mut self, now: TimeNs) -> Decisions {
        let target =
            Tick((now.0 - i64::from(self.cfg.tick_grace_ms) * 1_000_000).div_euclid(TICK_NS));
        self.advance_to(target)
    }

    /// The drone's liveliness token appeared (`true`) or vanished (`false`).
    pub fn on_drone_liveliness(&mut self, alive: bool, now: TimeNs) -> Decisions {
        let mut out = self.on_clock(now);
        if self.drone_alive != alive {
            self.drone_alive = alive;
            out.extend(self.revise());
        }
        out
    }

    /// Takes one measurement. Returns the decisions it caused — those of
    /// ticks the clock closed first, then the revised decision of its own
    /// tick — and, when it was refused, why.
    pub fn on_measurement(&mut self, m: &Measurement, now: TimeNs) -> Outcome {
        let mut decisions = self.on_clock(now);
        match self.accept(m, now) {
            Ok(tick) => {
                if Some(tick) > self.current {
                    let before = self.current;
                    decisions.extend(self.advance_to(tick.plus(-1)));
                    self.record_delivery(m, tick);
                    decisions.extend(self.advance_to(tick));
                    // `advance_to` declined (a clock jump restarted the grid).
                    if self.current == before {
                        decisions.extend(self.revise());
                    }
                } else {
                    let t = self.current.unwrap_or(tick);
                    if tick < t {
                        self.counters.late += 1;
                    }
                    self.record_delivery(m, t);
                    decisions.extend(self.revise());
                }
                self.counters.accepted[m.source] += 1;
                Outcome {
                    decisions,
                    rejected: None,
                }
            }
            Err(r) => {
                self.counters.rejected[m.source][r.index()] += 1;
                Outcome {
                    decisions,
                    rejected: Some(r),
                }
            }
        }
    }

    /// Validates a measurement and returns the tick it belongs to.
    fn accept(&mut self, m: &Measurement, now: TimeNs) -> Result<Tick, Rejection> {
        let finite_rates = m.kinematics.is_none_or(|k| {
            k.speed.is_finite() && k.acceleration.is_finite() && k.distance.is_finite()
        });
        if !(m.distance.is_finite() && m.distance.0 >= 0.0 && finite_rates) {
            return Err(Rejection::BadValue);
        }
        if m.time.0 > now.0 + i64::from(self.cfg.max_future_ms) * 1_000_000 {
            return Err(Rejection::FromTheFuture);
        }
        let slot = &self.slots[m.source];
        if let Some((epoch, seq)) = slot.last_seq {
            if epoch == m.epoch && m.seq == seq {
                return Err(Rejection::Duplicate);
            }
            if epoch == m.epoch && m.seq < seq {
                return Err(Rejection::OutOfOrder);
            }
        }
        if let Some((t, _, _)) = slot.latest {
            if m.time <= t {
                return Err(Rejection::OutOfOrder);
            }
        }
        let tick = Tick::containing(m.time).max(self.current.unwrap_or(Tick(i64::MIN)));
        if tick.time().0 - m.time.0 > self.cfg.deadlines.of(m.source) {
            return Err(Rejection::Stale);
        }
        Ok(tick)
    }

    fn record_delivery(&mut self, m: &Measurement, tick: Tick) {
        let slot = &mut self.slots[m.source];
        let state = match m.kinematics {
            Some(k) => Some(k),
            None => slot.estimator.push(m.time, m.distance).ok(),
        };
        slot.last_seq = Some((m.epoch, m.seq));
        if let Some(k) = state {
            slot.latest = Some((m.time, m.seq, k));
            slot.delivered_at = Some(tick);
        }
    }

    fn advance_to(&mut self, target: Tick) -> Decisions {
        let mut out = Vec::new();
        let Some(current) = self.current else {
            self.current = Some(target);
            self.committed = self.pending.clone();
            out.push(self.compute(target, 0));
            return out;
        };
        if target <= current {
            return out;
        }
        if target.0 - current.0 > i64::from(self.cfg.max_catchup_ticks) {
            self.counters.clock_jumps += 1;
            self.pending = Self::fresh_state(&self.cfg);
            self.current = Some(target);
            self.committed = self.pending.clone();
            out.push(self.compute(target, 0));
            return out;
        }
        for t in current.0 + 1..=target.0 {
            self.committed = self.pending.clone();
            self.current = Some(Tick(t));
            out.push(self.compute(Tick(t), 0));
        }
        out
    }

    fn revise(&mut self) -> Decisions {
        let Some(t) = self.current else {
            return Vec::new();
        };
        let revision = self
            .last
            .map_or(0, |d| if d.tick == t { d.revision + 1 } else { 0 });
        vec![self.compute(t, revision)]
    }

    /// Computes tick `t` from the committed state into `pending`.
    fn compute(&mut self, t: Tick, revision: u32) -> Decision {
        let mut st = self.committed.clone();
        let time = t.time();
        let mut fresh = SourceSet::EMPTY;
        let mut input = TickInput {
            time,
            sources: PerSource::default(),
        };
        for s in Source::ALL {
            let slot = &self.slots[s];
            if let Some((ts, _, k)) = slot.latest {
                if time.0 - ts.0 <= self.cfg.deadlines.of(s) {
                    fresh = fresh.with(s);
                    input.sources[s] = SourceInput {
                        state: Some(k),
                        delivered: slot.delivered_at == Some(t),
                    };
                }
            }
        }
        let drone_ok = self.drone_alive && fresh.contains(Source::DroneCamera);
        if !drone_ok {
            // A lost drone feeds neither engine, even if its last sample is young.
            input.sources[Source::DroneCamera] = SourceInput::default();
        }
        let full: FusedTick = st.full.step(&input);
        let local: FusedTick = st.local.step(&input);
        let p = &self.cfg.danger;
        let method = self.cfg.fusion;
        let (mode, danger, raw, used) = if drone_ok {
            (
                Mode::Full,
                full.danger_of(method),
                full.verdict_of(method, p),
                full.defined,
            )
        } else {
            match self.cfg.degraded {
                Degraded::Single { source } if fresh.contains(source) => {
                    let g = full.per_source[source];
                    (Mode::SingleSensor, g, p.verdict(g), SourceSet::only(source))
                }
                Degraded::Local if !local.defined.is_empty() => (
                    Mode::LocalFusion,
                    local.danger_of(method),
                    local.verdict_of(method, p),
                    local.defined,
                ),
                _ => (
                    Mode::NoFreshSource,
                    Danger::Unknown,
                    Verdict::Wait,
                    SourceSet::EMPTY,
                ),
            }
        };
        if raw == Verdict::Wait {
            st.last_raw_wait = Some(t);
        }
        let held = st
            .last_raw_wait
            .is_some_and(|w| t.0 - w.0 <= i64::from(self.cfg.hold_wait_ticks));
        let verdict = if held { Verdict::Wait } else { Verdict::Cross };
        if st.mode != Some(mode) {
            if revision == 0 || self.committed.mode != Some(mode) {
                self.counters.mode_changes += 1;
            }
            st.mode = Some(mode);
        }
        let mut uses = PerSource([None; 3]);
        for s in used.iter() {
            if let Some((ts, seq, _)) = self.slots[s].latest {
                uses[s] = Some(SourceUse {
                    seq,
                    age_ns: time.0 - ts.0,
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
        };
        self.pending = st;
        if revision == 0 {
            self.counters.decisions += 1;
        } else {
            self.counters.revisions += 1;
        }
        self.last = Some(d);
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::{MetersPerSecond, MetersPerSecond2};

    fn ms(t: i64) -> TimeNs {
        TimeNs(t * 1_000_000)
    }

    fn m(source: Source, seq: u64, t_ms: i64, d: f64) -> Measurement {
        Measurement {
            source,
            epoch: 1,
            seq,
            time: ms(t_ms),
            distance: Meters(d),
            kinematics: Some(Kinematics {
                distance: Meters(d),
                speed: MetersPerSecond(0.0),
                acceleration: MetersPerSecond2(0.0),
            }),
        }
    }

    /// Feeds all three sources every 30 ms from 0 to `until_ms`, except the
    /// drone after `drone_until_ms`; the clock ticks every ms.
    fn run(d: &mut Decider, until_ms: i64, drone_until_ms: i64) -> Vec<Decision> {
        let mut out = Vec::new();
        let mut seq = 0;
        for t in 0..=until_ms {
            out.extend(d.on_clock(ms(t)));
            if t % 30 == 0 {
                seq += 1;
                for s in Source::ALL {
                    if s == Source::DroneCamera && t > drone_until_ms {
                        continue;
                    }
                    let o = d.on_measurement(&m(s, seq, t, 5.0), ms(t));
                    assert_eq!(o.rejected, None);
                    out.extend(o.decisions);
                }
            }
        }
        out
    }

    fn last_per_tick(v: &[Decision]) -> Vec<Decision> {
        let mut out: Vec<Decision> = Vec::new();
        for d in v {
            match out.last_mut() {
                Some(l) if l.tick == d.tick => *l = *d,
                _ => out.push(*d),
            }
        }
        out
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
    }

    #[test]
    fn lost_liveliness_degrades_at_once_and_nothing_fresh_waits() {
        let mut d = Decider::new(PolicyConfig::default());
        run(&mut d, 500, 500);
        let out = d.on_drone_liveliness(false, ms(501));
        assert_eq!(out.last().unwrap().mode, Mode::SingleSensor);
        // Silence everywhere: WAIT once the RSU deadline passes, for good.
        let later = d.on_clock(ms(2000));
        let stale_from = ms(480 + 350 + 10);
        for x in later.iter().filter(|x| x.time >= stale_from) {
            assert_eq!((x.mode, x.verdict), (Mode::NoFreshSource, Verdict::Wait));
        }
        assert!(!later.is_empty());
    }

    #[test]
    fn bad_duplicate_old_and_future_samples_are_counted_not_used() {
        let mut d = Decider::new(PolicyConfig::default());
        d.on_clock(ms(100));
        let ok = m(Source::Range, 5, 100, 3.0);
        assert!(d.on_measurement(&ok, ms(100)).result().is_ok());
        let mut nan = m(Source::Range, 6, 101, f64::NAN);
        assert_eq!(
            d.on_measurement(&nan, ms(101)).result(),
            Err(Rejection::BadValue)
        );
        nan.distance = Meters(-1.0);
        assert_eq!(
            d.on_measurement(&nan, ms(101)).result(),
            Err(Rejection::BadValue)
        );
        assert_eq!(
            d.on_measurement(&ok, ms(102)).result(),
            Err(Rejection::Duplicate)
        );
        assert_eq!(
            d.on_measurement(&m(Source::Range, 4, 99, 3.0), ms(102))
                .result(),
            Err(Rejection::OutOfOrder)
        );
        assert_eq!(
            d.on_measurement(&m(Source::Range, 9, 5000, 3.0), ms(102))
                .result(),
            Err(Rejection::FromTheFuture)
        );
        assert_eq!(
            d.on_measurement(&m(Source::DroneCamera, 1, -50, 3.0), ms(102))
                .result(),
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
}
