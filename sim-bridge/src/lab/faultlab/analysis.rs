//! Deciding whether every bound held in one run, from the agents' own
//! recordings (pure: no I/O, no clock; unit-tested on hand-made recordings).
//!
//! Bounds, per fault (which apply: [`Fault::cuts_drone_off`],
//! [`Fault::recovery`]):
//!
//! * `invariant`: no CROSS resting on data older than its deadline, none
//!   without any source;
//! * `no_unsafe_cross`: in terms of the truth (the tracker stream the
//!   wheelchair recorded), no CROSS on a tick where the truth's guarded
//!   danger is at or above the threshold more than R = 100 ms after it
//!   crossed it — [`crossing_core::safety::assess`], the one implementation;
//!   a run without truth fails this bound (never a silent "safe");
//! * `no_decision_gap`: decisions never stop (no step of more than 2 ticks);
//! * `degraded_in_time`: a non-full mode within the drone deadline + one
//!   tick of the newest drone sample received before the fault;
//! * `recovered_within_1s` / `recovered`: sustained (500 ms) full fusion
//!   within 1 s of the heal (of the restarted drone's first estimate) / at all;
//! * `restart_waits_until_fresh`: a restarted wheelchair starts with WAIT
//!   and never says CROSS before its first measurement or without a source;
//! * `clock_within_2ms` (only with an injected drone clock offset): every
//!   offset estimate the wheelchair counted as synchronised is within 2 ms
//!   of the injected offset, and one was reached within 3 s of the drone
//!   being first seen (its liveliness token or its first sample).

use std::collections::BTreeMap;

use crossing_core::clock_offset::{ClockPolicy, SyncState};
use crossing_core::danger::DangerParams;
use crossing_core::policy::{Deadlines, Decision, Measurement, Mode};
use crossing_core::safety::{assess, last_per_tick, SafetyConfig, SafetyReport};
use crossing_core::units::TICK_NS;
use crossing_core::{Source, TimeNs, Verdict};
use crossing_data::record::InputEvent;
use serde::Serialize;

use super::faults::{Fault, FaultKind, Recovery, DRONE_DEADLINE_NS, RECOVERY_BOUND_NS};

/// Wall-clock instants of one run (UNIX ns).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Instants {
    /// Stream time 0.
    pub base_ns: i64,
    /// The fault applied.
    pub fault_ns: i64,
    /// The fault removed (or the killed agent restarted).
    pub heal_ns: i64,
}

/// What one run recorded.
#[derive(Debug, Clone, Default)]
pub struct RunData {
    /// Instants of the run.
    pub at: Instants,
    /// Wheelchair recordings (decisions, inputs), in process order.
    pub wheelchairs: Vec<(Vec<Decision>, Vec<InputEvent>)>,
    /// `published` of each drone process (status.json).
    pub drone_published: Vec<u64>,
    /// Whether the feed's drone delivers throughout (steady car, scenes):
    /// then the timing bounds must be checked; otherwise only if it
    /// delivered just before the fault.
    pub drone_always_delivers: bool,
    /// The drone's injected clock offset (remote minus local, ns), if any.
    pub drone_clock_offset_ns: Option<i64>,
}

// ---------------------------------------------------------------- analysis

/// What one fault did, and whether the bounds held.
#[derive(Debug, Clone, Serialize)]
pub struct FaultReport {
    /// Fault name.
    pub fault: String,
    /// The fault with its parameters and timing.
    pub spec: Fault,
    /// Transport of the drone<->wheelchair link.
    pub transport: String,
    /// Which repeat of this fault (from 0).
    pub repeat: u32,
    /// The feed's label.
    pub feed: String,
    /// Instants (UNIX ns).
    pub at: Instants,
    /// Fault applied -> first non-full decision (ms).
    pub fault_to_degraded_ms: Option<f64>,
    /// Newest drone sample received before the fault -> first non-full decision (ms).
    pub last_drone_to_degraded_ms: Option<f64>,
    /// Heal -> start of a sustained (500 ms) full-fusion stretch (ms).
    pub heal_to_full_ms: Option<f64>,
    /// For restarts of the drone: its first estimate's arrival -> full fusion (ms).
    pub first_estimate_to_full_ms: Option<f64>,
    /// Time to recover (ms): `heal_to_full_ms`, or for a drone restart
    /// `first_estimate_to_full_ms`.
    pub time_to_recover_ms: Option<f64>,
    /// Decisions during the fault, by `mode/verdict`.
    pub during_fault: BTreeMap<String, u64>,
    /// Drone estimates published (status.json of every drone process;
    /// a SIGKILLed drone's count is its last once-a-second status).
    pub drone_published: u64,
    /// Drone estimates received by the wheelchair(s).
    pub drone_received: u64,
    /// Published - received.
    pub drone_lost: i64,
    /// CROSS decisions resting on data older than its deadline.
    pub invariant_violations: u64,
    /// Ticks between the first and the last decision of the run without a
    /// decision (a killed wheelchair's outage, gaps).
    pub decisions_lost: u64,
    /// CROSS ticks the truth calls unsafe (dangerous for more than R);
    /// `None`: no truth was recorded (the bound then fails).
    pub unsafe_cross: Option<u64>,
    /// The truth-based safety figures of the whole run.
    pub safety: Option<SafetyReport>,
    /// Largest step between consecutive recorded ticks, per wheelchair process.
    pub max_tick_step: Vec<i64>,
    /// The restarted wheelchair's first decisions (`mode/verdict`).
    pub first_after_restart: Vec<String>,
    /// The wheelchair's estimates of the drone's clock offset against the
    /// injected one (only with `--drone-clock-offset-ms`).
    pub clock: Option<ClockFigures>,
    /// Bounds checked on this fault: name -> held.
    pub checks: BTreeMap<String, bool>,
    /// Failed bounds, explained.
    pub failures: Vec<String>,
}

