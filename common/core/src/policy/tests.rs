//! Unit and regression tests of the live policy (one per hazard of issue 9).

use super::*;
use crate::danger::{DangerParams, DangerVariant, Kinematics, Verdict};
use crate::fusion::{
    FusionConfig, FusionEngine, FusionMethod, FusionOptions, SourceInput, TickInput,
};
use crate::source::{PerSource, Source, SourceSet};
use crate::units::{Meters, MetersPerSecond, MetersPerSecond2, TimeNs, TICK_NS};

fn ms(t: i64) -> TimeNs {
    TimeNs(t * 1_000_000)
}

fn kin(d: f64, v: f64) -> Kinematics {
    Kinematics {
        distance: Meters(d),
        speed: MetersPerSecond(v),
        acceleration: MetersPerSecond2(0.0),
    }
}

fn m(source: Source, seq: u64, t_ms: i64, d: f64) -> Measurement {
    Measurement {
        source,
        epoch: 1,
        seq,
        time: ms(t_ms),
        distance: Meters(d),
        kinematics: Some(kin(d, 0.0)),
        observed: crate::measurement::Observed::Car,
    }
}

fn raw(source: Source, seq: u64, t_ms: i64, d: f64) -> Measurement {
    Measurement {
        kinematics: None,
        ..m(source, seq, t_ms, d)
    }
}

/// Collects decisions.
#[derive(Default)]
struct Sink(Vec<Decision>);

impl Sink {
    fn clock(&mut self, d: &mut Decider, t_ms: i64) {
        d.on_clock(ms(t_ms), &mut self.0);
    }
    fn feed(&mut self, d: &mut Decider, x: &Measurement, now_ms: i64) -> Result<(), Rejection> {
        d.on_measurement(x, ms(now_ms), &mut self.0)
    }
}

/// Feeds the given sources every 30 ms from `from_ms` to `until_ms` at
/// distance `dist(t)`; the clock ticks every ms.
/// A fresh default decider fed on the RSU alone: a clock reading every
/// millisecond up to `until_ms` and, every 100 ms, the sample
/// `sample(t_ms)` returns (its `seq` numbered here), or none. Returns
/// the decider and the last decision of every tick.
fn rsu_every_100ms(
    until_ms: i64,
    sample: impl Fn(i64) -> Option<Measurement>,
) -> (Decider, Vec<Decision>) {
    let mut d = Decider::new(PolicyConfig::default());
    let mut s = Sink::default();
    let mut seq = 0;
    for t in 0..=until_ms {
        s.clock(&mut d, t);
        if t % 100 == 0 {
            if let Some(x) = sample(t) {
                seq += 1;
                s.feed(&mut d, &Measurement { seq, ..x }, t).unwrap();
            }
        }
    }
    let ticks = last_per_tick(&s.0);
    (d, ticks)
}

fn run_with(
    d: &mut Decider,
    from_ms: i64,
    until_ms: i64,
    sources: &[Source],
    dist: impl Fn(Source, i64) -> f64,
) -> Vec<Decision> {
    let mut s = Sink::default();
    for t in from_ms..=until_ms {
        s.clock(d, t);
        if t % 30 == 0 {
            for &src in sources {
                let x = m(src, t as u64, t, dist(src, t));
                // Refusals are counted; the tests check the counters.
                let _ = s.feed(d, &x, t);
            }
        }
    }
    s.0
}

fn run(d: &mut Decider, until_ms: i64, drone_until_ms: i64) -> Vec<Decision> {
    let mut out = run_with(d, 0, drone_until_ms.min(until_ms), &Source::ALL, |_, _| 5.0);
    if until_ms > drone_until_ms {
        out.extend(run_with(
            d,
            drone_until_ms + 1,
            until_ms,
            &[Source::Range, Source::WheelchairCamera],
            |_, _| 5.0,
        ));
    }
    out
}

fn last_per_tick(v: &[Decision]) -> Vec<Decision> {
    super::last_per_tick(v)
}

#[test]
fn starts_waiting_then_crosses_with_fresh_far_car() {
    let mut d = Decider::new(PolicyConfig::default());
    let ticks = last_per_tick(&run(&mut d, 1000, 1000));
    assert_eq!(ticks[0].verdict, Verdict::Wait);
    assert!(
        ticks.windows(2).all(|w| w[1].tick.0 == w[0].tick.0 + 1),
        "every tick decided"
    );
    let last = ticks.last().unwrap();
    assert_eq!((last.mode, last.verdict), (Mode::Full, Verdict::Cross));
    assert_eq!(last.sources(), SourceSet::ALL);
    assert_eq!(last.valid_until, TimeNs(last.time.0 + 25_000_000));
}

#[test]
fn tracking_fusion_decides_live_crosses_far_waits_near_and_reports_trust() {
    let cfg = PolicyConfig {
        fusion: FusionMethod::Tracking,
        ..PolicyConfig::default()
    };
    let mut d = Decider::try_new(cfg).unwrap();
    // A standing car 5 m away: the track learns it is not closing.
    let ticks = last_per_tick(&run(&mut d, 3000, 3000));
    let last = ticks.last().unwrap();
    assert_eq!((last.mode, last.verdict), (Mode::Full, Verdict::Cross));
    assert!(last.danger.level().is_some_and(|g| g < 1.0), "{last:?}");
    let tr = d.tracker().expect("tracking configured");
    for s in Source::ALL {
        assert!(tr.counters().accepted[s] > 10, "{s}: {:?}", tr.counters());
        assert!(tr.trust()[s].health > 0.99, "{s}: {:?}", tr.trust());
    }
    // A car closing at 1 m/s from 3 m: WAIT long before any source alone
    // is within the minimum distance.
    let mut d = Decider::try_new(cfg).unwrap();
    let ticks = last_per_tick(&run_with(&mut d, 0, 2000, &Source::ALL, |_, t| {
        3.0 - t as f64 * 1e-3
    }));
    let crossing_late = ticks
        .iter()
        .filter(|x| x.time.0 > 1_000_000_000 && x.verdict == Verdict::Cross)
        .count();
    assert_eq!(crossing_late, 0, "within 2 m and closing: WAIT");
    // Without the tracking fusion configured there is no tracker to report.
    assert!(Decider::new(PolicyConfig::default()).tracker().is_none());
    assert_eq!(
        "tracking".parse::<FusionMethod>(),
        Ok(FusionMethod::Tracking)
    );
}

#[test]
fn drone_silence_degrades_within_deadline_plus_a_tick() {
    let mut d = Decider::new(PolicyConfig::default());
    let ticks = last_per_tick(&run(&mut d, 1000, 480));
    let first_single = ticks.iter().find(|x| x.mode == Mode::SingleSensor).unwrap();
    assert!(
        first_single.time.0 <= ms(480 + 100 + 10).0,
        "{first_single:?}"
    );
    for x in ticks.iter().filter(|x| x.time.0 > ms(480 + 100).0) {
        assert!(x.used[Source::DroneCamera].is_none(), "{x:?}");
        assert_eq!(x.mode, Mode::SingleSensor);
    }
    // Settling: WAIT for settle_ms after the change, then CROSS again.
    let settle_end = first_single.time.0 + i64::from(PolicyConfig::default().settle_ms) * 1_000_000;
    assert!(ticks
        .iter()
        .filter(|x| x.time >= first_single.time && x.time.0 < settle_end)
        .all(|x| x.verdict == Verdict::Wait));
    assert_eq!(ticks.last().unwrap().verdict, Verdict::Cross);
}

