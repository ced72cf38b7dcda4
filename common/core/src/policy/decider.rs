//! The [`Decider`] state machine: its events (measurements, clock
//! readings, drone liveliness, veto-only marks, forgotten sources), the
//! 10 ms tick grid they advance, clock faults, and the revision of the
//! current tick when a later event changes what it rests on. What one tick
//! decides is `Decider::compute`'s, in `rules.rs`.

use crate::admission;
use crate::danger::{Danger, Kinematics, Verdict};
use crate::evidence::Evidence;
use crate::fusion::{FusionConfig, FusionEngine, FusionMethod, FusionOptions};
use crate::kinematics::{EstimatorConfig, KinematicsEstimator};
use crate::measurement::{Measurement, Observed, Rejection};
use crate::source::{PerSource, Source, SourceSet};
use crate::tracking::Tracker;
use crate::units::{MetersPerSecond, MetersPerSecond2, Tick, TimeNs, TICK_NS};

use super::config::{ConfigError, Degraded, PolicyConfig};
use super::decision::{DeciderCounters, Decision, Mode, WaitCause};
use super::judge::Judged;
use super::slot::{Latest, Slot};

/// Per-tick state that a revision recomputes. `clone_from` (the per-tick
/// copy) never allocates: the engines reuse their tracking filter's box.
#[derive(Debug, PartialEq)]
pub(super) struct TickState {
    pub(super) full: FusionEngine,
    pub(super) local: FusionEngine,
    /// Last tick of the WAIT hold in force.
    pub(super) hold_until: Option<Tick>,
    /// First tick after the settling period in force.
    pub(super) settle_until: Option<Tick>,
    pub(super) mode: Option<Mode>,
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
        self.copy_from(src, true);
    }
}

impl TickState {
    /// Copies `src` into this state in place; the local engine only
    /// `with_local`. Without `Degraded::Local` it is never fed nor stepped,
    /// so it stays as fresh in every state and its copy would change
    /// nothing.
    pub(super) fn copy_from(&mut self, src: &Self, with_local: bool) {
        self.full.clone_from(&src.full);
        if with_local {
            self.local.clone_from(&src.local);
        }
        self.hold_until = src.hold_until;
        self.settle_until = src.settle_until;
        self.mode = src.mode;
    }

    /// Swaps this state with `other`; the local engines only `with_local`
    /// (see [`TickState::copy_from`]).
    pub(super) fn swap_with(&mut self, other: &mut Self, with_local: bool) {
        std::mem::swap(&mut self.full, &mut other.full);
        if with_local {
            std::mem::swap(&mut self.local, &mut other.local);
        }
        std::mem::swap(&mut self.hold_until, &mut other.hold_until);
        std::mem::swap(&mut self.settle_until, &mut other.settle_until);
        std::mem::swap(&mut self.mode, &mut other.mode);
    }
}

/// The decision state machine; see the module documentation.
#[derive(Debug, Clone)]
pub struct Decider {
    pub(super) cfg: PolicyConfig,
    pub(super) slots: PerSource<Slot>,
    pub(super) drone_alive: bool,
    /// Sources that may veto but never support CROSS nor feed a fusion
    /// (a remote source whose clock offset is unknown or too uncertain).
    pub(super) veto_only: SourceSet,
    pub(super) current: Option<Tick>,
    pub(super) last_now: Option<TimeNs>,
    pub(super) committed: TickState,
    pub(super) pending: TickState,
    pub(super) last: Option<Decision>,
    pub(super) counters: DeciderCounters,
    /// What each source has shown beyond its newest sample.
    pub(super) evidence: Evidence,
    /// How each source was judged on the newest tick (the belief's terms).
    pub(super) judged: Judged,
}

/// A sender's rates are claims: the speed and acceleration judged are never
/// lower than the receiver's own differences of the same distances. The
/// distance is the sender's own reading (the judgement also takes the raw
/// one; the receiver's trailing mean of it lags).
fn no_safer_than(claimed: Kinematics, own: Kinematics) -> Kinematics {
    Kinematics {
        distance: claimed.distance,
        speed: claimed.speed.max(own.speed),
        acceleration: claimed.acceleration.max(own.acceleration),
    }
}