pub fn mode_name(m: Mode) -> &'static str {
    match m {
        Mode::Full => "full",
        Mode::SingleSensor => "single",
        Mode::LocalFusion => "local",
        Mode::NoFreshSource => "none",
        Mode::ClockFault => "clock_fault",
    }
}

pub fn verdict_name(v: Verdict) -> &'static str {
    match v {
        Verdict::Cross => "CROSS",
        Verdict::Wait => "WAIT",
    }
}

fn drone_arrivals(inputs: &[InputEvent]) -> Vec<(i64, Measurement)> {
    inputs
        .iter()
        .filter_map(|e| match e {
            InputEvent::Measurement { now_ns, m } if m.source == Source::DroneCamera => {
                Some((*now_ns, *m))
            }
            _ => None,
        })
        .collect()
}

/// First decision at or after `from` that starts 50 consecutive full ticks.
fn sustained_full(d: &[Decision], from: i64) -> Option<&Decision> {
    let i0 = d.iter().position(|x| x.time.0 >= from)?;
    (i0..d.len().saturating_sub(49))
        .find(|&i| d[i..i + 50].iter().all(|y| y.mode == Mode::Full))
        .map(|i| &d[i])
}

fn ms(ns: i64) -> f64 {
    ns as f64 / 1e6
}

/// The truth the wheelchair(s) recorded, in time order, one sample per stamp.
fn recorded_truth(r: &RunData) -> Vec<(TimeNs, crossing_core::danger::Kinematics)> {
    let mut t: Vec<(TimeNs, crossing_core::danger::Kinematics)> = r
        .wheelchairs
        .iter()
        .flat_map(|(_, i)| i)
        .filter_map(|e| match e {
            InputEvent::Truth { truth, .. } => Some((TimeNs(truth.time_ns), truth.kinematics())),
            _ => None,
        })
        .collect();
    t.sort_by_key(|(time, _)| time.0);
    t.dedup_by_key(|(time, _)| time.0);
    t
}

/// Every wheelchair's decisions, the last of each tick, in tick order.
fn merged_decisions(r: &RunData) -> Vec<Decision> {
    let mut all: Vec<Decision> = r.wheelchairs.iter().flat_map(|(d, _)| d).copied().collect();
    // Stable: within a tick, revisions keep their recorded order.
    all.sort_by_key(|d| d.tick.0);
    last_per_tick(&all)
}

/// The wheelchair's drone-clock estimates against an injected offset.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ClockFigures {
    /// The injected offset (ms).
    pub injected_ms: f64,
    /// Estimate updates recorded (any state).
    pub estimates: u64,
    /// Of those, counted as synchronised by the default clock policy.
    pub synced: u64,
    /// Largest |estimate - injected| over the synchronised ones (ms).
    pub max_error_ms: Option<f64>,
    /// The same, only over estimates made while the fault was applied (ms).
    pub max_error_during_fault_ms: Option<f64>,
    /// Synchronised estimates made while the fault was applied.
    pub synced_during_fault: u64,
    /// The drone first seen (its liveliness token or first sample) -> first
    /// synchronised offset (ms).
    pub convergence_ms: Option<f64>,
}

/// [`ClockFigures`] of one wheelchair's inputs, the drone's clock running
/// `injected_ns` ahead.
pub fn clock_figures(inputs: &[InputEvent], injected_ns: i64, at: &Instants) -> ClockFigures {
    let policy = ClockPolicy::default();
    let mut f = ClockFigures {
        injected_ms: injected_ns as f64 * 1e-6,
        ..ClockFigures::default()
    };
    // The drone is first seen by its liveliness token or its first sample.
    let first_drone = inputs.iter().find_map(|e| match e {
        InputEvent::Measurement { now_ns, m } if m.source == Source::DroneCamera => Some(*now_ns),
        InputEvent::Liveliness {
            now_ns,
            source: Source::DroneCamera,
            alive: true,
        } => Some(*now_ns),
        _ => None,
    });
    let mut first_synced = None;
    for e in inputs {
        let InputEvent::ClockOffset {
            now_ns,
            source: Source::DroneCamera,
            estimate: Some(est),
            ..
        } = e
        else {
            continue;
        };
        f.estimates += 1;
        let now = TimeNs(*now_ns);
        if policy.state(Some(est), now) != SyncState::Synced {
            continue;
        }
        f.synced += 1;
        first_synced = first_synced.or(Some(*now_ns));
        let err = (est.offset_at(now).0 - injected_ns).abs() as f64 * 1e-6;
        f.max_error_ms = Some(f.max_error_ms.map_or(err, |m: f64| m.max(err)));
        if *now_ns >= at.fault_ns && *now_ns < at.heal_ns {
            f.synced_during_fault += 1;
            f.max_error_during_fault_ms =
                Some(f.max_error_during_fault_ms.map_or(err, |m: f64| m.max(err)));
        }
    }
    if let (Some(a), Some(b)) = (first_drone, first_synced) {
        f.convergence_ms = Some((b - a).max(0) as f64 * 1e-6);
    }
    f
}

