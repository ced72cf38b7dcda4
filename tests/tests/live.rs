//! The live system, end to end: the real `wheelchair`, `drone` and
//! `sim-bridge` binaries as separate processes talking Zenoh over loopback,
//! each test with its own ports and key prefix. Time in assertions comes
//! from the recorded sample and tick stamps, never from how long a test ran.
//!
//! These tests share the machine's two cores with each other, so they run
//! one at a time (a lock), each bounded.

use std::time::Duration;

use crossing_core::policy::Mode;
use crossing_core::{Source, Verdict};
use crossing_data::record::InputEvent;
use crossing_tests::rig::{Recording, Rig};
use crossing_tests::{dataset_path, serial, sleep_until_wall};

const DRONE_DEADLINE_NS: i64 = 100_000_000;
const TICK_NS: i64 = 10_000_000;

/// Wall time of instant `t_s` of the recorded run, from replay's start line.
/// The wall-clock instant (ns) at which the replay that printed `start`
/// publishes the recorded run's instant `t_s`, at its `speed`.
fn wall_of(start: &serde_json::Value, t_s: f64) -> i64 {
    let first = start["first_sample_s"].as_f64().unwrap();
    let speed = start["speed"].as_f64().unwrap();
    start["base_ns"].as_i64().unwrap() + ((first + (t_s - first) / speed) * 1e9).round() as i64
}

fn assert_offline_equal(rec: &Recording) -> serde_json::Value {
    let report = rec.offline(None);
    let c = &report["comparison"];
    assert_eq!(
        c["mismatches"], 0,
        "live and offline differ: {}",
        c["first_mismatch"]
    );
    assert_eq!(
        c["compared"], c["recorded_ticks"],
        "every recorded tick was replayed"
    );
    report
}

#[test]
fn replay_decisions_equal_the_offline_evaluator() {
    let Some(csv) = dataset_path() else { return };
    let _g = serial();
    let mut rig = Rig::start("replay", &[]).unwrap();
    let mut sb = rig.replay(&csv, &[]).unwrap();
    sb.wait_json("replay_start", Duration::from_secs(10))
        .unwrap();
    assert!(sb.wait_exit(Duration::from_secs(30)).unwrap().success());
    std::thread::sleep(Duration::from_millis(300));
    let rec = rig.finish().unwrap();
    rec.assert_every_tick();
    let report = assert_offline_equal(&rec);
    let modes: Vec<Mode> = rec.decisions.iter().map(|d| d.mode).collect();
    assert!(modes.contains(&Mode::Full), "the drone took part");
    assert!(rec.decisions.iter().any(|d| d.verdict == Verdict::Cross));
    assert!(rec.decisions.iter().any(|d| d.verdict == Verdict::Wait));
    let s = &report["score"];
    println!(
        "live replay vs tracker: RMSE {} accuracy {} recall {} precision {} over {} ticks \
         (paper, distance fusion: RMSE 0.447 accuracy 0.92 recall 0.91 precision 0.95)",
        s["rmse"], s["accuracy"], s["recall"], s["precision"], s["ticks"]
    );
    assert!(s["ticks"].as_u64().unwrap() > 400);
    assert!(
        s["accuracy"].as_f64().unwrap() > 0.6,
        "live accuracy {}",
        s["accuracy"]
    );
}

