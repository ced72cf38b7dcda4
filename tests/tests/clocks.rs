//! The clock exchange between the robots, end to end: the real `wheelchair`,
//! a real `drone` whose clock is skewed on purpose (its test-only
//! `--test-clock-*` options) and `sim-bridge simulate --publish`, separate
//! processes over loopback Zenoh, each run with its own ports and prefix.
//!
//! * With the drone's clock 0.5 s ahead, 0.5 s behind, or drifting by
//!   100 ppm, the decisions equal those of a synchronised run on the same
//!   scene to within one tick, the drone takes part (full mode), the offset
//!   in the wheelchair's status is within 1 ms of the injected one, and the
//!   estimate converged within 3 s of the drone's start.
//! * A 300 ms step of the drone's clock mid-run: detected, the drone is
//!   veto-only until re-estimated at the fast exchange period (no full
//!   mode, no CROSS resting on its samples), then takes part again with the
//!   new offset.
//!
//! Times in assertions come from recorded stamps. Every recording must
//! replay (`wheelchair evaluate`) to its live decisions.
//!
//! The offset under the fault lab's 30 % loss (root, network namespaces) is
//! `tests/faultlab.rs`'s
//! `the_drone_clock_offset_is_estimated_within_2_ms_under_30_percent_loss`.

use std::time::Duration;

use crossing_core::clock_offset::{ClockPolicy, SyncState};
use crossing_core::policy::{Decision, Mode, PolicyConfig};
use crossing_core::{Source, TimeNs, Verdict};
use crossing_data::record::InputEvent;
use crossing_tests::rig::{Endpoints, Recording, Rig};
use crossing_tests::{bin, serial, strings, temp_dir, Proc};

const TICK_NS: i64 = 10_000_000;
const MS: i64 = 1_000_000;

/// What one run produced.
struct Run {
    rec: Recording,
    /// The scene's first instant on the wall clock (replay_start's base_ns).
    base_ns: i64,
    /// The wheelchair's status (its status.json, written at exit).
    status: serde_json::Value,
    /// The drone's status.json (its test clock: offset, drift, start).
    drone: serde_json::Value,
    /// Wall time at which the drone process was started.
    drone_started_ns: i64,
    dir: std::path::PathBuf,
}

impl Drop for Run {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

fn wall() -> i64 {
    crossing_net::session::wall_now().0
}

/// Starts a wheelchair and a drone with `drone_extra`, publishes the
/// `passing` scene (seed 3) once the drone's clock is synchronised, and
/// collects everything.
fn run(label: &str, drone_extra: &[&str]) -> Run {
    let _g = serial();
    let ep = Endpoints::new(label);
    let dir = temp_dir(label);
    let mut wa = strings(&["run", "--listen", &ep.wheelchair, "--prefix", &ep.prefix]);
    wa.push("--record".into());
    wa.push(dir.join("wheelchair").display().to_string());
    let mut wheelchair = Proc::start("wheelchair", &bin("wheelchair"), &wa, &dir).unwrap();
    let mut da = strings(&[
        "run",
        "--listen",
        &ep.drone,
        "--connect",
        &ep.wheelchair,
        "--prefix",
        &ep.prefix,
    ]);
    da.push("--record".into());
    da.push(dir.join("drone").display().to_string());
    da.extend(strings(drone_extra));
    let drone_started_ns = wall();
    let mut drone = Proc::start("drone", &bin("drone"), &da, &dir).unwrap();
    let mut sb = Rig::publish_scene(&ep, &dir, "passing", 3, 3000).unwrap();
    let start = sb
        .wait_json("replay_start", Duration::from_secs(20))
        .unwrap();
    assert!(sb.wait_exit(Duration::from_secs(60)).unwrap().success());
    std::thread::sleep(Duration::from_millis(300));
    drone.stop(Duration::from_secs(10)).unwrap();
    wheelchair.stop(Duration::from_secs(10)).unwrap();
    let rec = Recording::read(&dir.join("wheelchair")).unwrap();
    let status = rec.status.clone();
    let drone_status: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("drone/status.json")).unwrap()).unwrap();
    Run {
        rec,
        base_ns: start["base_ns"].as_i64().unwrap(),
        status,
        drone: drone_status,
        drone_started_ns,
        dir,
    }
}

