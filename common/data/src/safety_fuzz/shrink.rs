//! Shrinking: [`shrink`] cuts an unsafe case down to a small one that
//! still yields an unsafe CROSS, and [`storable`] makes its script
//! storable as JSON.

use super::faults::{Honest, FAULTY_KEYS};
use super::runner::{Attribution, FastRunner, Judge};
use super::scenes::Case;
use crate::hazard_scripts::{Script, ScriptKey};

/// Smallest `x` in `lo..=hi` (steps of `step`) for which `ok(x)` holds,
/// assuming `ok(hi)` and monotony.
fn bisect(mut lo: i64, mut hi: i64, step: i64, mut ok: impl FnMut(i64) -> bool) -> i64 {
    while hi - lo > step {
        let mid = lo + (hi - lo) / 2 / step * step;
        let mid = mid.max(lo + step);
        if ok(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// Shrinks an unsafe case to a smaller one that still yields an unsafe
/// CROSS (overridden by its fault, with [`Judge::fault_caused`]).
pub fn shrink(case: &Case, judge: &Judge, runner: &mut FastRunner) -> Case {
    let mut c = case.clone();
    let mut bad = |c: &Case| judge.bad(runner, c);
    if !bad(&c) {
        return c;
    }
    // The end: just after the first unsafe tick (decisions are causal).
    let base = c.clone();
    c.duration_ms = bisect(0, c.duration_ms, 10, |ms| {
        bad(&Case {
            duration_ms: ms,
            ..base.clone()
        })
    });
    c.honest.retain(|h| h.event.at_ms <= c.duration_ms);
    c.fault.to_ms = c.fault.to_ms.min(c.duration_ms + 1);
    // The start: drop as much as still fails, halving the step.
    let mut step = c.duration_ms / 2 / 10 * 10;
    while step >= 10 {
        let s = c.shifted(step);
        if s.duration_ms > 0 && bad(&s) {
            c = s;
        } else {
            step = step / 2 / 10 * 10;
        }
    }
    c = shrink_fault(c, &mut bad);
    shrink_honest(c, &mut bad)
}

/// Shortens the fault's window: a later end, then a later start.
fn shrink_fault(mut c: Case, bad: &mut impl FnMut(&Case) -> bool) -> Case {
    let base = c.clone();
    if c.fault.to_ms > c.fault.from_ms + 1 {
        c.fault.to_ms = bisect(c.fault.from_ms, c.fault.to_ms, 1, |to| {
            let mut t = base.clone();
            t.fault.to_ms = to;
            bad(&t)
        });
    }
    let mut step = (c.fault.to_ms - c.fault.from_ms) / 2;
    while step >= 1 {
        let mut t = c.clone();
        t.fault.from_ms += step;
        if t.fault.from_ms < t.fault.to_ms && bad(&t) {
            c = t;
        } else {
            step /= 2;
        }
    }
    c
}

/// Drops the honest sensor messages before a window ending at the script's
/// end (the smallest window that still fails), then whole keys.
fn shrink_honest(mut c: Case, bad: &mut impl FnMut(&Case) -> bool) -> Case {
    let sensor = |h: &Honest| h.event.key != ScriptKey::Truth;
    let mut window = 100;
    while window < c.duration_ms {
        let from = c.duration_ms - window;
        let mut t = c.clone();
        t.honest.retain(|h| !sensor(h) || h.event.at_ms >= from);
        if bad(&t) {
            c = t;
            break;
        }
        window *= 2;
    }
    for key in FAULTY_KEYS {
        let mut t = c.clone();
        t.honest.retain(|h| h.event.key != key);
        if t.honest.len() < c.honest.len() && bad(&t) {
            c = t;
        }
    }
    c
}

/// The case's script if it fails, made storable as JSON (which has no NaN
/// nor infinity): such distances become -1 (refused as well), or are
/// dropped, if the case still fails; `None` if it fails in no such form.
pub(super) fn storable(case: &Case, judge: &Judge, runner: &mut FastRunner) -> Option<Script> {
    let script = case.script();
    let fails = |s: &Script, runner: &mut FastRunner| {
        let ticks = runner.attribute(s, case.fault.key, judge.policy, &judge.truth);
        !ticks.is_empty()
            && (!judge.fault_caused || ticks.iter().any(|(_, a)| *a == Attribution::Overridden))
    };
    if script.events.iter().all(|e| e.distance.is_finite()) {
        return fails(&script, runner).then_some(script);
    }
    let mut neg = script.clone();
    neg.events
        .iter_mut()
        .filter(|e| !e.distance.is_finite())
        .for_each(|e| e.distance = -1.0);
    let mut dropped = script;
    dropped.events.retain(|e| e.distance.is_finite());
    [neg, dropped].into_iter().find(|s| fails(s, runner))
}
