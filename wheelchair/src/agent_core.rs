//! The wheelchair agent without its transport: every input, whether it
//! arrives live over Zenoh or is read back from a recording, goes through
//! [`AgentCore::apply`] — the one place where events meet the
//! [`Decider`]. The live agent and `wheelchair evaluate` on an input
//! recording therefore cannot drift apart: they run the same function on
//! the same events.
//!
//! Live, [`AgentCore::on_payload`] decodes a payload (refusals counted by
//! key and reason), turns it into the [`InputEvent`] that is recorded, and
//! applies that event; [`AgentCore::on_timer`] closes ticks without
//! arrivals. Offline, [`replay`] applies the recorded events. Neither reads
//! a clock: the caller passes `now`.
//!
//! A flood on one input key is cut by a token bucket per key
//! ([`RateLimit`]), driven by the same `now`: payloads over the rate are
//! counted and dropped before decoding, and neither recorded nor applied,
//! so the recording still replays to the live decisions.
//!
//! Not here: Zenoh sessions, threads, files (see the `wheelchair` binary).

use std::collections::BTreeMap;

use crossing_core::clock_offset::{
    ClockCounters, ClockEstimate, ClockRefusal, ClockUpdate, Exchange, OffsetEstimator, SyncState,
};
use crossing_core::policy::{
    Belief, Decider, DeciderCounters, Decision, Measurement, Mode, PolicyConfig,
};
use crossing_core::units::TimeNs;
use crossing_core::{PerSource, Source, SourceSet};
use crossing_record::record::{last_per_tick, InputEvent};
use crossing_wire::wire::{
    self, DecodeCounters, DecodeError, DistanceEstimate, RsuReading, TruthSample,
};
use serde::Serialize;

/// Which input key a payload arrived on, and so how to read it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKey {
    /// `<p>/wheelchair/rsu/ranges`: an [`RsuReading`].
    RsuRanges,
    /// A [`DistanceEstimate`] that must come from this source.
    Estimate(Source),
    /// `<p>/truth/tracker`: recorded for scoring, never used to decide.
    Truth,
}

/// Where the core's results go: the live agent publishes and records, a
/// replay collects.
pub trait Outputs {
    /// A decision to publish (first versions and revisions, in order).
    fn decision(&mut self, d: &Decision);
    /// An event to append to the input recording.
    fn input(&mut self, e: &InputEvent);
    /// Whether [`Outputs::belief`] is wanted now (someone watches it).
    fn wants_belief(&self) -> bool {
        false
    }
    /// The decider's belief behind the newest decision of an event.
    fn belief(&mut self, _b: &Belief) {}
}

/// Counters of the core, for the status key and `status.json`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct CoreStatus {
    /// The decider's own counters.
    pub decider: DeciderCounters,
    /// Refused payloads per key, by reason.
    pub refused: BTreeMap<String, BTreeMap<&'static str, u64>>,
    /// Mode of the newest decision.
    pub last_mode: Option<Mode>,
    /// Drone liveliness tokens currently present.
    pub drone_tokens: i64,
    /// Payloads dropped by the per-key rate limit, per key.
    pub rate_limited: BTreeMap<String, u64>,
    /// Per remote source (by name): its clock offset and sync state.
    pub clock: BTreeMap<&'static str, ClockStatus>,
    /// The tracking fusion's trust in each source and its counters; only
    /// with `fusion = "tracking"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tracking: Option<TrackingStatus>,
}

/// The tracking fusion in the status (`tracking`): per source its trust
/// and what became of its samples, and the tracks started.
#[derive(Debug, Clone, Default, Serialize)]
pub struct TrackingStatus {
    /// Per source (by name).
    pub sources: BTreeMap<&'static str, TrackedSource>,
    /// Tracks started (the first, after a coast, after persistent gating).
    pub tracks_started: u64,
    /// Of those, restarts after every source disagreed for a while.
    pub reinitialised: u64,
}

/// One source as the tracking fusion sees it.
#[derive(Debug, Clone, Default, Serialize)]
pub struct TrackedSource {
    /// Trust in [0, 1]: its measurement variance is divided by this (1 = full weight).
    pub health: f64,
    /// Moving average of its normalized innovation squared (1 when consistent).
    pub nis_avg: f64,
    /// Samples used.
    pub accepted: u64,
    /// Samples outside the Mahalanobis gate.
    pub gated: u64,
    /// Samples judged on probation (joining a track), not used.
    pub probation: u64,
    /// NaN, infinite or negative distances refused.
    pub bad_value: u64,
    /// Out-of-sequence samples applied by re-filtering.
    pub refiltered: u64,
    /// Out-of-sequence samples older than the re-filtering history (dropped).
    pub too_late: u64,
}