#[test]
fn lost_liveliness_degrades_at_once_and_nothing_fresh_waits() {
    let mut d = Decider::new(PolicyConfig::default());
    run(&mut d, 500, 500);
    let mut s = Sink::default();
    d.on_drone_liveliness(false, ms(501), &mut s.0);
    assert_eq!(s.0.last().unwrap().mode, Mode::SingleSensor);
    assert_eq!(s.0.last().unwrap().verdict, Verdict::Wait, "settling");
    // Silence everywhere: WAIT once the RSU deadline passes, for good.
    let mut later = Sink::default();
    later.clock(&mut d, 1400);
    let stale_from = ms(480 + 350 + 10);
    for x in later.0.iter().filter(|x| x.time >= stale_from) {
        assert_eq!((x.mode, x.verdict), (Mode::NoFreshSource, Verdict::Wait));
    }
    assert!(!later.0.is_empty());
}

#[test]
fn bad_duplicate_old_and_future_samples_are_counted_not_used() {
    let mut d = Decider::new(PolicyConfig::default());
    let mut s = Sink::default();
    s.clock(&mut d, 100);
    let ok = m(Source::Range, 5, 100, 3.0);
    assert_eq!(s.feed(&mut d, &ok, 100), Ok(()));
    let mut nan = m(Source::Range, 6, 101, f64::NAN);
    assert_eq!(s.feed(&mut d, &nan, 101), Err(Rejection::BadValue));
    nan.distance = Meters(-1.0);
    assert_eq!(s.feed(&mut d, &nan, 101), Err(Rejection::BadValue));
    assert_eq!(s.feed(&mut d, &ok, 102), Err(Rejection::Duplicate));
    assert_eq!(
        s.feed(&mut d, &m(Source::Range, 4, 99, 3.0), 102),
        Err(Rejection::OutOfOrder)
    );
    assert_eq!(
        s.feed(&mut d, &m(Source::Range, 9, 5000, 3.0), 102),
        Err(Rejection::FromTheFuture)
    );
    assert_eq!(
        s.feed(&mut d, &m(Source::DroneCamera, 1, -50, 3.0), 102),
        Err(Rejection::Stale)
    );
    let c = d.counters();
    assert_eq!(c.rejected(Source::Range, Rejection::BadValue), 2);
    assert_eq!(c.rejected(Source::Range, Rejection::Duplicate), 1);
    assert_eq!(c.accepted[Source::Range], 1);
    assert_eq!(
        d.last_decision().unwrap().used[Source::Range].unwrap().seq,
        5
    );
}

#[test]
fn same_events_same_decisions() {
    let mut a = Decider::new(PolicyConfig::default());
    let mut b = Decider::new(PolicyConfig::default());
    assert_eq!(run(&mut a, 700, 300), run(&mut b, 700, 300));
}

// ---- Issue 9, hazard 1: one absurd timestamp -------------------------------

#[test]
fn hazard1_absurd_timestamp_is_refused_and_the_stream_still_sees_the_car() {
    for stamp in [i64::MIN, i64::MIN + 1, -1_000_000_000_000, i64::MAX] {
        let mut d = Decider::new(PolicyConfig::default());
        let mut s = Sink::default();
        s.clock(&mut d, 0);
        let mut bad = raw(Source::Range, 0, 0, 5.0);
        bad.time = TimeNs(stamp);
        let r = s.feed(&mut d, &bad, 0);
        assert!(
            matches!(r, Err(Rejection::TooOld | Rejection::FromTheFuture)),
            "{stamp}: {r:?}"
        );
        // The real stream: a car approaching at 1 m/s from 4 m, RSU at 10 Hz.
        for i in 1..=30 {
            let t = i * 100;
            s.clock(&mut d, t);
            let x = raw(Source::Range, i as u64, t, 4.0 - 0.1 * i as f64);
            assert_eq!(s.feed(&mut d, &x, t), Ok(()));
        }
        let last = *d.last_decision().unwrap();
        assert_eq!(last.verdict, Verdict::Wait, "{stamp}: car at 1 m");
        assert!(
            d.counters().vetoes[Source::Range] > 0,
            "{stamp}: the RSU registers the car"
        );
    }
}

// ---- hazard 2: one implausible value --------------------------------------

#[test]
fn hazard2_implausible_drone_distance_cannot_turn_wait_into_cross() {
    let mut d = Decider::new(PolicyConfig::default());
    let out = run_with(&mut d, 0, 1000, &Source::ALL, |s, _| {
        if s == Source::DroneCamera {
            336.0
        } else {
            0.4
        }
    });
    assert!(out.iter().all(|x| x.verdict == Verdict::Wait));
    assert!(
        d.counters()
            .rejected(Source::DroneCamera, Rejection::Implausible)
            > 0
    );
    // Even a plausible outlier (20 m) cannot: vetoes and the robust distance.
    let mut d = Decider::new(PolicyConfig::default());
    let out = run_with(&mut d, 0, 1000, &Source::ALL, |s, _| {
        if s == Source::DroneCamera {
            20.0
        } else {
            0.4
        }
    });
    assert!(out.iter().all(|x| x.verdict == Verdict::Wait));
}

// ---- hazard 3: the drone alone ----------------------------------------------

#[test]
fn hazard3_drone_alone_never_crosses() {
    let mut d = Decider::new(PolicyConfig::default());
    let out = run_with(&mut d, 0, 2000, &[Source::DroneCamera], |_, _| 8.0);
    assert!(out.iter().all(|x| x.verdict == Verdict::Wait));
    assert!(d.counters().unsupported > 0);
}

// ---- unsynchronised remote clock: veto only --------------------------------

#[test]
fn a_veto_only_drone_supports_nothing_but_its_veto_still_waits() {
    // Far car everywhere: with the drone veto-only the wheelchair decides
    // on its own (single-sensor mode), never resting on the drone.
    let mut d = Decider::new(PolicyConfig::default());
    let mut sink = Vec::new();
    d.set_veto_only(Source::DroneCamera, true, ms(0), &mut sink);
    assert_eq!(d.veto_only(), SourceSet::only(Source::DroneCamera));
    let out = run_with(&mut d, 0, 2000, &Source::ALL, |_, _| 5.0);
    let tail = &out[out.len() - 50..];
    assert!(tail.iter().all(|x| x.verdict == Verdict::Cross
        && x.mode == Mode::SingleSensor
        && x.used[Source::DroneCamera].is_none()));
    // The drone alone sees the car close: WAIT at once, the drone named.
    let out = run_with(&mut d, 2001, 2300, &Source::ALL, |s, _| {
        if s == Source::DroneCamera {
            0.3
        } else {
            5.0
        }
    });
    let after: Vec<_> = out.iter().filter(|x| x.time.0 >= ms(2040).0).collect();
    assert!(after.iter().all(|x| x.verdict == Verdict::Wait));
    assert!(d.counters().vetoes[Source::DroneCamera] > 0);
    assert!(after.iter().any(|x| x.used[Source::DroneCamera].is_some()));
    // Synchronised again: full mode returns (after the settling period).
    d.set_veto_only(Source::DroneCamera, false, ms(2301), &mut sink);
    let out = run_with(&mut d, 2302, 4000, &Source::ALL, |_, _| 5.0);
    assert!(out[out.len() - 50..]
        .iter()
        .all(|x| x.verdict == Verdict::Cross && x.mode == Mode::Full));
}