/// Writes one decision into the caller's sink (no allocation once it has
/// capacity).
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
            evidence: Evidence::default(),
            judged: Judged::default(),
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

    /// The per-tick state of a decider with no history: both engines
    /// empty, no hold, no settling, no mode.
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

    /// Whether the local engine is fed and stepped (`Degraded::Local`).
    pub(super) fn steps_local(&self) -> bool {
        matches!(self.cfg.degraded, Degraded::Local)
    }

    /// `ms` milliseconds in nanoseconds.
    pub(super) fn ms_ns(ms: u32) -> i64 {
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
        self.evidence.forget(source);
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

    /// Records an admitted sample at admitted time `t` into its source's
    /// slot, delivered into `tick`: its gap-free run (a gap longer than the
    /// deadline restarts the estimator, rule 4), its kinematics, whether its
    /// speed is known and may support CROSS, and the tick's raw samples.
    fn record_delivery(&mut self, m: &Measurement, t: TimeNs, tick: Tick) {
        let clear = m.observed == Observed::Clear;
        let v = self.cfg.worst_case_speed;
        if self
            .evidence
            .record(m.source, m.epoch, t, m.distance.0, clear, v)
        {
            self.counters.interleaved[m.source] += 1;
        }
        if clear {
            self.record_clear(m, t, tick);
            return;
        }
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
        let own = slot.estimator.push(t, m.distance).ok();
        let state = match (m.kinematics, own) {
            (Some(claimed), Some(own)) => Some(no_safer_than(claimed, own)),
            (claimed, own) => claimed.or(own),
        };
        let Some(k) = state else {
            slot.run = Some((first, t, n));
            return;
        };
        let n = n.saturating_add(1);
        slot.run = Some((first, t, n));
        let merge = EstimatorConfig::published(m.source).merge_within_ns;
        let known = n >= 2 && t.saturating_since(first) >= merge;
        slot.latest = Some(Latest {
            time: t,
            seq: m.seq,
            k,
            raw: m.distance.0,
            speed_known: known,
            speed_supports: known && interval_ok,
            clear: false,
        });
        slot.car_rates = known.then_some((k.speed, k.acceleration));
        slot.delivered_at = Some(tick);
        slot.tick_samples.push(tick, t, m.distance.0);
    }

    /// A clear observation at admitted time `t`: the source's newest sample
    /// says no car nearer than its distance, judged as a car just beyond it
    /// closing at the worst-case speed. It places no car, feeds no fusion,
    /// and ends the source's run (a car seen next starts a new one, its
    /// speed unknown until two samples).
    fn record_clear(&mut self, m: &Measurement, t: TimeNs, tick: Tick) {
        let slot = &mut self.slots[m.source];
        slot.order.record(m.epoch, m.seq, t);
        if slot.run.is_some() {
            slot.estimator = KinematicsEstimator::new(EstimatorConfig::published(m.source));
        }
        slot.run = None;
        slot.latest = Some(Latest {
            time: t,
            seq: m.seq,
            k: Kinematics {
                distance: m.distance,
                speed: MetersPerSecond(self.cfg.worst_case_speed),
                acceleration: MetersPerSecond2(0.0),
            },
            raw: m.distance.0,
            speed_known: true,
            speed_supports: true,
            clear: true,
        });
        slot.delivered_at = Some(tick);
    }

    /// Rule 9: the grid restarts at `target`, every sample is forgotten, and
    /// WAIT is emitted at once.
    fn clock_fault(&mut self, target: Tick, out: &mut impl Extend<Decision>) {
        self.slots = PerSource(Source::ALL.map(Slot::new));
        self.evidence = Evidence::default();
        self.pending = Self::fresh_state(&self.cfg);
        self.current = Some(target);
        self.committed = self.pending.clone();
        let d = self.fault_decision(target);
        emit(out, d);
    }

    /// The WAIT decision of a clock fault on tick `t` ([`Mode::ClockFault`]).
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
            cause: Some(WaitCause::ClockFault),
        };
        self.last = Some(d);
        d
    }

    /// Until when a decision of instant `time` stands (rule 10).
    pub(super) fn valid_until(&self, time: TimeNs) -> TimeNs {
        time.saturating_add_ns(Self::ms_ns(self.cfg.tick_grace_ms) + 2 * TICK_NS)
    }

    /// Decides every tick after the current one up to `target`, in order;
    /// a gap beyond `max_catchup_ticks` is a clock fault instead.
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
            let with_local = self.steps_local();
            self.committed.swap_with(&mut self.pending, with_local);
            self.current = Some(Tick(t));
            let d = self.compute(Tick(t), 0);
            emit(out, d);
        }
    }

    /// Recomputes the current tick after an event changed what it rests on,
    /// as its next revision.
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
}