impl TrackingStatus {
    /// The status of a tracker.
    pub fn of(t: &crossing_core::tracking::Tracker) -> Self {
        let c = t.counters();
        TrackingStatus {
            sources: Source::ALL
                .into_iter()
                .map(|s| {
                    (
                        s.name(),
                        TrackedSource {
                            health: t.trust()[s].health,
                            nis_avg: t.trust()[s].nis_avg,
                            accepted: c.accepted[s],
                            gated: c.gated[s],
                            probation: c.probation[s],
                            bad_value: c.bad_value[s],
                            refiltered: c.refiltered[s],
                            too_late: c.too_late[s],
                        },
                    )
                })
                .collect(),
            tracks_started: c.tracks_started,
            reinitialised: c.reinitialised,
        }
    }
}

/// One remote source's clock, for the status (`clock.<source>`).
#[derive(Debug, Clone, Default, Serialize)]
pub struct ClockStatus {
    /// `synced` (its samples count in full), or why it is veto-only:
    /// `unknown` (no estimate yet, or re-estimating after a step),
    /// `too_uncertain`, `expired` (no exchange for too long).
    pub state: Option<SyncState>,
    /// Remote minus local clock at `at_ns` (ns), drift applied.
    pub offset_ns: Option<i64>,
    /// The bound on the offset's error at `at_ns` (ns).
    pub uncertainty_ns: Option<i64>,
    /// Round trip of the exchange the estimate rests on (ns).
    pub rtt_ns: Option<i64>,
    /// Remote clock rate minus local (ppm); 0 until tracked.
    pub drift_ppm: Option<f64>,
    /// Whether the drift was measured yet.
    pub drift_tracked: bool,
    /// Local time of the newest exchange in the estimate (ns).
    pub at_ns: Option<i64>,
    /// Exchanges in the estimator's window.
    pub samples: u32,
    /// Exchanges offered, accepted, and steps of the remote clock seen.
    pub exchanges: u64,
    /// Exchanges that entered the window.
    pub accepted: u64,
    /// Steps of the remote clock detected (each made it veto-only until
    /// re-estimated).
    pub steps: u64,
    /// Exchanges refused, by reason (only in the local status.json).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub refused: BTreeMap<&'static str, u64>,
    /// Queries without a (decodable, matching) reply in time.
    pub unanswered: u64,
}

impl CoreStatus {
    /// All refused payloads, whatever the key and reason.
    pub fn refused_total(&self) -> u64 {
        self.refused.values().flat_map(|m| m.values()).sum()
    }
    /// All payloads dropped by the rate limit.
    pub fn rate_limited_total(&self) -> u64 {
        self.rate_limited.values().sum()
    }
}

/// The per-key rate limit on payload arrivals: a token bucket per key,
/// refilled at `per_second`, holding at most `burst` payloads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateLimit {
    /// Sustained payloads per second per key.
    pub per_second: f64,
    /// Payloads that may arrive at once after a quiet spell.
    pub burst: f64,
}

impl RateLimit {
    /// 500 payloads/s with bursts of 100 per key: the fastest real input
    /// (a 30 fps camera, a 10-40 Hz RSU, the recorded run's streams)
    /// stays an order of magnitude below, while a flood of 10 000 payloads
    /// a second is cut to 5 % before any decoding.
    pub const DEFAULT: RateLimit = RateLimit {
        per_second: 500.0,
        burst: 100.0,
    };
}

/// One key's bucket.
#[derive(Debug, Clone, Copy)]
struct Bucket {
    tokens: f64,
    last: TimeNs,
    dropped: u64,
}

impl Bucket {
    /// Takes one token at `now` if there is one.
    fn take(&mut self, now: TimeNs, limit: RateLimit) -> bool {
        // A clock that stepped back refills nothing (never a free burst).
        let dt_ns = now.0.saturating_sub(self.last.0).max(0);
        self.tokens = (self.tokens + dt_ns as f64 * 1e-9 * limit.per_second).min(limit.burst);
        self.last = TimeNs(self.last.0.max(now.0));
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            true
        } else {
            self.dropped += 1;
            false
        }
    }
}

