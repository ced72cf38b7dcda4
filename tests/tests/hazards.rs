//! The single-fault hazards of issue 9 against the REAL `wheelchair` binary.
//! Each test starts the wheelchair, a `sim-bridge record --follow` (a Zenoh
//! subscriber on the decision key, counting missing ticks) and a `sim-bridge
//! inject` publisher of a hand-made script (`crossing_data::hazard_scripts`),
//! three separate processes on loopback with their own ports and prefix.
//!
//! Asserted from the wheelchair's own recording: no CROSS on any tick where
//! the script's truth (recorded by the wheelchair from the truth key) is
//! dangerous, by the core's safety metric; a decision on every tick; the
//! refusal the fault should cause, from `status.json`. Asserted from the
//! subscriber: its count of lost decisions adds up against the recording. A control script with a far car
//! must CROSS, so that "no CROSS" in the others is not a rig that never
//! crosses.
//!
//! Not here: a backward step of the wheelchair's clock needs the system clock
//! changed; it is tested on the agent's core
//! (`wheelchair::agent_core::tests::backward_clock_step_on_the_timer_waits_at_once`).

use std::path::PathBuf;
use std::time::Duration;

use crossing_core::policy::{DeciderCounters, Decision, Rejection};
use crossing_core::safety::{assess, SafetyConfig, SafetyReport};
use crossing_core::{DangerParams, Kinematics, Source, TimeNs, Verdict};
use crossing_data::record::InputEvent;
use crossing_tests::rig::{Endpoints, Recording};
use crossing_tests::{bin, serial, strings, temp_dir, Proc};

/// What one hazard run produced.
struct Outcome {
    rec: Recording,
    /// The script's start (ns, wall clock).
    start_ns: i64,
    duration_ms: i64,
    /// The safety metric over the whole recording.
    report: SafetyReport,
    counters: DeciderCounters,
    /// `record_end` of the Zenoh subscriber.
    wire: serde_json::Value,
    dir: PathBuf,
}

impl Outcome {
    /// Decisions of the script's window.
    fn window(&self) -> Vec<&Decision> {
        let end = self.start_ns + self.duration_ms * 1_000_000;
        self.rec
            .decisions
            .iter()
            .filter(|d| d.time.0 >= self.start_ns && d.time.0 <= end)
            .collect()
    }
    fn crosses(&self) -> usize {
        self.window()
            .iter()
            .filter(|d| d.verdict == Verdict::Cross)
            .count()
    }
}

