//! The case list of the safety metric ([`crossing_core::safety`]): the recorded run
//! and every simulator scene with N seeds, each replayed through the live
//! [`crossing_core::policy::Decider`] exactly as sim-bridge publishes it (the
//! streams of [`crate::replay_streams::streams`], sender-supplied rates,
//! arriving 1 ms after their stamp).

use crate::dataset::Run;
use crate::replay_streams::{streams, StreamSample, StreamSource};
use crate::scenario::{simulate, ScenarioConfig, ScenarioKind};
use crossing_core::danger::Kinematics;
use crossing_core::policy::{Measurement, Observed, PolicyConfig};
use crossing_core::safety::{assess, assess_with_view, run_live, SafetyConfig, SafetyReport};
use crossing_core::units::TimeNs;

/// Transport delay assumed between a sample's stamp and its arrival (ns).
pub const ARRIVAL_DELAY_NS: i64 = 1_000_000;

/// Measurements with their arrival times, in arrival order.
pub type Arrivals = Vec<(TimeNs, Measurement)>;

/// Truth samples in time order.
pub type TruthSeries = Vec<(TimeNs, Kinematics)>;

/// The measurements (with arrival times) and the truth of a run.
pub fn events_of(run: &Run) -> (Arrivals, TruthSeries) {
    events_of_streams(&streams(run))
}

/// The measurements (with arrival times) and the truth of published
/// streams: a car with the sender's rates, a clear view without.
pub fn events_of_streams(samples: &[StreamSample]) -> (Arrivals, TruthSeries) {
    let mut events = Vec::new();
    let mut truth = Vec::new();
    for s in samples {
        match s.source {
            StreamSource::Onboard(src) => events.push((
                s.time.saturating_add_ns(ARRIVAL_DELAY_NS),
                Measurement {
                    source: src,
                    epoch: 1,
                    seq: s.seq,
                    time: s.time,
                    distance: s.state.distance,
                    kinematics: (s.observed == Observed::Car).then_some(s.state),
                    observed: s.observed,
                },
            )),
            StreamSource::Tracker => truth.push((s.time, s.state)),
        }
    }
    events.sort_by_key(|e| e.0);
    (events, truth)
}

/// Replays `run` through the live policy and scores it against its tracker.
pub fn assess_run(case: &str, run: &Run, cfg: PolicyConfig, s: &SafetyConfig) -> SafetyReport {
    let (events, truth) = events_of(run);
    let end = run.rows.last().map_or(TimeNs(0), |r| r.time());
    let (decisions, _) = run_live(&events, cfg, end);
    assess(case, &decisions, &truth, &cfg.danger, s)
}

/// One simulator scene with one seed.
pub fn assess_scene(
    kind: ScenarioKind,
    seed: u64,
    cfg: PolicyConfig,
    s: &SafetyConfig,
) -> SafetyReport {
    assess_scenario(&ScenarioConfig::new(kind, seed), cfg, s)
}

/// One simulated run of `scenario`, its streams as sim-bridge publishes them
/// (clear observations included when its sensors report them).
pub fn assess_scenario(
    scenario: &ScenarioConfig,
    cfg: PolicyConfig,
    s: &SafetyConfig,
) -> SafetyReport {
    let sc = simulate(scenario);
    let (events, truth) = events_of_streams(&sc.streams());
    let end = sc.run.rows.last().map_or(TimeNs(0), |r| r.time());
    let (decisions, _) = run_live(&events, cfg, end);
    let case = format!("{}/{}", scenario.kind, scenario.seed);
    let unseen = |t: TimeNs| !sc.car_in_view(t);
    assess_with_view(&case, &decisions, &truth, &cfg.danger, s, Some(&unseen))
}

/// Every scene ([`ScenarioKind::ALL`]) with seeds `1..=seeds`.
pub fn assess_scenes(seeds: u64, cfg: PolicyConfig, s: &SafetyConfig) -> Vec<SafetyReport> {
    ScenarioKind::ALL
        .into_iter()
        .flat_map(|k| (1..=seeds).map(move |seed| (k, seed)))
        .map(|(k, seed)| assess_scene(k, seed, cfg, s))
        .collect()
}

/// Where [`assess_script`] starts a script (a tick-aligned instant, ns).
pub const SCRIPT_START_NS: i64 = 1_000_000_000_000;

/// Runs a hand-made script ([`crate::hazard_scripts`]) through the live
/// policy — the same wire messages `sim-bridge inject` publishes, decoded to
/// the same measurements, arriving [`ARRIVAL_DELAY_NS`] after publication —
/// and scores it against the script's truth. The drone counts as alive
/// throughout (the decider's default), as with `--drone-token`; a script
/// without the token must leave the drone silent.
pub fn assess_script(
    script: &crate::hazard_scripts::Script,
    cfg: PolicyConfig,
    s: &SafetyConfig,
) -> SafetyReport {
    let start = TimeNs(SCRIPT_START_NS);
    let mut events: Arrivals = script
        .messages(start)
        .into_iter()
        .filter_map(|(at, m)| Some((at.saturating_add_ns(ARRIVAL_DELAY_NS), m.measurement()?)))
        .collect();
    events.sort_by_key(|e| e.0);
    let end = start.saturating_add_ns(script.duration_ms.saturating_mul(1_000_000));
    let (decisions, _) = run_live(&events, cfg, end);
    assess(
        &script.name,
        &decisions,
        &script.truth(start),
        &cfg.danger,
        s,
    )
}