/// The wheelchair's decision loop, minus its transport; see the module docs.
#[derive(Debug)]
pub struct AgentCore {
    decider: Decider,
    refused: BTreeMap<String, DecodeCounters>,
    drone_tokens: i64,
    last_clock_record: Option<TimeNs>,
    /// The newest timer reading that was applied but not recorded: it is
    /// recorded after all if the next event turns out to be a clock fault,
    /// so that the replay closes the same ticks before the fault.
    unrecorded_clock: Option<TimeNs>,
    /// Decisions of the event being handled, published after it is
    /// recorded; reused, so the decision path allocates nothing.
    decided: Vec<Decision>,
    /// Reused for every event: the decision path allocates nothing.
    scratch: Vec<Decision>,
    limit: RateLimit,
    buckets: BTreeMap<String, Bucket>,
    /// Sources stamped on another robot's clock: mapped onto ours.
    remote: SourceSet,
    /// Per remote source: the estimate in force (from recorded events).
    clock: PerSource<Option<ClockEstimate>>,
    /// Per remote source: its sync state after the newest event.
    clock_state: PerSource<SyncState>,
    /// Per remote source: the live estimator (fed by exchanges; its results
    /// enter as recorded `ClockOffset` events).
    estimators: PerSource<OffsetEstimator>,
    /// Per remote source: queries that got no usable reply.
    unanswered: PerSource<u64>,
}

/// How often a plain clock reading is recorded even when nothing else
/// happens: often enough that a replay never sees a silent stretch long
/// enough to look like a clock gap.
const CLOCK_RECORD_PERIOD_NS: i64 = 1_000_000_000;

impl AgentCore {
    /// A core with no history.
    pub fn new(cfg: PolicyConfig) -> Self {
        Self::with_rate_limit(cfg, RateLimit::DEFAULT)
    }

    /// A core with no history and this per-key rate limit.
    pub fn with_rate_limit(cfg: PolicyConfig, limit: RateLimit) -> Self {
        let remote = SourceSet::only(Source::DroneCamera);
        AgentCore {
            // A remote source's offset is unknown until exchanged: veto only.
            decider: Decider::new(cfg).with_veto_only(remote),
            refused: BTreeMap::new(),
            drone_tokens: 0,
            last_clock_record: None,
            unrecorded_clock: None,
            decided: Vec::with_capacity(64),
            scratch: Vec::with_capacity(64),
            limit,
            buckets: BTreeMap::new(),
            remote,
            clock: PerSource([None; 3]),
            clock_state: PerSource([SyncState::Unknown; 3]),
            estimators: PerSource::default(),
            unanswered: PerSource([0; 3]),
        }
    }

    /// One clock exchange with the remote `source` completed at `now` (its
    /// `t4`): the estimator takes it; a changed estimate or a step of the
    /// remote clock is recorded and applied as an [`InputEvent::ClockOffset`].
    /// A refused exchange is counted and changes nothing.
    pub fn on_clock_exchange(
        &mut self,
        source: Source,
        x: &Exchange,
        now: TimeNs,
        out: &mut impl Outputs,
    ) -> ClockUpdate {
        if !self.remote.contains(source) {
            return ClockUpdate::Refused(ClockRefusal::OutOfOrder);
        }
        let u = self.estimators[source].push(x);
        let event = match u {
            ClockUpdate::Refused(_) => return u,
            ClockUpdate::Accepted => InputEvent::ClockOffset {
                now_ns: now.0,
                source,
                estimate: self.estimators[source].estimate(),
                step: false,
            },
            ClockUpdate::Step { .. } => InputEvent::ClockOffset {
                now_ns: now.0,
                source,
                estimate: None,
                step: true,
            },
        };
        self.step(&event, true, out);
        u
    }

    /// Exchanges in `source`'s estimator window since its last reset.
    pub fn clock_samples(&self, source: Source) -> usize {
        self.estimators[source].len()
    }

    /// A clock query to `source` got no usable reply in time (counted only).
    pub fn on_clock_unanswered(&mut self, source: Source) {
        self.unanswered[source] += 1;
    }

    /// Re-derives every remote source's sync state at `now` and tells the
    /// decider which are veto-only.
    fn update_sync(&mut self, now: TimeNs, out: &mut Vec<Decision>) {
        for s in self.remote.iter() {
            let state = self
                .decider
                .config()
                .clock
                .state(self.clock[s].as_ref(), now);
            self.clock_state[s] = state;
            self.decider
                .set_veto_only(s, state != SyncState::Synced, now, out);
        }
    }

    /// A remote source's stamp mapped onto the local clock with the
    /// estimate in force (unmapped while there is none: the source is then
    /// veto-only, and a stamp far off is refused by admission anyway).
    fn map(&self, m: &Measurement) -> Measurement {
        match (self.remote.contains(m.source), &self.clock[m.source]) {
            (true, Some(e)) => Measurement {
                time: e.to_local(m.time),
                ..*m
            },
            _ => *m,
        }
    }

    /// The decider (for its configuration and counters).
    pub fn decider(&self) -> &Decider {
        &self.decider
    }