#[test]
fn forgetting_a_source_drops_its_samples_at_once() {
    let mut d = Decider::new(PolicyConfig::default());
    let out = run_with(&mut d, 0, 1000, &Source::ALL, |_, _| 5.0);
    assert_eq!(out.last().unwrap().mode, Mode::Full);
    let mut sink = Vec::new();
    d.forget_source(Source::DroneCamera, ms(1001), &mut sink);
    let last = sink.last().unwrap();
    assert!(last.used[Source::DroneCamera].is_none(), "{last:?}");
    assert_ne!(last.mode, Mode::Full);
}

// ---- hazard 4: camera ignored ---------------------------------------------

#[test]
fn hazard4_own_camera_vetoes_single_sensor_mode() {
    let mut d = Decider::new(PolicyConfig::default());
    let out = run_with(
        &mut d,
        0,
        2000,
        &[Source::Range, Source::WheelchairCamera],
        |s, _| if s == Source::Range { 6.0 } else { 0.3 },
    );
    let ticks = last_per_tick(&out);
    assert!(ticks.iter().any(|x| x.mode == Mode::SingleSensor));
    assert!(out.iter().all(|x| x.verdict == Verdict::Wait));
    assert!(d.counters().vetoes[Source::WheelchairCamera] > 0);
}

// ---- hazard 5: stamps from the future ---------------------------------------

#[test]
fn hazard5_future_stamps_buy_no_freshness() {
    let mut d = Decider::new(PolicyConfig::default());
    let mut s = Sink::default();
    s.clock(&mut d, 100);
    // 50 ms ahead: refused (skew allowance 5 ms).
    assert_eq!(
        s.feed(&mut d, &m(Source::WheelchairCamera, 1, 150, 3.0), 100),
        Err(Rejection::FromTheFuture)
    );
    // 4 ms ahead: admitted, but aged from its arrival.
    assert_eq!(
        s.feed(&mut d, &m(Source::WheelchairCamera, 2, 104, 3.0), 100),
        Ok(())
    );
    s.clock(&mut d, 150);
    let u = d.last_decision().unwrap().used[Source::WheelchairCamera].unwrap();
    assert_eq!(u.age_ns, ms(40).0, "age from arrival at 100 ms");
    // Stale once a tick lies more than the deadline after the arrival.
    s.clock(&mut d, 205);
    assert!(d.last_decision().unwrap().used[Source::WheelchairCamera].is_some());
    s.clock(&mut d, 215);
    assert!(d.last_decision().unwrap().used[Source::WheelchairCamera].is_none());
    // An honest later sample is not outranked by the future one.
    let mut d = Decider::new(PolicyConfig::default());
    let mut s = Sink::default();
    s.clock(&mut d, 100);
    assert_eq!(s.feed(&mut d, &m(Source::Range, 1, 104, 3.0), 100), Ok(()));
    assert_eq!(s.feed(&mut d, &m(Source::Range, 2, 102, 2.0), 102), Ok(()));
}

// ---- also: hold, first speed, gaps, sign, clock, seq, config ---------------

#[test]
fn wait_hold_covers_the_rsu_gap() {
    // RSU only (local fusion off: single-sensor on the RSU), far car.
    let (_, ticks) = rsu_every_100ms(3000, |t| {
        let dist = if t == 1900 { 0.3 } else { 5.0 };
        (t != 2000).then(|| m(Source::Range, 0, t, dist))
    });
    assert_eq!(
        ticks.iter().find(|x| x.time == ms(1800)).map(|x| x.verdict),
        Some(Verdict::Cross)
    );
    // One close reading at 1.9 s; the next comes at 2.1 s: no CROSS until
    // the hold (>= the RSU deadline, 350 ms) has run out. The far
    // readings of 2.1 and 2.2 s do not end it early: two safe samples
    // after a veto can be noise (ending the hold on them gave 8 unsafe
    // CROSS ticks in stop_and_go/11, docs/safety.md).
    for x in ticks
        .iter()
        .filter(|x| x.time >= ms(1900) && x.time <= ms(1900 + 350))
    {
        assert_eq!(x.verdict, Verdict::Wait, "{x:?}");
    }
    // And no longer: the close sample vetoed on every tick until 2.09 s,
    // but the hold counts from when it was taken, not from the last
    // tick it vetoed (which would hold until 2.44 s).
    assert_eq!(
        ticks
            .iter()
            .find(|x| x.time == ms(1900 + 350 + 10))
            .map(|x| x.verdict),
        Some(Verdict::Cross)
    );
    assert_eq!(ticks.last().unwrap().verdict, Verdict::Cross);
}

#[test]
fn a_veto_by_age_alone_ends_when_a_newer_sample_answers_it() {
    // RSU only. A car standing at 0.6 m: safe when each sample is taken
    // (beyond min_distance 0.5 m, speed 0), a veto from 30 ms of age on
    // (0.6 - 3.5 m/s x 30 ms < 0.5 m). From 2.0 s it is at 5 m.
    let (_, ticks) = rsu_every_100ms(3000, |t| {
        let dist = if t < 2000 { 0.6 } else { 5.0 };
        Some(m(Source::Range, 0, t, dist))
    });
    let at = |t_ms| ticks.iter().find(|x| x.time == ms(t_ms)).unwrap();
    assert_eq!(at(1990).verdict, Verdict::Wait);
    // The last veto, at 1.99 s, holds for hold_wait_ticks (until 2.09 s),
    // not for the RSU's deadline from its sample (until 2.25 s): the
    // sample of 2.0 s has answered what the age of the old one left open.
    for t in (2000..=2090).step_by(10) {
        assert_eq!(at(t).verdict, Verdict::Wait, "{:?}", at(t));
    }
    assert_eq!(at(2100).verdict, Verdict::Cross, "{:?}", at(2100));
}

#[test]
fn the_sample_after_a_long_interval_supports_no_cross() {
    // RSU only, a far car; 10 Hz, but nothing between 1.5 s and 1.8 s:
    // 300 ms, within the deadline (350 ms) but longer than the RSU's
    // speed interval (150 ms).
    let gap = |t: i64| (1600..1800).contains(&t);
    let (d, ticks) = rsu_every_100ms(2500, |t| (!gap(t)).then(|| m(Source::Range, 0, t, 5.0)));
    let at = |t_ms| ticks.iter().find(|x| x.time == ms(t_ms)).unwrap();
    // Still fresh in the gap, its speed from before still known, and it
    // supports CROSS up to its support age (200 ms, two periods) ...
    assert_eq!(at(1700).verdict, Verdict::Cross, "{:?}", at(1700));
    // ... and no longer: overdue data is no evidence of a clear road.
    for t in (1710..=1790).step_by(10) {
        assert_eq!(at(t).verdict, Verdict::Wait, "{:?}", at(t));
        assert_eq!(at(t).mode, Mode::SingleSensor);
    }
    // The sample of 1.8 s supports nothing (a WAIT for want of data, no
    // hold) until the next regular sample.
    for t in (1800..=1890).step_by(10) {
        assert_eq!(at(t).verdict, Verdict::Wait, "{:?}", at(t));
        assert_eq!(at(t).mode, Mode::SingleSensor);
    }
    assert_eq!(at(1900).verdict, Verdict::Cross, "{:?}", at(1900));
    assert_eq!(d.counters().vetoes[Source::Range], 0);

    // The same gap, but the sample after it sees a close, fast car: its
    // speed, biased low if anything, still vetoes.
    let (d, _) = rsu_every_100ms(1850, |t| {
        (!gap(t)).then(|| match t {
            1800 => Measurement {
                kinematics: Some(kin(1.5, 1.5)),
                ..m(Source::Range, 0, t, 1.5)
            },
            _ => m(Source::Range, 0, t, 5.0),
        })
    });
    assert!(d.counters().vetoes[Source::Range] > 0);
}

