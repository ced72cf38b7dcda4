//! Every source judged on its own, each tick: fresh or not, its distance
//! taken at the worst case in time, whether it vetoes CROSS and whether it
//! supports it (docs/safety.md, rules 3 to 7). A veto needs no agreement and
//! no fusion; the fusions only decide among sources that no one vetoes.

use crate::danger::{Danger, DangerParams, Kinematics};
use crate::fusion::{SourceInput, TickInput};
use crate::source::{PerSource, Source, SourceSet};
use crate::units::{Meters, MetersPerSecond, MetersPerSecond2, Tick, TimeNs, TICK_NS};

use super::decider::Decider;

/// How long a source that interleaved two epochs on its key supports no
/// CROSS after the last interleaving (ns).
const INTERLEAVE_HOLD_NS: i64 = 1_000_000_000;
use super::slot::Latest;

/// How each source was judged on one tick.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Judged {
    /// Rule 3: the sources whose newest sample is within its deadline.
    pub(super) fresh: SourceSet,
    /// Rule 6: the fresh sources that, on their own, make the tick WAIT.
    pub(super) vetoes: SourceSet,
    /// The vetoes that only the worst case in time made: the sample, judged
    /// at its own age origin, was safe.
    pub(super) aged_vetoes: SourceSet,
    /// Rule 7: the fresh local sources with a known speed that, on their
    /// own, say CROSS.
    pub(super) supports: SourceSet,
    /// Per fresh source: the tick's instant and the nearest place its
    /// recent samples put the car at it (where it is placed, rule 6a).
    pub(super) seen: PerSource<Option<(TimeNs, f64)>>,
    /// Per fresh source: the admitted time of the sample its judgement rests
    /// on (the nearest of its recent samples; the hold counts from it).
    pub(super) origin: PerSource<Option<TimeNs>>,
    /// Per fresh source whose newest sample is a car: its admitted time and
    /// raw distance (what may find a lost car).
    pub(super) cars: PerSource<Option<(TimeNs, f64)>>,
    /// The fresh sources whose newest sample is a clear observation.
    pub(super) clear: SourceSet,
    /// Rule 6a: the silent sources whose last car no covering source has
    /// answered for, and that car's worst case is a veto.
    pub(super) unanswered: SourceSet,
    /// Of those, the sources whose dangerous car is one they lost from
    /// their field rather than one they last saw before falling silent.
    pub(super) lost: SourceSet,
    /// Per unanswered source: where that car may be at the tick (m), at
    /// the worst case in time.
    pub(super) unanswered_at: PerSource<Option<f64>>,
}

impl Judged {
    /// Some fresh source vetoes CROSS (rule 6).
    pub(super) fn vetoed(&self) -> bool {
        !self.vetoes.is_empty()
    }

    /// Some fresh local source supports CROSS (rule 7).
    pub(super) fn supported(&self) -> bool {
        !self.supports.is_empty()
    }
}

/// Rule 5, the worst case in time: the nearer of the raw and the smoothed
/// distance (a trailing mean must not hide a close reading), reduced by
/// `worst_case_speed × age` (the car may have come this much closer since).
/// Returns that nearer distance and the kinematics to judge; an unknown
/// speed (rule 4) is judged as no speed and no acceleration.
fn worst_case_in_time(l: &Latest, worst_case_speed: f64, age: i64) -> (f64, Kinematics) {
    let nearest = l.raw.min(l.k.distance.0);
    let worst = (nearest - worst_case_speed * age as f64 * 1e-9).max(0.0);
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
    (nearest, judged)
}

