//! One tick of the live policy: `Decider::compute` reads as the sequence
//! of rules of docs/safety.md ("The live policy in plain words"), one
//! function per rule: the per-source judgement (rules 3 to 7, `judge.rs`),
//! what feeds the engines, the mode and its fusion, veto and support, the
//! hold and the settling (rule 8), the sources the decision rests on, and
//! the counters.

use crate::danger::{Danger, Verdict};
use crate::fusion::{FusedTick, FusionMethod, SourceInput, TickInput};
use crate::source::{PerSource, Source};
use crate::units::{Meters, Tick, TimeNs, TICK_NS};

use super::config::Degraded;
use super::decider::Decider;
use super::decision::{Decision, Mode, SourceUse, WaitCause};
use super::judge::Judged;
use super::slot::TICK_SAMPLES;

/// Whole ticks covering `ns` (non-negative).
fn ceil_ticks(ns: i64) -> i64 {
    (ns.max(0) + TICK_NS - 1) / TICK_NS
}

/// Every fresh source looked and saw no car, and no fused source has one:
/// there is nothing to fuse, and the fusion's verdict is CROSS (the vetoes
/// and the support still judge each clear observation).
fn nothing_seen(j: &Judged, fused: &FusedTick) -> bool {
    fused.defined.is_empty() && !j.clear.is_empty() && j.clear == j.fresh
}

/// Why the data made the tick WAIT (rules 3, 5 to 7): the first rule that
/// applies. A source's own dangerous sample comes before a remembered car.
fn data_cause(mode: Mode, j: &Judged) -> WaitCause {
    if mode == Mode::NoFreshSource {
        WaitCause::NoFreshSource
    } else if j.vetoed() {
        let own = j.vetoes.iter().any(|s| !j.aged_vetoes.contains(s));
        let aged = j.aged_vetoes.iter().any(|s| !j.unanswered.contains(s));
        if own {
            WaitCause::Veto
        } else if aged {
            WaitCause::AgedVeto
        } else if !j.lost.is_empty() {
            WaitCause::LostCar
        } else {
            WaitCause::UnansweredCar
        }
    } else if !j.supported() {
        WaitCause::Unsupported
    } else {
        WaitCause::Fusion
    }
}

/// Veto and support (rules 6 and 7): the mode's fused verdict stands only
/// when the mode has fresh data, no fresh source vetoes and a fresh local
/// source supports CROSS; otherwise WAIT.
fn vetoed_or_supported(mode: Mode, j: &Judged, fused: Verdict) -> Verdict {
    if mode != Mode::NoFreshSource && !j.vetoed() && j.supported() {
        fused
    } else {
        Verdict::Wait
    }
}

impl Decider {
    /// Computes tick `t` from the committed state into `pending`, rule by
    /// rule; `revision` 0 is the tick's first decision.
    pub(super) fn compute(&mut self, t: Tick, revision: u32) -> Decision {
        let time = t.time();
        let mut input = TickInput {
            time,
            sources: PerSource::default(),
        };
        let j = self.judge(time, t, &mut input);
        self.evidence.place(&j.seen);
        self.evidence.find_lost(&j.cars, self.cfg.worst_case_speed);
        let drone_ok = self.drone_feeds(&j);
        self.withhold_feeds(drone_ok, &mut input);
        let (full, local) = self.step_engines(t, &input);
        let (mode, danger, fused) = self.choose_mode(drone_ok, &j, &full, local.as_ref());
        let raw = vetoed_or_supported(mode, &j, fused);
        self.start_hold(t, mode, raw, danger, &j);
        self.settle_on_mode_change(t, mode, revision);
        let cause = if raw == Verdict::Wait {
            Some(data_cause(mode, &j))
        } else {
            self.hold_or_settling(t)
        };
        let verdict = if cause.is_none() {
            Verdict::Cross
        } else {
            Verdict::Wait
        };
        let d = Decision {
            tick: t,
            time,
            danger,
            verdict,
            mode,
            used: self.used(time, drone_ok, &j),
            revision,
            valid_until: self.valid_until(time),
            cause,
        };
        self.count(revision, mode, &j);
        self.judged = j;
        self.last = Some(d);
        d
    }

    /// Rule 3, the drone's part: the drone feeds the engines only while its
    /// liveliness token is up, its data fresh and its clock trusted.
    fn drone_feeds(&self, j: &Judged) -> bool {
        self.drone_alive
            && j.fresh.contains(Source::DroneCamera)
            && !self.veto_only.contains(Source::DroneCamera)
    }

    /// A lost or unsynchronised drone, and every veto-only source, feed
    /// neither engine, even with a young sample (they may still veto).
    fn withhold_feeds(&self, drone_ok: bool, input: &mut TickInput) {
        if !drone_ok {
            input.sources[Source::DroneCamera] = SourceInput::default();
        }
        for s in self.veto_only.iter() {
            input.sources[s] = SourceInput::default();
        }
    }