/// Kills the drone at `kill_at_s` of the run and checks the degradation.
fn drone_killed_at(kill_at_s: f64) {
    let Some(csv) = dataset_path() else { return };
    let _g = serial();
    let mut rig = Rig::start("kill", &[]).unwrap();
    let mut sb = rig.replay(&csv, &[]).unwrap();
    let start = sb
        .wait_json("replay_start", Duration::from_secs(10))
        .unwrap();
    sleep_until_wall(wall_of(&start, kill_at_s));
    rig.drone.kill();
    assert!(sb.wait_exit(Duration::from_secs(30)).unwrap().success());
    let rec = rig.finish().unwrap();
    rec.assert_every_tick();
    assert_offline_equal(&rec);
    let kill_ns = wall_of(&start, kill_at_s);
    let last_drone = rec
        .measurements(Source::DroneCamera)
        .iter()
        .map(|(_, m)| m.time.0)
        .filter(|t| *t <= kill_ns + 50_000_000)
        .max();
    // The kill must fall while the drone delivers, or the degradation
    // checked below would not be caused by it.
    let reference = last_drone.expect("the drone delivered before it was killed");
    assert!(
        rec.decisions
            .iter()
            .any(|d| d.time.0 <= reference && d.mode == Mode::Full),
        "full fusion before the kill"
    );
    let after: Vec<_> = rec
        .decisions
        .iter()
        .filter(|d| d.time.0 > reference)
        .collect();
    let degraded = after
        .iter()
        .find(|d| d.mode != Mode::Full)
        .expect("a degraded decision after the kill");
    assert!(
        degraded.time.0 <= reference + DRONE_DEADLINE_NS + TICK_NS,
        "degraded only at {} ns after the last drone sample",
        degraded.time.0 - reference
    );
    let late: Vec<_> = after
        .iter()
        .filter(|d| d.time.0 > reference + DRONE_DEADLINE_NS)
        .collect();
    assert!(late.len() > 50, "decisions kept coming after the kill");
    for d in late {
        assert!(
            d.used[Source::DroneCamera].is_none(),
            "drone data after its deadline: {d:?}"
        );
        assert_ne!(d.mode, Mode::Full);
        assert!(
            matches!(d.mode, Mode::SingleSensor | Mode::NoFreshSource),
            "{d:?}"
        );
    }
    let single = rec
        .decisions
        .iter()
        .filter(|d| d.time.0 > reference && d.mode == Mode::SingleSensor);
    assert!(single.count() > 10, "single-sensor mode was reported");
}

#[test]
fn drone_killed_while_delivering_degrades_within_the_deadline() {
    drone_killed_at(7.6);
}

#[test]
fn drone_restarted_resumes_full_fusion() {
    let Some(csv) = dataset_path() else { return };
    let _g = serial();
    let mut rig = Rig::start("restart", &[]).unwrap();
    // At half speed, so that the restarted drone (its start and the feed's
    // reconnection to it take a few hundred ms) has over two seconds of
    // the recorded drone camera left to deliver.
    let mut sb = rig.replay(&csv, &["--speed", "0.5"]).unwrap();
    let start = sb
        .wait_json("replay_start", Duration::from_secs(10))
        .unwrap();
    // The recorded drone camera delivers from 7.09 s to 8.5 s: kill it early
    // in that stretch so that the restarted drone has time to deliver.
    sleep_until_wall(wall_of(&start, 7.25));
    rig.drone.kill();
    sleep_until_wall(wall_of(&start, 7.35));
    let mut drone2 = Rig::spawn_drone(&rig.ep, &rig.dir, "drone2").unwrap();
    assert!(sb.wait_exit(Duration::from_secs(30)).unwrap().success());
    drone2.stop(Duration::from_secs(10)).unwrap();
    let rec = rig.finish().unwrap();
    rec.assert_every_tick();
    assert_offline_equal(&rec);
    let drone = rec.measurements(Source::DroneCamera);
    let first_epoch = drone.first().expect("drone samples").1.epoch;
    let (arrived, first_new) = drone
        .iter()
        .find(|(_, m)| m.epoch != first_epoch)
        .copied()
        .expect("the restarted drone delivered");
    let degraded_between = rec.decisions.iter().any(|d| {
        d.time.0 < first_new.time.0 && d.time.0 > wall_of(&start, 7.25) && d.mode != Mode::Full
    });
    assert!(
        degraded_between,
        "the wheelchair degraded while the drone was down"
    );
    let resumed = rec
        .decisions
        .iter()
        .find(|d| d.time.0 >= first_new.time.0 && d.mode == Mode::Full)
        .expect("full fusion resumed");
    let delay = resumed.time.0 - arrived.max(first_new.time.0);
    assert!(
        delay <= 200_000_000,
        "full fusion resumed {delay} ns after the first new estimate"
    );
}