/// Rule 6, the veto: the judged distance at or below `min_distance`, or the
/// guarded danger at or above the threshold (or undefined).
fn vetoes(p: &DangerParams, judged: &Kinematics, speed_known: bool) -> bool {
    let worst = judged.distance.0;
    // Skip the logarithm where the answer is known: at or below
    // min_distance it is a veto; with no speed and no acceleration
    // the guarded danger is 0.
    let g = if worst <= p.min_distance {
        Danger::Level(f64::INFINITY)
    } else if !speed_known {
        Danger::Level(0.0)
    } else {
        p.guarded(judged)
    };
    worst <= p.min_distance || g.level().is_none_or(|x| x.is_nan() || x >= p.threshold)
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

impl Decider {
    /// Judges every source on its own at instant `time` (rules 3 to 7);
    /// fills the engines' input with every fresh source's state.
    pub(super) fn judge(&self, time: TimeNs, t: Tick, input: &mut TickInput) -> Judged {
        let mut j = Judged::default();
        for s in Source::ALL {
            let slot = &self.slots[s];
            let Some(l) = slot.latest else { continue };
            let age = time.saturating_since(l.time).max(0);
            if age > self.cfg.deadlines.of(s) {
                continue;
            }
            j.fresh = j.fresh.with(s);
            if l.clear {
                // Nothing seen: nothing to fuse.
                j.clear = j.clear.with(s);
                self.judge_fresh(s, &l, time, age, &mut j);
                continue;
            }
            input.sources[s] = SourceInput {
                state: Some(l.k),
                delivered: slot.delivered_at == Some(t),
            };
            self.judge_fresh(s, &l, time, age, &mut j);
        }
        for s in Source::ALL {
            if let Some((lost, at)) = self.unanswered_vetoes(s, time, j.fresh) {
                j.vetoes = j.vetoes.with(s);
                j.aged_vetoes = j.aged_vetoes.with(s);
                j.unanswered = j.unanswered.with(s);
                j.unanswered_at[s] = Some(at);
                if lost {
                    j.lost = j.lost.with(s);
                }
            }
        }
        j
    }

    /// Rules 5 to 7 for one fresh source: every recent sample counts (the
    /// nearest of them, each at the worst case in time), then veto or support.
    fn judge_fresh(&self, s: Source, l: &Latest, time: TimeNs, age: i64, j: &mut Judged) {
        let p = &self.cfg.danger;
        let v = self.cfg.worst_case_speed;
        let window = self.cfg.support_ages.of(s);
        let (mut nearest, mut judged) = worst_case_in_time(l, v, age);
        let mut saw_car = !l.clear;
        j.origin[s] = Some(l.time);
        let tick_start = time.saturating_add_ns(-TICK_NS);
        if let Some((d, at, clear)) = self.evidence.nearest_recent(s, time, tick_start, window, v) {
            if d < judged.distance.0 {
                judged.distance = Meters(d);
                j.origin[s] = Some(at);
                nearest = nearest.min(self.evidence.raw_at(s, at).unwrap_or(d));
                saw_car |= !clear;
                if l.clear && !clear {
                    judged = self.remembered_car(s, judged, time);
                }
            }
        }
        j.seen[s] = Some((time, judged.distance.0));
        if !l.clear {
            j.cars[s] = Some((l.time, l.raw));
        }
        let dangerous = vetoes(p, &judged, l.speed_known);
        if dangerous && saw_car {
            j.vetoes = j.vetoes.with(s);
            if safe_when_taken(p, nearest, &judged) {
                j.aged_vetoes = j.aged_vetoes.with(s);
            }
        } else if !dangerous && self.supports(s, l, time, age) {
            // A clear view supports CROSS only if a car just beyond it,
            // closing at the worst-case speed, would be safe; it never vetoes
            // (it saw no car).
            j.supports = j.supports.with(s);
        }
    }

    /// A car the source saw within its support age, after which it reported
    /// a clear view (a missed frame is not a car gone): judged with the
    /// speed and acceleration the source measured for it, as if the clear
    /// frame had not come. The clear view's own speed is the worst case of
    /// a car *beyond its range*, which says nothing of the car seen nearer.
    /// Only when that car's speed is known and no second publisher shares
    /// the key; otherwise it keeps the worst-case speed.
    fn remembered_car(&self, s: Source, judged: Kinematics, time: TimeNs) -> Kinematics {
        match self.slots[s].car_rates {
            Some((speed, acceleration))
                if !self.evidence.interleaving(s, time, INTERLEAVE_HOLD_NS) =>
            {
                Kinematics {
                    distance: judged.distance,
                    speed,
                    acceleration,
                }
            }
            _ => judged,
        }
    }

    /// Rule 6a: a silent source's last car, moved towards the wheelchair at
    /// the worst-case speed since, vetoes while no source that agreed with
    /// it reports (a car seen does not vanish with its sensor). Returns
    /// whether the vetoing car is one the source lost and where it may be
    /// (m), or `None` for no veto.
    fn unanswered_vetoes(&self, s: Source, time: TimeNs, fresh: SourceSet) -> Option<(bool, f64)> {
        let lost = self.evidence.lost(s);
        let unanswered = self.evidence.unanswered(s, fresh);
        let (placed, is_lost) = match (unanswered, lost) {
            (Some(u), Some(l))
                if l.worst_at(time, self.cfg.worst_case_speed)
                    < u.worst_at(time, self.cfg.worst_case_speed) =>
            {
                (l, true)
            }
            (Some(u), _) => (u, false),
            (None, Some(l)) => (l, true),
            (None, None) => return None,
        };
        let v = self.cfg.worst_case_speed;
        let judged = Kinematics {
            distance: Meters(placed.worst_at(time, v)),
            speed: MetersPerSecond(v),
            acceleration: MetersPerSecond2(0.0),
        };
        vetoes(&self.cfg.danger, &judged, true).then_some((is_lost, judged.distance.0))
    }

    /// Rule 7, the support of one source that does not veto: a local source
    /// (never the drone), not veto-only, whose speed may support CROSS, its
    /// sample not overdue (at most its support age old) and its key not
    /// shared by two interleaving epochs.
    fn supports(&self, s: Source, l: &Latest, time: TimeNs, age: i64) -> bool {
        l.speed_supports
            && s != Source::DroneCamera
            && !self.veto_only.contains(s)
            && age <= self.cfg.support_ages.of(s)
            && !self.evidence.interleaving(s, time, INTERLEAVE_HOLD_NS)
    }
}