#[test]
fn first_sample_and_first_after_a_gap_have_unknown_speed() {
    let mut d = Decider::new(PolicyConfig::default());
    let mut s = Sink::default();
    s.clock(&mut d, 0);
    s.feed(&mut d, &m(Source::Range, 1, 0, 5.0), 0).unwrap();
    s.clock(&mut d, 300);
    // One sample: far, but speed unknown: no support.
    assert!(s.0.iter().all(|x| x.verdict == Verdict::Wait));
    assert!(d.counters().unsupported > 0);
    // Raw RSU readings: after a gap longer than the deadline the estimator
    // restarts, so the history does not span the gap.
    let mut d = Decider::new(PolicyConfig::default());
    let mut s = Sink::default();
    for (i, t) in [0, 100, 200, 900, 1000].into_iter().enumerate() {
        s.clock(&mut d, t);
        s.feed(&mut d, &raw(Source::Range, i as u64, t, 5.0), t)
            .unwrap();
    }
    assert_eq!(d.counters().estimator_resets[Source::Range], 1);
    // Sender-supplied rates: after a gap the first sample's speed is
    // unknown again, so a far car with rates cannot support CROSS on it.
    let mut d = Decider::new(PolicyConfig::default());
    let mut s = Sink::default();
    for t in (0..=600).step_by(10) {
        s.clock(&mut d, t);
        if t % 100 == 0 {
            s.feed(&mut d, &m(Source::Range, t as u64, t, 5.0), t)
                .unwrap();
        }
    }
    assert_eq!(d.last_decision().unwrap().verdict, Verdict::Cross);
    // 500 ms of silence (RSU deadline 350 ms), then one sample.
    for t in (610..=1100).step_by(10) {
        s.clock(&mut d, t);
    }
    s.0.clear();
    s.feed(&mut d, &m(Source::Range, 1100, 1100, 5.0), 1100)
        .unwrap();
    for t in (1101..=1190).step_by(1) {
        s.clock(&mut d, t);
    }
    assert!(s.0.iter().all(|x| x.verdict == Verdict::Wait), "{:?}", s.0);
    assert_eq!(d.counters().estimator_resets[Source::Range], 1);
    let known = |d: &Decider| d.slots[Source::Range].latest.unwrap().speed_known;
    assert!(!known(&d), "first sample after the gap");
    s.feed(&mut d, &m(Source::Range, 1200, 1200, 5.0), 1200)
        .unwrap();
    assert!(known(&d), "second sample of the new run");
}

#[test]
fn live_fused_acceleration_has_the_physical_sign() {
    // A car speeding up must look more dangerous than one at constant speed.
    let p = DangerParams::default();
    let mk = |options| {
        FusionEngine::new(FusionConfig {
            params: p,
            variant: DangerVariant::Guarded,
            members: SourceSet::only(Source::Range),
            options,
        })
    };
    let feed = |e: &mut FusionEngine, t_ms: i64, d: f64| {
        let mut input = TickInput {
            time: ms(t_ms),
            sources: PerSource::default(),
        };
        input.sources[Source::Range] = SourceInput {
            state: Some(kin(d, 0.0)),
            delivered: true,
        };
        e.step(&input)
    };
    let (mut live, mut published) = (mk(FusionOptions::LIVE), mk(FusionOptions::PUBLISHED));
    for (t, d) in [(0, 3.0), (100, 2.99), (200, 2.95)] {
        let a = feed(&mut live, t, d);
        let b = feed(&mut published, t, d);
        if t == 200 {
            assert!(a.fused_acceleration.0 > 0.0 && b.fused_acceleration.0 < 0.0);
        }
    }
}

#[test]
fn backward_clock_step_waits_at_once_until_fresh_data() {
    let mut d = Decider::new(PolicyConfig::default());
    run(&mut d, 1000, 1000);
    assert_eq!(d.last_decision().unwrap().verdict, Verdict::Cross);
    let mut s = Sink::default();
    s.clock(&mut d, 500); // 500 ms back
    assert_eq!(s.0.len(), 1);
    assert_eq!(
        (s.0[0].mode, s.0[0].verdict),
        (Mode::ClockFault, Verdict::Wait)
    );
    assert_eq!(d.counters().clock_steps_back, 1);
    // Time moves on without data: WAIT, no stale CROSS revived.
    s.0.clear();
    for t in 500..900 {
        s.clock(&mut d, t);
    }
    assert!(s.0.iter().all(|x| x.verdict == Verdict::Wait));
    // Fresh data on the new clock: CROSS again eventually.
    let out = run_with(&mut d, 900, 2000, &Source::ALL, |_, _| 5.0);
    assert_eq!(out.last().unwrap().verdict, Verdict::Cross);
    // A step back of less than a tick is jitter, not a fault.
    s.clock(&mut d, 1995);
    assert_eq!(d.counters().clock_steps_back, 1);
}

#[test]
fn forward_clock_jump_waits_at_once() {
    let mut d = Decider::new(PolicyConfig::default());
    run(&mut d, 1000, 1000);
    let mut s = Sink::default();
    s.clock(&mut d, 1000 + 60_000);
    assert_eq!(s.0.len(), 1);
    assert_eq!(
        (s.0[0].mode, s.0[0].verdict),
        (Mode::ClockFault, Verdict::Wait)
    );
    assert_eq!(d.counters().clock_jumps, 1);
}

#[test]
fn sequence_u64_max_blocks_nothing() {
    let mut d = Decider::new(PolicyConfig::default());
    let mut s = Sink::default();
    s.clock(&mut d, 0);
    s.feed(&mut d, &m(Source::Range, u64::MAX, 0, 5.0), 0)
        .unwrap();
    for i in 1..20 {
        let t = i * 100;
        s.clock(&mut d, t);
        assert_eq!(
            s.feed(&mut d, &m(Source::Range, i as u64, t, 5.0), t),
            Ok(())
        );
    }
    // A new epoch with a newer time is accepted too.
    let mut x = m(Source::Range, 0, 2000, 5.0);
    x.epoch = 2;
    s.clock(&mut d, 2000);
    assert_eq!(s.feed(&mut d, &x, 2000), Ok(()));
}