#[test]
fn everything_silent_means_wait_for_good() {
    let Some(csv) = dataset_path() else { return };
    let _g = serial();
    let mut rig = Rig::start("silent", &[]).unwrap();
    let mut sb = rig.replay(&csv, &[]).unwrap();
    let start = sb
        .wait_json("replay_start", Duration::from_secs(10))
        .unwrap();
    sleep_until_wall(wall_of(&start, 7.8));
    sb.kill();
    // Stay silent for 1.5 s of decisions.
    std::thread::sleep(Duration::from_millis(1500));
    let rec = rig.finish().unwrap();
    rec.assert_every_tick();
    assert_offline_equal(&rec);
    let last_sample = rec
        .inputs
        .iter()
        .filter_map(|e| match e {
            InputEvent::Measurement { m, .. } => Some(m.time.0),
            _ => None,
        })
        .max()
        .unwrap();
    // The longest deadline (the RSU's, 350 ms) bounds every source's data.
    let silent_from = last_sample + 350_000_000 + TICK_NS;
    let silent: Vec<_> = rec
        .decisions
        .iter()
        .filter(|d| d.time.0 >= silent_from)
        .collect();
    assert!(silent.len() >= 80, "{} silent ticks", silent.len());
    for d in &silent {
        assert_eq!(
            (d.verdict, d.mode),
            (Verdict::Wait, Mode::NoFreshSource),
            "{d:?}"
        );
        assert!(d.used.0.iter().all(Option::is_none));
    }
    // And at no point after the last sample does a CROSS rest on stale data.
    for d in rec.decisions.iter().filter(|d| d.verdict == Verdict::Cross) {
        for s in Source::ALL {
            if let Some(u) = d.used[s] {
                let deadline = if s == Source::Range {
                    350_000_000
                } else {
                    100_000_000
                };
                assert!(u.age_ns <= deadline, "CROSS on stale {s}: {d:?}");
            }
        }
    }
}