    /// Decodes a payload that arrived on `key` at `now`, records what it
    /// was (or why it was refused) and applies it.
    pub fn on_payload(
        &mut self,
        input: InputKey,
        key: &str,
        bytes: &[u8],
        now: TimeNs,
        out: &mut impl Outputs,
    ) {
        let limit = self.limit;
        let bucket = match self.buckets.get_mut(key) {
            Some(b) => b,
            None => self.buckets.entry(key.to_owned()).or_insert(Bucket {
                tokens: limit.burst,
                last: now,
                dropped: 0,
            }),
        };
        if !bucket.take(now, limit) {
            return;
        }
        let event = match decode(input, bytes) {
            Ok(Decoded::Measurement(m)) => InputEvent::Measurement { now_ns: now.0, m },
            Ok(Decoded::Truth(truth)) => InputEvent::Truth {
                now_ns: now.0,
                truth,
            },
            Err(e) => {
                self.refused.entry(key.to_owned()).or_default().count(e);
                InputEvent::Refused {
                    now_ns: now.0,
                    key: key.to_owned(),
                    reason: e.name().to_owned(),
                    bytes: bytes.len(),
                }
            }
        };
        self.step(&event, true, out);
    }

    /// A drone liveliness token appeared (`present`) or vanished. The drone
    /// is alive while at least one of its tokens is present.
    pub fn on_liveliness(&mut self, present: bool, now: TimeNs, out: &mut impl Outputs) {
        self.drone_tokens += if present { 1 } else { -1 };
        let event = InputEvent::Liveliness {
            now_ns: now.0,
            source: Source::DroneCamera,
            alive: self.drone_tokens > 0,
        };
        self.step(&event, true, out);
    }

    /// The tick timer fired at `now`. The reading is recorded when it
    /// shapes the tick grid (the first one, one that restarted the history
    /// after a clock jump) and once a second, so the offline replay steps
    /// the same ticks.
    pub fn on_timer(&mut self, now: TimeNs, out: &mut impl Outputs) {
        let due = self
            .last_clock_record
            .is_none_or(|t| now.0.saturating_sub(t.0) >= CLOCK_RECORD_PERIOD_NS);
        self.step(&InputEvent::Clock { now_ns: now.0 }, due, out);
    }

    /// The last clock reading before shutdown: recorded and applied alike,
    /// so the replay ends on the same tick as the live run.
    pub fn on_shutdown(&mut self, now: TimeNs, out: &mut impl Outputs) {
        self.step(&InputEvent::Clock { now_ns: now.0 }, true, out);
    }

    /// Applies `event`, records it when `record` says so or when it shaped
    /// the tick grid (the first decision, a clock fault either way), and
    /// publishes its decisions. Before a clock fault the newest unrecorded
    /// timer reading is recorded too: the live run closed ticks up to it
    /// before the fault restarted the grid, and the replay must as well.
    fn step(&mut self, event: &InputEvent, record: bool, out: &mut impl Outputs) {
        let before = *self.decider.counters();
        let veto_before = self.decider.veto_only();
        let mut decided = std::mem::take(&mut self.decided);
        self.apply(event, &mut |d| decided.push(d));
        let after = self.decider.counters();
        // A change of a source's veto-only flag shapes the decisions from
        // this event on: recorded, so the replay flips it at the same point.
        let fault = after.clock_jumps != before.clock_jumps
            || after.clock_steps_back != before.clock_steps_back
            || self.decider.veto_only() != veto_before;
        let now = TimeNs(event.now_ns());
        if record || fault || before.decisions == 0 {
            if let (true, Some(t)) = (fault, self.unrecorded_clock) {
                out.input(&InputEvent::Clock { now_ns: t.0 });
            }
            out.input(event);
            self.unrecorded_clock = None;
            if matches!(event, InputEvent::Clock { .. }) {
                self.last_clock_record = Some(now);
            }
        } else {
            self.unrecorded_clock = Some(now);
        }
        let decided_any = !decided.is_empty();
        for d in decided.drain(..) {
            out.decision(&d);
        }
        self.decided = decided;
        if decided_any && out.wants_belief() {
            if let Some(b) = self.decider.belief() {
                out.belief(&b);
            }
        }
    }

    /// Applies one event to the decider: the only mapping of events onto
    /// decisions, live and offline.
    pub fn apply(&mut self, e: &InputEvent, sink: &mut impl FnMut(Decision)) {
        let mut out = std::mem::take(&mut self.scratch);
        out.clear();
        let now = TimeNs(e.now_ns());
        if let InputEvent::ClockOffset {
            source,
            estimate,
            step,
            ..
        } = e
        {
            if self.remote.contains(*source) {
                self.clock[*source] = *estimate;
                if *step {
                    // Its samples were mapped with the old offset.
                    self.decider.forget_source(*source, now, &mut out);
                }
            }
        }
        self.update_sync(now, &mut out);
        let out = &mut out;
        match e {
            InputEvent::Measurement { now_ns, m } => {
                // A refusal is counted by the decider (and in the status).
                let m = self.map(m);
                let _ = self.decider.on_measurement(&m, TimeNs(*now_ns), out);
            }
            InputEvent::Liveliness {
                now_ns,
                source: Source::DroneCamera,
                alive,
            } => self
                .decider
                .on_drone_liveliness(*alive, TimeNs(*now_ns), out),
            InputEvent::Liveliness { now_ns, .. }
            | InputEvent::Truth { now_ns, .. }
            | InputEvent::Refused { now_ns, .. }
            | InputEvent::ClockOffset { now_ns, .. }
            | InputEvent::Clock { now_ns } => self.decider.on_clock(TimeNs(*now_ns), out),
        }
        for d in out.drain(..) {
            sink(d);
        }
        self.scratch = std::mem::take(out);
    }