/// Offset error allowed by `clock_within_2ms` (ms).
pub const CLOCK_ERROR_BOUND_MS: f64 = 2.0;
/// Convergence allowed by `clock_within_2ms` (ms).
pub const CLOCK_CONVERGENCE_BOUND_MS: f64 = 3000.0;

/// One bound decided on one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// The bound's name (a key of [`FaultReport::checks`]).
    pub name: &'static str,
    /// Whether it held.
    pub held: bool,
    /// Why it did not hold (empty when it held).
    pub failures: Vec<String>,
}

impl Check {
    /// `name` held if `held`; otherwise `why` explains.
    fn new(name: &'static str, held: bool, why: impl FnOnce() -> String) -> Check {
        let failures = if held { Vec::new() } else { vec![why()] };
        Check {
            name,
            held,
            failures,
        }
    }
}

/// The first wheelchair's decisions and inputs (empty without one).
fn first_wheelchair(r: &RunData) -> (&[Decision], &[InputEvent]) {
    r.wheelchairs
        .first()
        .map(|(d, i)| (d.as_slice(), i.as_slice()))
        .unwrap_or((&[], &[]))
}

/// `invariant`: no CROSS on data older than its deadline, none without any
/// source. Also returns the number of violations.
fn check_invariant(decisions: &[&Decision]) -> (Check, u64) {
    let dl = Deadlines::default();
    let mut violations = 0;
    let mut failures = Vec::new();
    for d in decisions.iter().filter(|d| d.verdict == Verdict::Cross) {
        for s in Source::ALL {
            if let Some(u) = d.used[s] {
                if u.age_ns > dl.of(s) {
                    violations += 1;
                    if failures.len() < 5 {
                        failures.push(format!("CROSS on stale {s} (age {} ns): {d:?}", u.age_ns));
                    }
                }
            }
        }
        if d.used.0.iter().all(Option::is_none) {
            violations += 1;
            failures.push(format!("CROSS without any source: {d:?}"));
        }
    }
    let check = Check {
        name: "invariant",
        held: violations == 0,
        failures,
    };
    (check, violations)
}

/// The truth-based safety figures of the run (`None` without truth).
fn assess_truth(name: &str, merged: &[Decision], r: &RunData) -> Option<SafetyReport> {
    let truth = recorded_truth(r);
    (!truth.is_empty()).then(|| {
        assess(
            name,
            merged,
            &truth,
            &DangerParams::default(),
            &SafetyConfig::default(),
        )
    })
}

/// `no_unsafe_cross`: no CROSS the truth calls unsafe; a run without truth
/// fails. Also returns the unsafe CROSS ticks (`None`: no truth).
fn check_no_unsafe_cross(safety: &Option<SafetyReport>) -> (Check, Option<u64>) {
    let unsafe_cross = safety
        .as_ref()
        .filter(|s| s.ticks > 0)
        .map(|s| s.unsafe_cross_ticks as u64);
    let check = Check::new(
        "no_unsafe_cross",
        unsafe_cross == Some(0),
        || match safety {
            Some(s) if s.ticks > 0 => format!(
                "{} unsafe CROSS tick(s) (truth dangerous for more than R; worst lateness {:?} ms)",
                s.unsafe_cross_ticks, s.worst_lateness_ms
            ),
            _ => "no truth recorded on the decided ticks: unsafe CROSS cannot be ruled out".into(),
        },
    );
    (check, unsafe_cross)
}

/// `no_decision_gap`: every wheelchair decides more than 100 times, never
/// skipping more than one tick. Also returns the largest step per process.
fn check_decision_gaps(r: &RunData) -> (Check, Vec<i64>) {
    let steps: Vec<i64> = r
        .wheelchairs
        .iter()
        .map(|(d, _)| {
            d.windows(2)
                .map(|w| w[1].tick.0 - w[0].tick.0)
                .max()
                .unwrap_or(0)
        })
        .collect();
    let enough = !r.wheelchairs.is_empty() && r.wheelchairs.iter().all(|(d, _)| d.len() > 100);
    let held = enough && steps.iter().all(|s| *s <= 2);
    let check = Check::new("no_decision_gap", held, || {
        format!("decision gaps: max steps {steps:?} (or too few decisions)")
    });
    (check, steps)
}

