//! Tick-by-tick trace of one simulated scene through the live decider,
//! against the truth (docs/safety.md, "What each needless WAIT comes from").
//!
//! `cargo run --release --example trace_scene -- KIND SEED [clear]` prints
//! one line per tick: the truth (distance, speed, danger, safe or not), the
//! decision (verdict, cause, mode), the sources that vetoed on that tick (the
//! decider's own veto counters), and per source its newest admitted sample
//! (age, distance or clear range, the claimed speed and the receiver's own
//! speed) with its danger at its own distance and at the worst case in time.

use crossing_core::danger::{DangerParams, Kinematics};
use crossing_core::kinematics::{EstimatorConfig, KinematicsEstimator};
use crossing_core::policy::{Decider, Observed, PolicyConfig};
use crossing_core::source::{PerSource, Source};
use crossing_core::units::{Meters, MetersPerSecond, TimeNs};
use crossing_data::safety_cases::events_of_streams;
use crossing_data::scenario::{simulate, ScenarioConfig, ScenarioKind};

/// The newest sample of a source as the trace shows it.
#[derive(Clone, Copy)]
struct Seen {
    time: TimeNs,
    distance: f64,
    claimed: f64,
    own: Option<f64>,
    clear: bool,
}

fn danger(p: &DangerParams, d: f64, v: f64, a: f64) -> f64 {
    p.guarded(&Kinematics {
        distance: Meters(d),
        speed: MetersPerSecond(v),
        acceleration: crossing_core::units::MetersPerSecond2(a),
    })
    .level()
    .unwrap_or(f64::NAN)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let kind: ScenarioKind = args
        .get(1)
        .map_or(Ok(ScenarioKind::Braking), |s| s.parse())
        .unwrap_or(ScenarioKind::Braking);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut sc = ScenarioConfig::new(kind, seed);
    sc.sensors.report_clear = args.get(3).is_some_and(|s| s == "clear");
    let scene = simulate(&sc);
    let (events, truth) = events_of_streams(&scene.streams());
    let end = scene.run.rows.last().map_or(TimeNs(0), |r| r.time());
    let cfg = PolicyConfig::default();
    let p = cfg.danger;
    let mut d = Decider::new(cfg);
    let mut seen: PerSource<Option<Seen>> = PerSource([None; 3]);
    let mut est =
        PerSource(Source::ALL.map(|s| KinematicsEstimator::new(EstimatorConfig::published(s))));
    let mut out = Vec::new();
    let mut t = events.first().map_or(end, |e| e.0);
    let mut i = 0;
    let mut tj = 0;
    let mut vetoes = *d.counters();
    let mut lines: Vec<(crossing_core::units::Tick, String)> = Vec::new();
    while t <= end {
        while i < events.len() && events[i].0 <= t {
            let (now, m) = &events[i];
            let clear = m.observed == Observed::Clear;
            let own = if clear {
                est[m.source] = KinematicsEstimator::new(EstimatorConfig::published(m.source));
                None
            } else {
                est[m.source]
                    .push(m.time, m.distance)
                    .ok()
                    .map(|k| k.speed.0)
            };
            seen[m.source] = Some(Seen {
                time: m.time,
                distance: m.distance.0,
                claimed: m.kinematics.map_or(f64::NAN, |k| k.speed.0),
                own,
                clear,
            });
            let _ = d.on_measurement(m, *now, &mut out);
            i += 1;
        }
        d.on_clock(t, &mut out);
        for dec in out.drain(..) {
            while tj + 1 < truth.len() && truth[tj + 1].0 <= dec.time {
                tj += 1;
            }
            let k = truth[tj].1;
            let g = p.guarded(&k).level().unwrap_or(f64::NAN);
            let c = *d.counters();
            let mut v = String::new();
            for s in Source::ALL {
                if c.vetoes[s] > vetoes.vetoes[s] {
                    v.push_str(&format!("{s:?},"));
                }
            }
            vetoes = c;
            let mut line = format!(
                "{:7.2} truth d={:5.2} v={:5.2} g={:5.2} {} | {:?} {:?} {:?} veto[{v}]",
                dec.time.as_secs(),
                k.distance.0,
                k.speed.0,
                g,
                if g < p.threshold { "safe" } else { "DNGR" },
                dec.verdict,
                dec.cause.map_or("-", |c| c.name()),
                dec.mode,
            );
            for s in Source::ALL {
                if let Some(x) = seen[s] {
                    let age = dec.time.saturating_since(x.time) as f64 * 1e-9;
                    if x.clear {
                        line.push_str(&format!(
                            " | {s:?} age {:3.0} clear {:4.2}",
                            age * 1e3,
                            x.distance
                        ));
                    } else {
                        let v = x.own.map_or(x.claimed, |o| o.max(x.claimed));
                        let worst = (x.distance - cfg.worst_case_speed * age).max(0.0);
                        line.push_str(&format!(
                            " | {s:?} age {:3.0} d {:4.2} v {:5.2}/{:5.2} g {:4.2} gw {:4.2}",
                            age * 1e3,
                            x.distance,
                            x.claimed,
                            x.own.unwrap_or(f64::NAN),
                            danger(&p, x.distance, v, 0.0),
                            danger(&p, worst, v, 0.0),
                        ));
                    }
                }
            }
            // A revision replaces its tick's line: the last one is scored.
            if lines.last().is_some_and(|(tick, _)| *tick == dec.tick) {
                lines.pop();
            }
            lines.push((dec.tick, line));
        }
        t = t.saturating_add_ns(1_000_000);
    }
    for (_, line) in lines {
        println!("{line}");
    }
}