/// The recorded clock estimates with the state the policy gives each at
/// its own instant.
fn clock_events(rec: &Recording) -> Vec<(i64, SyncState, bool, Option<i64>)> {
    let p = ClockPolicy::default();
    rec.inputs
        .iter()
        .filter_map(|e| match e {
            InputEvent::ClockOffset {
                now_ns,
                source: Source::DroneCamera,
                estimate,
                step,
            } => Some((
                *now_ns,
                p.state(estimate.as_ref(), TimeNs(*now_ns)),
                *step,
                estimate.map(|e| e.offset_at(TimeNs(*now_ns)).0),
            )),
            _ => None,
        })
        .collect()
}

/// The injected offset (ns) at wall time `t` from the drone's status.
fn injected_at(drone: &serde_json::Value, t: i64) -> i64 {
    let c = &drone["test_clock"];
    if c.is_null() {
        return 0;
    }
    let start = c["start_ns"].as_i64().unwrap();
    let el = t - start;
    let mut off = c["offset_ns"].as_i64().unwrap()
        + (el as f64 * c["drift_ppm"].as_f64().unwrap() * 1e-6) as i64;
    if let Some(after) = c["step_after_ns"].as_i64() {
        if el >= after {
            off += c["step_ns"].as_i64().unwrap();
        }
    }
    off
}

/// Verdicts of the scene by tick relative to its start.
fn verdicts(r: &Run) -> Vec<(i64, Verdict)> {
    let base_tick = r.base_ns.div_euclid(TICK_NS);
    r.rec
        .decisions
        .iter()
        .filter(|d| d.time.0 >= r.base_ns)
        .map(|d| (d.tick.0 - base_tick, d.verdict))
        .collect()
}

fn assert_replays(rec: &Recording) {
    let report = rec.offline(None);
    let c = &report["comparison"];
    assert_eq!(
        c["mismatches"], 0,
        "live and offline differ: {}",
        c["first_mismatch"]
    );
}

/// The checks of a skewed run against the synchronised reference.
fn assert_like_reference(r: &Run, reference: &[(i64, Verdict)], what: &str) {
    r.rec.assert_every_tick();
    assert_replays(&r.rec);
    // Converged (synchronised) within 3 s of the drone's start.
    let events = clock_events(&r.rec);
    let synced = events
        .iter()
        .find(|e| e.1 == SyncState::Synced)
        .unwrap_or_else(|| panic!("{what}: never synchronised: {events:?}"));
    let took = synced.0 - r.drone_started_ns;
    println!(
        "{what}: synchronised {} ms after the drone's start",
        took / MS
    );
    assert!(took < 3_000 * MS, "{what}: synchronised after {took} ns");
    assert!(events.iter().all(|e| !e.2), "{what}: no step was detected");
    // The offset in the status, against the injected one at its instant.
    let c = &r.status["clock"]["drone_camera"];
    assert_eq!(c["state"], "synced", "{what}: {c}");
    let at = c["at_ns"].as_i64().unwrap();
    let err = c["offset_ns"].as_i64().unwrap() - injected_at(&r.drone, at);
    println!(
        "{what}: offset error {:.3} ms, uncertainty {:.3} ms, rtt {:.3} ms, drift {} ppm",
        err as f64 * 1e-6,
        c["uncertainty_ns"].as_f64().unwrap() * 1e-6,
        c["rtt_ns"].as_f64().unwrap() * 1e-6,
        c["drift_ppm"]
    );
    assert!(err.abs() < MS, "{what}: offset off by {err} ns: {c}");
    // The drone took part.
    let full = r
        .rec
        .decisions
        .iter()
        .filter(|d| d.time.0 >= r.base_ns && d.mode == Mode::Full)
        .count();
    // (about 80-150 ticks of the scene's 9 s: the drone sees the car
    // only on part of its path)
    assert!(full > 50, "{what}: {full} ticks in full mode");
    // Decisions equal the synchronised run's to within one tick.
    let mine = verdicts(r);
    let by_tick: std::collections::BTreeMap<i64, Verdict> = reference.iter().copied().collect();
    let end = reference.last().unwrap().0.min(mine.last().unwrap().0);
    let mut compared = 0;
    for (k, v) in mine.iter().filter(|(k, _)| *k <= end) {
        let near = [k - 1, *k, k + 1]
            .iter()
            .filter_map(|j| by_tick.get(j))
            .any(|x| x == v);
        assert!(
            near,
            "{what}: tick {k} of the scene says {v:?}, the synchronised run not within one tick"
        );
        compared += 1;
    }
    assert!(compared > 500, "{what}: only {compared} ticks compared");
    assert!(mine.iter().any(|(_, v)| *v == Verdict::Cross));
    assert!(mine.iter().any(|(_, v)| *v == Verdict::Wait));
}