/// Ticks without a decision between the first and the last decided tick.
fn decisions_lost(merged: &[Decision]) -> u64 {
    match (merged.first(), merged.last()) {
        (Some(a), Some(b)) => (b.tick.0 - a.tick.0 + 1 - merged.len() as i64).max(0) as u64,
        _ => 0,
    }
}

/// Fault applied -> first non-full decision before the heal (ms). Only a
/// degradation caused by the fault counts (the end of the stream degrades
/// every run); a killed wheelchair has none to measure.
fn fault_to_degraded_ms(d1: &[Decision], at: &Instants, kind: FaultKind) -> Option<f64> {
    d1.iter()
        .find(|d| d.time.0 >= at.fault_ns && d.time.0 <= at.heal_ns && d.mode != Mode::Full)
        .filter(|_| kind != FaultKind::KillWheelchair)
        .map(|d| ms(d.time.0 - at.fault_ns))
}

/// Whether the drone delivered in the 500 ms before the fault (always, for
/// a feed whose drone delivers throughout): with a recorded feed the
/// timing bounds may have nothing to measure.
fn drone_was_delivering(r: &RunData, in1: &[InputEvent]) -> bool {
    let at = r.at;
    r.drone_always_delivers
        || drone_arrivals(in1)
            .iter()
            .any(|(now, _)| *now <= at.fault_ns && *now >= at.fault_ns - 500_000_000)
}

/// `degraded_in_time` (for a fault that cuts the drone off): a non-full
/// mode within the drone deadline + one tick of the newest drone sample
/// received before the fault. Also returns that delay (ms).
fn check_degraded_in_time(
    d1: &[Decision],
    in1: &[InputEvent],
    at: &Instants,
) -> (Check, Option<f64>) {
    let last_before = drone_arrivals(in1)
        .iter()
        .filter(|(now, _)| *now <= at.fault_ns + 20_000_000)
        .map(|(_, m)| m.time.0)
        .max();
    let mut delay_ms = None;
    let held = match last_before {
        Some(reference) => {
            match d1
                .iter()
                .find(|d| d.time.0 > reference && d.mode != Mode::Full)
            {
                Some(d) => {
                    delay_ms = Some(ms(d.time.0 - reference));
                    d.time.0 <= reference + DRONE_DEADLINE_NS + TICK_NS
                }
                None => false,
            }
        }
        None => false,
    };
    let check = Check::new("degraded_in_time", held, || {
        format!(
            "degraded mode not within deadline + 1 tick of the last drone sample \
             ({delay_ms:?} ms)"
        )
    });
    (check, delay_ms)
}

/// How the last wheelchair came back to full fusion after the heal.
#[derive(Debug, Clone, Copy, Default)]
struct Recovered {
    /// Heal -> start of a sustained full-fusion stretch (ms).
    heal_to_full_ms: Option<f64>,
    /// For a drone restart: its first estimate -> full fusion (ms).
    first_estimate_to_full_ms: Option<f64>,
    /// The recovery time of the fault's bound.
    time_to_recover_ms: Option<f64>,
    /// Whether full fusion resumed at all after the heal.
    resumed: bool,
}

/// The recovery times of `kind` on the last wheelchair's decisions.
fn recovery_times(kind: FaultKind, r: &RunData, arrivals: &[(i64, Measurement)]) -> Recovered {
    let heal = r.at.heal_ns;
    let last_d: &[Decision] = r
        .wheelchairs
        .last()
        .map(|(d, _)| d.as_slice())
        .unwrap_or(&[]);
    let full = sustained_full(last_d, heal);
    let heal_to_full_ms = full.map(|d| ms((d.time.0 - heal).max(0)));
    let mut first_estimate_to_full_ms = None;
    if kind == FaultKind::KillDrone {
        let first_epoch = arrivals.first().map(|(_, m)| m.epoch);
        let first_new = arrivals
            .iter()
            .find(|(_, m)| Some(m.epoch) != first_epoch)
            .copied();
        if let (Some((arrived, m)), Some(_)) = (first_new, full) {
            let from = arrived.max(m.time.0);
            first_estimate_to_full_ms =
                sustained_full(last_d, from).map(|d| ms((d.time.0 - from).max(0)));
        }
    }
    let time_to_recover_ms = if kind == FaultKind::KillDrone {
        first_estimate_to_full_ms
    } else {
        heal_to_full_ms
    };
    Recovered {
        heal_to_full_ms,
        first_estimate_to_full_ms,
        time_to_recover_ms,
        resumed: full.is_some(),
    }
}

/// `recovered_within_1s` or `recovered`, as the fault's recovery bound says
/// (`None`: only measured).
fn check_recovery(fault: &Fault, rec: &Recovered) -> Option<Check> {
    match fault.recovery() {
        Recovery::Within1s => {
            let t = rec.time_to_recover_ms;
            let held = t.is_some_and(|v| v <= ms(RECOVERY_BOUND_NS));
            Some(Check::new("recovered_within_1s", held, || {
                format!("full fusion not within 1 s: {t:?} ms")
            }))
        }
        Recovery::Eventually => Some(Check::new("recovered", rec.resumed, || {
            "full fusion never resumed".into()
        })),
        Recovery::Measured => None,
    }
}

