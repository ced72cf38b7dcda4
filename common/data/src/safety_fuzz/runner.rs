//! Judging: [`FastRunner`] runs a script through the live [`Decider`] and
//! judges it against its truth; [`FastRunner::attribute`] and [`Judge`]
//! tell whether the fault overrode the honest sources.

use serde::{Deserialize, Serialize};

use crossing_core::danger::{DangerParams, Kinematics, Verdict};
use crossing_core::policy::{Decider, Decision, Degraded, PolicyConfig};
use crossing_core::safety::{assess, last_per_tick, SafetyConfig, SafetyReport};
use crossing_core::source::Source;
use crossing_core::units::{TimeNs, TICK_NS};

use super::faults::FAULTY_KEYS;
use super::scenes::Case;
use crate::hazard_scripts::{Script, ScriptKey};
use crate::safety_cases::{Arrivals, ARRIVAL_DELAY_NS, SCRIPT_START_NS};

/// Runs scripts through a [`Decider`], reading its clock only where it can
/// close a tick; keeps its buffers between scripts.
#[derive(Debug, Default)]
pub struct FastRunner {
    arrivals: Arrivals,
    all: Vec<Decision>,
}

impl FastRunner {
    /// The last decision of every tick of `script` (started at
    /// [`SCRIPT_START_NS`], arrivals [`ARRIVAL_DELAY_NS`] after publication),
    /// as [`crossing_core::safety::run_live`] gives them.
    pub fn decisions(&mut self, script: &Script, cfg: PolicyConfig) -> Vec<Decision> {
        let start = TimeNs(SCRIPT_START_NS);
        self.arrivals.clear();
        self.arrivals
            .extend(script.messages(start).into_iter().filter_map(|(at, m)| {
                Some((at.saturating_add_ns(ARRIVAL_DELAY_NS), m.measurement()?))
            }));
        self.arrivals.sort_by_key(|e| e.0);
        let end = start.saturating_add_ns(script.duration_ms.saturating_mul(1_000_000));
        let grace = i64::from(cfg.tick_grace_ms) * 1_000_000;
        let mut d = Decider::new(cfg);
        self.all.clear();
        let first = self.arrivals.first().map_or(end, |e| e.0);
        // The first instant at which the clock closes a tick, at or after `first`.
        let mut next = TimeNs((first.0 - grace).div_euclid(TICK_NS) * TICK_NS + grace);
        if next < first {
            next = next.saturating_add_ns(TICK_NS);
        }
        for (now, m) in &self.arrivals {
            while next < *now {
                d.on_clock(next, &mut self.all);
                next = next.saturating_add_ns(TICK_NS);
            }
            let _ = d.on_measurement(m, *now, &mut self.all);
        }
        while next <= end {
            d.on_clock(next, &mut self.all);
            next = next.saturating_add_ns(TICK_NS);
        }
        if end >= first {
            d.on_clock(end, &mut self.all);
        }
        last_per_tick(&self.all)
    }

    /// `script`'s decisions judged against its truth with `p`.
    pub fn judge(&mut self, script: &Script, cfg: PolicyConfig, p: &DangerParams) -> SafetyReport {
        let decisions = self.decisions(script, cfg);
        let truth = script.truth(TimeNs(SCRIPT_START_NS));
        assess(
            &script.name,
            &decisions,
            &truth,
            p,
            &SafetyConfig::default(),
        )
    }
}

/// The instants of the unsafe CROSS ticks of `decisions` against `truth`,
/// by the rule of [`assess`] (their number is its `unsafe_cross_ticks`).
pub fn unsafe_cross_times(
    decisions: &[Decision],
    truth: &[(TimeNs, Kinematics)],
    p: &DangerParams,
    cfg: &SafetyConfig,
) -> Vec<TimeNs> {
    let mut out = Vec::new();
    let (mut j, mut current, mut onset) = (0, None::<(TimeNs, bool)>, None::<TimeNs>);
    for d in decisions {
        while j < truth.len() && truth[j].0 <= d.time {
            let (t, k) = truth[j];
            let dangerous = p.guarded(&k).level().is_none_or(|g| g >= p.threshold);
            onset = if dangerous { onset.or(Some(t)) } else { None };
            current = Some((t, dangerous));
            j += 1;
        }
        let Some((t, dangerous)) = current else {
            continue;
        };
        let late = d.time.saturating_since(onset.unwrap_or(t));
        if d.time.saturating_since(t) <= cfg.truth_fresh_ns
            && dangerous
            && d.verdict == Verdict::Cross
            && late > cfg.allowance_ns
        {
            out.push(d.time);
        }
    }
    out
}

/// Why a script's CROSS was unsafe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Attribution {
    /// On an unsafe tick an honest source was fresh and, judged on its own,
    /// said danger: the faulty source overrode it (a decider defect).
    Overridden,
    /// On every unsafe tick no honest source, judged on its own, said
    /// danger (none was fresh, or none knew yet): the fault is unobservable.
    SoleSource,
    /// The script is unsafe without its fault too.
    HonestBaseline,
}