#[test]
fn a_trailing_mean_cannot_hide_a_close_raw_reading() {
    // Found by the property test: raw RSU readings 9.4 m then 0.3 m; the
    // 5-sample mean says 4.9 m. The raw 0.3 m must veto.
    let mut d = Decider::new(PolicyConfig::default());
    let mut s = Sink::default();
    s.feed(&mut d, &raw(Source::Range, 0, 1001, 9.4), 1001)
        .unwrap();
    s.feed(&mut d, &raw(Source::Range, 1, 1030, 0.3), 1031)
        .unwrap();
    s.clock(&mut d, 1385);
    assert!(s.0.iter().all(|x| x.verdict == Verdict::Wait));
    assert!(d.counters().vetoes[Source::Range] > 0);
}

#[test]
fn local_fusion_fallback_crosses_on_far_car_and_vetoes_close_one() {
    let cfg = PolicyConfig {
        degraded: Degraded::Local,
        ..PolicyConfig::default()
    };
    let local = [Source::Range, Source::WheelchairCamera];
    let mut d = Decider::new(cfg);
    let out = run_with(&mut d, 0, 1000, &local, |_, _| 5.0);
    let last = out.last().unwrap();
    assert_eq!(
        (last.mode, last.verdict),
        (Mode::LocalFusion, Verdict::Cross)
    );
    let mut d = Decider::new(cfg);
    let out = run_with(&mut d, 0, 1000, &local, |s, _| {
        if s == Source::Range {
            5.0
        } else {
            0.4
        }
    });
    assert!(out.iter().all(|x| x.verdict == Verdict::Wait));
}

#[test]
fn config_validation_refuses_zero_deadlines_and_holds() {
    assert_eq!(PolicyConfig::default().validate(), Ok(()));
    let mut c = PolicyConfig::default();
    c.deadlines.drone_camera_ms = 0;
    assert_eq!(
        c.validate(),
        Err(ConfigError::ZeroDeadline(Source::DroneCamera))
    );
    let mut c = PolicyConfig::default();
    c.speed_intervals.range_ms = 0;
    assert_eq!(
        c.validate(),
        Err(ConfigError::ZeroSpeedInterval(Source::Range))
    );
    let c = PolicyConfig {
        hold_wait_ticks: 0,
        ..PolicyConfig::default()
    };
    assert_eq!(c.validate(), Err(ConfigError::ZeroHold));
    let c = PolicyConfig {
        max_age_ms: 100,
        ..PolicyConfig::default()
    };
    assert_eq!(c.validate(), Err(ConfigError::MaxAgeTooShort));
    let c = PolicyConfig {
        worst_case_speed: 1.0,
        ..PolicyConfig::default()
    };
    assert_eq!(c.validate(), Err(ConfigError::WorstCaseSpeed));
    let c = PolicyConfig {
        degraded: Degraded::Single {
            source: Source::DroneCamera,
        },
        ..PolicyConfig::default()
    };
    assert_eq!(c.validate(), Err(ConfigError::DroneAsDegraded));
    let mut c = PolicyConfig::default();
    c.danger.threshold = 100.0;
    assert!(matches!(c.validate(), Err(ConfigError::Danger(_))));
    c.danger.threshold = 1.0;
    c.plausibility.min_box_px = 0.0;
    assert_eq!(c.validate(), Err(ConfigError::Plausibility));
    assert!(Decider::try_new(c).is_err());
}