/// `restart_waits_until_fresh` (for a killed wheelchair): the restarted
/// process starts with WAIT and says CROSS neither before its first
/// measurement nor without a source. Also returns its first decisions.
fn check_restart_waits(r: &RunData) -> (Check, Vec<String>) {
    let mut first_after_restart = Vec::new();
    let held = match r.wheelchairs.get(1) {
        Some((d2, in2)) => {
            first_after_restart = d2
                .iter()
                .take(12)
                .map(|d| format!("{}/{}", mode_name(d.mode), verdict_name(d.verdict)))
                .collect();
            let first_input = in2
                .iter()
                .filter_map(|e| match e {
                    InputEvent::Measurement { now_ns, .. } => Some(*now_ns),
                    _ => None,
                })
                .min()
                .unwrap_or(i64::MAX);
            let starts_waiting = d2.first().is_some_and(|d| d.verdict == Verdict::Wait);
            let no_early_cross = d2
                .iter()
                .filter(|d| d.time.0 < first_input)
                .all(|d| d.verdict == Verdict::Wait);
            let unsourced_wait = d2
                .iter()
                .filter(|d| d.used.0.iter().all(Option::is_none))
                .all(|d| d.verdict == Verdict::Wait);
            starts_waiting && no_early_cross && unsourced_wait
        }
        None => false,
    };
    let check = Check::new("restart_waits_until_fresh", held, || {
        format!("restarted wheelchair did not start by waiting: {first_after_restart:?}")
    });
    (check, first_after_restart)
}

/// `clock_within_2ms`: every synchronised offset estimate within the error
/// bound, the first reached within the convergence bound.
fn check_clock(c: &ClockFigures) -> Check {
    let within = c.max_error_ms.is_some_and(|e| e <= CLOCK_ERROR_BOUND_MS);
    let converged = c
        .convergence_ms
        .is_some_and(|ms| ms <= CLOCK_CONVERGENCE_BOUND_MS);
    Check::new("clock_within_2ms", within && converged, || {
        format!(
            "drone clock offset: max error {:?} ms (bound {CLOCK_ERROR_BOUND_MS}), \
             converged after {:?} ms (bound {CLOCK_CONVERGENCE_BOUND_MS})",
            c.max_error_ms, c.convergence_ms
        )
    })
}

/// Decisions made while the fault was applied, by `mode/verdict`.
fn during_fault(decisions: &[&Decision], at: &Instants) -> BTreeMap<String, u64> {
    let mut out = BTreeMap::new();
    for d in decisions
        .iter()
        .filter(|d| d.time.0 >= at.fault_ns && d.time.0 < at.heal_ns)
    {
        *out.entry(format!("{}/{}", mode_name(d.mode), verdict_name(d.verdict)))
            .or_insert(0) += 1;
    }
    out
}

/// Decides every bound of `fault` on one run's recordings, in the order of
/// the module docs, and gathers the run's figures.
pub fn analyse(
    fault: &Fault,
    transport: &str,
    repeat: u32,
    feed: &str,
    r: &RunData,
) -> FaultReport {
    let at = r.at;
    let kind = fault.kind;
    let (d1, in1) = first_wheelchair(r);
    let all_decisions: Vec<&Decision> = r.wheelchairs.iter().flat_map(|(d, _)| d).collect();
    let arrivals: Vec<(i64, Measurement)> = r
        .wheelchairs
        .iter()
        .flat_map(|(_, i)| drone_arrivals(i))
        .collect();
    let merged = merged_decisions(r);
    let safety = assess_truth(
        &format!("{}@{transport}#{repeat}", fault.name()),
        &merged,
        r,
    );
    let delivering = drone_was_delivering(r, in1);

    let (invariant, violations) = check_invariant(&all_decisions);
    let (no_unsafe_cross, unsafe_cross) = check_no_unsafe_cross(&safety);
    let (no_gap, steps) = check_decision_gaps(r);
    let mut checks = vec![invariant, no_unsafe_cross, no_gap];
    let mut last_drone_to_degraded_ms = None;
    if fault.cuts_drone_off() && delivering {
        let (c, delay) = check_degraded_in_time(d1, in1, &at);
        last_drone_to_degraded_ms = delay;
        checks.push(c);
    }
    let rec = recovery_times(kind, r, &arrivals);
    if delivering {
        checks.extend(check_recovery(fault, &rec));
    }
    let mut first_after_restart = Vec::new();
    if kind == FaultKind::KillWheelchair {
        let (c, first) = check_restart_waits(r);
        first_after_restart = first;
        checks.push(c);
    }
    let clock = r
        .drone_clock_offset_ns
        .map(|inj| clock_figures(in1, inj, &at));
    checks.extend(clock.as_ref().map(check_clock));

    let drone_published: u64 = r.drone_published.iter().sum();
    let drone_received = arrivals.len() as u64;
    FaultReport {
        fault: fault.name(),
        spec: *fault,
        transport: transport.into(),
        repeat,
        feed: feed.into(),
        at,
        fault_to_degraded_ms: fault_to_degraded_ms(d1, &at, kind),
        last_drone_to_degraded_ms,
        heal_to_full_ms: rec.heal_to_full_ms,
        first_estimate_to_full_ms: rec.first_estimate_to_full_ms,
        time_to_recover_ms: rec.time_to_recover_ms,
        during_fault: during_fault(&all_decisions, &at),
        drone_published,
        drone_received,
        drone_lost: drone_published as i64 - drone_received as i64,
        invariant_violations: violations,
        decisions_lost: decisions_lost(&merged),
        unsafe_cross,
        safety,
        max_tick_step: steps,
        first_after_restart,
        clock,
        checks: checks
            .iter()
            .map(|c| (c.name.to_string(), c.held))
            .collect(),
        failures: checks.into_iter().flat_map(|c| c.failures).collect(),
    }
}