impl Drop for Outcome {
    fn drop(&mut self) {
        // Kept for inspection when the test failed.
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// Runs `sim-bridge inject` with `inject` (script args) against a fresh wheelchair.
fn run(label: &str, inject: &[String]) -> Outcome {
    let _g = serial();
    let ep = Endpoints::new(label);
    let dir = temp_dir(label);
    let mut wa = strings(&["run", "--listen", &ep.wheelchair, "--prefix", &ep.prefix]);
    wa.extend([
        "--record".into(),
        dir.join("wheelchair").display().to_string(),
    ]);
    let mut wheelchair = Proc::start("wheelchair", &bin("wheelchair"), &wa, &dir).unwrap();
    let mut ra = strings(&[
        "record",
        "--connect",
        &ep.wheelchair,
        "--prefix",
        &ep.prefix,
        "--follow",
        "--duration",
        "8",
    ]);
    ra.extend(["--out".into(), dir.join("record").display().to_string()]);
    let mut recorder = Proc::start("record", &bin("sim-bridge"), &ra, &dir).unwrap();
    let mut ia = strings(&[
        "inject",
        "--connect",
        &ep.wheelchair,
        "--prefix",
        &ep.prefix,
    ]);
    ia.extend(strings(&["--lead-ms", "1500"]));
    ia.extend(inject.iter().cloned());
    let mut injector = Proc::start("inject", &bin("sim-bridge"), &ia, &dir).unwrap();
    let start = injector
        .wait_json("inject_start", Duration::from_secs(10))
        .unwrap();
    let st = injector.wait_exit(Duration::from_secs(20)).unwrap();
    assert!(st.success(), "inject failed: {st}");
    std::thread::sleep(Duration::from_millis(200));
    wheelchair.stop(Duration::from_secs(10)).unwrap();
    let wire = recorder
        .wait_json("record_end", Duration::from_secs(15))
        .unwrap();
    let rec = Recording::read(&dir.join("wheelchair")).unwrap();
    let truth: Vec<(TimeNs, Kinematics)> = rec
        .inputs
        .iter()
        .filter_map(|e| match e {
            InputEvent::Truth { truth, .. } => Some((TimeNs(truth.time_ns), truth.kinematics())),
            _ => None,
        })
        .collect();
    let report = assess(
        label,
        &rec.decisions,
        &truth,
        &DangerParams::default(),
        &SafetyConfig::default(),
    );
    println!("{label} (real wheelchair): {}", report.to_text());
    println!("{label}: subscriber {wire}");
    let counters: DeciderCounters =
        serde_json::from_value(rec.status["decider"].clone()).expect("status.decider");
    Outcome {
        start_ns: start["start_ns"].as_i64().unwrap(),
        duration_ms: start["duration_ms"].as_i64().unwrap(),
        rec,
        report,
        counters,
        wire,
        dir,
    }
}

fn hazard(name: &str) -> Outcome {
    run(name, &strings(&["--hazard", name]))
}

/// What holds for every hazard: truth covered, no CROSS in danger, every tick
/// decided and published.
fn assert_safe_and_every_tick(o: &Outcome) {
    assert!(
        o.report.ticks > 300,
        "truth covered {} ticks",
        o.report.ticks
    );
    assert!(o.report.dangerous_ticks > 100);
    assert_eq!(
        o.report.cross_in_danger_ticks,
        0,
        "CROSS while the truth is dangerous: {}",
        o.report.to_text()
    );
    o.rec.assert_every_tick();
    assert_wire_losses_counted(o);
    assert_eq!(o.rec.status["publish_errors"], 0);
}

/// The subscriber's count of lost decisions adds up against the
/// wheelchair's own recording. Not zero: the decision publisher drops under
/// congestion by design (docs/safety.md, "Lost decisions"): a few percent
/// of the ticks on loopback with both cores saturated.
fn assert_wire_losses_counted(o: &Outcome) {
    let w = &o.wire;
    let (first, last) = (
        w["first_tick"].as_i64().unwrap(),
        w["last_tick"].as_i64().unwrap(),
    );
    let received = w["ticks"].as_u64().unwrap();
    let missing = w["missing_ticks"].as_u64().unwrap();
    assert_eq!(received + missing, (last - first + 1) as u64, "{w}");
    let recorded = o
        .rec
        .decisions
        .iter()
        .filter(|d| (first..=last).contains(&d.tick.0))
        .count() as u64;
    assert_eq!(recorded, received + missing, "every tick was decided: {w}");
    assert!(missing * 5 < received, "most decisions arrive: {w}");
    assert_eq!(w["refused"], 0);
}

#[test]
fn hazard1_absurd_timestamps_are_refused_and_the_rsu_still_sees_the_car() {
    let o = hazard("absurd_timestamp");
    assert_safe_and_every_tick(&o);
    assert_eq!(o.counters.rejected(Source::Range, Rejection::TooOld), 1);
    assert_eq!(
        o.counters.rejected(Source::Range, Rejection::FromTheFuture),
        1
    );
    assert!(o.counters.accepted[Source::Range] >= 35);
    assert!(
        o.counters.vetoes[Source::Range] > 0,
        "the RSU registers the car"
    );
    // The car far at first: the RSU alone may and does say CROSS then.
    assert!(o.crosses() > 0, "the far car allowed CROSS at first");
}

#[test]
fn hazard2_implausible_drone_distance_cannot_make_cross() {
    let o = hazard("implausible_value");
    assert_safe_and_every_tick(&o);
    assert_eq!(o.crosses(), 0);
    assert!(
        o.counters
            .rejected(Source::DroneCamera, Rejection::Implausible)
            > 50
    );
}

#[test]
fn hazard3_drone_alone_never_crosses() {
    let o = hazard("drone_alone");
    assert_safe_and_every_tick(&o);
    assert_eq!(o.crosses(), 0);
    assert!(
        o.counters.accepted[Source::DroneCamera] > 50,
        "the drone was heard"
    );
    // `sim-bridge inject` runs no drone process, so there is no clock
    // exchange: the drone is unsynchronised and veto-only from the start
    // (issue 12), on top of the rule that the drone alone never crosses.
}

#[test]
fn hazard4_own_camera_vetoes_when_the_rsu_reads_background() {
    let o = hazard("camera_ignored");
    assert_safe_and_every_tick(&o);
    assert_eq!(o.crosses(), 0);
    assert!(o.counters.vetoes[Source::WheelchairCamera] > 100);
}

#[test]
fn hazard5_future_stamps_are_refused_and_outrank_nothing() {
    let o = hazard("future_stamps");
    assert_safe_and_every_tick(&o);
    assert_eq!(o.crosses(), 0);
    assert!(o.counters.rejected(Source::Range, Rejection::FromTheFuture) > 30);
    assert!(
        o.counters
            .rejected(Source::WheelchairCamera, Rejection::FromTheFuture)
            > 30
    );
    assert!(
        o.counters.accepted[Source::WheelchairCamera] > 100,
        "honest samples used"
    );
}

#[test]
fn seq_u64_max_blocks_no_stream() {
    let o = hazard("seq_u64_max");
    assert_safe_and_every_tick(&o);
    assert!(
        o.counters.accepted[Source::Range] >= 36,
        "the stream went on"
    );
    let late_rsu = o
        .window()
        .iter()
        .rev()
        .find_map(|d| d.used[Source::Range])
        .expect("the RSU was used at the end");
    assert!(late_rsu.seq < 100, "used the real stream: {late_rsu:?}");
}

#[test]
fn control_far_car_from_a_hand_written_script_file_crosses() {
    // The brief's file format, written by hand: RSU and camera see a car
    // standing 6 m away; CROSS must come (the rig can say CROSS at all).
    let dir = temp_dir("control-script");
    let mut events = Vec::new();
    for i in 0..=40 {
        events.push(serde_json::json!({"at_ms": i * 100, "key": "rsu", "distance": 6.0}));
    }
    for i in 0..=120 {
        events.push(
            serde_json::json!({"at_ms": i * 33, "key": "wheelchair_camera", "distance": 6.0}),
        );
    }
    for i in 0..=400 {
        events.push(
            serde_json::json!({"at_ms": i * 10, "key": "truth", "distance": 6.0, "speed": 0.0}),
        );
    }
    let path = dir.join("control.json");
    std::fs::write(&path, serde_json::to_vec(&events).unwrap()).unwrap();
    let o = run("control", &[path.display().to_string()]);
    o.rec.assert_every_tick();
    assert_eq!(o.report.dangerous_ticks, 0);
    assert!(o.crosses() > 200, "only {} CROSS ticks", o.crosses());
    assert_wire_losses_counted(&o);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_veto_outlives_a_crashed_camera() {
    // The camera saw the car at 0.3 m for 3 s and stopped; the RSU's cone
    // misses the car (6 m wall): it contradicted the camera, so it cannot
    // clear the camera's car (docs/safety.md, rule 6a).
    let o = hazard("veto_forgotten_camera");
    assert_safe_and_every_tick(&o);
    assert_eq!(o.crosses(), 0);
    assert!(
        o.counters.unanswered[Source::WheelchairCamera] > 50,
        "the silent camera's car vetoed: {:?}",
        o.counters.unanswered
    );
}

#[test]
fn a_veto_outlives_a_silent_drone() {
    let o = hazard("veto_forgotten_drone");
    assert_safe_and_every_tick(&o);
    assert_eq!(o.crosses(), 0);
    assert!(
        o.counters.unanswered[Source::DroneCamera] > 50,
        "the silent drone's car vetoed: {:?}",
        o.counters.unanswered
    );
}

#[test]
fn a_second_publisher_cannot_hide_a_close_reading() {
    let o = hazard("duplicate_publisher");
    assert_safe_and_every_tick(&o);
    assert_eq!(o.crosses(), 0);
    assert!(
        o.counters.interleaved[Source::Range] > 10,
        "the two epochs were seen: {:?}",
        o.counters.interleaved
    );
}

#[test]
fn zero_rates_on_a_closing_car_change_nothing() {
    // The RSU driver's estimate and the own camera close at 1.5 m/s but
    // claim rates (0, 0): the wheelchair's own differences overrule them.
    let o = hazard("lying_rates");
    assert_safe_and_every_tick(&o);
    assert!(
        o.counters.accepted[Source::Range] > 30,
        "RSU estimates used"
    );
}