#[test]
fn worst_case_in_time_shrinks_old_distances() {
    // RSU reading 1.8 m, car standing: fresh it is safe; 350 ms old it
    // may be 1.8 - 3.5 * 0.35 = 0.575 m away; at 0.4 s it would be stale.
    let mut d = Decider::new(PolicyConfig::default());
    let mut s = Sink::default();
    for t in (0..=1000).step_by(10) {
        s.clock(&mut d, t);
        if t % 100 == 0 {
            s.feed(&mut d, &m(Source::Range, t as u64, t, 1.8), t)
                .unwrap();
        }
    }
    assert_eq!(d.last_decision().unwrap().verdict, Verdict::Cross);
    let v0 = d.counters().vetoes[Source::Range];
    // Now a 340 ms silence: the judged distance falls to 0.61 m: still above
    // min_distance (0.5); at 1.7 m it would fall below and veto.
    let mut d2 = Decider::new(PolicyConfig::default());
    let mut s2 = Sink::default();
    for t in (0..=1000).step_by(10) {
        s2.clock(&mut d2, t);
        if t % 100 == 0 {
            s2.feed(&mut d2, &m(Source::Range, t as u64, t, 0.7 + 3.5 * 0.1), t)
                .unwrap();
        }
    }
    // 1.05 m read, 100 ms later the worst case is 0.7 m > 0.5: no veto by
    // distance; 200 ms old it would be 0.35 m: veto.
    for t in (1010..=1200).step_by(10) {
        s2.clock(&mut d2, t);
    }
    assert!(d2.counters().vetoes[Source::Range] > 0);
    assert_eq!(v0, 0);
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    #[derive(Debug, Clone)]
    enum Ev {
        Sample {
            dt_ms: i64,
            source: usize,
            distance: f64,
            speed: f64,
            rates: bool,
            stamp_offset_ms: i64,
            seq: u64,
        },
        Clock {
            dt_ms: i64,
        },
        StepBack {
            ms: i64,
        },
        Liveliness {
            alive: bool,
        },
    }

    fn ev() -> impl Strategy<Value = Ev> {
        prop_oneof![
            8 => (
                0i64..40,
                0usize..3,
                prop_oneof![0.0f64..12.0, Just(0.3), Just(336.0)],
                0.0f64..4.0,
                any::<bool>(),
                -400i64..8,
                prop_oneof![any::<u64>(), Just(u64::MAX), 0u64..10],
            )
                .prop_map(|(dt_ms, source, distance, speed, rates, stamp_offset_ms, seq)| {
                    Ev::Sample {
                        dt_ms,
                        source,
                        distance,
                        speed,
                        rates,
                        stamp_offset_ms,
                        seq,
                    }
                }),
            3 => (0i64..400).prop_map(|dt_ms| Ev::Clock { dt_ms }),
            1 => (0i64..2000).prop_map(|ms| Ev::StepBack { ms }),
            1 => any::<bool>().prop_map(|alive| Ev::Liveliness { alive }),
        ]
    }

    /// Per source: the admitted time and distance of the newest accepted
    /// sample, and how many were accepted since the last clock fault.
    #[derive(Default, Clone, Copy)]
    struct Model {
        latest: Option<(TimeNs, f64)>,
        since_fault: u32,
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]
        #[test]
        fn live_policy_invariants(evs in proptest::collection::vec(ev(), 1..300)) {
            invariants(evs, false)?;
        }

        /// An unsynchronised (veto-only) drone never makes a CROSS: no
        /// CROSS uses it or runs in full mode, and every invariant of
        /// the policy holds, among them that no fresh sample of any
        /// source at or below `min_distance` stands under a CROSS (its
        /// veto still gives WAIT).
        #[test]
        fn a_veto_only_drone_never_makes_cross_and_still_vetoes(
            evs in proptest::collection::vec(ev(), 1..300)
        ) {
            invariants(evs, true)?;
        }
    }

    fn invariants(evs: Vec<Ev>, veto_only_drone: bool) -> Result<(), TestCaseError> {
        let cfg = PolicyConfig::default();
        let mut d = Decider::new(cfg);
        let mut out: Vec<Decision> = Vec::new();
        if veto_only_drone {
            d.set_veto_only(Source::DroneCamera, true, TimeNs(1_000_000_000), &mut out);
        }
        let mut model = [Model::default(); 3];
        let mut now = 1_000_000_000i64;
        let mut seen_fault = false;
        for e in evs {
            out.clear();
            let mut accepted = None;
            match e {
                Ev::Sample {
                    dt_ms,
                    source,
                    distance,
                    speed,
                    rates,
                    stamp_offset_ms,
                    seq,
                } => {
                    now += dt_ms * 1_000_000;
                    let src = Source::ALL[source];
                    let stamp = TimeNs(now + stamp_offset_ms * 1_000_000);
                    let m = Measurement {
                        source: src,
                        epoch: 1,
                        seq,
                        time: stamp,
                        distance: Meters(distance),
                        kinematics: rates.then_some(kin(distance, speed)),
                        observed: crate::measurement::Observed::Car,
                    };
                    if d.on_measurement(&m, TimeNs(now), &mut out).is_ok() {
                        accepted = Some((source, stamp.min(TimeNs(now)), distance));
                    }
                }
                Ev::Clock { dt_ms } => {
                    now += dt_ms * 1_000_000;
                    d.on_clock(TimeNs(now), &mut out);
                }
                Ev::StepBack { ms } => {
                    now -= ms * 1_000_000;
                    d.on_clock(TimeNs(now), &mut out);
                }
                Ev::Liveliness { alive } => d.on_drone_liveliness(alive, TimeNs(now), &mut out),
            }
            // Decisions of one event: ticks in order, none skipped
            // except at a clock fault.
            for w in out.windows(2) {
                prop_assert!(
                    w[1].mode == Mode::ClockFault
                        || w[1].tick == w[0].tick
                        || w[1].tick.0 == w[0].tick.0 + 1,
                    "{:?} then {:?}",
                    w[0],
                    w[1]
                );
            }
            let fault_at = out.iter().rposition(|x| x.mode == Mode::ClockFault);
            for (i, x) in out.iter().enumerate() {
                if accepted.is_some() && i + 1 == out.len() {
                    // Rests on the new sample: checked below.
                    continue;
                }
                if fault_at.is_some_and(|f| i >= f) {
                    // The model forgets at the fault (below).
                    prop_assert!(i != fault_at.unwrap() || x.verdict == Verdict::Wait);
                    continue;
                }
                check(&cfg, &model, x, seen_fault)?;
                check_veto_only(veto_only_drone, x)?;
            }
            if fault_at.is_some() {
                model = [Model::default(); 3];
                seen_fault = true;
            }
            if let Some((s, t, dist)) = accepted {
                model[s].latest = Some((t, dist));
                model[s].since_fault += 1;
                // The revision just issued saw this sample.
                if let Some(x) = out.last() {
                    check(&cfg, &model, x, seen_fault)?;
                    check_veto_only(veto_only_drone, x)?;
                }
            }
            // A decision on every tick: the newest one is at most a
            // tick (plus grace) behind the clock.
            if let Some(last) = d.last_decision() {
                prop_assert!(
                    now - last.time.0 <= TICK_NS + 5_000_000 || now < last.time.0,
                    "clock {now} but last decision at {:?}",
                    last.time
                );
            }
        }
        Ok(())
    }

    fn check_veto_only(veto_only_drone: bool, x: &Decision) -> Result<(), TestCaseError> {
        if veto_only_drone && x.verdict == Verdict::Cross {
            prop_assert!(
                x.used[Source::DroneCamera].is_none(),
                "CROSS using a veto-only drone: {x:?}"
            );
            prop_assert!(
                x.mode != Mode::Full,
                "full mode on a veto-only drone: {x:?}"
            );
        }
        Ok(())
    }

    fn check(
        cfg: &PolicyConfig,
        model: &[Model; 3],
        x: &Decision,
        seen_fault: bool,
    ) -> Result<(), TestCaseError> {
        if x.verdict != Verdict::Cross {
            return Ok(());
        }
        let fresh = |s: Source| {
            model[s.index()].latest.is_some_and(|(t, _)| {
                let age = x.time.0 - t.0;
                (0..=cfg.deadlines.of(s)).contains(&age)
            })
        };
        for s in Source::ALL {
            if let (true, Some((_, dist))) = (fresh(s), model[s.index()].latest) {
                prop_assert!(
                    dist > cfg.danger.min_distance,
                    "CROSS while {s} sees the car at {dist} m: {x:?}"
                );
            }
        }
        prop_assert!(
            fresh(Source::Range) || fresh(Source::WheelchairCamera),
            "CROSS without a fresh local source (drone alone): {x:?}"
        );
        prop_assert!(x.used[Source::Range].is_some() || x.used[Source::WheelchairCamera].is_some());
        prop_assert!(x.mode != Mode::NoFreshSource && x.mode != Mode::ClockFault);
        if seen_fault {
            // After a clock fault: fresh data (two local samples) first.
            prop_assert!(
                model[0].since_fault >= 2 || model[1].since_fault >= 2,
                "CROSS after a clock fault without fresh data: {x:?}"
            );
        }
        Ok(())
    }
}

// ---- clear observations, placements, rates, epochs (docs/safety.md l-o) --

/// A clear observation of `source`: no car nearer than `d`.
fn clear(source: Source, seq: u64, t_ms: i64, d: f64) -> Measurement {
    Measurement {
        kinematics: None,
        observed: crate::measurement::Observed::Clear,
        ..m(source, seq, t_ms, d)
    }
}

/// Feeds, every millisecond up to `until_ms`, what `at(t)` returns; the
/// clock ticks every millisecond. Returns the last decision of every tick.
fn feed_script(
    d: &mut Decider,
    until_ms: i64,
    at: impl Fn(i64) -> Vec<Measurement>,
) -> Vec<Decision> {
    let mut s = Sink::default();
    for t in 0..=until_ms {
        s.clock(d, t);
        for x in at(t) {
            let _ = s.feed(d, &x, t);
        }
    }
    last_per_tick(&s.0)
}

#[test]
fn an_empty_road_seen_clear_by_every_source_is_crossed() {
    // The RSU reads the wall at 6 m, both cameras see no car up to 5.5 m.
    let mut d = Decider::new(PolicyConfig::default());
    let ticks = feed_script(&mut d, 2000, |t| {
        let mut v = Vec::new();
        if t % 100 == 0 {
            v.push(raw(Source::Range, t as u64, t, 6.0));
        }
        if t % 33 == 0 {
            v.push(clear(Source::WheelchairCamera, t as u64, t, 5.5));
            v.push(clear(Source::DroneCamera, t as u64, t, 5.5));
        }
        v
    });
    let late: Vec<&Decision> = ticks.iter().filter(|x| x.time >= ms(500)).collect();
    assert!(late.iter().all(|x| x.verdict == Verdict::Cross), "{late:?}");
    assert!(late.iter().all(|x| x.mode == Mode::Full));
    // The cameras alone (the RSU silent) still cross: they looked and saw none.
    let mut d = Decider::new(PolicyConfig {
        degraded: Degraded::Local,
        ..PolicyConfig::default()
    });
    let ticks = feed_script(&mut d, 1000, |t| {
        if t % 33 == 0 {
            vec![clear(Source::WheelchairCamera, t as u64, t, 5.5)]
        } else {
            vec![]
        }
    });
    assert_eq!(ticks.last().unwrap().verdict, Verdict::Cross);
    assert_eq!(ticks.last().unwrap().mode, Mode::LocalFusion);
}