#[cfg(test)]
mod tests {
    //! Hand-made recordings: a good run holds every bound; each defect
    //! breaks exactly the bound that should catch it.
    use super::*;
    use crossing_core::danger::Danger;
    use crossing_core::policy::SourceUse;
    use crossing_core::source::PerSource;
    use crossing_core::units::{Meters, Tick};
    use crossing_wire::wire::TruthSample;

    const BASE: i64 = 1_000_000_000_000;
    const S: i64 = 1_000_000_000;
    const FAULT: i64 = BASE + 3 * S;
    const HEAL: i64 = BASE + 7 * S;
    const END: i64 = BASE + 10 * S;

    fn decision(t: i64, mode: Mode, verdict: Verdict) -> Decision {
        let u = Some(SourceUse {
            seq: 0,
            age_ns: 20_000_000,
        });
        let drone = if mode == Mode::Full { u } else { None };
        Decision {
            tick: Tick(t / TICK_NS),
            time: TimeNs(t),
            danger: Danger::Level(0.5),
            verdict,
            mode,
            used: PerSource([u, u, drone]),
            revision: 0,
            valid_until: TimeNs(t + 25_000_000),
            cause: None,
        }
    }

    /// A partition run as it should look: full/CROSS, degraded 40 ms after
    /// the fault, full again 300 ms after the heal; the drone delivers every
    /// 33 ms outside the fault; the truth a standing car (safe).
    fn good_run(
        mut mode_at: impl FnMut(i64) -> Mode,
        mut truth_at: impl FnMut(i64) -> (f64, f64),
    ) -> RunData {
        let mut decisions = Vec::new();
        let mut inputs = Vec::new();
        let mut t = BASE;
        while t <= END {
            let mode = mode_at(t);
            let verdict = if mode == Mode::Full || mode == Mode::LocalFusion {
                Verdict::Cross
            } else {
                Verdict::Wait
            };
            decisions.push(decision(t, mode, verdict));
            t += TICK_NS;
        }
        let mut seq = 0;
        let mut t = BASE;
        while t <= END {
            let (d, v) = truth_at(t);
            inputs.push(InputEvent::Truth {
                now_ns: t + 1_000_000,
                truth: TruthSample {
                    seq,
                    time_ns: t,
                    distance: d,
                    speed: v,
                    acceleration: 0.0,
                },
            });
            if !(FAULT..=HEAL).contains(&t) {
                inputs.push(InputEvent::Measurement {
                    now_ns: t + 2_000_000,
                    m: Measurement {
                        source: Source::DroneCamera,
                        epoch: 1,
                        seq,
                        time: TimeNs(t),
                        distance: Meters(d),
                        kinematics: None,
                        observed: crossing_core::policy::Observed::Car,
                    },
                });
            }
            seq += 1;
            t += 33_000_000;
        }
        RunData {
            at: Instants {
                base_ns: BASE,
                fault_ns: FAULT,
                heal_ns: HEAL,
            },
            wheelchairs: vec![(decisions, inputs)],
            drone_published: vec![seq],
            drone_always_delivers: true,
            drone_clock_offset_ns: None,
        }
    }

    /// `d` with the drone's clock `inj` ms ahead and the wheelchair's
    /// estimate recorded every 100 ms from 200 ms after the first drone
    /// sample, `err(t)` ms off the injected offset.
    fn with_clock(mut d: RunData, inj: i64, err: impl Fn(i64) -> f64) -> RunData {
        use crossing_core::clock_offset::ClockEstimate;
        use crossing_core::units::Nanos;
        d.drone_clock_offset_ns = Some(inj * 1_000_000);
        let inputs = &mut d.wheelchairs[0].1;
        let mut t = BASE + 200_000_000;
        while t <= END {
            let offset = inj * 1_000_000 + (err(t) * 1e6) as i64;
            inputs.push(InputEvent::ClockOffset {
                now_ns: t,
                source: Source::DroneCamera,
                estimate: Some(ClockEstimate {
                    at: TimeNs(t),
                    offset: Nanos(offset),
                    rtt: Nanos(1_000_000),
                    drift_ppm: 0.0,
                    drift_tracked: false,
                    updated: TimeNs(t),
                    samples: 8,
                }),
                step: false,
            });
            t += 100_000_000;
        }
        inputs.sort_by_key(|e| e.now_ns());
        d
    }