#[test]
fn hostile_input_is_counted_and_changes_nothing() {
    let Some(csv) = dataset_path() else { return };
    let _g = serial();
    let mut rig = Rig::start("hostile", &[]).unwrap();
    let mut sb = rig.replay(&csv, &[]).unwrap();
    let start = sb
        .wait_json("replay_start", Duration::from_secs(10))
        .unwrap();
    // The drone's camera input first: its valid probe sample must be older
    // than the recorded drone stream (from 7.09 s), or it would push the
    // real samples out of order.
    sleep_until_wall(wall_of(&start, 4.3));
    rig.hostile("drone_input", 1).unwrap();
    rig.hostile("drone", 1).unwrap();
    rig.hostile("range", 1).unwrap();
    assert!(sb.wait_exit(Duration::from_secs(30)).unwrap().success());
    assert!(rig.drone.alive(), "the drone survived its hostile input");
    assert!(
        rig.wheelchair.alive(),
        "the wheelchair survived its hostile input"
    );
    let rec = rig.finish().unwrap();
    rec.assert_every_tick();
    let st = &rec.status;
    let prefix = &rig.ep.prefix;
    for key in [
        format!("{prefix}/drone/estimate"),
        format!("{prefix}/wheelchair/rsu/estimate"),
    ] {
        let r = &st["refused"][&key];
        // Garbage bytes fail on their first byte already: not our version.
        assert_eq!(r["wrong_version"], 2, "{key}: garbage + wrong version: {r}");
        assert_eq!(r["malformed"], 1, "{key}: truncated: {r}");
        assert_eq!(r["empty"], 1, "{key}: {r}");
        assert_eq!(r["trailing_bytes"], 1, "{key}: {r}");
        assert_eq!(r["wrong_kind"], 1, "{key}: {r}");
        assert_eq!(r["bad_value"], 3, "{key}: NaN, negative, infinite: {r}");
    }
    // The live decisions are the offline ones, and the refused events
    // change nothing: dropping them from the log gives the same decisions.
    assert_offline_equal(&rec);
    let events: Vec<InputEvent> = rec.inputs.clone();
    let cfg = crossing_core::policy::PolicyConfig::default();
    let (with, counters) = wheelchair::agent_core::replay(&events, cfg, |_| {});
    let refused_by_decider = counters.rejected.0.iter().flatten().sum::<u64>();
    assert!(refused_by_decider >= 4);
    let mut probe = crossing_core::policy::Decider::new(cfg);
    let kept: Vec<InputEvent> = events
        .into_iter()
        .filter(|e| match e {
            InputEvent::Refused { .. } => false,
            InputEvent::Measurement { now_ns, m } => probe
                .on_measurement(m, crossing_core::TimeNs(*now_ns), &mut Vec::new())
                .is_ok(),
            _ => true,
        })
        .collect();
    let (without, _) = wheelchair::agent_core::replay(&kept, cfg, |_| {});
    assert_eq!(with, without, "refused samples changed a decision");
    // The hostile ordering attack (epoch 1): a valid sample, an exact copy
    // and an older one. The copy and the older one must never be used. (The
    // valid one itself may lose a race against the real stream and be
    // refused as out of order; then all three are refused. A real sample
    // of the source accepted between the valid one and its copy makes the
    // copy out of order rather than a duplicate.)
    let mut probe = crossing_core::policy::Decider::new(cfg);
    for s in [Source::Range, Source::DroneCamera] {
        let mut real_accepted_between = false;
        let mut outcomes: Vec<(u64, Option<crossing_core::policy::Rejection>)> = Vec::new();
        for e in &rec.inputs {
            let InputEvent::Measurement { now_ns, m } = e else {
                continue;
            };
            let r = probe
                .on_measurement(m, crossing_core::TimeNs(*now_ns), &mut Vec::new())
                .err();
            if m.source == s && m.epoch == 1 {
                outcomes.push((m.seq, r));
            } else if m.source == s && r.is_none() && outcomes.len() == 1 {
                real_accepted_between = true;
            }
        }
        assert_eq!(
            outcomes.len(),
            3,
            "{s}: the three ordering probes arrived: {outcomes:?}"
        );
        use crossing_core::policy::Rejection::{Duplicate, OutOfOrder};
        let (valid, copy, older) = (outcomes[0], outcomes[1], outcomes[2]);
        assert_eq!(copy.0, valid.0);
        assert!(older.0 < valid.0);
        match valid.1 {
            None if !real_accepted_between => {
                assert_eq!(copy.1, Some(Duplicate), "{s}: {outcomes:?}")
            }
            _ => assert!(
                matches!(copy.1, Some(Duplicate | OutOfOrder)),
                "{s}: {outcomes:?}"
            ),
        }
        assert_eq!(older.1, Some(OutOfOrder), "{s}: {outcomes:?}");
        probe = crossing_core::policy::Decider::new(cfg);
    }
    // The live agent counted what the offline replay refused.
    let live = &st["decider"]["rejected"];
    let offline = serde_json::to_value(counters.rejected).unwrap();
    assert_eq!(live, &offline, "live and offline refusal counts");
    // The drone refused the hostile camera input in the same way.
    let drone_log = std::fs::read_to_string(&rig.drone.log).unwrap();
    assert!(
        drone_log.contains("\"wrong_version\":2"),
        "drone status: {drone_log}"
    );
    assert!(
        drone_log.contains("\"out_of_order\":2"),
        "drone: duplicate + older: {drone_log}"
    );
}