#[test]
fn a_clear_view_too_short_to_exclude_a_fast_car_waits() {
    // Clear up to 2 m only: a car just beyond may be closing at 3.5 m/s, so
    // it supports no CROSS; it saw no car, so it vetoes nothing either.
    let mut d = Decider::new(PolicyConfig {
        degraded: Degraded::Local,
        ..PolicyConfig::default()
    });
    let ticks = feed_script(&mut d, 1000, |t| {
        if t % 33 == 0 {
            vec![clear(Source::WheelchairCamera, t as u64, t, 2.0)]
        } else {
            vec![]
        }
    });
    assert!(ticks.iter().all(|x| x.verdict == Verdict::Wait));
    assert_eq!(d.counters().vetoes[Source::WheelchairCamera], 0);
    assert!(d.counters().unsupported > 50);
}

#[test]
fn a_lying_clear_cannot_remove_a_car_another_source_sees() {
    let mut d = Decider::new(PolicyConfig::default());
    let ticks = feed_script(&mut d, 2000, |t| {
        let mut v = Vec::new();
        if t % 100 == 0 {
            v.push(raw(Source::Range, t as u64, t, 0.3));
        }
        if t % 33 == 0 {
            v.push(clear(Source::WheelchairCamera, t as u64, t, 5.5));
            v.push(clear(Source::DroneCamera, t as u64, t, 5.5));
        }
        v
    });
    assert!(ticks.iter().all(|x| x.verdict == Verdict::Wait));
}

#[test]
fn a_clear_observation_with_rates_is_refused() {
    let mut d = Decider::new(PolicyConfig::default());
    let mut s = Sink::default();
    s.clock(&mut d, 0);
    let lying = Measurement {
        kinematics: Some(kin(5.5, 0.0)),
        ..clear(Source::WheelchairCamera, 1, 0, 5.5)
    };
    assert_eq!(s.feed(&mut d, &lying, 0), Err(Rejection::BadValue));
}

#[test]
fn a_car_seen_stays_after_its_camera_falls_silent_until_a_covering_source_reports() {
    // Case l: the camera sees 0.3 m, the RSU reads the wall at 6 m (it
    // contradicts), the drone is silent; the camera stops at 1 s.
    let mut d = Decider::new(PolicyConfig::default());
    let ticks = feed_script(&mut d, 3000, |t| {
        let mut v = Vec::new();
        if t % 100 == 0 {
            v.push(raw(Source::Range, t as u64, t, 6.0));
        }
        if t % 33 == 0 && t <= 1000 {
            v.push(raw(Source::WheelchairCamera, t as u64, t, 0.3));
        }
        v
    });
    assert!(ticks.iter().all(|x| x.verdict == Verdict::Wait));
    assert!(d.counters().unanswered[Source::WheelchairCamera] > 100);
    // With an RSU that saw the car too (it covers it), the RSU's own
    // judgement takes over once the car has gone (6 m from 1.5 s on).
    let mut d = Decider::new(PolicyConfig::default());
    let ticks = feed_script(&mut d, 3000, |t| {
        let mut v = Vec::new();
        if t % 100 == 0 {
            v.push(raw(
                Source::Range,
                t as u64,
                t,
                if t <= 1000 { 0.35 } else { 6.0 },
            ));
        }
        if t % 33 == 0 && t <= 1000 {
            v.push(raw(Source::WheelchairCamera, t as u64, t, 0.3));
        }
        v
    });
    assert_eq!(ticks.last().unwrap().verdict, Verdict::Cross);
}

#[test]
fn zero_rates_claimed_on_a_closing_car_are_overruled_by_the_own_differences() {
    // Case n: the RSU's estimate closes at 1.5 m/s from 4 m but claims 0.
    let mut d = Decider::new(PolicyConfig::default());
    let ticks = feed_script(&mut d, 1500, |t| {
        if t % 100 == 0 {
            vec![m(Source::Range, t as u64, t, 4.0 - 1.5 * t as f64 * 1e-3)]
        } else {
            vec![]
        }
    });
    // From 1.26 s the car is within 2.12 m at 1.5 m/s: dangerous (its
    // claimed speed of 0 would say safe down to min_distance).
    assert_eq!(
        ticks.iter().find(|x| x.time == ms(900)).unwrap().verdict,
        Verdict::Cross
    );
    for x in ticks.iter().filter(|x| x.time >= ms(1300)) {
        assert_eq!(x.verdict, Verdict::Wait, "{x:?}");
    }
}

#[test]
fn a_second_publisher_on_the_key_is_counted_and_hides_no_close_reading() {
    // Case m: epoch 1 reads 0.3 m, epoch 2 reads 6 m 1 ms later, both 10 Hz.
    let mut d = Decider::new(PolicyConfig::default());
    let ticks = feed_script(&mut d, 2000, |t| match t % 100 {
        0 => vec![raw(Source::Range, t as u64, t, 0.3)],
        1 => vec![Measurement {
            epoch: 2,
            ..raw(Source::Range, t as u64, t, 6.0)
        }],
        _ => vec![],
    });
    assert!(ticks.iter().all(|x| x.verdict == Verdict::Wait));
    assert!(d.counters().interleaved[Source::Range] > 10);
    // Far readings from both: still no CROSS while the epochs interleave.
    let mut d = Decider::new(PolicyConfig::default());
    let ticks = feed_script(&mut d, 2000, |t| match t % 100 {
        0 => vec![raw(Source::Range, t as u64, t, 6.0)],
        1 => vec![Measurement {
            epoch: 2,
            ..raw(Source::Range, t as u64, t, 6.1)
        }],
        _ => vec![],
    });
    assert!(ticks.iter().all(|x| x.verdict == Verdict::Wait));
}

/// The cause of the WAIT decided at `t_ms` among `ticks`.
fn cause_at(ticks: &[Decision], t_ms: i64) -> Option<WaitCause> {
    ticks.iter().find(|x| x.time == ms(t_ms)).unwrap().cause
}