    /// What has been counted so far.
    pub fn status(&self) -> CoreStatus {
        CoreStatus {
            decider: *self.decider.counters(),
            refused: self
                .refused
                .iter()
                .map(|(k, c)| {
                    let by = DecodeError::ALL
                        .iter()
                        .filter(|e| c.get(**e) > 0)
                        .map(|e| (e.name(), c.get(*e)))
                        .collect();
                    (k.clone(), by)
                })
                .collect(),
            last_mode: self.decider.last_decision().map(|d| d.mode),
            drone_tokens: self.drone_tokens,
            rate_limited: self
                .buckets
                .iter()
                .filter(|(_, b)| b.dropped > 0)
                .map(|(k, b)| (k.clone(), b.dropped))
                .collect(),
            clock: self
                .remote
                .iter()
                .map(|s| (s.name(), self.clock_status(s)))
                .collect(),
            tracking: self.decider.tracker().map(TrackingStatus::of),
        }
    }

    fn clock_status(&self, s: Source) -> ClockStatus {
        let c: &ClockCounters = self.estimators[s].counters();
        let e = self.clock[s];
        ClockStatus {
            state: Some(self.clock_state[s]),
            offset_ns: e.map(|e| e.offset_at(e.updated).0),
            uncertainty_ns: e.map(|e| e.uncertainty().0),
            rtt_ns: e.map(|e| e.rtt.0),
            drift_ppm: e.map(|e| e.drift_ppm),
            drift_tracked: e.is_some_and(|e| e.drift_tracked),
            at_ns: e.map(|e| e.updated.0),
            samples: e.map_or(0, |e| e.samples),
            exchanges: c.exchanges,
            accepted: c.accepted,
            steps: c.steps,
            refused: ClockRefusal::ALL
                .iter()
                .filter(|r| c.refused[r.index()] > 0)
                .map(|r| (r.name(), c.refused[r.index()]))
                .collect(),
            unanswered: self.unanswered[s],
        }
    }
}

enum Decoded {
    Measurement(Measurement),
    Truth(TruthSample),
}

fn decode(input: InputKey, bytes: &[u8]) -> Result<Decoded, DecodeError> {
    match input {
        InputKey::RsuRanges => {
            wire::decode::<RsuReading>(bytes).map(|r| Decoded::Measurement(r.measurement()))
        }
        InputKey::Estimate(src) => wire::decode::<DistanceEstimate>(bytes).and_then(|e| {
            if e.source == src {
                Ok(Decoded::Measurement(e.measurement()))
            } else {
                Err(DecodeError::WrongKind)
            }
        }),
        InputKey::Truth => wire::decode::<TruthSample>(bytes).map(Decoded::Truth),
    }
}

