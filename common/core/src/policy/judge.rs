//! Every source judged on its own, each tick: fresh or not, its distance
//! taken at the worst case in time, whether it vetoes CROSS and whether it
//! supports it (docs/safety.md, rules 3 to 7). A veto needs no agreement and
//! no fusion; the fusions only decide among sources that no one vetoes.

use crate::danger::{Danger, DangerParams, Kinematics};
use crate::fusion::{SourceInput, TickInput};
use crate::source::{Source, SourceSet};
use crate::units::{Meters, MetersPerSecond, MetersPerSecond2, Tick, TimeNs};

use super::decider::Decider;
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
            let (nearest, judged) = worst_case_in_time(&l, self.cfg.worst_case_speed, age);
            if vetoes(p, &judged, l.speed_known) {
                j.vetoes = j.vetoes.with(s);
                if safe_when_taken(p, nearest, &judged) {
                    j.aged_vetoes = j.aged_vetoes.with(s);
                }
            } else if self.supports(s, &l) {
                j.supports = j.supports.with(s);
            }
        }
        j
    }

    /// Rule 7, the support of one source that does not veto: a local source
    /// (never the drone), not veto-only, whose speed may support CROSS.
    fn supports(&self, s: Source, l: &Latest) -> bool {
        l.speed_supports && s != Source::DroneCamera && !self.veto_only.contains(s)
    }
}
