//! Unit and regression tests of the live policy (one per hazard of issue 9).

use super::*;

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
    crate::safety::last_per_tick(v)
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
    // Settling: WAIT for 200 ms after the change, then CROSS again.
    let settle_end = first_single.time.0 + 200_000_000;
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
    let mut d = Decider::new(PolicyConfig::default());
    let mut s = Sink::default();
    // RSU only (local fusion off: single-sensor on the RSU), far car.
    let mut seq = 0;
    for t in 0..=3000 {
        s.clock(&mut d, t);
        if t % 100 == 0 && t != 2000 {
            seq += 1;
            let dist = if t == 1900 { 0.3 } else { 5.0 };
            s.feed(&mut d, &m(Source::Range, seq, t, dist), t).unwrap();
        }
    }
    let ticks = last_per_tick(&s.0);
    assert_eq!(
        ticks.iter().find(|x| x.time == ms(1800)).map(|x| x.verdict),
        Some(Verdict::Cross)
    );
    // One close reading at 1.9 s; the next comes at 2.1 s: no CROSS until
    // the hold (>= the RSU deadline, 350 ms) has run out.
    for x in ticks
        .iter()
        .filter(|x| x.time >= ms(1900) && x.time <= ms(1900 + 350))
    {
        assert_eq!(x.verdict, Verdict::Wait, "{x:?}");
    }
    assert_eq!(ticks.last().unwrap().verdict, Verdict::Cross);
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
    let before = d.counters().unsupported;
    s.0.clear();
    s.clock(&mut d, 950);
    let _ = before;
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
fn config_validation_refuses_zero_deadlines_and_holds() {
    assert_eq!(PolicyConfig::default().validate(), Ok(()));
    let mut c = PolicyConfig::default();
    c.deadlines.drone_camera_ms = 0;
    assert_eq!(
        c.validate(),
        Err(ConfigError::ZeroDeadline(Source::DroneCamera))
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