/// Runs an input recording through a fresh core and returns the last
/// decision of every tick (as the live agent recorded them) and the
/// decider's counters. `progress(events done)` is called every 4096 events.
pub fn replay(
    events: &[InputEvent],
    cfg: PolicyConfig,
    mut progress: impl FnMut(usize),
) -> (Vec<Decision>, DeciderCounters) {
    let mut core = AgentCore::new(cfg);
    let mut all = Vec::new();
    for (i, e) in events.iter().enumerate() {
        if i % 4096 == 0 {
            progress(i);
        }
        core.apply(e, &mut |d| all.push(d));
    }
    (last_per_tick(all), *core.decider.counters())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crossing_core::danger::Verdict;

    #[derive(Default)]
    struct Collect {
        decisions: Vec<Decision>,
        inputs: Vec<InputEvent>,
    }
    impl Outputs for Collect {
        fn decision(&mut self, d: &Decision) {
            self.decisions.push(*d);
        }
        fn input(&mut self, e: &InputEvent) {
            self.inputs.push(e.clone());
        }
    }

    /// The replay equals the live run tick by tick; on a difference, names
    /// the first one rather than printing thousands of decisions.
    fn assert_same_ticks(replayed: &[Decision], live: &[Decision]) {
        if let Some(i) =
            (0..replayed.len().max(live.len())).find(|&i| replayed.get(i) != live.get(i))
        {
            panic!(
                "replay differs from live at decision {i} of {}/{}:\n replayed {:?}\n live     {:?}\n live before {:?}",
                replayed.len(),
                live.len(),
                replayed.get(i),
                live.get(i),
                i.checked_sub(1).and_then(|j| live.get(j)),
            );
        }
    }

    fn ms(t: i64) -> TimeNs {
        TimeNs(t * 1_000_000)
    }

    fn rsu(seq: u64, t_ms: i64, d: f64) -> Vec<u8> {
        wire::encode(&RsuReading {
            epoch: 1,
            seq,
            time_ns: ms(t_ms).0,
            ranges: [d; 4],
        })
    }

    /// A live session of payloads, liveliness changes and timer wakes.
    fn live_session(core: &mut AgentCore, out: &mut Collect) {
        for t in 0..2000i64 {
            if t % 10 == 0 {
                core.on_timer(ms(t), out);
            }
            if t % 100 == 0 {
                core.on_payload(
                    InputKey::RsuRanges,
                    "p/rsu",
                    &rsu(t as u64, t, 4.0),
                    ms(t),
                    out,
                );
            }
            if t == 500 {
                core.on_liveliness(true, ms(t), out);
                core.on_payload(InputKey::RsuRanges, "p/rsu", b"\x07junk", ms(t), out);
            }
            if t == 1500 {
                core.on_liveliness(false, ms(t), out);
            }
        }
        core.on_shutdown(ms(2000), out);
    }

    #[test]
    fn the_recorded_inputs_replay_to_the_live_decisions() {
        let mut core = AgentCore::new(PolicyConfig::default());
        let mut out = Collect::default();
        live_session(&mut core, &mut out);
        let (replayed, counters) = replay(&out.inputs, PolicyConfig::default(), |_| {});
        assert_same_ticks(&replayed, &last_per_tick(out.decisions.clone()));
        assert_eq!(counters, *core.decider().counters());
        assert!(replayed.iter().any(|d| d.verdict == Verdict::Cross));
    }

    #[test]
    fn tracking_fusion_replays_exactly_and_its_trust_is_in_the_status() {
        let cfg = PolicyConfig {
            fusion: crossing_core::fusion::FusionMethod::Tracking,
            ..PolicyConfig::default()
        };
        let mut core = AgentCore::new(cfg);
        let mut out = Collect::default();
        live_session(&mut core, &mut out);
        let (replayed, counters) = replay(&out.inputs, cfg, |_| {});
        assert_same_ticks(&replayed, &last_per_tick(out.decisions.clone()));
        assert_eq!(counters, *core.decider().counters());
        let v = serde_json::to_value(core.status()).unwrap();
        let rsu = &v["tracking"]["sources"]["range"];
        assert!(rsu["accepted"].as_u64().unwrap() >= 10, "{v}");
        assert_eq!(rsu["health"].as_f64(), Some(1.0), "{v}");
        assert!(v["tracking"]["tracks_started"].as_u64().unwrap() >= 1);
        // Not configured: no `tracking` object at all.
        let plain = serde_json::to_value(AgentCore::new(PolicyConfig::default()).status()).unwrap();
        assert!(plain.get("tracking").is_none(), "{plain}");
    }

    #[test]
    fn a_refused_payload_is_counted_by_key_and_reason_and_recorded() {
        let mut core = AgentCore::new(PolicyConfig::default());
        let mut out = Collect::default();
        core.on_payload(InputKey::RsuRanges, "p/rsu", &[], ms(0), &mut out);
        let wrong_source = wire::encode(&DistanceEstimate {
            source: Source::DroneCamera,
            epoch: 1,
            seq: 1,
            time_ns: 0,
            published_ns: 0,
            distance: 3.0,
            rates: None,
            detection: None,
            observed: crossing_core::policy::Observed::Car,
        });
        core.on_payload(
            InputKey::Estimate(Source::WheelchairCamera),
            "p/cam",
            &wrong_source,
            ms(1),
            &mut out,
        );
        let s = core.status();
        assert_eq!(s.refused["p/rsu"]["empty"], 1);
        assert_eq!(s.refused["p/cam"]["wrong_kind"], 1);
        assert!(
            matches!(out.inputs[1], InputEvent::Refused { ref reason, .. } if reason == "wrong_kind")
        );
    }

    #[test]
    fn timer_readings_are_recorded_first_then_once_a_second() {
        let mut core = AgentCore::new(PolicyConfig::default());
        let mut out = Collect::default();
        for t in 0..2500i64 {
            core.on_timer(ms(t), &mut out);
        }
        let clocks: Vec<i64> = out
            .inputs
            .iter()
            .map(|e| match e {
                InputEvent::Clock { now_ns } => *now_ns,
                _ => panic!("only clock readings expected"),
            })
            .collect();
        assert_eq!(clocks, vec![0, ms(1000).0, ms(2000).0]);
    }

    #[test]
    fn drone_tokens_are_counted_and_the_drone_lives_while_one_is_present() {
        let mut core = AgentCore::new(PolicyConfig::default());
        let mut out = Collect::default();
        core.on_liveliness(true, ms(0), &mut out);
        core.on_liveliness(true, ms(1), &mut out);
        core.on_liveliness(false, ms(2), &mut out);
        let alive: Vec<bool> = out
            .inputs
            .iter()
            .filter_map(|e| match e {
                InputEvent::Liveliness { alive, .. } => Some(*alive),
                _ => None,
            })
            .collect();
        assert_eq!(alive, vec![true, true, true]);
        core.on_liveliness(false, ms(3), &mut out);
        assert!(matches!(
            out.inputs.last(),
            Some(InputEvent::Liveliness { alive: false, .. })
        ));
        assert_eq!(core.status().drone_tokens, 0);
    }

    #[test]
    fn a_flood_on_one_key_is_cut_to_the_rate_and_counted_without_touching_others() {
        let limit = RateLimit {
            per_second: 100.0,
            burst: 10.0,
        };
        let mut core = AgentCore::with_rate_limit(PolicyConfig::default(), limit);
        let mut out = Collect::default();
        // 10 000 payloads a second on one key for one second: 1 every 100 us.
        for i in 0..10_000i64 {
            let t = TimeNs(i * 100_000);
            core.on_payload(InputKey::RsuRanges, "p/flood", b"\x07junk", t, &mut out);
        }
        // A real stream on another key, 20 Hz, in the same second.
        for i in 0..20i64 {
            core.on_payload(
                InputKey::RsuRanges,
                "p/rsu",
                &rsu(i as u64 + 1, i * 50, 4.0),
                ms(i * 50),
                &mut out,
            );
        }
        let s = core.status();
        let passed = s.refused["p/flood"]["wrong_version"];
        // The burst, then 100/s for (almost) one second.
        assert!((105..=111).contains(&passed), "{passed} passed");
        assert_eq!(s.rate_limited["p/flood"], 10_000 - passed);
        assert!(
            !s.rate_limited.contains_key("p/rsu"),
            "the real stream lost nothing"
        );
        assert_eq!(s.rate_limited_total(), 10_000 - passed);
        // Dropped payloads are neither recorded nor applied.
        let recorded = out
            .inputs
            .iter()
            .filter(|e| matches!(e, InputEvent::Refused { key, .. } if key == "p/flood"))
            .count() as u64;
        assert_eq!(recorded, passed);
        let (replayed, counters) = replay(&out.inputs, PolicyConfig::default(), |_| {});
        assert_same_ticks(&replayed, &last_per_tick(out.decisions.clone()));
        assert_eq!(counters, *core.decider().counters());
    }

    #[test]
    fn the_bucket_refills_with_time_and_a_clock_step_back_refills_nothing() {
        let limit = RateLimit {
            per_second: 10.0,
            burst: 2.0,
        };
        let mut b = Bucket {
            tokens: 2.0,
            last: ms(1000),
            dropped: 0,
        };
        assert!(b.take(ms(1000), limit));
        assert!(b.take(ms(1000), limit));
        assert!(!b.take(ms(1000), limit));
        assert!(!b.take(ms(500), limit), "stepping back gives no token");
        assert!(!b.take(ms(1050), limit), "half a token after 50 ms");
        assert!(b.take(ms(1100), limit), "one token after 100 ms");
        assert!(b.take(ms(9000), limit) && b.take(ms(9000), limit));
        assert!(!b.take(ms(9000), limit), "never more than the burst");
        assert_eq!(b.dropped, 4);
    }

    /// Issue 9: a backward step of the wheelchair's clock. On the real
    /// binary this needs the system clock changed, so it is tested here, on
    /// the core the binary runs, through its timer and payload entry points.
    #[test]
    fn backward_clock_step_on_the_timer_waits_at_once() {
        use crossing_core::policy::Mode;
        let mut core = AgentCore::new(PolicyConfig::default());
        let mut out = Collect::default();
        let base = 10_000;
        for t in 0..1500i64 {
            if t % 10 == 0 {
                core.on_timer(ms(base + t), &mut out);
            }
            if t % 100 == 0 {
                let t = base + t;
                core.on_payload(
                    InputKey::RsuRanges,
                    "p/rsu",
                    &rsu(t as u64, t, 4.0),
                    ms(t),
                    &mut out,
                );
            }
        }
        assert_eq!(out.decisions.last().unwrap().verdict, Verdict::Cross);
        // The clock steps back by 3 s while CROSS stands.
        let n = out.decisions.len();
        core.on_timer(ms(base + 1500 - 3000), &mut out);
        let after = &out.decisions[n..];
        assert!(!after.is_empty(), "a decision at once");
        assert!(after
            .iter()
            .all(|d| d.verdict == Verdict::Wait && d.mode == Mode::ClockFault));
        assert_eq!(core.decider().counters().clock_steps_back, 1);
        // The old samples are forgotten: no CROSS until fresh data has
        // rebuilt a speed and the settling period passed.
        let t0 = base + 1500 - 3000;
        let n = out.decisions.len();
        for t in 1..1000i64 {
            if t % 10 == 0 {
                core.on_timer(ms(t0 + t), &mut out);
            }
            if t % 100 == 0 {
                let t = t0 + t;
                core.on_payload(
                    InputKey::RsuRanges,
                    "p/rsu",
                    &rsu(100_000 + t as u64, t, 4.0),
                    ms(t),
                    &mut out,
                );
            }
        }
        let first_cross = out.decisions[n..]
            .iter()
            .find(|d| d.verdict == Verdict::Cross)
            .expect("CROSS returns on fresh data");
        assert!(
            first_cross.time.0 >= ms(t0 + 200).0,
            "not before two fresh samples and the settling: {first_cross:?}"
        );
        // The recording replays to the same decisions (the step is recorded).
        core.on_shutdown(ms(t0 + 999), &mut out);
        let (replayed, _) = replay(&out.inputs, PolicyConfig::default(), |_| {});
        assert_same_ticks(&replayed, &last_per_tick(out.decisions.clone()));
    }

    /// The clock-jump restart at the agent core (a real clock step needs
    /// root, so the steps are given as `now` readings, as the live timer
    /// would read them): a backward step and a forward jump each emit a
    /// `ClockFault` WAIT from the very call that saw them, no CROSS follows
    /// before fresh samples and the settling period, and the recording
    /// replays to the same decisions (the jump's reading is recorded).
    #[test]
    fn clock_steps_emit_clock_fault_wait_at_once_and_replay() {
        use crossing_core::policy::Mode;
        let mut core = AgentCore::new(PolicyConfig::default());
        let mut out = Collect::default();
        let mut seq = 0;
        // Wall readings: 0..1000 ms, then the clock steps back by 600 ms
        // (reads 400..1400), then jumps 10 s ahead (11_400..12_400).
        let mut run = |core: &mut AgentCore, out: &mut Collect, from: i64, to: i64| {
            for t in from..to {
                if t % 10 == 0 {
                    core.on_timer(ms(t), out);
                }
                if t % 100 == 0 {
                    seq += 1;
                    core.on_payload(InputKey::RsuRanges, "p/rsu", &rsu(seq, t, 4.0), ms(t), out);
                }
            }
        };
        run(&mut core, &mut out, 0, 1000);
        assert_eq!(
            out.decisions.last().map(|d| d.verdict),
            Some(Verdict::Cross)
        );
        for (from, to) in [(400, 1400), (11_400, 12_400)] {
            let n = out.decisions.len();
            let faults = |c: &AgentCore| {
                let k = c.decider().counters();
                k.clock_jumps + k.clock_steps_back
            };
            let before = faults(&core);
            core.on_timer(ms(from), &mut out);
            assert_eq!(faults(&core), before + 1, "step to {from} ms");
            let first = out.decisions.get(n).expect("a decision at once");
            assert_eq!(
                (first.verdict, first.mode),
                (Verdict::Wait, Mode::ClockFault),
                "step to {from} ms: {first:?}"
            );
            assert!(out.decisions[n..]
                .iter()
                .all(|d| d.verdict == Verdict::Wait));
            run(&mut core, &mut out, from + 1, to);
            let after: Vec<&Decision> = out.decisions[n..].iter().collect();
            let first_cross = after
                .iter()
                .find(|d| d.verdict == Verdict::Cross)
                .expect("CROSS again on fresh far samples");
            // Two fresh RSU samples (100 ms apart) and 200 ms of settling.
            assert!(
                first_cross.time.0 >= ms(from + 200).0,
                "CROSS {} ms after the step",
                (first_cross.time.0 - ms(from).0) / 1_000_000
            );
        }
        core.on_shutdown(ms(12_400), &mut out);
        let (replayed, counters) = replay(&out.inputs, PolicyConfig::default(), |_| {});
        assert_same_ticks(&replayed, &last_per_tick(out.decisions.clone()));
        assert_eq!(
            (counters.clock_steps_back, counters.clock_jumps),
            (1, 1),
            "one step back, one jump ahead"
        );
    }
}