    /// The fusions of the tick (rule 7's "the mode's fusion", rule 12's
    /// tracking): `pending` starts as a copy of the committed state, the
    /// tracking filters take the tick's raw samples, and the engines step.
    /// The local engine decides only with `Degraded::Local`; otherwise its
    /// output is never read, so it is neither copied nor stepped (half the
    /// engine cost).
    fn step_engines(&mut self, t: Tick, input: &TickInput) -> (FusedTick, Option<FusedTick>) {
        // Computed in place: `pending` starts as a copy of the committed state.
        let with_local = self.steps_local();
        self.pending.copy_from(&self.committed, with_local);
        if self.cfg.fusion == FusionMethod::Tracking {
            self.feed_trackers(t, input);
        }
        let st = &mut self.pending;
        let full = st.full.step(input);
        let local = with_local.then(|| st.local.step(input));
        (full, local)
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
        let local = self.steps_local();
        for &(time, s, d) in all.iter() {
            // Refusals are counted by the tracker itself.
            let _ = self.pending.full.measure(s, time, Meters(d));
            if local {
                let _ = self.pending.local.measure(s, time, Meters(d));
            }
        }
    }

    /// The mode, with its danger and fused verdict (rules 3 and 7, and the
    /// fallback `[policy.degraded]`): the full fusion while the drone feeds;
    /// without it the degraded single source's own verdict (CROSS only if it
    /// supports) or the local fusion; with nothing fresh to decide on, WAIT.
    fn choose_mode(
        &self,
        drone_ok: bool,
        j: &Judged,
        full: &FusedTick,
        local: Option<&FusedTick>,
    ) -> (Mode, Danger, Verdict) {
        let p = &self.cfg.danger;
        let method = self.cfg.fusion;
        if drone_ok {
            if nothing_seen(j, full) {
                return (Mode::Full, Danger::Level(0.0), Verdict::Cross);
            }
            return (
                Mode::Full,
                full.danger_of(method),
                full.verdict_of(method, p),
            );
        }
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
                Some(l) if nothing_seen(j, l) => {
                    (Mode::LocalFusion, Danger::Level(0.0), Verdict::Cross)
                }
                Some(l) if !l.defined.is_empty() => (
                    Mode::LocalFusion,
                    l.danger_of(method),
                    l.verdict_of(method, p),
                ),
                _ => (Mode::NoFreshSource, Danger::Unknown, Verdict::Wait),
            },
            _ => (Mode::NoFreshSource, Danger::Unknown, Verdict::Wait),
        }
    }

    /// Rule 8, the start of the hold. A *dangerous* tick — a veto, or the
    /// fusion saying WAIT on supported data with a danger it computed —
    /// holds WAIT for `hold_wait_ticks` and until every deciding sample's
    /// deadline has run out. A WAIT for want of data (nothing fresh, no
    /// supporting source yet, a fusion whose window is not yet filled: its
    /// danger unknown) observed no danger: it lasts exactly as long as the
    /// want, and a mode change settles anyway.
    fn start_hold(&mut self, t: Tick, mode: Mode, raw: Verdict, danger: Danger, j: &Judged) {
        let vetoed = j.vetoed();
        let fused_danger = raw == Verdict::Wait
            && j.supported()
            && mode != Mode::NoFreshSource
            && danger.level().is_some();
        let dangerous = vetoed || fused_danger;
        if !dangerous {
            return;
        }
        // The deciding sources: those that vetoed; without a veto, every
        // fresh source (the fusion rests on them all).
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
            if let Some(origin) = j.origin[s] {
                let expiry = origin.saturating_add_ns(self.cfg.deadlines.of(s));
                until = until.max(Tick::containing(expiry));
            }
        }
        let st = &mut self.pending;
        st.hold_until = Some(st.hold_until.map_or(until, |u| u.max(until)));
    }

    /// Rule 8, settling: after every change of mode the verdict is WAIT for
    /// `settle_ms`. A revision that returns to the committed mode is no new
    /// change and is not counted again.
    fn settle_on_mode_change(&mut self, t: Tick, mode: Mode, revision: u32) {
        if self.pending.mode == Some(mode) {
            return;
        }
        if revision == 0 || self.committed.mode != Some(mode) {
            self.counters.mode_changes += 1;
        }
        let settle = ceil_ticks(Self::ms_ns(self.cfg.settle_ms));
        self.pending.settle_until = Some(t.plus(settle));
        self.pending.mode = Some(mode);
    }

    /// Rule 8, the test: tick `t` lies within the hold or the settling
    /// period in force, so it is WAIT whatever the data say.
    fn hold_or_settling(&self, t: Tick) -> Option<WaitCause> {
        if self.pending.hold_until.is_some_and(|u| t <= u) {
            Some(WaitCause::Hold)
        } else if self.pending.settle_until.is_some_and(|u| t < u) {
            Some(WaitCause::Settling)
        } else {
            None
        }
    }

    /// The sources the decision rests on, with their samples' ages
    /// ([`Decision::used`]): every fresh source, except a drone that feeds
    /// no engine and does not veto.
    fn used(&self, time: TimeNs, drone_ok: bool, j: &Judged) -> PerSource<Option<SourceUse>> {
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
        uses
    }

    /// Counts the decision: a first version with its vetoes per source and
    /// whether nothing vetoed yet nothing supported CROSS; or a revision.
    fn count(&mut self, revision: u32, mode: Mode, j: &Judged) {
        if revision != 0 {
            self.counters.revisions += 1;
            return;
        }
        self.counters.decisions += 1;
        for s in j.vetoes.iter() {
            self.counters.vetoes[s] += 1;
        }
        for s in j.unanswered.iter() {
            self.counters.unanswered[s] += 1;
        }
        if !j.vetoed() && !j.supported() && mode != Mode::NoFreshSource {
            self.counters.unsupported += 1;
        }
    }
}