#[test]
fn a_skewed_or_drifting_drone_clock_decides_as_a_synchronised_one() {
    let reference = run("clk-sync", &[]);
    reference.rec.assert_every_tick();
    assert_replays(&reference.rec);
    let ref_verdicts = verdicts(&reference);
    for (label, extra) in [
        ("clk-ahead", &["--test-clock-offset-ms", "500"][..]),
        ("clk-behind", &["--test-clock-offset-ms", "-500"][..]),
        ("clk-drift", &["--test-clock-drift-ppm", "100"][..]),
    ] {
        let r = run(label, extra);
        assert_like_reference(&r, &ref_verdicts, label);
    }
}

#[test]
fn a_step_of_the_drone_clock_makes_it_veto_only_until_re_estimated() {
    // The step falls a few seconds into the scene (the scene starts about
    // 3.5 s after the drone).
    let r = run(
        "clk-step",
        &[
            "--test-clock-offset-ms",
            "20",
            "--test-clock-step-after-s",
            "5",
            "--test-clock-step-ms",
            "300",
        ],
    );
    r.rec.assert_every_tick();
    assert_replays(&r.rec);
    let step_at = r.drone["test_clock"]["start_ns"].as_i64().unwrap() + 5_000 * MS;
    assert!(step_at > r.base_ns, "the step falls inside the scene");
    let events = clock_events(&r.rec);
    let detected = events
        .iter()
        .find(|e| e.2)
        .unwrap_or_else(|| panic!("the step was detected: {events:?}"));
    assert!(detected.0 >= step_at, "detected after it happened");
    let resynced = events
        .iter()
        .find(|e| e.0 > detected.0 && e.1 == SyncState::Synced)
        .unwrap_or_else(|| panic!("re-estimated: {events:?}"));
    println!(
        "step detected {} ms after it, re-estimated {} ms after detection",
        (detected.0 - step_at) / MS,
        (resynced.0 - detected.0) / MS
    );
    // After a step the exchanges run at the fast period (100 ms): two more
    // make the estimate, well before the slow period's second.
    assert!(
        resynced.0 - detected.0 < 1_000 * MS,
        "re-estimated at the fast period after the step"
    );
    // From the step until re-estimated: the drone never supports CROSS and
    // no full mode rests on it (its samples are refused as future, or
    // forgotten at the detection). A tick is decided `tick_grace_ms` after
    // its end, so one that ends within that grace before the re-estimate
    // already decides with it (and with drone samples mapped by it): the
    // window ends at the last tick decided before the re-estimate.
    let grace_ns = i64::from(PolicyConfig::default().tick_grace_ms) * MS;
    let between: Vec<&Decision> = r
        .rec
        .decisions
        .iter()
        .filter(|d| d.time.0 > step_at && d.time.0 + grace_ns < resynced.0)
        .collect();
    assert!(!between.is_empty());
    // A drone sample captured before the step was mapped with the offset
    // that was right for it and may be used until it ages out; one stamped
    // after the step (300 ms ahead under the old offset) must never be.
    let mut late_full = 0;
    for d in &between {
        if let Some(u) = d.used[Source::DroneCamera] {
            let admitted = d.time.0 - u.age_ns;
            assert!(
                admitted < step_at,
                "a decision rests on a drone sample stamped after the step: {d:?}"
            );
        }
        if d.mode == Mode::Full && d.time.0 > step_at + 200 * MS {
            late_full += 1;
        }
    }
    // Pre-step samples are stale 100 ms after the step (their deadline).
    assert_eq!(late_full, 0, "full mode long after the step");
    // Re-estimated to the new offset; the drone takes part again.
    let off = resynced.3.unwrap();
    let err = off - injected_at(&r.drone, resynced.0);
    assert!(err.abs() < MS, "new offset off by {err} ns");
    let after: Vec<&Decision> = r
        .rec
        .decisions
        .iter()
        .filter(|d| d.time.0 > resynced.0)
        .collect();
    let used = after
        .iter()
        .filter(|d| d.used[Source::DroneCamera].is_some())
        .count();
    let full = after.iter().filter(|d| d.mode == Mode::Full).count();
    println!(
        "after re-estimation: {} ticks, {used} use the drone, {full} in full mode, last {:?}",
        after.len(),
        after.last()
    );
    assert!(full > 0, "the drone takes part again");
    let c = &r.status["clock"]["drone_camera"];
    assert_eq!(c["steps"], 1, "{c}");
    assert_eq!(c["state"], "synced", "{c}");
}