#[test]
fn every_wait_names_the_rule_that_made_it_and_a_cross_none() {
    // The RSU alone: a far car (CROSS), then a close one (a veto and its
    // hold), then silence (nothing fresh).
    let (_, ticks) = rsu_every_100ms(2500, |t| {
        (200..=1500)
            .contains(&t)
            .then(|| raw(Source::Range, 0, t, if t < 1000 { 6.0 } else { 0.3 }))
    });
    for x in &ticks {
        assert_eq!(x.cause.is_none(), x.verdict == Verdict::Cross, "{x:?}");
    }
    assert_eq!(cause_at(&ticks, 50), Some(WaitCause::NoFreshSource));
    // The first sample's speed is unknown until the second.
    assert_eq!(cause_at(&ticks, 250), Some(WaitCause::Unsupported));
    assert_eq!(cause_at(&ticks, 900), None);
    assert_eq!(cause_at(&ticks, 1050), Some(WaitCause::Veto));
    assert_eq!(cause_at(&ticks, 2400), Some(WaitCause::NoFreshSource));
    // The camera's car outlives its silence (case l): unanswered.
    let mut d = Decider::new(PolicyConfig::default());
    let ticks = feed_script(&mut d, 2000, |t| {
        let mut v = Vec::new();
        if t % 100 == 0 {
            v.push(raw(Source::Range, t as u64, t, 6.0));
        }
        if t % 33 == 0 && t <= 1000 {
            v.push(raw(Source::WheelchairCamera, t as u64, t, 0.3));
        }
        v
    });
    assert_eq!(cause_at(&ticks, 1800), Some(WaitCause::UnansweredCar));
    // A camera that saw a car at 0.4 m and then sees clear to 1.5 m lost it.
    let mut d = Decider::new(PolicyConfig::default());
    let ticks = feed_script(&mut d, 1500, |t| {
        let mut v = Vec::new();
        if t % 100 == 0 {
            v.push(raw(Source::Range, t as u64, t, 6.0));
        }
        if t % 33 == 0 {
            v.push(if t <= 500 {
                raw(Source::WheelchairCamera, t as u64, t, 0.4)
            } else {
                clear(Source::WheelchairCamera, t as u64, t, 1.5)
            });
        }
        v
    });
    assert_eq!(cause_at(&ticks, 1400), Some(WaitCause::LostCar));
}

// ---- availability: what a missed frame and an aged veto cost -------------

#[test]
fn a_missed_frame_judges_the_car_seen_before_it_at_that_cars_own_speed() {
    // The RSU and the wheelchair camera see a car standing at 1.2 m; every
    // tenth camera frame finds no car (a clear view to 1.5 m). The car seen
    // 33 ms before each clear frame still counts, at the speed the camera
    // measured for it (0), not at the worst-case speed of a car beyond
    // 1.5 m: it vetoes nothing, and the road is crossed.
    let feed = |closing: f64| {
        let mut d = Decider::new(PolicyConfig::default());
        let ticks = feed_script(&mut d, 2000, |t| {
            let mut v = Vec::new();
            if t % 100 == 0 {
                v.push(Measurement {
                    kinematics: Some(kin(1.2, closing)),
                    ..m(Source::Range, t as u64, t, 1.2)
                });
            }
            if t % 33 == 0 {
                v.push(if (t / 33) % 10 == 9 {
                    clear(Source::WheelchairCamera, t as u64, t, 1.5)
                } else {
                    Measurement {
                        kinematics: Some(kin(1.2, closing)),
                        ..m(Source::WheelchairCamera, t as u64, t, 1.2)
                    }
                });
            }
            v
        });
        (d, ticks)
    };
    let (d, ticks) = feed(0.0);
    assert_eq!(d.counters().vetoes[Source::WheelchairCamera], 0);
    let late: Vec<&Decision> = ticks.iter().filter(|x| x.time >= ms(500)).collect();
    assert!(late.iter().all(|x| x.verdict == Verdict::Cross), "{late:?}");
    // A car closing at 0.8 m/s (danger 1.4 at 1.2 m) keeps vetoing through
    // the missed frames: its own speed is dangerous.
    let (d, ticks) = feed(0.8);
    assert!(d.counters().vetoes[Source::WheelchairCamera] > 0);
    assert!(ticks.iter().all(|x| x.verdict == Verdict::Wait));
    // A clear frame right after the first car sample (its speed unknown)
    // keeps the worst-case speed: the car 33 ms old vetoes.
    let mut d = Decider::new(PolicyConfig::default());
    feed_script(&mut d, 200, |t| match t {
        100 => vec![m(Source::WheelchairCamera, 1, t, 1.2)],
        133 => vec![clear(Source::WheelchairCamera, 2, t, 1.5)],
        _ => vec![],
    });
    assert!(d.counters().vetoes[Source::WheelchairCamera] > 0);
}

#[test]
fn a_fusion_of_unknown_danger_starts_no_hold() {
    // A far car seen fresh by every source from the start: while the
    // fusion's window fills its danger is unknown and it says WAIT, which
    // observed no danger, so no tick waits on a hold and the road is
    // crossed as soon as the fused danger is known and low.
    let mut d = Decider::new(PolicyConfig::default());
    let ticks = last_per_tick(&run(&mut d, 1000, 1000));
    let held: Vec<&Decision> = ticks
        .iter()
        .filter(|x| x.cause == Some(WaitCause::Hold))
        .collect();
    assert!(held.is_empty(), "held without danger: {held:?}");
    let known = ticks
        .iter()
        .position(|x| x.danger.level().is_some_and(|g| g < 1.0))
        .expect("the fused danger becomes known");
    assert!(
        ticks[known..].iter().all(|x| x.verdict == Verdict::Cross),
        "{:?}",
        &ticks[known..]
    );
}

#[test]
fn the_belief_names_each_sources_evidence_and_keeps_a_silent_sources_car() {
    // The camera sees a car at 0.3 m for 1 s, the RSU reads the wall at
    // 6 m, both drone camera samples clear; then the camera falls silent.
    let mut d = Decider::new(PolicyConfig::default());
    assert_eq!(d.belief(), None);
    let script = |camera_until: i64| {
        move |t: i64| {
            let mut v = Vec::new();
            if t % 100 == 0 {
                v.push(raw(Source::Range, t as u64, t, 6.0));
            }
            if t % 33 == 0 && t <= camera_until {
                v.push(raw(Source::WheelchairCamera, t as u64, t, 0.3));
                v.push(clear(Source::DroneCamera, t as u64, t, 5.5));
            }
            v
        }
    };
    feed_script(&mut d, 1000, script(1000));
    let b = d.belief().expect("a belief after a tick");
    assert_eq!(b.time, d.last_decision().unwrap().time);
    let cam = b.sources[Source::WheelchairCamera];
    assert_eq!(cam.evidence, BeliefTerm::Car);
    assert!(cam.vetoes && !cam.supports);
    assert!(cam.nearest.is_some_and(|x| x.0 <= 0.3), "{cam:?}");
    let rsu = b.sources[Source::Range];
    assert_eq!(rsu.evidence, BeliefTerm::Car);
    assert!(
        rsu.nearest.is_some_and(|x| x.0 > 5.0 && x.0 <= 6.0),
        "{rsu:?}"
    );
    assert_eq!(b.sources[Source::DroneCamera].evidence, BeliefTerm::Clear);
    assert_eq!(b.track, None, "no tracking fusion configured");
    // 400 ms after the camera's last sample its car is still counted,
    // nearer by the worst case in time.
    let mut d2 = Decider::new(PolicyConfig::default());
    feed_script(&mut d2, 1400, script(1000));
    let cam = d2.belief().unwrap().sources[Source::WheelchairCamera];
    assert_eq!(cam.evidence, BeliefTerm::Remembered, "{cam:?}");
    assert!(cam.vetoes);
    assert!(cam.nearest.is_some_and(|x| x.0 < 0.3), "{cam:?}");
    assert_eq!(d2.last_decision().unwrap().verdict, Verdict::Wait);
}
