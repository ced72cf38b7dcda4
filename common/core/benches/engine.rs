//! Benchmarks of the decision core: one fusion-engine tick with three
//! sources, one tracking-fusion tick, one decider event, and the whole
//! evaluation of the recorded run (skipped with a note when the dataset is
//! not beside the checkout).

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion};
use crossing_core::danger::{DangerParams, DangerVariant, Kinematics};
use crossing_core::fusion::{FusionConfig, FusionEngine, SourceInput, TickInput};
use crossing_core::policy::{Decider, Measurement, PolicyConfig};
use crossing_core::{
    Meters, MetersPerSecond, MetersPerSecond2, PerSource, Source, SourceSet, TimeNs,
};

fn state(d: f64) -> Option<Kinematics> {
    Some(Kinematics {
        distance: Meters(d),
        speed: MetersPerSecond(0.4),
        acceleration: MetersPerSecond2(0.3),
    })
}

/// The engine over all three sources with the live options.
fn live_engine() -> FusionEngine {
    FusionEngine::new(FusionConfig {
        params: DangerParams::default(),
        variant: DangerVariant::Guarded,
        members: SourceSet::ALL,
        options: crossing_core::fusion::FusionOptions::LIVE,
    })
}

fn engine_tick(c: &mut Criterion) {
    let mut e = live_engine();
    let mut t = 0i64;
    c.bench_function("engine tick, three sources", |b| {
        b.iter(|| {
            t += 10_000_000;
            let d = 3.0 - (t % 1_000_000_000) as f64 * 1e-9;
            let input = TickInput {
                time: TimeNs(t),
                sources: PerSource([
                    SourceInput {
                        state: state(d),
                        delivered: true,
                    },
                    SourceInput {
                        state: state(d + 0.05),
                        delivered: t % 30_000_000 == 0,
                    },
                    SourceInput {
                        state: state(d - 0.05),
                        delivered: t % 30_000_000 == 0,
                    },
                ]),
            };
            black_box(e.step(black_box(&input)))
        })
    });
}

/// One tick of the tracking fusion as the decider runs it: the tick's raw
/// samples into the tracker (an RSU sample every 10 ticks, a camera sample
/// every 3), then the engine step that predicts the track to the tick and
/// judges its worst case. The engine is a fixed-size value: no allocation.
fn tracking_tick(c: &mut Criterion) {
    let mut e = live_engine();
    let mut t = 0i64;
    let mut tick = 0u64;
    c.bench_function("tracking tick, three sources", |b| {
        b.iter(|| {
            tick += 1;
            t += 10_000_000;
            // A car closing at 1 m/s from 4 m, again every 3 s.
            let d = 4.0 - (t % 3_000_000_000) as f64 * 1e-9;
            let rsu = tick.is_multiple_of(10);
            let cam = tick.is_multiple_of(3);
            if rsu {
                let _ = e.measure(Source::Range, TimeNs(t - 2_000_000), Meters(d));
            }
            if cam {
                let _ = e.measure(Source::WheelchairCamera, TimeNs(t - 1_000_000), Meters(d));
                let _ = e.measure(Source::DroneCamera, TimeNs(t - 4_000_000), Meters(d));
            }
            let input = TickInput {
                time: TimeNs(t),
                sources: PerSource([
                    SourceInput {
                        state: state(d),
                        delivered: rsu,
                    },
                    SourceInput {
                        state: state(d),
                        delivered: cam,
                    },
                    SourceInput {
                        state: state(d),
                        delivered: cam,
                    },
                ]),
            };
            black_box(e.step(black_box(&input)).tracking)
        })
    });
}

fn decider_event(c: &mut Criterion) {
    decider_event_with(
        c,
        "decider: measurement in, decision out",
        PolicyConfig::default(),
    );
}

/// The same event with `fusion = "tracking"`: the tracker is stepped from
/// the committed state on every (re)computed tick.
fn decider_event_tracking(c: &mut Criterion) {
    decider_event_with(
        c,
        "decider (tracking fusion): measurement in, decision out",
        PolicyConfig {
            fusion: crossing_core::fusion::FusionMethod::Tracking,
            ..PolicyConfig::default()
        },
    );
}

fn decider_event_with(c: &mut Criterion, name: &str, cfg: PolicyConfig) {
    let mut d = Decider::new(cfg);
    let mut t = 0i64;
    let mut seq = 0u64;
    // The caller's sink, reused: no allocation per event.
    let mut out = Vec::with_capacity(64);
    c.bench_function(name, |b| {
        b.iter(|| {
            t += 10_000_000;
            seq += 1;
            let m = Measurement {
                source: Source::ALL[(seq % 3) as usize],
                epoch: 1,
                seq,
                time: TimeNs(t),
                distance: Meters(2.0),
                kinematics: state(2.0),
                observed: crossing_core::measurement::Observed::Car,
            };
            out.clear();
            let r = d.on_measurement(&m, TimeNs(t + 1_000_000), &mut out);
            black_box((r, out.len()))
        })
    });
}

fn whole_run(c: &mut Criterion) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let Some(p) = crossing_data::dataset::recorded_run_for_tests(&root) else {
        return;
    };
    c.bench_function("load + evaluate the recorded run", |b| {
        b.iter(|| {
            let run = crossing_data::dataset::load(&p).unwrap();
            black_box(crossing_data::evaluate::evaluate(
                &run,
                &DangerParams::default(),
                DangerVariant::Published,
            ))
        })
    });
}

criterion_group!(
    benches,
    engine_tick,
    tracking_tick,
    decider_event,
    decider_event_tracking,
    whole_run
);
criterion_main!(benches);