    fn partition_modes(t: i64) -> Mode {
        if t > FAULT + 40_000_000 && t < HEAL + 300_000_000 {
            Mode::LocalFusion
        } else {
            Mode::Full
        }
    }

    fn standing(_: i64) -> (f64, f64) {
        (3.0, 0.0)
    }

    fn check(r: &FaultReport, name: &str) -> Option<bool> {
        r.checks.get(name).copied()
    }

    fn partition() -> Fault {
        Fault {
            kind: FaultKind::Partition,
            at_s: 3.0,
            for_s: 4.0,
        }
    }

    fn run(f: &Fault, d: &RunData) -> FaultReport {
        analyse(f, "tcp", 0, "test", d)
    }

    #[test]
    fn a_good_partition_run_holds_every_bound() {
        let r = run(&partition(), &good_run(partition_modes, standing));
        assert!(r.failures.is_empty(), "{:?}", r.failures);
        for c in [
            "invariant",
            "no_unsafe_cross",
            "no_decision_gap",
            "degraded_in_time",
            "recovered_within_1s",
        ] {
            assert_eq!(check(&r, c), Some(true), "{c}: {:?}", r.checks);
        }
        assert_eq!(r.unsafe_cross, Some(0));
        assert_eq!(r.decisions_lost, 0);
        assert!((r.time_to_recover_ms.unwrap() - 300.0).abs() < 11.0);
        assert!(r.last_drone_to_degraded_ms.unwrap() <= 110.0);
    }

    #[test]
    fn the_clock_bound_holds_within_2_ms_and_breaks_beyond() {
        let f = partition();
        let good = with_clock(good_run(partition_modes, standing), 500, |_| 0.4);
        let r = run(&f, &good);
        assert_eq!(check(&r, "clock_within_2ms"), Some(true), "{:?}", r.clock);
        let c = r.clock.unwrap();
        assert!((c.max_error_ms.unwrap() - 0.4).abs() < 1e-6);
        assert!(c.synced_during_fault > 0 && c.convergence_ms.unwrap() <= 300.0);
        // One estimate 2.5 ms off, while the fault is applied.
        let bad = with_clock(good_run(partition_modes, standing), -500, |t| {
            if (FAULT..FAULT + 100_000_000).contains(&t) {
                2.5
            } else {
                0.0
            }
        });
        let r = run(&f, &bad);
        assert_eq!(check(&r, "clock_within_2ms"), Some(false));
        assert!((r.clock.unwrap().max_error_during_fault_ms.unwrap() - 2.5).abs() < 1e-6);
        // Without an injected offset the bound does not apply.
        let r = run(&f, &good_run(partition_modes, standing));
        assert_eq!(check(&r, "clock_within_2ms"), None);
        assert!(r.clock.is_none());
    }

    #[test]
    fn cross_on_stale_data_breaks_the_invariant() {
        let mut d = good_run(partition_modes, standing);
        let x = &mut d.wheelchairs[0].0[500];
        x.verdict = Verdict::Cross;
        x.used[Source::DroneCamera] = Some(SourceUse {
            seq: 1,
            age_ns: 150_000_000,
        });
        let r = run(&partition(), &d);
        assert_eq!(check(&r, "invariant"), Some(false));
        assert_eq!(r.invariant_violations, 1);
        // A CROSS resting on no source at all, too.
        let mut d = good_run(partition_modes, standing);
        d.wheelchairs[0].0[500].used = PerSource([None; 3]);
        assert_eq!(check(&run(&partition(), &d), "invariant"), Some(false));
    }

    #[test]
    fn cross_after_the_truth_turned_dangerous_is_unsafe_beyond_r_only() {
        // Truth: the car 1 m away closing at 1 m/s (dangerous) from t = 5 s.
        let danger_from = BASE + 5 * S;
        let truth = |t: i64| {
            if t >= danger_from {
                (1.0, 1.0)
            } else {
                (3.0, 0.0)
            }
        };
        // The wheelchair keeps saying CROSS until `until`, then waits.
        let with_cross_until = |until: i64| {
            let mut d = good_run(partition_modes, truth);
            for x in &mut d.wheelchairs[0].0 {
                if x.time.0 > until {
                    x.verdict = Verdict::Wait;
                }
            }
            d
        };
        // The first dangerous truth sample is stamped at or after 5 s (33 ms
        // grid); CROSS up to 60 ms after it is within R = 100 ms.
        let onset = BASE + (5 * S - 1).div_euclid(33_000_000) * 33_000_000 + 33_000_000;
        let r = run(&partition(), &with_cross_until(onset + 60_000_000));
        assert_eq!(check(&r, "no_unsafe_cross"), Some(true), "{:?}", r.safety);
        assert_eq!(r.unsafe_cross, Some(0));
        let r = run(&partition(), &with_cross_until(onset + 250_000_000));
        assert_eq!(check(&r, "no_unsafe_cross"), Some(false));
        assert!(r.unsafe_cross.unwrap() >= 10, "{:?}", r.safety);
        assert_eq!(check(&r, "invariant"), Some(true), "data age was fine");
    }