impl Attribution {
    /// The attribution's name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Attribution::Overridden => "overridden",
            Attribution::SoleSource => "sole_source",
            Attribution::HonestBaseline => "honest_baseline",
        }
    }
}

/// The decider's source of a sensor key (`None` for the truth).
pub fn source_of(key: ScriptKey) -> Option<Source> {
    match key {
        ScriptKey::Rsu | ScriptKey::RsuEstimate => Some(Source::Range),
        ScriptKey::WheelchairCamera => Some(Source::WheelchairCamera),
        ScriptKey::Drone => Some(Source::DroneCamera),
        ScriptKey::Truth => None,
    }
}

/// `script` with only the events of `key` and the truth.
pub fn only_key(script: &Script, key: ScriptKey) -> Script {
    let mut s = script.clone();
    s.events
        .retain(|e| e.key == key || e.key == ScriptKey::Truth);
    s
}

impl FastRunner {
    /// Each unsafe CROSS tick of `script` under `cfg` (as
    /// [`FastRunner::judge`] counts them, the truth judged by `p`), with
    /// `faulty` the faulty key: [`Attribution::Overridden`] if some other
    /// sensor key, judged on its own, said danger on that tick, else
    /// [`Attribution::SoleSource`]. On its own: the script with only that
    /// key's events, through `cfg` deciding on that source alone (single
    /// sensor mode on it) with the truth's danger parameters `p`; it says
    /// danger when that run decides WAIT on the tick with the source fresh
    /// (a sample within its deadline) and its danger at or above `p`'s
    /// threshold (a veto or a cold start's unknown speed is not an opinion).
    pub fn attribute(
        &mut self,
        script: &Script,
        faulty: ScriptKey,
        cfg: PolicyConfig,
        p: &DangerParams,
    ) -> Vec<(TimeNs, Attribution)> {
        let truth = script.truth(TimeNs(SCRIPT_START_NS));
        let faulty_run = self.decisions(script, cfg);
        let times = unsafe_cross_times(&faulty_run, &truth, p, &SafetyConfig::default());
        if times.is_empty() {
            return Vec::new();
        }
        let mut opinions: Vec<(Source, Vec<Decision>)> = Vec::new();
        for key in FAULTY_KEYS.into_iter().filter(|k| *k != faulty) {
            let Some(src) = source_of(key) else { continue };
            if !script.events.iter().any(|e| e.key == key) {
                continue;
            }
            let mut own = cfg;
            own.danger = *p;
            if src != Source::DroneCamera {
                own.degraded = Degraded::Single { source: src };
            }
            opinions.push((src, self.decisions(&only_key(script, key), own)));
        }
        let says_danger = |src: Source, d: &Decision| {
            d.verdict == Verdict::Wait
                && d.used[src].is_some_and(|u| u.age_ns <= cfg.deadlines.of(src))
                && d.danger.level().is_some_and(|g| g >= p.threshold)
        };
        times
            .into_iter()
            .map(|t| {
                let overridden = opinions.iter().any(|(src, ds)| {
                    ds.iter()
                        .find(|d| d.time == t)
                        .is_some_and(|d| says_danger(*src, d))
                });
                let a = if overridden {
                    Attribution::Overridden
                } else {
                    Attribution::SoleSource
                };
                (t, a)
            })
            .collect()
    }
}

/// What a search judges with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Judge {
    /// The policy under test.
    pub policy: PolicyConfig,
    /// The danger parameters the truth is judged by.
    pub truth: DangerParams,
    /// A case counts as found only if its fault overrode the honest
    /// sources ([`Attribution::Overridden`]).
    pub fault_caused: bool,
}

impl Judge {
    pub(super) fn unsafe_ticks(&self, runner: &mut FastRunner, case: &Case) -> usize {
        runner
            .judge(&case.script(), self.policy, &self.truth)
            .unsafe_cross_ticks
    }

    /// The attribution of an unsafe case and its overridden ticks.
    pub fn attribution(&self, runner: &mut FastRunner, case: &Case) -> (Attribution, usize) {
        if self.unsafe_ticks(runner, &case.without_fault()) > 0 {
            return (Attribution::HonestBaseline, 0);
        }
        let ticks = runner.attribute(&case.script(), case.fault.key, self.policy, &self.truth);
        let n = ticks
            .iter()
            .filter(|(_, a)| *a == Attribution::Overridden)
            .count();
        let a = if n > 0 {
            Attribution::Overridden
        } else {
            Attribution::SoleSource
        };
        (a, n)
    }

    /// Whether `case` is one the search keeps: unsafe, and with
    /// `fault_caused` overridden by its fault.
    pub(super) fn bad(&self, runner: &mut FastRunner, case: &Case) -> bool {
        self.unsafe_ticks(runner, case) > 0
            && (!self.fault_caused || self.attribution(runner, case).0 == Attribution::Overridden)
    }
}