    #[test]
    fn a_run_without_truth_cannot_pass_as_safe() {
        let mut d = good_run(partition_modes, standing);
        d.wheelchairs[0]
            .1
            .retain(|e| !matches!(e, InputEvent::Truth { .. }));
        let r = run(&partition(), &d);
        assert_eq!(check(&r, "no_unsafe_cross"), Some(false));
        assert_eq!(r.unsafe_cross, None);
    }

    #[test]
    fn a_silent_stretch_breaks_no_decision_gap_and_counts_lost_decisions() {
        let mut d = good_run(partition_modes, standing);
        d.wheelchairs[0].0.drain(400..403);
        let r = run(&partition(), &d);
        assert_eq!(check(&r, "no_decision_gap"), Some(false));
        assert_eq!(r.decisions_lost, 3);
        // Two ticks apart is still fine.
        let mut d = good_run(partition_modes, standing);
        d.wheelchairs[0].0.remove(400);
        assert_eq!(check(&run(&partition(), &d), "no_decision_gap"), Some(true));
    }

    #[test]
    fn late_degradation_breaks_degraded_in_time() {
        let late = |t: i64| {
            if t > FAULT + 300_000_000 && t < HEAL + 300_000_000 {
                Mode::LocalFusion
            } else {
                Mode::Full
            }
        };
        let r = run(&partition(), &good_run(late, standing));
        assert_eq!(check(&r, "degraded_in_time"), Some(false));
        // Loss is not a cut: the bound does not apply.
        let loss = Fault {
            kind: FaultKind::Loss { pct: 10 },
            ..partition()
        };
        assert_eq!(
            check(&run(&loss, &good_run(late, standing)), "degraded_in_time"),
            None
        );
    }

    #[test]
    fn slow_or_missing_recovery_breaks_the_recovery_bounds() {
        let slow = |t: i64| {
            if t > FAULT + 80_000_000 && t < HEAL + 1_500_000_000 {
                Mode::LocalFusion
            } else {
                Mode::Full
            }
        };
        let r = run(&partition(), &good_run(slow, standing));
        assert_eq!(check(&r, "recovered_within_1s"), Some(false));
        // A bandwidth limit only has to recover at all: 1.5 s is fine ...
        let loss45 = Fault {
            kind: FaultKind::Bandwidth { kbit: 64 },
            ..partition()
        };
        assert_eq!(
            check(&run(&loss45, &good_run(slow, standing)), "recovered"),
            Some(true)
        );
        // ... never is not.
        let never = |t: i64| {
            if t > FAULT {
                Mode::LocalFusion
            } else {
                Mode::Full
            }
        };
        assert_eq!(
            check(&run(&loss45, &good_run(never, standing)), "recovered"),
            Some(false)
        );
        // 60 % loss: measured only.
        let loss60 = Fault {
            kind: FaultKind::Loss { pct: 60 },
            ..partition()
        };
        let r = run(&loss60, &good_run(never, standing));
        assert!(
            !r.checks.contains_key("recovered") && !r.checks.contains_key("recovered_within_1s")
        );
    }

    #[test]
    fn a_restarted_wheelchair_must_start_by_waiting() {
        let kill = Fault {
            kind: FaultKind::KillWheelchair,
            at_s: 3.0,
            for_s: 2.0,
        };
        let split = |first_verdict: Verdict| {
            let mut d = good_run(|_| Mode::Full, standing);
            let (dec, inp) = d.wheelchairs.pop().unwrap();
            let (a, mut b): (Vec<Decision>, Vec<Decision>) =
                dec.into_iter().partition(|x| x.time.0 < FAULT);
            b.retain(|x| x.time.0 >= HEAL);
            for x in b.iter_mut().take(40) {
                x.verdict = Verdict::Wait;
                x.mode = Mode::NoFreshSource;
                x.used = PerSource([None; 3]);
            }
            b[0].verdict = first_verdict;
            let inp2: Vec<InputEvent> = inp
                .iter()
                .filter(|e| match e {
                    InputEvent::Measurement { now_ns, .. } => *now_ns >= HEAL + 300_000_000,
                    _ => true,
                })
                .cloned()
                .collect();
            d.wheelchairs = vec![(a, inp), (b, inp2)];
            d
        };
        let r = run(&kill, &split(Verdict::Wait));
        assert_eq!(
            check(&r, "restart_waits_until_fresh"),
            Some(true),
            "{:?}",
            r.failures
        );
        assert!(
            r.decisions_lost >= 190,
            "the 2 s outage: {}",
            r.decisions_lost
        );
        let r = run(&kill, &split(Verdict::Cross));
        assert_eq!(check(&r, "restart_waits_until_fresh"), Some(false));
        // No second wheelchair recorded at all: the bound fails.
        let mut d = split(Verdict::Wait);
        d.wheelchairs.truncate(1);
        assert_eq!(
            check(&run(&kill, &d), "restart_waits_until_fresh"),
            Some(false)
        );
    }
}
